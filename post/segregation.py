"""The segregation benchmark's analysis (after Chassagne, Maurin, Chauchat, Gray & Frey 2020,
J. Fluid Mech. 895 A30): how a layer of fines on a bed of coarse grains descends into it.

Read from a post-processed run directory (composition.csv, summary.json, run.json): the height
of the fines' centre of mass (class 1, the smallest) against time. Their finding, tested here
qualitatively (their runs are gravity-driven on a steep slope, ours horizontal under an imposed
u*): the fines descend into the quasi-static bed as a layer at a velocity nearly constant in
time, independent of the number of fines, and faster for a larger size ratio.

The descent's fit window: from the first frame at which the fines' centre of mass lies below the
base of the exchange layer (the run's own, post/exchange.py; the bed below it is quasi-static)
to the last frame. Over it z(t) = a - v t by least squares: v the descent velocity (m/s,
downward positive) and R^2 its linearity.

Targets (SEGREGATION_TARGETS), each a Verdict met or missed by how much:
  - every run descends at least DESCENT_MIN_COARSE coarse diameters (the runs' length);
  - every run's descent is linear, R^2 >= LINEAR_R2_MIN;
  - the two fine counts of one size ratio descend at velocities within VELOCITY_SPREAD_MAX of
    each other: |v1 - v2| / ((v1 + v2) / 2);
  - the larger size ratio descends faster than the smaller, each at its fewest fines.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mbs.io.records import read_summary
from mbs.io.rundir import RunDir

from .runinfo import load_run_info
from .tables import read_csv

DESCENT_MIN_COARSE = 3.0        # coarse diameters the fines' centre must descend
LINEAR_R2_MIN = 0.95
VELOCITY_SPREAD_MAX = 0.25
MIN_FIT_FRAMES = 10             # fewer frames below the exchange layer: no velocity


@dataclass(frozen=True)
class Descent:
    """The fines' descent in one run."""
    run_dir: str
    d_fine: float               # m
    d_coarse: float             # m
    n_fine: int
    time: np.ndarray            # (frames,) s
    z_fine: np.ndarray          # (frames,) m, the fines' centre of mass above y_b0
    exchange_base: float | None  # m above y_b0 (None: the run has no exchange layer)
    fit_start: float | None     # s, first frame of the fit window
    velocity: float | None      # m/s, downward positive
    r_squared: float | None
    reason: str = ""            # why there is no fit

    @property
    def size_ratio(self) -> float:
        return self.d_coarse / self.d_fine

    @property
    def descended(self) -> float:
        """Descent of the fines' centre from the first to the last frame, m."""
        return float(self.z_fine[0] - self.z_fine[-1]) if len(self.z_fine) else 0.0

    def as_dict(self) -> dict:
        return {"run_dir": self.run_dir, "d_fine": self.d_fine, "d_coarse": self.d_coarse,
                "size_ratio": self.size_ratio, "n_fine": self.n_fine,
                "duration": float(self.time[-1] - self.time[0]) if len(self.time) else 0.0,
                "descended": self.descended, "descended_over_d_coarse":
                self.descended / self.d_coarse, "exchange_base": self.exchange_base,
                "fit_start": self.fit_start, "velocity": self.velocity,
                "r_squared": self.r_squared, "reason": self.reason}


def linear_fit(t: np.ndarray, z: np.ndarray) -> tuple[float, float]:
    """(slope, R^2) of the least-squares line through (t, z)."""
    slope, intercept = np.polyfit(t, z, 1)
    residual = z - (slope * t + intercept)
    total = float(((z - z.mean()) ** 2).sum())
    return float(slope), (1.0 - float((residual ** 2).sum()) / total) if total > 0 else 1.0


def fit_descent(run_dir: str, d_fine: float, d_coarse: float, n_fine: int, time: np.ndarray,
                z_fine: np.ndarray, exchange_base: float | None) -> Descent:
    """The descent of the fines' centre z_fine(t) (m) below the exchange layer's base."""
    def without(reason):
        return Descent(run_dir, d_fine, d_coarse, n_fine, time, z_fine, exchange_base, None,
                       None, None, reason)
    if exchange_base is None:
        return without("the run has no exchange-layer thickness")
    below = np.nonzero(z_fine < exchange_base)[0]
    if len(below) == 0:
        return without("the fines' centre never reaches the base of the exchange layer")
    first = int(below[0])
    if len(time) - first < MIN_FIT_FRAMES:
        return without(f"only {len(time) - first} frames after the fines' centre reaches the "
                       f"base of the exchange layer (at least {MIN_FIT_FRAMES})")
    slope, r2 = linear_fit(time[first:], z_fine[first:])
    return Descent(run_dir, d_fine, d_coarse, n_fine, time, z_fine, exchange_base,
                   float(time[first]), -slope, r2)


