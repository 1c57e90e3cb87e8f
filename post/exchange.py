"""Exchange-layer thickness (model.md s7, Fig. 6).

From the initial mean bed level (z = 0) down to where the grain velocity dies out: the depth at
which the all-class area-weighted mean streamwise grain velocity u(z) first falls below
u_cut = EXCHANGE_CUTOFF_FRACTION * sqrt((s-1) g d_m), scanning down from the first bin above
z = 0, with linear interpolation between bin centres. The depth is returned in units of d_m.

The level where the motion dies out, z_stop (signed, units of d_m), is reported as well: when
the grains stop above the initial bed level (z_stop > 0: nothing below z = 0 moves faster than
the cut-off, typical of a short run or low shear) the thickness is a measured 0, and the result
says where the motion stopped and how fast the fastest bin below z = 0 moved, instead of a bare 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# what a thickness means (ExchangeLayer.status)
MEASURED = "measured"            # the motion dies out below z = 0: thickness = -z_stop
ZERO = "zero"                    # the motion dies out at or above z = 0: a measured 0
NO_MOTION = "no motion"          # no bin moves faster than the cut-off: a measured 0
LOWER_BOUND = "lower bound"      # motion down to the lowest bin: thickness >= the value
UNDEFINED = "undefined"          # no grains in the bins


@dataclass
class ExchangeLayer:
    thickness_dm: float | None      # in units of d_m; None if undefined
    cutoff_velocity: float          # m/s
    lower_bound: bool               # True: u(z) stays above the cut-off down to the lowest bin
    reason: str                     # what a 0 or a bound means / why undefined ("" if measured)
    status: str = UNDEFINED         # one of MEASURED, ZERO, NO_MOTION, LOWER_BOUND, UNDEFINED
    z_stop_dm: float | None = None  # signed level where the motion dies out (units of d_m)
    max_below_bed: float | None = None   # fastest bin mean velocity below z = 0, m/s

    def as_dict(self) -> dict:
        ratio = None
        if self.max_below_bed is not None and self.cutoff_velocity > 0:
            ratio = self.max_below_bed / self.cutoff_velocity
        return {"thickness_over_dm": self.thickness_dm, "status": self.status,
                "z_motion_stops_over_dm": self.z_stop_dm, "cutoff_velocity": self.cutoff_velocity,
                "max_velocity_below_bed": self.max_below_bed,
                "max_velocity_below_bed_over_cutoff": ratio,
                "lower_bound": self.lower_bound, "note": self.reason}


def _crossing(z: np.ndarray, u: np.ndarray, k_fast: int, k_slow: int, cutoff: float) -> float:
    """Level between bin centres k_fast (u >= cutoff) and k_slow (u < cutoff) where u = cutoff."""
    frac = (u[k_fast] - cutoff) / (u[k_fast] - u[k_slow])
    return float(z[k_fast] + frac * (z[k_slow] - z[k_fast]))


def exchange_layer_thickness(z: np.ndarray, u: np.ndarray, cutoff: float) -> ExchangeLayer:
    """z: bin centres (units of d_m, ascending); u: mean grain velocity (NaN = empty bin)."""
    z = np.asarray(z, dtype=float)
    u = np.asarray(u, dtype=float)
    filled = np.isfinite(u)
    z, u = z[filled], u[filled]
    if len(z) == 0:
        return ExchangeLayer(None, cutoff, False, "no grains in the profile bins", UNDEFINED)
    below = z < 0
    max_below = float(u[below].max()) if below.any() else None
    below_text = ("" if max_below is None else
                  f"; the fastest bin below z = 0 moves at {max_below / cutoff:.2g} of the cut-off")
    if not np.any(u >= cutoff):
        return ExchangeLayer(0.0, cutoff, False,
                             "the mean grain velocity is below the cut-off in every bin: the bed "
                             "did not move (no transport), so the thickness is a measured 0"
                             + below_text, NO_MOTION, None, max_below)
    # the first bin centre above z = 0 anchors the scan (the bed level itself)
    above = np.nonzero(z > 0)[0]
    start = above[0] if len(above) else len(z) - 1
    fast = np.nonzero(u >= cutoff)[0]
    z_stop = None
    if u[start] < cutoff and fast[-1] > start:
        # the motion stops above the anchor bin: where it starts, scanning up
        k = int(fast[fast > start][0])
        z_stop = _crossing(z, u, k, k - 1, cutoff)
    else:
        # scan down from the anchor (or from the highest moving bin below it)
        top = start if u[start] >= cutoff else int(fast[-1])
        for k in range(top, 0, -1):
            if u[k - 1] < cutoff:
                z_stop = _crossing(z, u, k, k - 1, cutoff)
                break
    if z_stop is None:
        return ExchangeLayer(max(0.0, -float(z[0])), cutoff, True,
                             "the grains move faster than the cut-off down to the lowest profile "
                             "bin (bottom of the mobile bed): the thickness is a lower bound",
                             LOWER_BOUND, None, max_below)
    if z_stop >= 0:
        return ExchangeLayer(0.0, cutoff, False,
                             f"the grain motion dies out at z = {z_stop:+.2f} d_m, above the "
                             "initial bed level: no grain layer below it moves faster than the "
                             "cut-off, so the thickness is a measured 0 (not a missing value)"
                             + below_text, ZERO, z_stop, max_below)
    return ExchangeLayer(-z_stop, cutoff, False, "", MEASURED, z_stop, max_below)
