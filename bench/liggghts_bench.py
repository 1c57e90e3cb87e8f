"""LIGGGHTS rows of the benchmark, when `make liggghts` has built the binary (`mbs info --json`
has a non-null "liggghts"): in.chute in LIGGGHTS syntax (bench/liggghts/in.chute, the same
system as LAMMPS's) and the Table-1 bed in transport with fix mbs_flow, from the LIGGGHTS deck
the workflow renders (engine "liggghts"), the same schedule as the LAMMPS row. One rank each.

Anything missing (no binary, a workflow without the LIGGGHTS renderer, a failed run) gives a
row that says so instead of figures: the rest of the benchmark goes on.
"""

from __future__ import annotations

import inspect
import os
import re
import shutil
from pathlib import Path

from mbs import installation
from mbs.io.rundir import PackDir, RunDir
from mbs.workflow import config as cfg
from mbs.workflow import render
from mbs.workflow.bed.box import resolve

from bed_cache import cached_pack
from chute import chute_dir
from lammps_timing import launch, read_last_timing

HERE = Path(__file__).resolve().parent
CHUTE_DECK = HERE / "liggghts" / "in.chute"
# LIGGGHTS 3.8 prints its breakdown in the 2013 format: "Pair  time (%) = 1.08 (64.6)"
OLD_SECTION = re.compile(r"^(Pair|Neigh|Comm|Outpt|Modfy|Modify|Other)\s+time \(%\) = \S+ \(([0-9.eE+-]+)\)", re.M)
SECTION_NAMES = {"Outpt": "Output", "Modfy": "Modify"}


def _environment() -> dict:
    env = dict(os.environ, OMP_NUM_THREADS="1")
    # Open MPI (LIGGGHTS's MPI) refuses to start as root unless told
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    return env


def run_liggghts(deck: str, workdir: Path):
    """Run deck (written to workdir/in.bench) with LIGGGHTS on one rank; its Timing."""
    cmd = [str(installation.liggghts_path()), "-in", "in.bench", "-log", "log.lammps", "-screen", "none"]
    wall, max_rss_kb = launch(deck, workdir, command=cmd, base_env=_environment())
    log = (workdir / "log.lammps").read_text()
    timing = read_last_timing(log)
    last = log[log.rfind("Loop time of"):]
    for match in OLD_SECTION.finditer(last):
        timing.sections[SECTION_NAMES.get(match.group(1), match.group(1))] = float(match.group(2))
    timing.wall_time, timing.max_rss_kb = wall, max_rss_kb
    return timing


def run_chute(workdir: Path, steps: int):
    source = chute_dir()
    workdir.mkdir(parents=True, exist_ok=True)
    shutil.copy(source / "data.chute", workdir / "data.chute")
    deck = CHUTE_DECK.read_text()
    if not re.search(r"^run\s+100\s*$", deck, re.M):
        raise RuntimeError(f"{CHUTE_DECK}: no 'run 100' line to lengthen")
    return run_liggghts(re.sub(r"^run\s+100\s*$", f"run             {steps}", deck, flags=re.M), workdir)


def table1_bed(config_path: Path, workdir: Path, tau_star: float, spinup_time: float,
               window_time: float):
    """The Table-1 transport deck for LIGGGHTS, the schedule of bed_throughput.run_bed."""
    if "engine_name" not in inspect.signature(render.render_run).parameters:
        raise RuntimeError("this mbs has no LIGGGHTS deck renderer")
    overrides = [f"run.spinup_time={spinup_time}", f"run.run_time={window_time}",
                 f"run.restart_time={spinup_time}", f"run.dump_time={window_time / 4}"]
    config = cfg.load(config_path, overrides)
    pack_dir = cached_pack(cfg.load(config_path), str(config_path), say=lambda text: None)
    bed = resolve(config, str(config_path))
    stable = bed.config
    deck = render.render_run(bed, tau_star, str(config_path), engine_name="liggghts")
    if stable["domain"]["dimension"] == 2:
        # LIGGGHTS: "Neigh multi with gran requires dimension 3"; the 2-D deck gets bin lists
        deck = re.sub(r"^(neighbor\s+\S+\s+)multi\b", r"\1bin  ", deck, flags=re.M)
    workdir.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(pack_dir / PackDir.BED, workdir / RunDir.BED)
    return run_liggghts(deck, workdir)


def measure(workdir: Path, chute_steps: int, config_path: Path, tau_star: float,
            spinup_time: float, window_time: float) -> dict:
    """{row name: Timing or the reason there is none}."""
    fluid = cfg.load(config_path)["flow"]["fluid"]
    names = ("LIGGGHTS 3.8 in.chute (same system)",
             f"LIGGGHTS 3.8 Table-1 bed, tau* 0.3, fix mbs_flow fluid {fluid}")
    if installation.liggghts_path() is None:
        return {name: "not built (mbs info: liggghts null)" for name in names}
    results = {}
    for name, job in zip(names, (lambda: run_chute(workdir / "chute", chute_steps),
                                 lambda: table1_bed(config_path, workdir / "table1", tau_star,
                                                    spinup_time, window_time))):
        try:
            results[name] = job()
        except (RuntimeError, OSError, ValueError, TypeError) as exc:
            results[name] = f"failed: {str(exc).splitlines()[0][:100]}"
    return results
