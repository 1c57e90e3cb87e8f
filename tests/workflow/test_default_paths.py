"""The default output paths (runs/NAME/pack, runs/NAME/tau_X, runs/NAME-sweep) stay under runs/:
a bed.name that is not one plain file-name component (absolute, '..', a '/', a leading dot or
dash) is refused, naming bed.name, before anything is written."""

import pytest

from mbs_cli import QUICK, cli_in_process

NAMES = ["/abs/path", "../../x", "..", "a/b", ".hidden", "-rf", "a b"]
COMMANDS = {"pack": ["pack"], "run": ["run", "--tau-star", "0.1"],
            "sweep": ["sweep", "--tau-star", "0.1"], "slurm": ["sweep", "--tau-star", "0.1",
                                                              "--slurm"]}


@pytest.mark.parametrize("command", list(COMMANDS))
@pytest.mark.parametrize("name", NAMES)
def test_name_that_would_leave_runs_is_refused(tmp_path, monkeypatch, capsys, command, name):
    here = tmp_path / "a" / "b"
    here.mkdir(parents=True)
    monkeypatch.chdir(here)
    code, err = cli_in_process(capsys, *COMMANDS[command], QUICK, "--set", f'bed.name="{name}"')
    assert code == 2 and "bed.name: must be a plain file name" in err, err
    assert [p for p in tmp_path.rglob("*") if p.name not in ("a", "b")] == []


def test_file_stem_as_default_name_is_checked_too(tmp_path, monkeypatch, capsys):
    text = QUICK.read_text().replace('name = "quick"\n', "")
    config = tmp_path / "-x.toml"
    config.write_text(text)
    monkeypatch.chdir(tmp_path)
    code, err = cli_in_process(capsys, "pack", config)
    assert code == 2 and "bed.name: not given, and the file's stem" in err, err
    assert sorted(tmp_path.iterdir()) == [config]
