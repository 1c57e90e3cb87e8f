"""Progress of a set of runs, read from their directories while workers run them.

The worker processes own LAMMPS; the parent only reads: run.json for the status and the last
thermo row of the log (log.lammps, log.liggghts) for the step reached. Simulated time is summed over all runs, and the
ETA extrapolates the simulated-time rate of this session.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path

from mbs.io.records import RunRecord, read_run
from mbs.io.rundir import RunDir, Status
from mbs.io.thermo import last_thermo_step


@dataclass
class RunProgress:
    name: str
    run_dir: Path
    total_steps: int
    dt: float

    def state(self) -> tuple[str, int]:
        """(status, steps done) now."""
        record = read_run(self.run_dir) or RunRecord()
        status = record.get("status", Status.RUNNING)
        if status == Status.FINISHED:
            return status, self.total_steps
        if not record.started:
            return Status.PENDING, 0
        log = RunDir(self.run_dir).file(record.log_name)
        return status, min(self.total_steps, last_thermo_step(log) or 0)


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    hours, rest = divmod(seconds, 3600)
    return f"{hours}:{rest // 60:02d}:{rest % 60:02d}" if hours else f"{rest // 60}:{rest % 60:02d}"


class ProgressMonitor:
    """Prints `runs done, simulated time, ETA` when asked, at most every `every` seconds."""

    def __init__(self, runs: list[RunProgress], label: str = "mbs", every: float = 5.0,
                 stream=None):
        self.runs, self.label, self.every = runs, label, every
        self.stream = stream or sys.stdout
        self.start = time.time()
        self.last_print = 0.0
        self.total_time = sum(r.total_steps * r.dt for r in runs)
        self.initial_done = self._simulated()[0]

    def _simulated(self) -> tuple[float, int, int]:
        done_time, finished, failed = 0.0, 0, 0
        for run in self.runs:
            status, steps = run.state()
            done_time += steps * run.dt
            finished += status == Status.FINISHED
            failed += status == Status.FAILED
        return done_time, finished, failed

    def line(self) -> str:
        done_time, finished, failed = self._simulated()
        elapsed = time.time() - self.start
        gained = done_time - self.initial_done
        if gained > 0 and elapsed > 0:
            eta = _clock((self.total_time - done_time) * elapsed / gained)
        else:
            eta = "?"
        text = (f"[{self.label}] runs {finished}/{len(self.runs)} done"
                f"{f' ({failed} failed)' if failed else ''} | simulated {done_time:.3g} of "
                f"{self.total_time:.3g} s | elapsed {_clock(elapsed)} | ETA {eta}")
        return text

    def update(self, force: bool = False) -> None:
        now = time.time()
        if force or now - self.last_print >= self.every:
            self.last_print = now
            print(self.line(), file=self.stream, flush=True)
