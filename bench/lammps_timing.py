"""Run a LAMMPS deck as a subprocess and read its timing: loop time, steps, atoms and the
per-section breakdown LAMMPS prints after every run."""

from __future__ import annotations

import re
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

from mbs import engine

LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
SECTION = re.compile(r"^(Pair|Neigh|Comm|Output|Modify|Other)\s+\|.*\|\s*([0-9.]+)\s*$")


@dataclass
class Timing:
    loop_time: float            # s, of the last run in the deck
    procs: int
    steps: int
    atoms: int
    sections: dict = field(default_factory=dict)   # section -> % of loop time
    wall_time: float = 0.0      # s, whole process

    @property
    def atom_steps_per_second(self) -> float:
        return self.atoms * self.steps / self.loop_time


def read_last_timing(log_text: str) -> Timing:
    """Timing of the last `run` in a LAMMPS log."""
    loops = list(LOOP.finditer(log_text))
    if not loops:
        raise RuntimeError("no 'Loop time' line in the LAMMPS log: did the run finish?")
    last = loops[-1]
    timing = Timing(float(last.group(1)), int(last.group(2)), int(last.group(3)), int(last.group(4)))
    for line in log_text[last.end():].splitlines():
        match = SECTION.match(line.strip())
        if match:
            timing.sections[match.group(1)] = float(match.group(2))
        elif line.startswith("Nlocal") or line.startswith("Total wall time"):
            break
    return timing


def run_deck(deck: str, workdir: Path, np: int = 1, extra_args: tuple[str, ...] = ()) -> Timing:
    """Write deck to workdir/in.bench, run it with the wheel's lmp on np ranks, return its timing."""
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "in.bench").write_text(deck)
    cmd = [str(engine.lmp_path()), "-in", "in.bench", "-log", "log.lammps", "-nocite", *extra_args]
    if np > 1:
        cmd = [str(engine.mpirun_path()), "-np", str(np)] + cmd
    start = time.perf_counter()
    proc = subprocess.run(cmd, cwd=workdir, env=engine.run_env(), capture_output=True, text=True)
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        raise RuntimeError(f"LAMMPS failed in {workdir}:\n{proc.stdout[-2000:]}{proc.stderr[-1000:]}")
    timing = read_last_timing((workdir / "log.lammps").read_text())
    timing.wall_time = wall
    return timing
