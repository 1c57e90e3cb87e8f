"""LAMMPS's own granular benchmark, bench/in.chute from the wheel (32 000 grains, 3-D,
gran/hooke/history): the yardstick every other figure is divided by."""

from __future__ import annotations

import shutil
from pathlib import Path

from lammps_timing import Timing, run_deck


def chute_dir() -> Path:
    import lammps
    return Path(lammps.__file__).resolve().parent / "share" / "lammps" / "bench"


def run_chute(workdir: Path, steps: int = 1000, np: int = 1) -> Timing:
    """in.chute as shipped, with its 100-step run lengthened to `steps` for a steadier figure."""
    source = chute_dir()
    workdir.mkdir(parents=True, exist_ok=True)
    shutil.copy(source / "data.chute", workdir / "data.chute")
    deck = (source / "in.chute").read_text()
    if "run             100" not in deck and "run 100" not in deck:
        raise RuntimeError("in.chute changed: no 'run 100' line to lengthen")
    deck = deck.replace("run             100", f"run             {steps}").replace("run 100", f"run {steps}")
    return run_deck(deck, workdir, np=np)
