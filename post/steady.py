"""Steady window of a time series and the standard error of its mean.

Window: starts no earlier than the run's spin-up time (run.json spinup_time) and no earlier
than the MSER-5 truncation point of the series (the start that minimises the standard error of
the remaining mean, searched over the first half only); it ends at the last frame. The run is
called steady unless a least-squares linear trend changes the series over the window by more
than STEADY_DRIFT_SIGMAS times its error (residual noise, inflated for correlation by block
averaging) and by more than STEADY_RELATIVE_DRIFT of the mean.

First steady block (a bed that starts late): the earliest start at or after the spin-up, on the
grid of MSER_BATCH frames, whose window to the last frame holds at least MIN_WINDOW_FRAMES frames,
passes the same drift test and in which the bed moves (the caller's detection rule), its first
frames trimmed by MSER-5 (the drift test lets a few frames at rest in); the time to it is the
bed's incubation. None where no start does: the bed has not moved steadily within the
run.

Standard error: Flyvbjerg-Petersen block averaging. The series is repeatedly halved by
averaging neighbour pairs; at each level the naive standard error of the block means is
computed; the reported value is the largest over the levels with at least MIN_BLOCKS blocks
(conservative where the estimate has not reached its plateau).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, asdict

import numpy as np

from . import defaults


@dataclass
class BlockEstimate:
    mean: float
    standard_error: float
    n_blocks: int           # blocks at the level the error was taken from
    n_samples: int


def block_average(series: np.ndarray, min_blocks: int = defaults.MIN_BLOCKS) -> BlockEstimate:
    x = np.asarray(series, dtype=float)
    n = len(x)
    if n < 2:
        raise ValueError("block averaging needs at least 2 samples")
    best_se, best_blocks = 0.0, n
    level = x
    while len(level) >= max(2, min_blocks):
        m = len(level)
        se = float(np.std(level, ddof=1) / np.sqrt(m))
        if se >= best_se:
            best_se, best_blocks = se, m
        level = 0.5 * (level[0:m - m % 2:2] + level[1:m - m % 2:2])
    return BlockEstimate(float(np.mean(x)), best_se, best_blocks, n)


def mser_truncation(series: np.ndarray, batch: int = defaults.MSER_BATCH,
                    keep_at_least: int = 0) -> int:
    """Index of the first sample kept by MSER-batch (searched over the first half, and never
    leaving fewer than keep_at_least samples)."""
    x = np.asarray(series, dtype=float)
    nb = len(x) // batch
    if nb < 4:
        return 0
    means = x[:nb * batch].reshape(nb, batch).mean(axis=1)
    best, best_d = np.inf, 0
    last = min(nb // 2, (len(x) - keep_at_least) // batch)
    for d in range(max(last, 0) + 1):
        tail = means[d:]
        stat = np.var(tail) / len(tail)     # ~ squared standard error of the kept mean
        if stat < best:
            best, best_d = stat, d
    return best_d * batch


@dataclass
class SteadyWindow:
    t_start: float
    t_end: float
    i_start: int            # first sample index in the window
    i_end: int              # one past the last
    method: str             # "given" or "spinup+MSER-5"
    steady: bool
    reason: str             # why not steady (empty when steady)

    @property
    def n_frames(self) -> int:
        return self.i_end - self.i_start

    def as_dict(self) -> dict:
        d = asdict(self)
        d["n_frames"] = self.n_frames
        return d


def _drift_check(t: np.ndarray, x: np.ndarray) -> tuple[bool, str]:
    """Trend test: least-squares slope times the window length against its error and the mean."""
    tm = t - t.mean()
    sxx = float(tm @ tm)
    if sxx == 0.0:
        return True, ""
    slope = float(tm @ (x - x.mean())) / sxx
    resid = x - x.mean() - slope * tm
    sigma = float(np.std(resid, ddof=2)) if len(x) > 2 else 0.0
    naive = sigma / np.sqrt(len(x))
    # correlated residuals: inflate the white-noise slope error by the block-averaging factor
    inflation = block_average(resid).standard_error / naive if naive > 0 else 1.0
    duration = float(t[-1] - t[0])
    drift = slope * duration
    drift_se = sigma / np.sqrt(sxx) * max(inflation, 1.0) * duration
    scale = abs(float(np.mean(x)))
    if abs(drift) <= defaults.STEADY_DRIFT_SIGMAS * drift_se or \
            abs(drift) <= defaults.STEADY_RELATIVE_DRIFT * scale:
        return True, ""
    return False, (f"the transport rate trends by {drift:.3g} over the window (linear trend fit; "
                   f"mean {scale:.3g}, trend error {drift_se:.2g}): more than "
                   f"{defaults.STEADY_DRIFT_SIGMAS:g} errors and {defaults.STEADY_RELATIVE_DRIFT:.0%} "
                   "of the mean")


def find_steady_window(time: np.ndarray, series: np.ndarray, spinup_time: float = 0.0,
                       given: tuple[float, float] | None = None) -> SteadyWindow:
    """Steady window of `series` sampled at `time` (see the module docstring)."""
    t = np.asarray(time, dtype=float)
    x = np.asarray(series, dtype=float)
    n = len(t)
    if n == 0:
        return SteadyWindow(np.nan, np.nan, 0, 0, "none", False, "no frames")
    if given is not None:
        t0, t1 = given
        i0 = int(np.searchsorted(t, t0 - 1e-12, side="left"))
        i1 = int(np.searchsorted(t, t1 + 1e-12, side="right"))
        method = "given"
    else:
        i0 = int(np.searchsorted(t, spinup_time - 1e-12, side="left"))
        i1 = n
        if i1 - i0 >= defaults.MIN_WINDOW_FRAMES:
            i0 += mser_truncation(x[i0:i1], keep_at_least=defaults.MIN_WINDOW_FRAMES)
        method = "spinup+MSER-5"
    i1 = max(i0, i1)
    t_start = float(t[i0]) if i0 < n else float(t[-1])
    t_end = float(t[i1 - 1]) if i1 > i0 else t_start
    if i1 - i0 < defaults.MIN_WINDOW_FRAMES:
        reason = (f"only {i1 - i0} frames after t = {t_start if i0 < n else spinup_time:.4g} s "
                  f"(need {defaults.MIN_WINDOW_FRAMES}): the run is too short to reach a "
                  "steady window")
        return SteadyWindow(t_start, t_end, i0, i1, method, False, reason)
    steady, reason = _drift_check(t[i0:i1], x[i0:i1])
    return SteadyWindow(t_start, t_end, i0, i1, method, steady, reason)


FIRST_BLOCK = "first steady block"      # the method of a window first_steady_block found


def first_steady_block(time: np.ndarray, series: np.ndarray,
                       moving: Callable[[BlockEstimate, float], bool],
                       spinup_time: float = 0.0) -> SteadyWindow | None:
    """The run's first steady block (see the module docstring): moving(estimate, duration) says
    whether the series' mean over a window of that duration tells motion from rest."""
    t = np.asarray(time, dtype=float)
    x = np.asarray(series, dtype=float)
    n = len(t)
    first = int(np.searchsorted(t, spinup_time - 1e-12, side="left"))

    def passes(i: int) -> bool:
        return moving(block_average(x[i:]), float(t[-1] - t[i])) and _drift_check(t[i:], x[i:])[0]

    for i in range(first, n - defaults.MIN_WINDOW_FRAMES + 1, defaults.MSER_BATCH):
        if passes(i):
            # the drift test lets a few frames at rest in: MSER-5 trims them, as it trims a
            # start-up transient
            trimmed = i + mser_truncation(x[i:], keep_at_least=defaults.MIN_WINDOW_FRAMES)
            i = trimmed if trimmed > i and passes(trimmed) else i
            return SteadyWindow(float(t[i]), float(t[-1]), i, n, FIRST_BLOCK, True, "")
    return None
