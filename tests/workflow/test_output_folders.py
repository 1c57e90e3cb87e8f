"""Where a command may write: an output folder of another kind (one holding a run's, a packed
bed's, a sweep's or a study's record) is refused with exit 2 and one line, before anything is
made in it, so a finished run is never overwritten by `mbs pack -o`; a file where a folder
goes, a folder name the file system cannot hold, a `--page-only` of a folder with no study are
the same (exit 2, nothing made); no file a command creates goes through a symbolic link (a link
planted as the lock, a record, a deck, a log or a run's folder is refused and its target never
created)."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest

from mbs_cli import QUICK, cli_in_process

DATA = Path(__file__).resolve().parents[1] / "post" / "data"

# a folder of each kind: the record that says what it is, and files a command would replace
KINDS = {"run": "run.json", "pack": "pack.json", "sweep": "sweep.json",
         "reproduction": "reproduction.json", "cases": "cases.json"}


def _folder(where: Path, kind: str) -> Path:
    folder = where / f"{kind}_folder"
    folder.mkdir()
    record = DATA / "run.json" if kind == "run" else None
    (folder / KINDS[kind]).write_text(record.read_text() if record else "{}\n")
    for name in ("log.lammps", "bed.data", "in.pack", "in.run"):
        (folder / name).write_text(f"the {kind}'s own {name}\n")
    return folder


def _snapshot(folder: Path) -> dict:
    return {str(p.relative_to(folder)): p.read_bytes() if p.is_file() else None
            for p in sorted(folder.rglob("*"))}


COMMANDS = {    # command -> (argv before the folder, the kind it writes)
    "pack": (["pack", QUICK, "-o"], "pack"),
    "run": (["run", QUICK, "--tau-star", "0.1", "-o"], "run"),
    "sweep": (["sweep", QUICK, "--tau-star", "0.1,0.2", "-o"], "sweep"),
    "demo": (["demo", "-o"], "sweep"),
    "reproduce --page-only": (["reproduce", "--quick", "--page-only", "-o"], "reproduction"),
    "sorting --page-only": (["sorting", "vertical", "--page-only", "-o"], "cases"),
}
CASES = [(command, kind) for command, (_, own) in COMMANDS.items() for kind in KINDS
         if kind != own]


@pytest.mark.parametrize("command,kind", CASES, ids=[f"{c} -o {k}" for c, k in CASES])
def test_an_output_folder_of_another_kind_is_refused(tmp_path, capsys, command, kind):
    argv, _ = COMMANDS[command]
    folder = _folder(tmp_path, kind)
    before = _snapshot(folder)
    code, err = cli_in_process(capsys, *argv, folder)
    assert code == 2, err
    assert f"{folder}: holds {KINDS[kind]}" in err and "nothing written" in err, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert _snapshot(folder) == before          # no lock, no record, no log replaced


def test_a_run_copied_elsewhere_keeps_its_files(tmp_path, capsys):
    """The issue's case: `cp -r runs/r2 runcopy; mbs pack -o runcopy` replaced the finished
    run's log and bed."""
    runcopy = _folder(tmp_path, "run")
    before = _snapshot(runcopy)
    code, err = cli_in_process(capsys, "pack", QUICK, "-o", runcopy)
    assert code == 2 and "holds run.json (a run), so it is not a packed bed" in err, err
    assert _snapshot(runcopy) == before


def test_a_sweep_whose_run_folder_is_of_another_kind(tmp_path, capsys):
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    inner = sweep / "tau_0.1000"
    inner.mkdir()
    (inner / "pack.json").write_text("{}\n")
    code, err = cli_in_process(capsys, "sweep", QUICK, "--tau-star", "0.1", "-o", sweep)
    assert code == 2 and f"{inner}: holds pack.json (a packed bed)" in err, err
    assert sorted(p.name for p in sweep.rglob("*")) == ["pack.json", "tau_0.1000"]


FILE_IN_THE_WAY = {
    "sorting --page-only -o FILE": ["sorting", "vertical", "--page-only", "-o", "{file}"],
    "sorting --publish FILE": ["sorting", "vertical", "--page-only", "-o", "{folder}",
                               "--publish", "{file}"],
    "demo -o FILE": ["demo", "-o", "{file}"],
    "pack -o FILE": ["pack", QUICK, "-o", "{file}"],
    "reproduce --publish FILE": ["reproduce", "--quick", "--page-only", "-o", "{folder}",
                                 "--publish", "{file}"],
}


@pytest.mark.parametrize("case", FILE_IN_THE_WAY)
def test_a_file_where_a_folder_goes_is_bad_input(tmp_path, capsys, case):
    target = tmp_path / "a_file"
    target.write_text("kept\n")
    folder = tmp_path / "empty"
    folder.mkdir()
    argv = [str(a).format(file=target, folder=folder) for a in FILE_IN_THE_WAY[case]]
    code, err = cli_in_process(capsys, *argv)
    assert code == 2 and f"{target}: a file is in the way (not a directory)" in err, err
    assert target.read_text() == "kept\n" and list(folder.iterdir()) == []


