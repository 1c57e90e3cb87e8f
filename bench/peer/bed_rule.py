"""The project's bed rules for a bed of equal spheres, in numpy alone (YADE's Python imports this
file too): the initial bed level of `surface packed`, the fluid grid of `fluid rans`, and the
solid-fraction profile on that grid (fixes/README.md, "Bed level" and "fluid rans")."""

from __future__ import annotations

import math

import numpy as np


def slab_solid(z: np.ndarray, r: float, edges: np.ndarray) -> np.ndarray:
    """Solid volume of spheres of radius r centred at heights z between consecutive edges: the
    sphere's cumulative volume (2 + 3u - u^3)/4 at each edge, as the fix spreads a grain."""
    u = np.clip((edges[None, :] - z[:, None]) / r, -1.0, 1.0)
    cumulative = (2.0 + 3.0 * u - u ** 3) / 4.0
    return (4.0 / 3.0) * math.pi * r ** 3 * np.diff(cumulative, axis=1).sum(axis=0)


def bed_level(z: np.ndarray, r: float, area: float, band: float,
              packed_fraction: float) -> tuple[float, float]:
    """(y_top, y_b): y_top the highest centre whose strip (band/4 high, from the floor z = 0) is
    at least packed_fraction solid, else the highest centre; y_b the mean centre height of the
    grains within band below y_top."""
    strip = band / 4.0
    edges = np.arange(int(math.ceil((z.max() + r) / strip)) + 2) * strip
    packed = slab_solid(z, r, edges) >= packed_fraction * strip * area
    in_packed = packed[np.floor(z / strip).astype(int)]
    y_top = float(z[in_packed].max()) if in_packed.any() else float(z.max())
    surface = (z <= y_top) & (z >= y_top - band)
    return y_top, float(z[surface].mean())


def fluid_grid(z: np.ndarray, r: float, area: float, flow: dict) -> dict:
    """The grid of `fluid rans`: from the lowest point of the grains to the free surface at
    y_b + depth, cells of at most grid x d shrunk so that the top face is the surface."""
    y_top, y_b = bed_level(z, r, area, flow["band"], flow["packed_fraction"])
    bottom = float(z.min() - r)
    surface = y_b + flow["depth"]
    cells = int(math.ceil((surface - bottom) / (flow["grid"] * 2.0 * r) - 1e-9))
    return {"z_ref": bottom, "surface": surface, "y_b": y_b, "y_top": y_top, "cells": cells,
            "dz": (surface - bottom) / cells}


def packing(z: np.ndarray, r: float, area: float, flow: dict) -> dict:
    """The bed on its fluid grid: the mean solid fraction between 2 d above the grid bottom and
    2 d below y_b, and the top of the highest cell at phi_max (below it the mixing length is 0),
    in diameters below y_b."""
    grid = fluid_grid(z, r, area, flow)
    edges = grid["z_ref"] + np.arange(grid["cells"] + 1) * grid["dz"]
    phi = slab_solid(z, r, edges) / (area * grid["dz"])
    mid = 0.5 * (edges[1:] + edges[:-1])
    d = 2.0 * r
    inner = (mid > grid["z_ref"] + 2 * d) & (mid < grid["y_b"] - 2 * d)
    packed = np.nonzero(phi >= flow["phi_max"])[0]
    top = float(edges[packed[-1] + 1]) if len(packed) else math.nan
    return {"phi_bulk": float(phi[inner].mean()) if inner.any() else math.nan,
            "packed_top_below_y_b_d": (grid["y_b"] - top) / d, "y_b": grid["y_b"],
            "thickness_d": (grid["y_b"] - grid["z_ref"]) / d}
