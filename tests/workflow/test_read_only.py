"""On a read-only file system every command says so in one line (the file and "Read-only file
system"), exits 1 and writes nothing; no traceback."""

import pytest

from mbs.post import post_run
from mbs.post.synthetic import make_run, make_sweep

from mbs_cli import QUICK, run_mbs
from mounts import read_only_tmpfs


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    base = tmp_path_factory.mktemp("ro-src")
    fresh = make_sweep(base / "fresh", tau_stars=(0.1, 0.2), n_frames=16)
    sweep = make_sweep(base / "sweep", tau_stars=(0.1, 0.2), n_frames=16)
    for run in sweep.glob("tau_*"):
        post_run(run)                  # current summaries: the report itself is refused
    return {"run": make_run(base / "run", n_frames=6), "sweep": sweep, "fresh": fresh}


CASES = {
    "run": ["run", QUICK, "--tau-star", "0.1", "-o", "{ro}/new"],
    "run into a run": ["run", QUICK, "--tau-star", "0.1", "-o", "{ro}/run"],
    "sweep": ["sweep", QUICK, "--tau-star", "0.1,0.2", "-o", "{ro}/new"],
    "pack": ["pack", QUICK, "-o", "{ro}/new"],
    "post": ["post", "{ro}/run"],
    "report": ["report", "{ro}/sweep"],
    "movie": ["movie", "{ro}/run"],
}


@pytest.mark.parametrize("case", CASES)
def test_a_read_only_disk_is_one_line(tmp_path, made, case):
    with read_only_tmpfs(tmp_path / "ro", made) as ro:
        args = [str(a).format(ro=ro) for a in CASES[case]]
        proc = run_mbs(*args, check=False, timeout=120)
        assert proc.returncode == 1, proc.stdout + proc.stderr
        assert "Traceback" not in proc.stderr
        errors = [line for line in proc.stderr.splitlines() if "error" in line]
        assert len(errors) == 1 and "Read-only file system" in errors[0], proc.stderr
        assert not (ro / "new").exists()


def test_a_report_of_runs_it_cannot_analyse_says_why_per_run(tmp_path, made):
    with read_only_tmpfs(tmp_path / "ro", made) as ro:
        proc = run_mbs("report", ro / "fresh", check=False, timeout=120)
        assert proc.returncode == 1 and "Traceback" not in proc.stderr
        for name in ("tau_0.1000", "tau_0.2000"):
            assert (f"{name}: not analysed ({ro}/fresh/{name}/transport.csv: Read-only file "
                    "system)") in proc.stderr, proc.stderr
