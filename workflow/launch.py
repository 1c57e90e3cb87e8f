"""Start worker processes: plain Python for one rank, the wheel's MPICH mpirun for more.

Debian's Open MPI `mpirun` on PATH cannot start the wheel's MPICH programs, so the mpirun is
always installation.mpirun_path(). The worker stays in our process group: a Ctrl-C or a kill of the
group reaches it too, and on our own exit we stop it. A kill of this process alone reaches it
as well: the direct child (worker or mpirun) has a parent-death signal, and every worker rank
watches our pid (PARENT_PID_VARIABLE) and ends itself when we are gone.

LIGGGHTS runs need no worker: run_pool keeps up to `workers` LIGGGHTS subprocesses going
(each under Debian's Open MPI mpirun when it has several ranks), one per run directory.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from typing import Callable

from mbs import installation
from mbs.engines import process
from mbs.io.files import open_append

from .runner import execute_run

WORKER_MODULE = "mbs.workflow.worker"
PARENT_PID_VARIABLE = "MBS_PARENT_PID"


def worker_command(job_args: list[str], ranks: int) -> list[str]:
    # -P: the worker imports installed modules only, whatever directory it is started in
    cmd = [sys.executable, "-P", "-m", WORKER_MODULE, *job_args]
    if ranks > 1:
        cmd = [*installation.mpi_launcher(ranks), *cmd]
    return cmd


def run_worker(job_args: list[str], ranks: int = 1, poll: Callable[[], None] | None = None,
               poll_every: float = 1.0, log_path=None) -> int:
    """Run the worker to completion, calling poll() every poll_every s; its exit code.

    The worker's own stdout/stderr (LAMMPS warnings, Python tracebacks) go to log_path.
    """
    env = installation.run_env()
    env.pop("LAMMPS_PLUGIN_PATH", None)       # the decks load the plugin by absolute path
    env["PYTHONUNBUFFERED"] = "1"
    env[PARENT_PID_VARIABLE] = str(os.getpid())
    out = open_append(log_path) if log_path else None
    proc = subprocess.Popen(worker_command(job_args, ranks), env=env, stdout=out,
                            stderr=subprocess.STDOUT if out else None,
                            preexec_fn=installation.stop_with_parent if ranks > 1
                            else installation.die_with_parent)
    try:
        while True:
            try:
                code = proc.wait(timeout=poll_every)
                break
            except subprocess.TimeoutExpired:
                if poll is not None:
                    poll()
    except BaseException:
        _stop(proc)
        raise
    finally:
        if out is not None:
            out.close()
    if poll is not None:
        poll()
    return code


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is not None:
        return
    proc.send_signal(signal.SIGTERM)
    deadline = time.time() + 10.0
    while proc.poll() is None and time.time() < deadline:
        time.sleep(0.1)
    if proc.poll() is None:
        proc.kill()
        proc.wait()


def run_pool(run_dirs: list, workers: int, ranks: int = 1, retry_failed: bool = False,
             poll: Callable[[], None] | None = None, poll_every: float = 1.0) -> None:
    """Run prepared LIGGGHTS run directories, up to `workers` at a time, `ranks` ranks each,
    calling poll() every poll_every s. On an interrupt every LIGGGHTS process is stopped (the
    runs stay resumable) and the interrupt goes on."""
    process.accept_new()
    pool = ThreadPoolExecutor(max_workers=max(1, workers))
    futures = {pool.submit(execute_run, d, None, retry_failed, ranks) for d in run_dirs}
    try:
        while futures:
            done, futures = wait(futures, timeout=poll_every, return_when=FIRST_COMPLETED)
            for future in done:
                future.result()         # an unexpected exception stops the pool
            if poll is not None:
                poll()
    except BaseException:
        process.stop_all()
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
