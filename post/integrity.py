"""Checks of a dump's frames against the run that wrote them, in the same pass as the analyses.

The time series: timesteps ascending, one dump interval apart (run.json dump_interval), so no
frame duplicated, out of order or missing. The values: finite positions and velocities, radius
> 0, the atom types of the run's classes, and no grain faster than SPEED_LIMIT_FACTOR times the
flow's surface velocity U(h) (mbs.physics.surface_velocity) or, in a still flow, the largest
grain's settling velocity. Every fault names the frames by timestep; a dump with one is not a
result (summary.json ok false)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mbs import physics
from mbs.io.frame import GrainFrame

from . import defaults
from .base import FrameAnalysis
from .runinfo import RunInfo

MAX_LISTED = 5          # steps named in one message; the rest are counted


@dataclass(frozen=True)
class Fault:
    kind: str                   # what is wrong, e.g. "duplicated frame"
    steps: tuple[int, ...]      # timesteps of the frames it was found in, in file order
    detail: str = ""            # about its first (for a speed: its worst) occurrence

    def message(self, file: str) -> str:
        shown = ", ".join(map(str, self.steps[:MAX_LISTED]))
        more = len(self.steps) - MAX_LISTED
        at = ("step " if len(self.steps) == 1 else "steps ") + shown + \
            (f" and {more} more" if more > 0 else "")
        return f"{file}: {self.kind} at {at}" + (f" ({self.detail})" if self.detail else "")

    def as_dict(self) -> dict:
        return {"fault": self.kind, "steps": list(self.steps), "detail": self.detail}


def time_series_faults(steps: list[int], interval: int | None) -> list[Fault]:
    """Duplicated and reordered frames in file order; gaps and uneven spacing over the distinct
    steps in order (a swapped pair is one fault, not two gaps)."""
    found: dict[str, list[tuple[int, str]]] = {}
    for before, step in zip(steps, steps[1:]):
        if step == before:
            found.setdefault("duplicated frame", []).append((step, ""))
        elif step < before:
            found.setdefault("frame out of order", []).append((step, f"after step {before}"))
    if interval:
        distinct = sorted(set(steps))
        for before, step in zip(distinct, distinct[1:]):
            gap = step - before
            if gap % interval:
                found.setdefault(f"frame not {interval} steps after the one before", []).append(
                    (step, f"{gap} steps after step {before}"))
            elif gap > interval:
                found.setdefault("gap", []).append(
                    (before, f"{gap // interval - 1} frames missing before step {step}"))
    return [Fault(kind, tuple(s for s, _ in hits), hits[0][1]) for kind, hits in found.items()]


def speed_limit(run: RunInfo) -> tuple[float, str]:
    """(m/s, its name): SPEED_LIMIT_FACTOR x the larger of U(h) over k_s = d_m (the run's
    flow.depth, kappa, A_r) and the largest grain's settling velocity (a still flow)."""
    flow = run.flow
    surface = physics.surface_velocity(run.ustar or 0.0,
                                       float(flow.get("depth", physics.FLOW_DEPTH)), run.d_m,
                                       float(flow.get("kappa", physics.KARMAN)),
                                       float(flow.get("ar", physics.LOG_LAW_AR)))
    c_d = float((run.record.material or {}).get("c_d", physics.DRAG_COEFF)) or \
        physics.DRAG_COEFF
    settling = physics.settling_velocity(max(run.diameters), run.s, c_d, run.g)
    factor = defaults.SPEED_LIMIT_FACTOR
    if surface >= settling:
        return factor * surface, f"{factor:g} U(h)"
    return factor * settling, f"{factor:g} w_s(d_max)"


def value_faults(frame: GrainFrame, types: set[int], limit: float,
                 limit_name: str) -> list[tuple[str, str, float]]:
    """(kind, detail, worst value) of each value fault of one frame."""
    faults = []
    columns = [c for c in (frame.x, frame.y, frame.z, frame.vx, frame.vy, frame.vz)
               if len(c) == len(frame.ids)]
    bad = ~np.all(np.isfinite(np.vstack(columns)), axis=0)
    if bad.any():
        faults.append(("non-finite position or velocity", _atoms(frame, bad), 0.0))
    bad = ~(frame.diameter > 0)
    if bad.any():
        faults.append(("radius <= 0", _atoms(frame, bad), 0.0))
    bad = ~np.isin(frame.types, list(types))
    if bad.any():
        faults.append(("unknown atom type",
                       f"{_atoms(frame, bad)}, type {frame.types[bad][0]}; the run's types: "
                       f"{', '.join(map(str, sorted(types)))}", 0.0))
    speed = np.sqrt(frame.vx ** 2 + frame.vy ** 2 + (frame.vz ** 2 if len(frame.vz) else 0.0))
    bad = speed > limit
    if bad.any():
        worst = int(np.argmax(np.where(bad, speed, -np.inf)))
        faults.append((f"speed above {limit_name} = {limit:.3g} m/s",
                       f"atom {frame.ids[worst]}, {speed[worst]:.3g} m/s", float(speed[worst])))
    return faults


def _atoms(frame: GrainFrame, bad: np.ndarray) -> str:
    ids = frame.ids[bad]
    return f"atom {ids[0]}" + (f" and {len(ids) - 1} more" if len(ids) > 1 else "")


class FrameChecks(FrameAnalysis):
    """The faults of the frames seen so far (faults(), also after a pass that stopped early);
    results.faults after a full pass. dump_interval: steps between frames (None: only order and
    duplicates are checked)."""

    def __init__(self, run: RunInfo, dump_interval: int | None, source=None):
        super().__init__(source)
        self.run_info, self.dump_interval = run, dump_interval
        self.types = {c.type for c in run.classes}
        self.limit, self.limit_name = speed_limit(run)
        self._prepare()

    def _prepare(self):
        self._steps: list[int] = []
        self._values: dict[str, tuple[list[int], str, float]] = {}

    def _single_frame(self, frame: GrainFrame):
        self._steps.append(int(frame.step))
        for kind, detail, worst in value_faults(frame, self.types, self.limit, self.limit_name):
            steps, _, value = self._values.setdefault(kind, ([], detail, worst))
            steps.append(int(frame.step))
            if worst > value:           # a speed names its fastest grain
                self._values[kind] = (steps, detail, worst)

    def faults(self) -> list[Fault]:
        return time_series_faults(self._steps, self.dump_interval) + [
            Fault(kind, tuple(steps), detail) for kind, (steps, detail, _) in self._values.items()]

    def _conclude(self):
        self.results.faults = self.faults()
