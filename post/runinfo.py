"""run.json of a run directory: the size classes, the flow and the time base."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mbs import physics
from mbs.io.rundir import DUMP_FILE, LOG_FILES, RUN_JSON

from . import defaults


class RunInfoError(ValueError):
    """run.json is missing or lacks what the analysis needs."""


@dataclass(frozen=True)
class SizeClass:
    index: int          # 1-based class number (diameters ascending)
    type: int           # LAMMPS atom type
    d: float            # m
    n: int              # grains the run was built with
    f0: float           # initial fraction: by area n d^2 (2-D) or volume n d^3 (3-D) of the total


@dataclass
class RunInfo:
    run_dir: Path
    raw: dict
    classes: list[SizeClass]
    d_m: float
    tau_star: float | None
    ustar: float | None
    dt: float
    length: float | None
    spinup_time: float
    status: str
    dimension: int = 2          # run.json domain.dimension: 2 (y up) or 3 (z up)
    width: float | None = None  # spanwise period (3-D)
    s: float = physics.SPECIFIC_GRAVITY
    g: float = physics.GRAVITY
    notes: list[str] = field(default_factory=list)

    @property
    def dump_path(self) -> Path:
        return self.run_dir / self.raw.get("dump_file", DUMP_FILE)

    @property
    def log_path(self) -> Path:
        return self.run_dir / self.raw.get("log_file", LOG_FILES[self.raw.get("engine") or "lammps"])

    @property
    def diameters(self) -> np.ndarray:
        return np.array([c.d for c in self.classes])

    @property
    def flow(self) -> dict:
        """The run's [flow] config section ({} for runs recorded without one): the fix's rules;
        a key a run lacks was made before its choice existed."""
        return (self.raw.get("config") or {}).get("flow") or {}

    @property
    def fluid(self) -> str:
        """The fix's mean-flow model: rans or loglaw (the fix's default, and what runs made
        before the choice existed used)."""
        return self.flow.get("fluid", "loglaw")

    @property
    def dump_interval(self) -> int | None:
        """Steps between dump frames: run.json's dump_interval, else the config's run.dump_time
        over dt; None if the run records neither."""
        steps = self.raw.get("dump_interval")
        if isinstance(steps, int) and not isinstance(steps, bool) and steps > 0:
            return steps
        dump_time = ((self.raw.get("config") or {}).get("run") or {}).get("dump_time")
        if isinstance(dump_time, (int, float)) and dump_time > 0 and self.dt > 0:
            return max(1, int(round(dump_time / self.dt)))
        return None

    def tau_star_of(self, d: float) -> float | None:
        """Shields number of diameter d at this run's u*: tau*_i = u*^2 / ((s-1) g d_i)."""
        if self.ustar is None:
            return None
        return physics.shields_number(self.ustar, d, self.s, self.g)

    def grain_velocity_scale(self, d: float) -> float:
        """sqrt((s-1) g d), the velocity unit of q* and of the exchange-layer cut-off."""
        return math.sqrt((self.s - 1.0) * self.g * d)


def load_run_info(run_dir: str | Path) -> RunInfo:
    run_dir = Path(run_dir)
    path = run_dir / RUN_JSON
    if not path.is_file():
        raise RunInfoError(f"{run_dir}: no run.json (not a run directory)")
    try:
        raw = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise RunInfoError(f"{path}: not valid JSON ({exc})") from None
    missing = [k for k in ("classes", "dt") if k not in raw]
    if missing:
        raise RunInfoError(f"{path}: lacks the keys {missing}")
    entries = sorted(raw["classes"], key=lambda c: float(c["d"]))
    classes = [SizeClass(i + 1, int(c.get("type", i + 1)), float(c["d"]), int(c.get("n", 0)),
                         float(c.get("f0", 0.0))) for i, c in enumerate(entries)]
    if not classes:
        raise RunInfoError(f"{path}: the class list is empty")
    domain = raw.get("domain") or {}
    dimension = domain.get("dimension")
    if dimension not in (2, 3):
        raise RunInfoError(f"{path}: domain.dimension is {dimension!r}; it must say 2 or 3 (the "
                           "vertical axis of the dump depends on it)")
    # f0 not recorded: the area (2-D) or volume (3-D) fractions from n and d
    if all(c.f0 == 0.0 for c in classes):
        total = sum(c.n * c.d ** dimension for c in classes)
        if total > 0:
            classes = [SizeClass(c.index, c.type, c.d, c.n, c.n * c.d ** dimension / total)
                       for c in classes]
    d_m = float(raw["d_m"]) if raw.get("d_m") else sum(c.f0 * c.d for c in classes)
    material = raw.get("material") or {}
    s = float(material.get("s", physics.SPECIFIC_GRAVITY))
    ustar = raw.get("ustar")
    tau_star = raw.get("tau_star")
    if ustar is None and tau_star is not None:
        ustar = physics.shear_velocity(float(tau_star), d_m, s)
    return RunInfo(run_dir=run_dir, raw=raw, classes=classes, d_m=d_m,
                   tau_star=None if tau_star is None else float(tau_star),
                   ustar=None if ustar is None else float(ustar), dt=float(raw["dt"]),
                   length=float(domain["length"]) if domain.get("length") else None,
                   spinup_time=float(raw.get("spinup_time") or 0.0),
                   status=str(raw.get("status", "unknown")), dimension=int(dimension),
                   width=float(domain["width"]) if domain.get("width") else None, s=s)


def assign_classes(diameter: np.ndarray, classes: list[SizeClass]) -> np.ndarray:
    """0-based class index of each grain, matched by diameter; raise if a grain fits no class."""
    d_class = np.array([c.d for c in classes])
    ratio = diameter[:, None] / d_class[None, :]
    nearest = np.argmin(np.abs(np.log(ratio)), axis=1)
    error = np.abs(ratio[np.arange(len(diameter)), nearest] - 1.0)
    bad = error > defaults.DIAMETER_TOLERANCE
    if np.any(bad):
        d_bad = np.unique(np.round(diameter[bad], 9))
        raise RunInfoError(f"{bad.sum()} grains have diameters {d_bad[:5].tolist()} m that match "
                           f"no class of run.json ({d_class.tolist()} m)")
    return nearest