def read_descent(run_dir: str | Path) -> Descent:
    """The descent of a post-processed run (mbs post wrote composition.csv)."""
    run_dir = Path(run_dir)
    run = load_run_info(run_dir)
    fine, coarse = run.classes[0], run.classes[-1]
    table = read_csv(RunDir(run_dir).file(RunDir.COMPOSITION_CSV))
    summary = read_summary(run_dir)
    thickness = (summary.exchange_layer or {}).get("thickness_over_dm")
    base = None if thickness is None else -thickness * run.d_m
    return fit_descent(str(run_dir), fine.d, coarse.d, fine.n, table["time"],
                       table["com_z_over_dm_1"] * run.d_m, base)


@dataclass(frozen=True)
class Verdict:
    """One target: met or missed, by how much."""
    target: str
    met: bool
    value: float | None
    threshold: float
    detail: str

    def line(self) -> str:
        return f"**{'met' if self.met else 'missed'}**: {self.target}: {self.detail}"

    def as_dict(self) -> dict:
        return {"target": self.target, "met": self.met, "value": self.value,
                "threshold": self.threshold, "detail": self.detail}


def _name(d: Descent) -> str:
    return f"ratio {d.size_ratio:g}, {d.n_fine} fines"


def depth_verdict(d: Descent) -> Verdict:
    value = d.descended / d.d_coarse
    met = value >= DESCENT_MIN_COARSE
    return Verdict(f"{_name(d)}: the fines descend >= {DESCENT_MIN_COARSE:g} coarse diameters",
                   met, value, DESCENT_MIN_COARSE,
                   f"{value:.2f} d_coarse" + ("" if met else
                                              f", short by {DESCENT_MIN_COARSE - value:.2f}"))


def linear_verdict(d: Descent) -> Verdict:
    target = f"{_name(d)}: descent linear in time, R^2 >= {LINEAR_R2_MIN:g}"
    if d.r_squared is None:
        return Verdict(target, False, None, LINEAR_R2_MIN, f"no fit: {d.reason}")
    met = d.r_squared >= LINEAR_R2_MIN
    return Verdict(target, met, d.r_squared, LINEAR_R2_MIN,
                   f"R^2 {d.r_squared:.3f} over t >= {d.fit_start:.3g} s, v = "
                   f"{d.velocity * 1e3:.3g} mm/s" + ("" if met else
                                                     f", short by {LINEAR_R2_MIN - d.r_squared:.3f}"))


def count_verdict(a: Descent, b: Descent) -> Verdict:
    target = (f"ratio {a.size_ratio:g}: velocities of {a.n_fine} and {b.n_fine} fines within "
              f"{VELOCITY_SPREAD_MAX:.0%} of each other")
    if a.velocity is None or b.velocity is None:
        return Verdict(target, False, None, VELOCITY_SPREAD_MAX, "a run has no velocity")
    mean = 0.5 * (a.velocity + b.velocity)
    spread = abs(a.velocity - b.velocity) / abs(mean) if mean != 0 else np.inf
    met = bool(spread <= VELOCITY_SPREAD_MAX and mean > 0)
    return Verdict(target, met, float(spread), VELOCITY_SPREAD_MAX,
                   f"{a.velocity * 1e3:.3g} and {b.velocity * 1e3:.3g} mm/s differ by "
                   f"{spread:.0%} of their mean" + ("" if met else
                                                    f", {spread - VELOCITY_SPREAD_MAX:.0%} over"))


def ratio_verdict(small: Descent, large: Descent) -> Verdict:
    target = (f"{large.n_fine}/{small.n_fine} fines: ratio {large.size_ratio:g} descends faster "
              f"than ratio {small.size_ratio:g}")
    if small.velocity is None or large.velocity is None:
        return Verdict(target, False, None, 1.0, "a run has no velocity")
    factor = large.velocity / small.velocity if small.velocity > 0 else np.inf
    met = bool(large.velocity > small.velocity)
    return Verdict(target, met, float(factor), 1.0,
                   f"{large.velocity * 1e3:.3g} against {small.velocity * 1e3:.3g} mm/s "
                   f"({factor:.2f} times)")


def verdicts(descents: list[Descent]) -> list[Verdict]:
    """Every target over the benchmark's runs: depth and linearity of each, the fine counts of
    each size ratio pairwise, and each larger size ratio against the next smaller, each at its
    fewest fines (in the benchmark one layer of fine diameters each)."""
    out = [depth_verdict(d) for d in descents] + [linear_verdict(d) for d in descents]
    by_ratio: dict[float, list[Descent]] = {}
    for d in descents:
        by_ratio.setdefault(round(d.size_ratio, 6), []).append(d)
    for group in by_ratio.values():
        group.sort(key=lambda d: d.n_fine)
        out += [count_verdict(a, b) for a, b in zip(group, group[1:])]
    ratios = sorted(by_ratio)
    out += [ratio_verdict(by_ratio[a][0], by_ratio[b][0]) for a, b in zip(ratios, ratios[1:])]
    return out
