"""Hostile records and files met by the workflow's commands, each one line naming the file and
the field (exit 2), nothing run: a pack.json, sweep.json, reproduction.json or cases.json of the
wrong types or nested 100 000 deep, a garbled reproduction.json (said to be garbled, not
missing), a bed.data line that is not an atom (named, not a grain-count mismatch), a config of a
5000-deep array."""

from __future__ import annotations

import json
import shutil

import pytest

from mbs_cli import QUICK, cli_in_process


def _deep(depth: int) -> str:
    return "[" * depth + "]" * depth


@pytest.fixture
def bed(quick_bed, tmp_path):
    copy = tmp_path / "bed"
    shutil.copytree(quick_bed, copy)
    return copy


@pytest.mark.parametrize("text,message", [
    (lambda ok: json.dumps(dict(ok, surface_shares="abc")),
     "pack.json: surface_shares: 'abc' is not a list of tables"),
    (lambda ok: _deep(100_000), "pack.json: nested deeper than 32 levels"),
    (lambda ok: json.dumps(dict(ok, data_file="../../../etc/hostname")),
     "pack.json: data_file: '../../../etc/hostname' is not a plain file name"),
    (lambda ok: json.dumps(dict(ok, surface_shares=[{"top": "x"}])),
     "pack.json: surface_shares[0]: {'top': 'x'} lacks class, d, band, bulk")],
    ids=["types", "nesting", "a file out of the folder", "shares without their keys"])
def test_a_bed_with_a_hostile_pack_json(bed, tmp_path, capsys, text, message):
    path = bed / "pack.json"
    path.write_text(text(json.loads(path.read_text())))
    out = tmp_path / "run"
    code, err = cli_in_process(capsys, "run", QUICK, "--tau-star", "0.1", "--bed", bed,
                               "-o", out)
    assert code == 2 and message in err and err.count("\n") == 1, err
    assert not out.exists()


def test_a_bed_data_line_that_is_not_an_atom(bed, tmp_path, capsys):
    path = bed / "bed.data"
    lines = path.read_text().splitlines(keepends=True)
    k = next(i for i, line in enumerate(lines) if line.startswith("Atoms")) + 5
    lines[k] = "abc 1 2 x\n"
    path.write_text("".join(lines))
    code, err = cli_in_process(capsys, "run", QUICK, "--tau-star", "0.1", "--bed", bed,
                               "-o", tmp_path / "run")
    assert code == 2 and err.count("\n") == 1, err
    assert (f"bed.data: line {k + 1}: 'abc 1 2 x' is not an atom line of atom_style sphere"
            in err), err
    assert "grains, the config has" not in err


@pytest.mark.parametrize("text,message", [
    (json.dumps({"tau_star": "abc"}), "sweep.json: tau_star: 'abc' is not a list of Shields"),
    (json.dumps({"runs": 5}), "sweep.json: runs: 5 is not a list of runs"),
    (_deep(100_000), "sweep.json: nested deeper than 32 levels")],
    ids=["tau_star a word", "runs a number", "nesting"])
def test_a_sweep_folder_with_a_hostile_sweep_json(quick_bed, tmp_path, capsys, text, message):
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    (sweep / "sweep.json").write_text(text)
    code, err = cli_in_process(capsys, "sweep", QUICK, "--tau-star", "0.1", "--bed", quick_bed,
                               "-o", sweep)
    assert code == 2 and message in err and err.count("\n") == 1, err
    assert sorted(p.name for p in sweep.iterdir()) == ["sweep.json"]


@pytest.mark.parametrize("text,message", [
    ("{garbled", "reproduction.json: not readable JSON"),
    (json.dumps({"sweeps": 5}), "reproduction.json: sweeps: 5 is not a table of sweeps"),
    (_deep(100_000), "reproduction.json: nested deeper than 32 levels"),
    (json.dumps({"schedule": "x"}), "reproduction.json: schedule: 'x' is not a schedule (full, "
                                    "quick)"),
    (json.dumps({"schedule": "quick", "estimated_cost": {"a": {}}}),
     "reproduction.json: estimated_cost.a: {} is not a sweep's cost")],
    ids=["garbled", "sweeps a number", "nesting", "schedule unknown", "a cost of no fields"])
def test_a_page_of_a_hostile_reproduction_json(tmp_path, capsys, text, message):
    out = tmp_path / "reproduction"
    out.mkdir()
    (out / "reproduction.json").write_text(text)
    code, err = cli_in_process(capsys, "reproduce", "--quick", "--page-only", "-o", out)
    assert code == 2 and message in err and err.count("\n") == 1, err
    assert "holds no reproduction.json" not in err
    assert sorted(p.name for p in out.iterdir()) == ["reproduction.json"]


@pytest.mark.parametrize("text,message", [
    (json.dumps({"wall_time": "x"}), "cases.json: wall_time: 'x' is not a number"),
    (_deep(100_000), "cases.json: nested deeper than 32 levels")], ids=["types", "nesting"])
def test_a_page_of_a_hostile_cases_json(tmp_path, capsys, text, message):
    out = tmp_path / "sorting"
    out.mkdir()
    (out / "cases.json").write_text(text)
    code, err = cli_in_process(capsys, "sorting", "vertical", "--page-only", "-o", out)
    assert code == 2 and message in err and err.count("\n") == 1, err


def test_a_config_of_a_5000_deep_array(tmp_path, capsys):
    config = tmp_path / "deep.toml"
    config.write_text(QUICK.read_text() + f"\n[extra]\nx = {_deep(5000)}\n")
    code, err = cli_in_process(capsys, "pack", config, "-o", tmp_path / "pack")
    assert code == 2 and err.count("\n") == 1, err
    assert f"{config}: -: nested deeper than 32 levels of arrays and tables" in err, err
    assert not (tmp_path / "pack").exists()
