"""The per-class solid flux across the base of the exchange layer, from the depth bins.

What a Hirano-type active-layer model leaves out. Such a model (Hirano 1971; in Parker's form)
carries one mixed active layer of thickness L_a over the substrate, whose exchange with the
substrate is set by the bed's aggradation alone:
  (1 - p) [L_a dF_i/dt + (F_i - f_Ii) dL_a/dt + f_Ii d(eta)/dt] = -dq_i/dx,
F_i the active layer's fractions, f_Ii those at its base, eta the bed level, p the porosity. In a
box periodic along the flow dq_i/dx = 0 on average, the bed neither aggrades nor degrades and L_a
is the measured exchange-layer thickness (constant), so dF_i/dt = 0: a constant surface
composition for any transport rates, and no exchange with the substrate.
The DEM's vertical sorting (fines falling through the moving layer, coarse grains rising) is
what that misses; its measure is the solid of each class crossing the base of the exchange layer.

With S_i(t) the class-i solid below the level z_e (per unit of plan, m: area per length in 2-D,
volume per area in 3-D), z_e = minus the exchange-layer thickness measured on the same run
(post/exchange.py; 0, the initial bed level, when that thickness is a measured 0):
  crossed_i(t) = S_i(t) - S_i(t_0)                          (net solid moved down across z_e)
  flux_i(t_k)  = (S_i(t_k) - S_i(t_{k-1})) / (t_k - t_{k-1})  (downward positive, m/s)
  mean_flux_i  = the least-squares slope of S_i(t) over the run.
S_i between two bin edges is interpolated linearly in the cumulative solid of the bins (exact
when z_e is an edge, or when the solid is spread evenly over the bin it falls in).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ExchangeFlux:
    level_dm: float             # z_e, units of d_m above the initial bed level
    level_source: str           # where z_e came from
    time: np.ndarray            # (frames,) s
    solid_below: np.ndarray     # (frames, classes) m
    crossed: np.ndarray         # (frames, classes) m, S_i(t) - S_i(t_0)
    flux: np.ndarray            # (frames, classes) m/s, NaN at the first frame
    mean_flux: np.ndarray       # (classes,) m/s

    def as_dict(self) -> dict:
        return {"level_over_dm": self.level_dm, "level_source": self.level_source,
                "crossed_down_final": self.crossed[-1].tolist() if len(self.crossed) else [],
                "mean_flux_down": self.mean_flux.tolist(),
                "units": "solid per unit of plan: m (2-D: area per length; 3-D: volume per "
                         "area); flux m/s, downward positive",
                "active_layer_model": "a Hirano-type active layer in a periodic box predicts a "
                                      "constant surface composition and zero flux"}


def solid_below_level(solid: np.ndarray, z_edges: np.ndarray, level: float) -> np.ndarray:
    """(frames, classes) solid below `level` from solid (frames, classes, bins) in the bins
    between z_edges (ascending, same unit as level)."""
    cumulative = np.concatenate([np.zeros(solid.shape[:2] + (1,)), np.cumsum(solid, axis=2)],
                                axis=2)
    k = int(np.clip(np.searchsorted(z_edges, level, side="right") - 1, 0, len(z_edges) - 2))
    frac = float(np.clip((level - z_edges[k]) / (z_edges[k + 1] - z_edges[k]), 0.0, 1.0))
    return cumulative[:, :, k] + frac * (cumulative[:, :, k + 1] - cumulative[:, :, k])


def exchange_flux(time: np.ndarray, solid: np.ndarray, z_edges: np.ndarray, level: float,
                  level_source: str) -> ExchangeFlux:
    """The flux across `level` (units of z_edges) of the binned solid over time."""
    time = np.asarray(time, dtype=float)
    below = solid_below_level(solid, z_edges, level)
    crossed = below - below[:1]
    flux = np.full_like(below, np.nan)
    if len(time) > 1:
        flux[1:] = np.diff(below, axis=0) / np.diff(time)[:, None]
        tc = time - time.mean()
        mean_flux = tc @ (below - below.mean(axis=0)) / (tc @ tc)
    else:
        mean_flux = np.full(below.shape[1], np.nan)
    return ExchangeFlux(float(level), level_source, time, below, crossed, flux, mean_flux)
