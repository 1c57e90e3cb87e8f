"""The process that drives LAMMPS: `python -m mbs.workflow.worker`, alone or under mpirun.

    python -m mbs.workflow.worker pack PACK_DIR
    mpirun -np N python -m mbs.workflow.worker runs --ranks-per-run K RUN_DIR [RUN_DIR ...]

MPI.COMM_WORLD is split into N/K groups of K ranks; group g drives one LAMMPS instance
(`lammps(comm=subcomm)`) through runs g, g + N/K, g + 2N/K, ... one after another. A run that
fails is marked failed and the group goes on with its next run. The directories must have been
prepared (packing.prepare_pack, runner.prepare_run); the parent process watches their logs.
"""

from __future__ import annotations

import argparse
import faulthandler
import os
import signal
import sys
import threading
import time
from pathlib import Path

from mpi4py import MPI  # noqa: E402  (first: the wheel's MPICH before lammps)

from mbs.io.rundir import Status

from .launch import PARENT_PID_VARIABLE
from .packing import execute_pack
from .runner import execute_run


def split_world(ranks_per_run: int):
    """(group communicator, group index, number of groups) of this rank."""
    world = MPI.COMM_WORLD
    size, rank = world.Get_size(), world.Get_rank()
    if ranks_per_run < 1 or size % ranks_per_run:
        raise SystemExit(f"mbs worker: {size} ranks do not split into groups of {ranks_per_run}")
    groups = size // ranks_per_run
    color = rank // ranks_per_run
    return world.Split(color, rank), color, groups


def exit_with_parent(variable: str = PARENT_PID_VARIABLE, every: float = 1.0) -> None:
    """End this rank when the mbs process named by $variable is gone. Under mpirun the rank's
    parent is an MPI proxy, not mbs, so a parent-death signal cannot reach it; LAMMPS runs with
    the GIL released (ctypes), so this thread gets its turn."""
    pid = int(os.environ.get(variable) or 0)
    if pid <= 0:
        return

    def watch():
        while True:
            time.sleep(every)
            try:
                os.kill(pid, 0)
            except ProcessLookupError:
                os.kill(os.getpid(), signal.SIGKILL)
            except PermissionError:
                pass
    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


def main(argv: list[str] | None = None) -> int:
    # a crash inside LAMMPS or the fix (SIGSEGV, SIGABRT, ...) writes where Python was to the
    # worker's log before the process dies of it; the parent then marks the run failed
    faulthandler.enable()
    exit_with_parent()
    parser = argparse.ArgumentParser(prog="python -m mbs.workflow.worker")
    sub = parser.add_subparsers(dest="job", required=True)
    p = sub.add_parser("pack")
    p.add_argument("pack_dir", type=Path)
    r = sub.add_parser("runs")
    r.add_argument("--ranks-per-run", type=int, default=1)
    r.add_argument("--retry-failed", action="store_true")
    r.add_argument("run_dirs", type=Path, nargs="+")
    args = parser.parse_args(argv)

    if args.job == "pack":
        return 0 if execute_pack(args.pack_dir, comm=MPI.COMM_WORLD) == Status.FINISHED else 1

    comm, group, groups = split_world(args.ranks_per_run)
    failed = 0
    for run_dir in args.run_dirs[group::groups]:
        status = execute_run(run_dir, comm=comm, retry_failed=args.retry_failed)
        failed += status != Status.FINISHED
    comm.Free()
    total_failed = MPI.COMM_WORLD.allreduce(failed, op=MPI.SUM)
    return 0 if total_failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
