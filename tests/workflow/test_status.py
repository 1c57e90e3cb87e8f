"""`mbs status` says what a folder is not (exit 2) when it is no sweep it can read: an empty
folder, /bin, a run directory, a garbage, truncated or empty sweep.json, a sweep whose run
directories are all gone. In a sweep it counts a run with an unreadable run.json as corrupt
and a run directory that is gone as missing (exit 1), never as pending."""

import shutil

import pytest

from mbs_cli import QUICK, cli_in_process, run_mbs


@pytest.fixture(scope="module")
def prepared(quick_bed, tmp_path_factory):
    """A sweep of three prepared (not started) runs: --slurm without --submit."""
    out = tmp_path_factory.mktemp("status") / "sweep"
    run_mbs("sweep", QUICK, "--tau-star", "0.1,0.2,0.3", "--bed", quick_bed, "-o", out,
            "--slurm")
    return out


def _folder(tmp_path, prepared, case):
    if case == "/bin":
        return "/bin"
    folder = tmp_path / "f"
    if case == "a file":
        folder.write_text("x")
        return folder
    folder.mkdir()
    if case == "run directory":
        shutil.copy(prepared / "tau_0.1000" / "run.json", folder)
    text = (prepared / "sweep.json").read_bytes()
    written = {"garbage sweep.json": b"\x00\xff{garbage", "truncated sweep.json": text[:200],
               "sweep.json without runs": b'{"runs": []}', "sweep.json a list": b"[1, 2]",
               "run directories gone": text}
    if case in written:
        (folder / "sweep.json").write_bytes(written[case])
    return folder


CASES = {"empty folder": "is not a sweep directory: no sweep.json there",
         "/bin": "is not a sweep directory: no sweep.json there",
         "a file": "is not a directory",
         "run directory": "is a run directory (run.json), not a sweep directory",
         "garbage sweep.json": "sweep.json: not readable JSON",
         "truncated sweep.json": "sweep.json: not readable JSON",
         "sweep.json without runs": "sweep.json: no list of runs",
         "sweep.json a list": "sweep.json: not a JSON object",
         "run directories gone": "none of the 3 run directories sweep.json lists is there"}


@pytest.mark.parametrize("case", list(CASES))
def test_folder_that_is_not_a_readable_sweep(prepared, tmp_path, capsys, case):
    code, err = cli_in_process(capsys, "status", _folder(tmp_path, prepared, case))
    assert code == 2 and CASES[case] in err and err.count("\n") == 1, err


def test_corrupt_and_missing_runs_are_counted_as_such(prepared, tmp_path):
    sweep = tmp_path / "sweep"
    shutil.copytree(prepared, sweep)
    (sweep / "tau_0.2000" / "run.json").write_bytes(b'{"status": "runn')
    shutil.rmtree(sweep / "tau_0.3000")
    shown = run_mbs("status", sweep, check=False)
    assert shown.returncode == 1
    rows = [line.split()[:2] for line in shown.stdout.splitlines()[:-1]]
    assert rows == [["tau_0.1000", "pending"], ["tau_0.2000", "corrupt"],
                    ["tau_0.3000", "missing"]]
    assert shown.stdout.splitlines()[-1] == \
        "0 done, 0 running, 0 failed, 1 pending, 1 corrupt, 1 missing"
