"""Exchange-layer thickness (model.md s7, Fig. 6).

From the initial mean bed level (z = 0) down to where the grain velocity dies out: the depth at
which the all-class area-weighted mean streamwise grain velocity u(z) first falls below
u_cut = EXCHANGE_CUTOFF_FRACTION * sqrt((s-1) g d_m), scanning down from z = 0, with linear
interpolation between bin centres. The depth is returned in units of d_m (>= 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class ExchangeLayer:
    thickness_dm: float | None      # in units of d_m; None if undefined
    cutoff_velocity: float          # m/s
    lower_bound: bool               # True: u(z) stays above the cut-off down to the lowest bin
    reason: str                     # why undefined / what the bound means


def exchange_layer_thickness(z: np.ndarray, u: np.ndarray, cutoff: float) -> ExchangeLayer:
    """z: bin centres (units of d_m, ascending); u: mean grain velocity (NaN = empty bin)."""
    z = np.asarray(z, dtype=float)
    u = np.asarray(u, dtype=float)
    filled = np.isfinite(u)
    z, u = z[filled], u[filled]
    if len(z) == 0:
        return ExchangeLayer(None, cutoff, False, "no grains in the profile bins")
    # the first bin centre above z = 0 anchors the scan (the bed level itself)
    above = np.nonzero(z > 0)[0]
    start = above[0] if len(above) else len(z) - 1
    if u[start] < cutoff:
        return ExchangeLayer(0.0, cutoff, False,
                             "the grain velocity is below the cut-off already at the initial bed level")
    for k in range(start, 0, -1):
        if u[k] >= cutoff and u[k - 1] < cutoff:
            frac = (u[k] - cutoff) / (u[k] - u[k - 1])
            z_cross = z[k] + frac * (z[k - 1] - z[k])
            return ExchangeLayer(max(0.0, -float(z_cross)), cutoff, False, "")
    return ExchangeLayer(max(0.0, -float(z[0])), cutoff, True,
                         "the grains move faster than the cut-off down to the lowest profile bin "
                         "(bottom of the mobile bed): the thickness is a lower bound")
