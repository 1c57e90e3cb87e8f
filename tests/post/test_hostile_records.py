"""Records a hostile user wrote, read by post, movie, report and status from real files: every
file a record names is a plain name inside its own folder and no link is followed (nothing of
/etc reaches summary.json or the report); every field of the wrong type or outside its range is
one line naming the file and the field, never a traceback; one bad run is reported and left out
by `mbs report` and `mbs status`, which go on with the others; a record nested 100 000 deep is
one line naming the file."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from mbs.cli import main
from mbs.io.files import MAX_NESTING, RecordError, read_json
from mbs.io.records import (CaseSetRecord, PackRecord, ReproductionRecord, RunRecord, Summary,
                            SweepRecord, read_record)
from mbs.post.synthetic import make_sweep

OUTSIDE = Path("/etc/hostname")


def _edit(path: Path, **changes) -> None:
    data = json.loads(path.read_text())
    data.update(changes)
    path.write_text(json.dumps(data))


def _deep(depth: int = 100_000) -> str:
    return "[" * depth + "]" * depth


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    return make_sweep(tmp_path_factory.mktemp("hostile") / "sweep", n_frames=16)


@pytest.fixture
def work(sweep, tmp_path):
    copy = tmp_path / "sweep"
    shutil.copytree(sweep, copy)
    return copy


NAMED = {"an absolute dump_file": ("dump_file", str(OUTSIDE)),
         "a dump_file up and out": ("dump_file", "../../../../../../etc/hostname"),
         "an absolute log_file": ("log_file", str(OUTSIDE)),
         "a log_file up and out": ("log_file", "../../../../../../etc/hostname")}


@pytest.mark.parametrize("case", NAMED)
def test_a_file_a_run_names_outside_its_folder_is_refused(run_factory, capsys, case):
    key, value = NAMED[case]
    run = run_factory(n_frames=6)
    _edit(run / "run.json", **{key: value})
    assert main(["post", str(run)]) == 1
    err = capsys.readouterr().err
    text = (run / "summary.json").read_text()
    assert f"run.json: {key}: {value!r} is not a plain file name inside the record's folder" \
        in err, err
    assert json.loads(text)["ok"] is False and "Traceback" not in err
    if OUTSIDE.is_file() and OUTSIDE.read_text().strip():
        assert OUTSIDE.read_text().split()[0] not in text     # nothing of the file is quoted


@pytest.mark.parametrize("name", ["dump.lammpstrj", "log.lammps"])
def test_a_link_in_the_run_folder_is_not_followed(run_factory, capsys, name):
    run = run_factory(n_frames=6)
    (run / name).unlink()
    (run / name).symlink_to(OUTSIDE)
    assert main(["post", str(run)]) == 1
    err = capsys.readouterr().err
    assert f"{run / name}: a symbolic link" in err, err
    assert json.loads((run / "summary.json").read_text())["ok"] is False


def test_a_linked_run_json_is_not_read(run_factory, tmp_path, capsys):
    run = run_factory(n_frames=6)
    elsewhere = tmp_path / "elsewhere.json"
    shutil.move(run / "run.json", elsewhere)
    (run / "run.json").symlink_to(elsewhere)
    assert main(["post", str(run)]) == 1
    assert f"{run / 'run.json'}: a symbolic link" in capsys.readouterr().err


TYPED = {   # run.json: key, value, what `mbs post` says
    "dump_file a number": ("dump_file", 5, "run.json: dump_file: 5 is not text"),
    "config.run a number": ("config", {"run": 5}, "run.json: config.run: 5 is not a table"),
    "material.s 1": ("material", {"s": 1.0}, "run.json: material.s: 1.0 is not a specific gravity"),
    "status a list": ("status", ["finished"], "run.json: status: ['finished'] is not text"),
    "d_m negative": ("d_m", -0.002, "run.json: d_m: -0.002 is not a number > 0"),
    "length negative": ("domain", {"length": -0.05, "dimension": 2},
                        "run.json: domain.length: -0.05 is not a length (> 0)"),
    "engine unknown": ("engine", "x", "run.json: engine: 'x' is not an engine (lammps, liggghts)"),
    "dt infinite": ("dt", float("inf"), "run.json: dt: inf is not a number"),
    "flow.depth null": ("config", {"flow": {"depth": None}},
                        "run.json: config.flow.depth: null is not a number"),
    "flow.packed_fraction a word": ("config", {"flow": {"packed_fraction": "x"}},
                                    "run.json: config.flow.packed_fraction: 'x' is not a number"),
    "flow.depth 0": ("config", {"flow": {"depth": 0}}, "run.json: config.flow.depth: 0 is not in"),
    "bed shares of no class": ("bed_surface_shares", [{}],
                               "run.json: bed_surface_shares[0]: {} lacks class, d, top, band"),
}


@pytest.mark.parametrize("case", TYPED)
def test_a_field_of_the_wrong_type_names_file_and_field(run_factory, capsys, case):
    key, value, message = TYPED[case]
    run = run_factory(n_frames=6)
    _edit(run / "run.json", **{key: value})
    assert main(["post", str(run)]) == 1
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err, err
    assert json.loads((run / "summary.json").read_text())["ok"] is False


@pytest.mark.parametrize("value", [5, "../../../../etc/hostname"])
def test_the_movie_names_the_field(run_factory, capsys, value):
    run = run_factory(n_frames=6)
    _edit(run / "run.json", dump_file=value)
    assert main(["movie", str(run)]) == 1
    err = capsys.readouterr().err
    assert "run.json: dump_file: " in err and err.count("\n") == 1, err
    assert not (run / "movie.gif").exists()


def test_report_leaves_out_the_bad_runs_and_goes_on(work, capsys):
    bad = {"tau_0.0300": {"config": {"run": 5}}, "tau_0.0450": {"dump_file": str(OUTSIDE)},
           "tau_0.0600": {"ustar": 1e200}, "tau_0.1000": {"classes": "x"}}
    for name, change in bad.items():
        _edit(work / name / "run.json", **change)
    assert main(["report", str(work)]) == 1
    err = capsys.readouterr().err
    assert "config.run: 5 is not a table" in err and "dump_file: '/etc/hostname'" in err
    assert "ustar: 1e+200 m/s gives no finite Shields number" in err
    assert "classes: 'x' is not a list of classes" in err
    assert "built from 3 of 7 runs" in err and "Traceback" not in err
    assert (work / "report" / "report.md").is_file()


def test_a_garbled_current_summary_is_analysed_again(work, capsys):
    """summary.json newer than the run but mistyped: `mbs report` analyses the run again
    instead of believing `ok: "yes"` or failing on `classes: 5`; the others it reuses."""
    assert main(["report", str(work)]) == 0
    garbled = {"tau_0.0300": {"classes": 5}, "tau_0.0450": {"classes": [{"q_star": "abc"}]},
               "tau_0.0600": {"ok": "yes"}, "tau_0.1000": {"missing": [5]}}
    for name, change in garbled.items():
        path = work / name / "summary.json"
        _edit(path, **change)
        with pytest.raises(RecordError, match=f"summary.json: {next(iter(change))}"):
            read_record(path, Summary)
    capsys.readouterr()
    assert main(["report", str(work)]) == 0
    analysed = [line.split()[-1] for line in capsys.readouterr().out.splitlines()
                if line.startswith("mbs report: post ")]
    assert analysed == list(garbled)
    assert all(read_record(work / name / "summary.json", Summary).ok for name in garbled)


def test_composition_names_a_garbled_summary(run_factory, capsys):
    run = run_factory(n_frames=6)
    (run / "summary.json").write_text('{"classes": 5}')
    assert main(["post", str(run), "--composition"]) == 2
    err = capsys.readouterr().err
    assert "summary.json: classes: 5 is not a list of classes" in err and "Traceback" not in err


RECORDS = {   # kind, what a hostile file holds, what the reader says
    "pack.json surface_shares": (PackRecord, {"surface_shares": "abc"},
                                 "pack.json: surface_shares: 'abc' is not a list of tables"),
    "sweep.json runs": (SweepRecord, {"runs": 5}, "sweep.json: runs: 5 is not a list of runs"),
    "sweep.json tau_star": (SweepRecord, {"tau_star": ["abc"]},
                            "sweep.json: tau_star: ['abc'] is not a list of Shields numbers"),
    "sweep.json a run out of the sweep": (
        SweepRecord, {"runs": [{"dir": "../../etc"}]},
        "sweep.json: runs[0].dir: '../../etc' is not a plain file name inside"),
    "reproduction.json sweeps": (ReproductionRecord, {"sweeps": 5},
                                 "reproduction.json: sweeps: 5 is not a table of sweeps"),
    "cases.json wall_time": (CaseSetRecord, {"wall_time": "x"},
                             "cases.json: wall_time: 'x' is not a number"),
}


@pytest.mark.parametrize("case", RECORDS)
def test_every_record_checks_its_fields(tmp_path, case):
    kind, data, message = RECORDS[case]
    path = tmp_path / kind.FILE
    path.write_text(json.dumps(data))
    with pytest.raises(RecordError) as raised:
        read_record(path, kind)
    assert str(raised.value).startswith(str(path)) and message in str(raised.value)


@pytest.mark.parametrize("name", ["run.json", "pack.json", "sweep.json", "summary.json",
                                  "reproduction.json", "cases.json"])
def test_a_record_nested_100000_deep_is_one_line(tmp_path, name):
    path = tmp_path / name
    path.write_text(_deep())
    with pytest.raises(RecordError, match=f"^{path}: nested deeper than {MAX_NESTING} levels"):
        read_json(path)
    path.write_text(_deep(MAX_NESTING + 1))        # under Python's limit, over the records'
    with pytest.raises(RecordError, match="nested deeper"):
        read_json(path)


def test_post_and_report_of_deep_records(work, capsys):
    (work / "tau_0.0300" / "run.json").write_text(_deep())
    assert main(["post", str(work / "tau_0.0300")]) == 1
    assert "run.json: nested deeper than" in capsys.readouterr().err
    assert main(["report", str(work)]) == 1
    err = capsys.readouterr().err
    assert "tau_0.0300: not analysed" in err and "built from 6 of 7 runs" in err


def test_status_shows_every_run_beside_a_bad_one(tmp_path, capsys):
    """A sweep of three prepared runs (records alone): one run.json with status a list, one
    nested 100 000 deep; the third is still shown, the two bad ones are corrupt (exit 1)."""
    sweep = tmp_path / "sweep"
    runs = [{"tau_star": t, "replicate": 1, "dir": f"tau_{t:.4f}", "status": "running"}
            for t in (0.1, 0.2, 0.3)]
    sweep.mkdir()
    (sweep / "sweep.json").write_text(json.dumps({"tau_star": [0.1, 0.2, 0.3], "runs": runs}))
    for run in runs:
        (sweep / run["dir"]).mkdir()
        (sweep / run["dir"] / "run.json").write_text(json.dumps(
            {"status": "running", "started": False, "total_steps": 100, "dt": 1e-5}))
    _edit(sweep / "tau_0.2000" / "run.json", status=["finished"])
    (sweep / "tau_0.3000" / "run.json").write_text(_deep())
    assert main(["status", str(sweep)]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[0].split()[:2] == ["tau_0.1000", "pending"]
    assert out[1].split()[:2] == ["tau_0.2000", "corrupt"] and "status: ['finished']" in out[1]
    assert out[2].split()[:2] == ["tau_0.3000", "corrupt"] and "nested deeper" in out[2]
    assert out[3] == "0 done, 0 running, 0 failed, 1 pending, 2 corrupt"


def test_the_committed_records_pass_every_check(repo_root):
    """The records mbs wrote pass every check: each committed one reads without a refusal."""
    kinds = {"run.json": RunRecord, "pack.json": PackRecord, "sweep.json": SweepRecord,
             "summary.json": Summary, "cases.json": CaseSetRecord,
             "reproduction.json": ReproductionRecord}
    paths = [(path, kind) for name, kind in kinds.items()
             for path in (repo_root / "results").rglob(name)]
    assert len(paths) > 200
    for path, kind in paths:
        assert read_record(path, kind) is not None, path


def test_report_follows_no_link(work, tmp_path, capsys):
    """A run folder of the sweep that is a link to a run elsewhere is not analysed (nothing
    written there); a report folder that is a link is refused, its target left empty."""
    elsewhere = tmp_path / "elsewhere"
    shutil.copytree(work / "tau_0.6000", elsewhere)
    (elsewhere / "summary.json").unlink(missing_ok=True)
    (work / "tau_0.7000").symlink_to(elsewhere, target_is_directory=True)
    assert main(["report", str(work)]) == 1          # a run left out
    err = capsys.readouterr().err
    assert "tau_0.7000: a symbolic link to a folder elsewhere, not followed" in err, err
    assert "built from 7 of 8 runs; not used: tau_0.7000" in err
    assert not (elsewhere / "summary.json").exists()
    target = tmp_path / "report_elsewhere"
    target.mkdir()
    shutil.rmtree(work / "report")
    (work / "report").symlink_to(target, target_is_directory=True)
    assert main(["report", str(work)]) == 2
    assert f"{work / 'report'}: a symbolic link" in capsys.readouterr().err
    assert list(target.iterdir()) == []
