"""`mbs sweep --slurm --submit` on the real single-node Slurm of conftest.py: a 4-run sweep of the
quick bed as a job array plus the dependent report job gives the same dumps and summary.json,
byte for byte, as the same sweep run locally; `mbs status` reads the run directories."""

from __future__ import annotations

import fcntl
import re
import subprocess
import sys

from mbs_cli import QUICK, run_mbs

TAUS = "0.1,0.2,0.3,0.4"
SHORT = ("--set", "run.spinup_time=0.05", "--set", "run.run_time=0.1")
RUNS = [f"tau_{float(t):.4f}" for t in TAUS.split(",")]


def test_slurm_sweep_matches_local_sweep(slurm_cluster, tmp_path):
    remote, local = tmp_path / "slurm", tmp_path / "local"
    remote.mkdir()
    local.mkdir()
    # the same relative sweep path in both: summary.json records the run directory as given
    proc = run_mbs("sweep", QUICK, "--tau-star", TAUS, *SHORT, "-o", "sweep", "--slurm", "--submit",
               "--time", "10", "--ranks-per-run", "1", cwd=remote, env=slurm_cluster.env,
                   timeout=600)
    ids = re.search(r"job array (\d+) \(4 tasks\), report job (\d+)", proc.stdout)
    assert ids, proc.stdout
    states = slurm_cluster.wait_jobs(list(ids.groups()), timeout=900)
    array, report = ids.groups()
    assert states == {**{f"{array}_{i}": "COMPLETED" for i in range(4)}, report: "COMPLETED"}, \
        (states, slurm_cluster.logs())
    status = run_mbs("status", "sweep", cwd=remote)
    assert status.stdout.strip().endswith("4 done, 0 running, 0 failed, 0 pending"), status.stdout

    run_mbs("sweep", QUICK, "--tau-star", TAUS, *SHORT, "-o", "sweep", "--np", "2",
        "--bed", remote / "sweep" / "pack", cwd=local, timeout=600)
    run_mbs("report", "sweep", cwd=local)
    for run in RUNS:
        for name in ("dump.lammpstrj", "summary.json"):
            a, b = remote / "sweep" / run / name, local / "sweep" / run / name
            assert a.read_bytes() == b.read_bytes(), f"{run}/{name} differs"
    assert (remote / "sweep" / "report" / "report.md").is_file()


def test_status_of_a_prepared_sweep_and_a_task_refused_while_its_run_is_held(tmp_path):
    """Without --submit the runs are prepared and pending; an array task whose run directory is
    locked by another mbs command stops before running anything."""
    out = tmp_path / "sweep"
    run_mbs("sweep", QUICK, "--tau-star", "0.1,0.3", *SHORT, "-o", out, "--slurm", cwd=tmp_path)
    status = run_mbs("status", out, cwd=tmp_path)
    assert status.stdout.strip().endswith("0 done, 0 running, 0 failed, 2 pending")
    script = (out / "slurm" / "array.sbatch").read_text()
    assert "#SBATCH --array=0-1" in script and "MBS_MPIRUN='srun --mpi=pmi2'" in script

    run_dir = out / RUNS[0]
    with open(run_dir / ".mbs.lock", "w") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        task = subprocess.run([sys.executable, "-P", "-m", "mbs.workflow.slurm", "task",
                               str(out / "slurm" / "runs.txt"), "0"], capture_output=True,
                              text=True, timeout=120)
    assert task.returncode != 0 and "in use by another mbs command" in task.stderr
    assert not (run_dir / "log.lammps").exists()
