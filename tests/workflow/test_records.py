"""The records between the stages (mbs.io.records) keep their files as they are: run.json,
pack.json, sweep.json and summary.json written by a real sweep, and the recorded run of
tests/post/data (a run.json older than several keys), read and written again are the same
text, key for key and in the same order; a key no field names is kept."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mbs.workflow.bed import box
from mbs.io.records import (ABSENT, CaseSetRecord, ClassRate, PackRecord, ReproductionRecord,
                            RunRecord, StudySweep, Summary, SweepRecord, read_run, read_sweep)
from mbs.io.rundir import PackDir, RunDir, Status, SweepDir
from mbs.post import post_run
from mbs.workflow import config

from mbs_cli import QUICK, run_mbs

DATA = Path(__file__).resolve().parents[1] / "post" / "data"


def _same_text(kind, path: Path) -> dict:
    data = json.loads(path.read_text())
    record = kind.from_json(data)
    assert json.dumps(record.to_json(), indent=2) == json.dumps(data, indent=2), path
    return data


@pytest.fixture(scope="module")
def quick_sweep(tmp_path_factory, quick_bed):
    out = tmp_path_factory.mktemp("records") / "sweep"
    run_mbs("sweep", QUICK, "--tau-star", "0.1,0.3", "--set", "run.spinup_time=0.02", "--set",
            "run.run_time=0.04", "--bed", quick_bed, "-o", out, timeout=120)
    for name in ("tau_0.1000", "tau_0.3000"):
        post_run(out / name)
    return out


def test_the_files_of_a_real_sweep_read_and_written_again_are_the_same(quick_sweep, quick_bed):
    sweep = SweepDir(quick_sweep)
    _same_text(SweepRecord, sweep.record)
    _same_text(PackRecord, PackDir(quick_bed).record)
    for run in sweep.run_dirs():
        data = _same_text(RunRecord, run.record)
        assert list(data)[-4:] == ["resumed_from", "final_step", "validity", "validity_reasons"]
        _same_text(Summary, run.summary)
    record = read_sweep(quick_sweep)
    assert [r.status for r in record.runs] == [Status.FINISHED] * 2
    run = read_run(sweep.run(0.3).path)
    assert run.status == Status.FINISHED and run.final_step == run.total_steps
    assert run.extra == {}              # every key of run.json is a field


def test_the_recorded_run_keeps_its_older_keys():
    data = _same_text(RunRecord, DATA / "run.json")
    record = RunRecord.from_json(data)
    assert "engine" not in data and record.engine is ABSENT and record.engine_name == "lammps"
    assert record.log_name == data["log_file"]
    if (DATA / "summary.json").is_file():
        _same_text(Summary, DATA / "summary.json")


@pytest.mark.parametrize("study", ["segregation", "sorting"])
def test_the_committed_case_sets_read_and_written_again_are_the_same(study):
    path = Path(__file__).resolve().parents[2] / "results" / study / "cases.json"
    data = _same_text(CaseSetRecord, path)
    record = CaseSetRecord.from_json(data)
    assert record.extra == {} and record.np == 2 and len(record.cases) == len(record.estimated)


def test_the_committed_reproduction_read_and_written_again_is_the_same():
    data = _same_text(ReproductionRecord,
                      Path(__file__).resolve().parents[2] / "results" / "paper" / "reproduction.json")
    record = ReproductionRecord.from_json(data)
    assert record.extra == {} and list(record.sweeps) == list(data["sweeps"])
    assert all(isinstance(s, StudySweep) and s.extra == {} for s in record.sweeps.values())
    assert sum(len(s.runs) for s in record.sweeps.values()) == 76


def test_an_unknown_key_is_kept_in_its_place_and_a_new_one_goes_last():
    data = {"status": "running", "a_key_of_another_version": 1, "tau_star": 0.1}
    record = RunRecord.from_json(data)
    assert record.extra == {"a_key_of_another_version": 1}
    changed = record.with_fields(status=Status.FINISHED, final_step=10)
    assert list(changed.to_json()) == ["status", "a_key_of_another_version", "tau_star",
                                       "final_step"]
    # a key removed and set again goes last, as a dict's would
    again = changed.with_fields(status=ABSENT).with_fields(status=Status.FAILED)
    assert list(again.to_json())[-1] == "status"


def test_a_class_rate_names_its_number_class_and_reads_a_missing_rate_as_nan():
    row = ClassRate.from_json({"class": 2, "d": 2e-3, "q_star": None})
    assert row.index == 2 and row.to_json() == {"class": 2, "d": 2e-3, "q_star": None}
    assert row.number("q_star") != row.number("q_star")          # NaN
    assert row.number("q_se") != row.number("q_se")              # absent: NaN too


def test_the_resolved_bed_is_the_config_once_resolved():
    cfg = config.load(QUICK)
    bed = box.resolve(cfg, str(QUICK))
    assert bed.requested is cfg and bed.config["contacts"]["dt"] == bed.dt == bed.stability.dt
    assert [c.as_dict() for c in bed.classes] == config.class_table(bed.config)
    assert bed.d_m == config.mean_diameter(cfg) and bed.bottom_type == len(bed.classes) + 1
    assert bed.box == box.box(bed.config)
    assert bed.flow.seed == cfg["flow"]["seed"] and bed.run.run_time == cfg["run"]["run_time"]
    with pytest.raises(AttributeError):
        bed.flow.seed = 2


def test_a_run_directory_names_its_files(tmp_path):
    run = RunDir(tmp_path)
    assert run.record.name == "run.json" and run.summary.name == "summary.json"
    assert run.log({"engine": "liggghts"}).name == "log.liggghts" and run.log().name == "log.lammps"
    (tmp_path / "run.20.restart").touch()
    (tmp_path / "run.100.restart").touch()
    assert [s for s, _ in run.restart_files()] == [100, 20]
    assert SweepDir.run_name(0.1, 2, 3) == "tau_0.1000_r2" and SweepDir.pack_name(3, 3) == "pack_r3"
