"""The single-node Slurm of conftest.py starts MPI programs the way the sweeps rely on:
`srun --mpi=pmi2` gives the wheel's MPICH one world of all tasks, and `mpirun` inside a batch
job does the same."""

from __future__ import annotations

import sys
from pathlib import Path

# each rank prints "rank size sum-of-ranks": an allreduce over one world of n ranks gives n(n-1)/2
PROBE = ("from mpi4py import MPI; c = MPI.COMM_WORLD; "
         "print(c.Get_rank(), c.Get_size(), c.allreduce(c.Get_rank()), flush=True)")


def probe_lines(text: str) -> list[tuple[int, int, int]]:
    return sorted(tuple(int(x) for x in ln.split()) for ln in text.splitlines()
                  if ln.strip() and ln.split()[0].isdigit())


def test_srun_pmi2_gives_one_world(slurm_cluster):
    r = slurm_cluster.slurm(["srun", "--mpi=pmi2", "-n", "2", "-t", "2", sys.executable, "-c",
                             PROBE], timeout=120)
    assert probe_lines(r.stdout) == [(0, 2, 1), (1, 2, 1)], r.stdout + r.stderr


def test_mpirun_inside_sbatch_gives_one_world(slurm_cluster, tmp_path):
    mpirun = Path(sys.prefix) / "bin" / "mpirun"
    out = tmp_path / "probe.out"
    r = slurm_cluster.slurm(["sbatch", "--parsable", "-n", "2", "-t", "2", "-o", str(out),
                             "--wrap", f"{mpirun} -np 2 {sys.executable} -c '{PROBE}'"])
    job = r.stdout.strip().split(";")[0]
    states = slurm_cluster.wait_jobs([job], timeout=180)
    assert states == {job: "COMPLETED"}, slurm_cluster.logs()
    assert probe_lines(out.read_text()) == [(0, 2, 1), (1, 2, 1)]
