"""The simulation engines behind one interface (base.Engine): the wheel's LAMMPS, driven in this
process through its library interface, and LIGGGHTS 3.8, a subprocess per deck. Callers ask
get(name) for the engine a run directory names instead of branching on the name."""

from __future__ import annotations

from .base import Engine, EngineError, EngineInterrupted, RunResult
from .lammps import LAMMPS
from .liggghts import LIGGGHTS

__all__ = ["ENGINES", "Engine", "EngineError", "EngineInterrupted", "RunResult", "get"]

ENGINES = ("lammps", "liggghts")   # --engine: the wheel's LAMMPS, or LIGGGHTS 3.8 (`make liggghts`)


def get(name: str | None) -> Engine:
    """The engine called `name` (None, as in a run.json written before engines were named:
    LAMMPS)."""
    name = name or "lammps"
    if name == "lammps":
        return LAMMPS
    if name == "liggghts":
        return LIGGGHTS
    raise ValueError(f"unknown engine {name!r} (allowed: {', '.join(ENGINES)})")
