"""A run killed at any restart step and resumed leaves the uninterrupted run's dump byte for
byte: the kill right after the spin-up's restart file (no frame of that step yet), right after
a restart file inside the spin-up and inside the window (the dump holds that step's frame), and
just before the next restart file (frames past the restart step, cut by the resume).

The killed states are the files a SIGKILL at those moments leaves, made from the deck run by
hand (plain lmp keeps every restart file): restart files up to the kill, the dump frames
written before it, the log, run.json still 'running'.
"""

import json
import shutil

import pytest

from mbs.workflow import config
from mbs.io.rundir import RunDir
from mbs.workflow.runner import prepare_run

from mbs_cli import QUICK, lmp_by_hand, run_mbs

SETS = ["run.spinup_time=0.02", "run.run_time=0.04", "run.dump_time=0.005",
        "run.restart_time=0.01"]
TAU = 0.1


def _frames(dump: str) -> list[tuple[int, str]]:
    """(timestep, text) of every frame of a dump's text."""
    parts = dump.split("ITEM: TIMESTEP\n")[1:]
    return [(int(p.split("\n", 1)[0]), "ITEM: TIMESTEP\n" + p) for p in parts]


@pytest.fixture(scope="module")
def reference(quick_bed, tmp_path_factory):
    """The uninterrupted run (deck run by hand: every restart file kept)."""
    cfg = config.load(QUICK, SETS)
    run_dir = tmp_path_factory.mktemp("resume") / "whole"
    record = prepare_run(cfg, run_dir, TAU, quick_bed, str(QUICK))
    proc = lmp_by_hand("in.run", run_dir)
    assert proc.returncode == 0, proc.stdout[-2000:]
    return run_dir, record


def _killed_copy(reference_dir, record, tmp_path, kill_step, frames_until):
    """The run directory as a kill after restart step kill_step leaves it, with the dump
    frames of steps <= frames_until written."""
    killed = tmp_path / "killed"
    shutil.copytree(reference_dir, killed)
    for step, path in RunDir(killed).restart_files():
        if step > kill_step:
            path.unlink()
    dump = killed / record.dump_file
    kept = [text for step, text in _frames(dump.read_text()) if step <= frames_until]
    if kept:
        dump.write_text("".join(kept))
    else:
        dump.unlink()
    (killed / "run.json").write_text(json.dumps(record.with_fields(started=True).to_json()))
    return killed


def _kill_positions():
    cfg = config.load(QUICK, SETS)
    dt, spin, restart, dump = (cfg["contacts"]["dt"], cfg["run"]["spinup_time"],
                               cfg["run"]["restart_time"], cfg["run"]["dump_time"])
    spinup = round(spin / dt)
    every = round(restart / dt)
    total = spinup + round(cfg["run"]["run_time"] / dt)
    cases = []
    for k in range(every, total, every):
        # right after restart k: at the spin-up's end the dump is not open yet
        cases.append(pytest.param(k, k - 1 if k <= spinup else k, id=f"after_restart_{k}"))
        # just before restart k + every: frames past k, written before the kill
        last = k + every - round(dump / dt)
        if last >= spinup:
            cases.append(pytest.param(k, last, id=f"before_restart_{k + every}"))
    return cases


@pytest.mark.parametrize("kill_step, frames_until", _kill_positions())
def test_resume_keeps_every_frame(reference, tmp_path, kill_step, frames_until):
    reference_dir, record = reference
    killed = _killed_copy(reference_dir, record, tmp_path, kill_step, frames_until)
    run_mbs("run", QUICK, *[a for s in SETS for a in ("--set", s)], "--tau-star", TAU,
            "--bed", record.bed_source, "-o", killed)
    resumed = json.loads((killed / "run.json").read_text())
    assert resumed["status"] == "finished"
    assert resumed["resumed_from"] == f"run.{kill_step}.restart"
    whole = (reference_dir / record.dump_file).read_text()
    again = (killed / record.dump_file).read_text()
    assert [s for s, _ in _frames(again)] == [s for s, _ in _frames(whole)]
    assert again == whole
