"""A run whose engine process dies (a signal, a non-zero exit) is marked failed in run.json
with how it died and the last lines of its log, never left `running` or called "interrupted";
`mbs status` shows it failed; a plain rerun skips it and --retry-failed runs it from the start.
A worker stopped from outside (SIGTERM) leaves its run resumable.

The engines are real processes: a LAMMPS binary (MBS_LMP) that writes its log and then dies,
and the in-process worker (the wheel's LAMMPS) sent a signal while it runs a deck."""

import json
import os
import signal
import subprocess
import time

import pytest

from mbs_cli import MBS, QUICK, run_mbs

SHORT = ("--set", "run.spinup_time=0.01", "--set", "run.run_time=0.02")
# the two runs' last thermo rows, written before the binary dies
LOG = "Step Time\n0 0\n100 0.001\n"
BINARY = """#!/bin/sh
case "$*" in
  -h*) printf 'Large-scale Atomic/Molecular Massively Parallel Simulator - 22 Jul 2025\\n'
       printf '* Fix styles:\\n\\nmbs_flow viscous\\n\\n* Compute styles:\\n'; exit 0 ;;
  *in.probe*) exit 0 ;;
esac
printf '{log}' >> log.lammps
{death}
"""
DEATHS = {"SIGSEGV": ("kill -SEGV $$", -11, "LAMMPS was killed by SIGSEGV (signal 11)"),
          "SIGKILL": ("kill -KILL $$", -9, "LAMMPS was killed by SIGKILL (signal 9)"),
          "exit 3": ("exit 3", 3, "LAMMPS ended with exit status 3")}


def _record(run_dir):
    return json.loads((run_dir / "run.json").read_text())


@pytest.mark.parametrize("death", list(DEATHS))
def test_engine_binary_that_dies_marks_its_run_failed(quick_bed, tmp_path, death):
    command, status, said = DEATHS[death]
    binary = tmp_path / "lmp"
    binary.write_text(BINARY.format(log=LOG.replace("\n", "\\n"), death=command))
    binary.chmod(0o755)
    crashing = dict(os.environ, MBS_LMP=str(binary))
    out = tmp_path / "sweep"
    sweep = ("sweep", QUICK, "--tau-star", "0.1", *SHORT, "--bed", quick_bed, "-o", out)
    proc = run_mbs(*sweep, env=crashing, check=False)
    assert proc.returncode == 1, proc.stderr
    assert f"tau_0.1000: failed: {said}" in proc.stdout
    assert "interrupted" not in proc.stdout + proc.stderr
    record = _record(out / "tau_0.1000")
    assert (record["status"], record["exit_status"]) == ("failed", status)
    assert record["error"].startswith(said)
    assert record["log_tail"][-2:] == ["0 0", "100 0.001"]
    shown = run_mbs("status", out, check=False)
    assert shown.returncode == 1
    assert shown.stdout.splitlines()[0].split()[:2] == ["tau_0.1000", "failed"]
    assert said in shown.stdout

    # a plain rerun leaves the failed run as it is; --retry-failed runs it again from the start
    again = run_mbs(*sweep, env=crashing, check=False)
    assert again.returncode == 1 and _record(out / "tau_0.1000") == record
    run_mbs(*sweep, "--retry-failed")               # with the wheel's LAMMPS: it finishes
    retried = _record(out / "tau_0.1000")
    assert retried["status"] == "finished" and "exit_status" not in retried
    assert retried["resumed_from"] is None


def _children(pid: int) -> list[int]:
    text = open(f"/proc/{pid}/task/{pid}/children").read()
    return [int(p) for p in text.split()]


@pytest.mark.parametrize("sig, status", [(signal.SIGSEGV, "failed"),
                                         (signal.SIGTERM, "running")])
def test_worker_killed_while_it_runs_a_deck(quick_bed, tmp_path, sig, status):
    """SIGSEGV: as a crash inside LAMMPS or the fix; SIGTERM: stopped from outside."""
    out = tmp_path / "run"
    proc = subprocess.Popen([str(MBS), "run", str(QUICK), "--tau-star", "0.1", "--set",
                             "run.run_time=20", "--bed", str(quick_bed), "-o", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            log = out / "log.lammps"
            if log.exists() and "Step" in log.read_text() and _children(proc.pid):
                break
            time.sleep(0.1)
        (worker,) = _children(proc.pid)
        os.kill(worker, sig)
        stdout, _ = proc.communicate(timeout=60)
    finally:
        proc.kill()
        proc.wait()
    record = _record(out)
    assert proc.returncode == 1 and record["status"] == status
    if status == "failed":
        assert record["exit_status"] == -11
        assert record["error"].startswith("the engine process was killed by SIGSEGV (signal 11): "
                                          "Fatal Python error: Segmentation fault")
        # the log's last non-empty lines as the run left them (the worker may have printed
        # several thermo rows after the header before it was killed)
        written = [line.rstrip() for line in (out / "log.lammps").read_text().splitlines()
                   if line.strip()]
        assert record["log_tail"] and record["log_tail"] == written[-len(record["log_tail"]):]
        assert "run tau* = 0.1: failed: the engine process was killed by SIGSEGV" in stdout
    else:
        assert record["error"] is None and "run tau* = 0.1: interrupted" in stdout
