"""run.json of a run directory: the size classes, the flow and the time base."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mbs import physics
from mbs.io.files import RecordError, read_json, shown
from mbs.io.records import RunRecord
from mbs.io.rundir import RunDir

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
    record: RunRecord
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
        return RunDir(self.run_dir).file(self.record.dump_file or RunDir.DUMP)

    @property
    def log_path(self) -> Path:
        return RunDir(self.run_dir).file(self.record.log_name)

    @property
    def diameters(self) -> np.ndarray:
        return np.array([c.d for c in self.classes])

    @property
    def flow(self) -> dict:
        """The run's [flow] config section ({} for runs recorded without one): the fix's rules;
        a key a run lacks was made before its choice existed."""
        return self.record.flow

    @property
    def fluid(self) -> str:
        """The fix's mean-flow model: rans or loglaw (the fix's default, and what runs made
        before the choice existed used)."""
        return self.flow.get("fluid", "loglaw")

    @property
    def dump_interval(self) -> int | None:
        """Steps between dump frames: run.json's dump_interval, else the config's run.dump_time
        over dt; None if the run records neither."""
        steps = self.record.get("dump_interval")
        if isinstance(steps, int) and not isinstance(steps, bool) and steps > 0:
            return steps
        dump_time = ((self.record.config or {}).get("run") or {}).get("dump_time")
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


def _number(path: Path, key: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise RunInfoError(f"{path}: {key}: {shown(value)} is not a number")
    return float(value)


def _size_classes(entries: list) -> list[SizeClass]:
    """run.json's classes (each checked by RunRecord: d > 0, integers, f0 a fraction, no class
    twice), diameters ascending."""
    ordered = sorted((float(c["d"]), c.get("type", i + 1), c.get("n", 0), float(c.get("f0", 0.0)))
                     for i, c in enumerate(entries))
    return [SizeClass(i + 1, type_, d, n, f0) for i, (d, type_, n, f0) in enumerate(ordered)]


def load_run_info(run_dir: str | Path) -> RunInfo:
    """run_dir's run.json as a RunInfo; RunInfoError naming the file and the field that is
    missing, of the wrong type or range (RunRecord's checks), or not what a run could have
    written (tau* and u*, dt and the times disagree)."""
    run_dir = Path(run_dir)
    path = RunDir(run_dir).record
    try:
        record = RunRecord.from_json(read_json(path), str(path))    # every field's type and range
        for name in (record.dump_file or RunDir.DUMP, record.log_name):
            RunDir(run_dir).file(name)          # plain names, no link: refused before any read
    except FileNotFoundError:
        raise RunInfoError(f"{run_dir}: no {path.name} (not a run directory)") from None
    except RecordError as exc:
        raise RunInfoError(str(exc)) from None
    missing = [k for k in ("classes", "dt") if record.get(k) is None]
    if missing:
        raise RunInfoError(f"{path}: lacks the keys {missing}")
    if not record.classes:
        raise RunInfoError(f"{path}: the class list is empty")
    classes = _size_classes(record.classes)
    domain = record.get("domain") or {}
    dimension = domain.get("dimension")
    if dimension is None:
        raise RunInfoError(f"{path}: domain.dimension is missing; it must say 2 or 3 (the "
                           "vertical axis of the dump depends on it)")
    # f0 not recorded: the area (2-D) or volume (3-D) fractions from n and d
    if all(c.f0 == 0.0 for c in classes):
        total = sum(c.n * c.d ** dimension for c in classes)
        if total > 0:
            classes = [SizeClass(c.index, c.type, c.d, c.n, c.n * c.d ** dimension / total)
                       for c in classes]
    d_m = record.get("d_m") or sum(c.f0 * c.d for c in classes)
    s = float((record.get("material") or {}).get("s", physics.SPECIFIC_GRAVITY))
    _check_flow(path, record.flow)
    ustar, tau_star = record.get("ustar"), record.get("tau_star")
    if ustar is None and tau_star is not None:
        ustar = physics.shear_velocity(tau_star, d_m, s)
    _check_shear(path, tau_star, ustar, d_m, s, [c.d for c in classes])
    dt = float(record.dt)
    _check_schedule(path, record, dt)
    return RunInfo(run_dir=run_dir, record=record, classes=classes, d_m=d_m, tau_star=tau_star,
                   ustar=ustar, dt=dt, length=domain.get("length") or None,
                   spinup_time=record.get("spinup_time") or 0.0,
                   status=str(record.get("status", "unknown")), dimension=dimension,
                   width=domain.get("width") or None, s=s)


# the flow keys the analyses read (the dump checks' surface velocity, the fix's surface and
# roughness rules): a number in its open interval (None: unbounded), or text
FLOW_NUMBERS = {"depth": (0.0, None), "kappa": (0.0, None), "ar": (None, None),
                "packed_fraction": (0.0, 1.0)}
FLOW_WORDS = ("surface", "roughness", "fluid", "drag")


def _check_flow(path: Path, flow: dict) -> None:
    for key, (low, high) in FLOW_NUMBERS.items():
        if key in flow:
            value = _number(path, f"config.flow.{key}", flow[key])
            if (low is not None and value <= low) or (high is not None and value >= high):
                raise RunInfoError(f"{path}: config.flow.{key}: {value:g} is not in "
                                   f"({low:g}, {'inf' if high is None else f'{high:g}'})")
    for key in FLOW_WORDS:
        if key in flow and not isinstance(flow[key], str):
            raise RunInfoError(f"{path}: config.flow.{key}: {shown(flow[key])} is not text")


def _agree(a: float, b: float) -> bool:
    return abs(a - b) <= defaults.RECORD_AGREEMENT * max(abs(a), abs(b))


def _check_shear(path: Path, tau_star, ustar, d_m: float, s: float, diameters) -> None:
    """The shear a run records twice must agree: u*^2 = tau* (s-1) g d_m, as the deck spelled u*
    from tau*; and every class's Shields number must be a number (a u* of 1e200 is not)."""
    if ustar is None:
        return
    try:
        implied = [physics.shields_number(ustar, d, s) for d in (d_m, *diameters)]
    except OverflowError:
        implied = [math.inf]
    if not all(math.isfinite(t) for t in implied):
        raise RunInfoError(f"{path}: ustar: {ustar:g} m/s gives no finite Shields number; not a "
                           "shear velocity of a run")
    if tau_star is not None and not _agree(implied[0], tau_star):
        raise RunInfoError(f"{path}: tau_star {tau_star:g} and ustar {ustar:g} m/s disagree (u*^2 "
                           f"= tau* (s-1) g d_m gives tau* = {implied[0]:.6g} at d_m = "
                           f"{d_m:g} m, s = {s:g}); the record was not written by a run")


def _check_schedule(path: Path, record: RunRecord, dt: float) -> None:
    """A step the run could have taken: at most the config's (the stability check only
    shortens it), and the spin-up and window the steps times dt the record says they are."""
    requested = record.get("dt_requested")
    if requested is not None and dt > requested * (1.0 + defaults.RECORD_AGREEMENT):
        raise RunInfoError(f"{path}: dt: {dt:g} s is longer than dt_requested {requested:g} s "
                           "(the stability check only shortens the step)")
    spinup, total = record.get("spinup_steps"), record.get("total_steps")
    if spinup is None or total is None:
        return
    for key, steps in (("spinup_time", spinup), ("run_time", total - spinup)):
        value = record.get(key)
        if value is not None and not _agree(value, steps * dt):
            raise RunInfoError(f"{path}: {key}: {value:g} s is not the {steps} steps of dt = "
                               f"{dt:g} s the record gives ({steps * dt:g} s)")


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
                           f"no class of {RunDir.RECORD} ({d_class.tolist()} m)")
    return nearest
