"""Where motion starts along a sweep, read without a transport law.

The detection rule: a class moves at a run when its q* exceeds DETECTION_SIGMAS block standard
errors (post/defaults.py); the figures draw the other points open. The onset bracket of a class
is the pair of shears between its last run without motion and its first with. The reference
bracket is the pair of runs between which W*_i = q*_Bi / tau*_i^1.5 first rises through the
reference rate W*_r, found as the reference method finds it (post/thresholds.py), with the
runs' detection limits in W*: the reference point is resolved where W*_r lies above both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import defaults
from .incubation import class_rate
from .sweep import SweepRun
from .thresholds import first_rise


def moves(q_star, se):
    """Whether q* (a number or an array) tells motion from zero by the detection rule."""
    return q_star > defaults.DETECTION_SIGMAS * se


def motion_onset(points: list[tuple[float, float | None, float | None]]) -> tuple:
    """(lower, upper) bracket of the shear where transport starts, from (tau*, q*, s.e.)
    points: upper = the smallest tau* where the class moves, lower = the largest tau* below it
    (with a q*) where it does not. None where the sweep does not reach (no run without motion
    below, or no run with motion at all)."""
    moving = [t for t, q, e in points if q is not None and e is not None and moves(q, e)]
    if not moving:
        still = [t for t, q, e in points if q is not None]
        return (max(still) if still else None), None
    upper = min(moving)
    below = [t for t, q, e in points if t < upper and q is not None]
    return (max(below) if below else None), upper


@dataclass(frozen=True)
class ReferenceBracket:
    """The runs (tau*_m) between which W*_i first rises through W*_r and their detection limits
    in W* (None when W*_i never does: `reason` says which side it stays on)."""
    taus: tuple[float, float] | None
    w_detection: tuple[float, float] | None
    resolved: bool
    reason: str = ""
    lowest_w_detection: float | None = None


def reference_bracket(runs: list[SweepRun], i: int,
                      w_ref: float = defaults.REFERENCE_W_STAR) -> ReferenceBracket:
    """Class i's reference point in the sweep: W*_i of each shear is the replicates' mean q*_Bi
    over tau*_i^1.5 (a bed that has not started counting as 0: post/incubation.py), its
    detection limit the largest of the replicates' (post/summary.py)."""
    by_tau = {}
    for r in runs:
        by_tau.setdefault(round(r.tau_star, 6), []).append(r)
    taus = sorted(by_tau)
    w, det = [], []
    for t in taus:
        rows = [class_rate(r.summary, i) for r in by_tau[t]]
        scale = by_tau[t][0].summary.classes[i].tau_star_i ** 1.5
        qs = [c.q_star for c in rows if c.q_star is not None]
        ds = [c.q_star_detection for c in rows if c.q_star_detection is not None]
        w.append(float(np.mean(qs)) / scale if qs else math.nan)
        det.append(max(ds) / scale if ds else math.nan)
    j = first_rise(w, w_ref)
    if j is not None:
        return ReferenceBracket((taus[j], taus[j + 1]), (det[j], det[j + 1]),
                                all(d < w_ref for d in (det[j], det[j + 1])))
    finite = [x for x in w if math.isfinite(x)]
    where = ("above" if finite and min(finite) >= w_ref else "below") if finite else "unknown"
    return ReferenceBracket(None, None, False,
                            f"W* {where} {w_ref:g} over the sweep" if finite else "no rates",
                            min((d for d in det if math.isfinite(d)), default=None))
