"""A sweep killed mid-run and started again skips the finished run, resumes the other from
its restart file, and leaves what an uninterrupted sweep leaves."""

import json
import os
import signal
import subprocess
import time

import pytest

from mbs.io.rundir import RunDir

from mbs_cli import MBS, QUICK, read_thermo, run_mbs

# 0.1 s spin-up + 0.4 s window = 25000 steps a run, restart files every 2500 steps
SETTINGS = ["--set", "run.run_time=0.4", "--set", "run.restart_time=0.05"]
TAUS = "0.1,0.3"
KILL_AFTER_STEP = 10000     # kill the second run once it has a restart file this far in


def _sweep(out, check=True):
    return run_mbs("sweep", QUICK, "--tau-star", TAUS, *SETTINGS, "-o", out, check=check)


def _kill_sweep_during_second_run(out):
    proc = subprocess.Popen([str(MBS), "sweep", str(QUICK), "--tau-star", TAUS, *SETTINGS,
                             "-o", str(out)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    second = out / "tau_0.3000"
    deadline = time.time() + 120
    try:
        while time.time() < deadline and proc.poll() is None:
            found = RunDir(second).restart_files() if second.exists() else []
            if found and found[0][0] >= KILL_AFTER_STEP:
                break
            time.sleep(0.02)
        assert proc.poll() is None, "the sweep finished before it could be killed"
    finally:
        os.killpg(proc.pid, signal.SIGKILL)      # the command and its worker, no clean-up
        proc.wait()


@pytest.mark.slow
def test_killed_sweep_resumes_to_the_uninterrupted_result(tmp_path):
    full, cut = tmp_path / "full", tmp_path / "cut"
    _sweep(full)
    _kill_sweep_during_second_run(cut)

    first = json.loads((cut / "tau_0.1000" / "run.json").read_text())
    killed = json.loads((cut / "tau_0.3000" / "run.json").read_text())
    assert first["status"] == "finished"
    assert killed["status"] == "running"        # never reported finished
    first_dump = (cut / "tau_0.1000" / "dump.lammpstrj").stat().st_mtime_ns

    proc = _sweep(cut)
    assert "packed bed reused" in proc.stdout
    again = json.loads((cut / "tau_0.1000" / "run.json").read_text())
    assert again == first                               # skipped, untouched
    assert (cut / "tau_0.1000" / "dump.lammpstrj").stat().st_mtime_ns == first_dump
    resumed = json.loads((cut / "tau_0.3000" / "run.json").read_text())
    assert resumed["status"] == "finished" and resumed["resumed_from"]
    resume_step = int(resumed["resumed_from"].split(".")[1])
    assert resume_step >= KILL_AFTER_STEP

    # the finished run is the uninterrupted one exactly (same seed, same bed, same deck)
    assert (full / "tau_0.1000" / "dump.lammpstrj").read_bytes() == \
        (cut / "tau_0.1000" / "dump.lammpstrj").read_bytes()

    # the resumed run is the uninterrupted one bit for bit: the restart file carries positions,
    # velocities, spins and the contact history, the forcing is a function of (seed, id, step),
    # and the uninterrupted run passes through the same setup at every restart step
    assert (full / "tau_0.3000" / "dump.lammpstrj").read_bytes() == \
        (cut / "tau_0.3000" / "dump.lammpstrj").read_bytes()
    # the log: the same thermo rows (each segment repeats its first row, as LAMMPS does)
    steps_full = [r["Step"] for r in read_thermo(full / "tau_0.3000" / "log.lammps")]
    steps_cut = [r["Step"] for r in read_thermo(cut / "tau_0.3000" / "log.lammps")]
    assert steps_cut == steps_full
    sweep = json.loads((cut / "sweep.json").read_text())
    assert [r["status"] for r in sweep["runs"]] == ["finished", "finished"]
