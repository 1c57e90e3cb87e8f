"""Run a LAMMPS deck as a subprocess and read its timing: loop time, steps, atoms and the
per-section breakdown LAMMPS prints after every run."""

from __future__ import annotations

import os
import re
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

from mbs import installation

LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
CPU_USE = re.compile(r"^([0-9.]+)% CPU use with", re.M)
SECTION = re.compile(r"^(Pair|Neigh|Comm|Output|Modify|Other)\s+\|.*\|\s*([0-9.]+)\s*$")


@dataclass
class Timing:
    loop_time: float            # s, of the last run in the deck
    procs: int
    steps: int
    atoms: int
    sections: dict = field(default_factory=dict)   # section -> % of loop time
    wall_time: float = 0.0      # s, whole process
    max_rss_kb: int = 0         # peak resident set of the process (with np > 1: of the largest rank)
    neighbor_builds: int = 0    # "Neighbor list builds" of the last run
    cpu_use: float = 0.0        # LAMMPS's "% CPU use" of the run (per task: < 100 = starved)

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
        elif line.startswith("Total wall time"):
            break
    cpu = CPU_USE.search(log_text, last.end())
    timing.cpu_use = float(cpu.group(1)) if cpu else 0.0
    builds = re.search(r"^Neighbor list builds = (\d+)", log_text[last.end():], re.M)
    timing.neighbor_builds = int(builds.group(1)) if builds else 0
    return timing


def run_deck(deck: str, workdir: Path, np: int = 1, extra_args: tuple[str, ...] = (),
             env: dict | None = None) -> Timing:
    """Write deck to workdir/in.bench, run it with the wheel's lmp on np ranks, return its timing
    (and the peak resident memory of the process, from its rusage; `env` adds variables)."""
    wall, max_rss_kb = launch(deck, workdir, np, extra_args, env)
    timing = read_last_timing((workdir / "log.lammps").read_text())
    timing.wall_time, timing.max_rss_kb = wall, max_rss_kb
    return timing


def launch(deck: str, workdir: Path, np: int = 1, extra_args: tuple[str, ...] = (),
           env: dict | None = None, command: list[str] | None = None,
           base_env: dict | None = None) -> tuple[float, int]:
    """Run deck (written to workdir/in.bench) with lmp (or `command`, in `base_env`, e.g.
    LIGGGHTS); (wall time s, peak RSS KiB). The log is workdir/log.lammps."""
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "in.bench").write_text(deck)
    cmd = command or [str(installation.lmp_path()), "-in", "in.bench", "-log", "log.lammps", "-nocite",
                      *extra_args]
    if np > 1:
        cmd = [str(installation.mpirun_path()), "-np", str(np)] + cmd
    start = time.perf_counter()
    with open(workdir / "screen.txt", "w") as screen:
        proc = subprocess.Popen(cmd, cwd=workdir, env={**(base_env or installation.run_env()), **(env or {})},
                                stdout=screen, stderr=subprocess.STDOUT)
        # wait4, not wait: the rusage of this child alone (ru_maxrss covers its own waited-for
        # children too: the ranks under mpirun), in KiB on Linux
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        log = workdir / "log.lammps"
        error = next((line.strip() for line in (log.read_text().splitlines() if log.exists() else [])
                      if "ERROR" in line), "")
        tail = (workdir / "screen.txt").read_text()[-3000:]
        raise RuntimeError(f"{error or 'LAMMPS failed'} in {workdir}:\n{tail}")
    return wall, usage.ru_maxrss