@pytest.mark.parametrize("study", ["vertical", "segregation"])
def test_a_page_of_a_folder_with_no_study_makes_nothing(tmp_path, capsys, study):
    new = tmp_path / "new"
    code, err = cli_in_process(capsys, "sorting", study, "--page-only", "-o", new)
    assert code == 2 and "holds no cases.json" in err and err.count("\n") == 1, err
    assert not new.exists()


@pytest.mark.parametrize("command", [["pack"], ["run", "--tau-star", "0.1"],
                                     ["sweep", "--tau-star", "0.1"]])
def test_a_folder_name_longer_than_the_file_system_takes(tmp_path, capsys, monkeypatch,
                                                         command):
    """A 300-character bed.name names the default folder runs/NAME/...: exit 2 and one line
    (it was 'File name too long', exit 1)."""
    config = tmp_path / "long.toml"
    config.write_text(QUICK.read_text().replace('name = "quick"', f'name = "{"b" * 300}"'))
    assert "b" * 300 in config.read_text()
    monkeypatch.chdir(tmp_path)
    code, err = cli_in_process(capsys, command[0], config, *command[1:])
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err, err
    assert not (tmp_path / "runs").exists()


# ------------------------------------------------------------------ symbolic links

LINKED = [".mbs.lock", "pack.json", "in.pack", "init.data", "log.lammps", "bed.png"]


@pytest.mark.parametrize("name", LINKED)
def test_a_link_in_a_folder_a_command_writes_is_refused(tmp_path, capsys, name):
    """`ln -s ELSEWHERE/created DIR/.mbs.lock; mbs pack -o DIR` created the link's target (as
    root in a shared folder: any file)."""
    elsewhere, folder = tmp_path / "elsewhere", tmp_path / "dir"
    elsewhere.mkdir()
    folder.mkdir()
    (folder / name).symlink_to(elsewhere / "created")
    code, err = cli_in_process(capsys, "pack", QUICK, "-o", folder)
    assert code == 2 and f"{folder / name}: a symbolic link" in err, err
    assert not (elsewhere / "created").exists() and list(elsewhere.iterdir()) == []


def test_a_linked_run_folder_of_a_sweep_is_refused(tmp_path, capsys, quick_bed):
    elsewhere, sweep = tmp_path / "elsewhere", tmp_path / "sweep"
    elsewhere.mkdir()
    sweep.mkdir()
    (sweep / "tau_0.1000").symlink_to(elsewhere, target_is_directory=True)
    code, err = cli_in_process(capsys, "sweep", QUICK, "--tau-star", "0.1", "--bed", quick_bed,
                               "-o", sweep)
    assert code == 2 and f"{sweep / 'tau_0.1000'}: a symbolic link" in err, err
    assert list(elsewhere.iterdir()) == [] and sorted(os.listdir(sweep)) == ["tau_0.1000"]


def test_a_link_planted_in_a_run_folder_before_the_run(tmp_path, capsys, quick_bed):
    """A run folder with a link where the engine would write its log: refused, the link's
    target never created (the engine's own files are not opened by mbs)."""
    elsewhere, run = tmp_path / "elsewhere", tmp_path / "run"
    elsewhere.mkdir()
    run.mkdir()
    (run / "log.lammps").symlink_to(elsewhere / "log")
    code, err = cli_in_process(capsys, "run", QUICK, "--tau-star", "0.1", "--bed", quick_bed,
                               "-o", run)
    assert code == 2 and f"{run / 'log.lammps'}: a symbolic link" in err, err
    assert list(elsewhere.iterdir()) == []


def test_a_published_copy_goes_through_no_link(tmp_path):
    """`--publish` copies into folders it makes; one that is a link is refused, and a file a
    link brings into the output is not copied."""
    from mbs.io.files import LinkRefused
    from mbs.studies.gotoh2000.study import publish
    out, dest, elsewhere = tmp_path / "out", tmp_path / "dest", tmp_path / "elsewhere"
    (out / "calib" / "report").mkdir(parents=True)
    (out / "calib" / "report" / "report.md").write_text("the report\n")
    (out / "REPRODUCTION.md").symlink_to(Path("/etc/hostname"))
    elsewhere.mkdir()
    dest.mkdir()
    assert publish(out, dest) == 1
    assert not (dest / "REPRODUCTION.md").exists()
    shutil.rmtree(dest / "calib")
    (dest / "calib").symlink_to(elsewhere, target_is_directory=True)
    with pytest.raises(LinkRefused, match="calib: a symbolic link"):
        publish(out, dest)
    assert list(elsewhere.iterdir()) == []
    assert json.dumps(sorted(os.listdir(dest))) == '["calib"]'
