"""Power laws along a sweep, fitted in log-log: the exponent of q* over tau* (the calibration's
slope, model.md s8) and of the exchange layer's thickness (Fig. 6), with the rank correlation
that says whether a trend holds at every step of the sweep."""

from __future__ import annotations

import math

import numpy as np


def power_law(x, y) -> tuple[float, float]:
    """(b, a) of y = a x^b, fitted by least squares on log y against log x (all x, y > 0)."""
    b, log_a = np.polyfit(np.log(x), np.log(y), 1)
    return float(b), math.exp(log_a)


def loglog_slope(points, low: float, high: float) -> tuple[float | None, int]:
    """The exponent of q* over tau* from the (tau*, q*) with low <= tau* <= high and q* > 0, and
    how many points it used (None below 2)."""
    pts = [(t, q) for t, q in points if q is not None and q > 0 and low <= t <= high + 1e-12]
    if len(pts) < 2:
        return None, len(pts)
    return power_law([p[0] for p in pts], [p[1] for p in pts])[0], len(pts)


def formula_slope(law, low: float, high: float) -> float:
    """The log-log slope of a transport formula q*(tau*) between two shears (as a sweep's)."""
    tau = np.array([low, high])
    return float(np.diff(np.log(law(tau)))[0] / np.diff(np.log(tau))[0])


def rank_correlation(x, y) -> float:
    """Spearman's rank correlation of two sequences (without ties)."""
    rank_x, rank_y = np.argsort(np.argsort(x)), np.argsort(np.argsort(y))
    return float(np.corrcoef(rank_x, rank_y)[0, 1])
