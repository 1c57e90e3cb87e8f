"""Cost of a run per flow mode: rank-seconds per grain per step of a short graded run (`mbs run
CONFIG --tau-star T --set flow.fluid=MODE`) on one packed bed, the modes alternated so that a
change of the machine's load falls on both. The figure is LAMMPS's loop time (every `run` of
the deck) over grains x steps, on 1 rank, and the same times LAMMPS's CPU use (the cost on a
core of its own, what a shared machine's load hides); the load average is printed with each run.
studies/gotoh2000/schedule.py estimates the reproduction's cost from these figures.

    .venv/bin/python bench/fluid_cost.py [--config inputs/paper_table1_long.toml] [--steps 5000]
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import tempfile
from pathlib import Path

from mbs import installation
from mbs.workflow import config as cfg
from mbs.workflow import stability

from bed_cache import cached_pack

MODES = ("rans", "loglaw")
LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
CPU_USE = re.compile(r"^([0-9.]+)% CPU use with", re.M)


def loop_cost(log_text: str) -> tuple[float, int]:
    """(rank-seconds, steps) summed over every `run` of a LAMMPS log."""
    loops = [m.groups() for m in LOOP.finditer(log_text)]
    if not loops:
        raise RuntimeError("no 'Loop time' line in the log")
    return sum(float(t) * int(p) for t, p, _, _ in loops), sum(int(s) for _, _, s, _ in loops)


def run_once(config_path: Path, bed: Path, out: Path, mode: str, tau_star: float,
             seconds: float, grains: int) -> tuple[float, float]:
    """Rank-seconds per grain-step of one run of `seconds` simulated (a fifth of it spin-up;
    grains: the bed's, not counting its frozen bottom row, as the estimate counts them), and
    LAMMPS's % CPU use of its last `run` (under 100: the rank waited for a core)."""
    sets = [f'flow.fluid="{mode}"', f"run.spinup_time={seconds / 5:g}",
            f"run.run_time={4 * seconds / 5:g}", f"run.dump_time={seconds / 5:g}"]
    cmd = [str(installation.venv_bin() / "mbs"), "run", str(config_path), "--tau-star", f"{tau_star:g}",
           "--bed", str(bed), "-o", str(out)]
    for item in sets:
        cmd += ["--set", item]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"mbs run failed in {out}:\n{proc.stdout[-2000:]}{proc.stderr[-2000:]}")
    log_text = (out / "log.lammps").read_text()
    rank_seconds, steps = loop_cost(log_text)
    cpu = [float(c) for c in CPU_USE.findall(log_text)]
    return rank_seconds / (steps * grains), (cpu[-1] if cpu else float("nan"))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--config", type=Path, default=Path("inputs/paper_table1_long.toml"))
    p.add_argument("--tau-star", type=float, default=0.1)
    p.add_argument("--steps", type=int, default=5000, help="steps of each run")
    p.add_argument("--repeats", type=int, default=2, help="runs of each mode, alternated")
    p.add_argument("--bed", type=Path, help="a packed bed of the config (else packed and cached)")
    args = p.parse_args()
    config = stability.with_stable_dt(cfg.load(args.config), str(args.config))[0]
    bed = args.bed or cached_pack(config, str(args.config))
    seconds = args.steps * config["contacts"]["dt"]
    grains = sum(c["n"] for c in config["bed"]["classes"])
    print(f"{args.config.name}: {grains} grains, dt {config['contacts']['dt']:g} s, "
          f"{args.steps} steps a run, tau* {args.tau_star:g}, 1 rank")
    figures = {mode: [] for mode in MODES}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeats):
            for mode in MODES:
                cost, cpu = run_once(args.config, bed, Path(tmp) / f"{mode}_{k}", mode,
                                args.tau_star, seconds, grains)
                figures[mode].append(cost * cpu / 100)
                print(f"  {mode:7s} run {k + 1}: {cost:.3g} rank-s per grain-step, "
                      f"{cost * cpu / 100:.3g} CPU-s "
                      f"({cpu:.0f} % CPU, load average {os.getloadavg()[0]:.2f})", flush=True)
    for mode, values in figures.items():
        print(f"{mode:7s} CPU-seconds per grain-step (rank-seconds x CPU use): "
              f"{min(values):.3g} .. {max(values):.3g}")


if __name__ == "__main__":
    main()
