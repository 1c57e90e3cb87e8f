"""Geometry of the grains as drawn: the section a plane cuts through spheres."""

from __future__ import annotations

import numpy as np


def plane_section(offset: np.ndarray, diameter: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(which spheres the plane cuts, the diameters of their sections) for spheres whose centres
    lie `offset` from the plane: a 3-D bed shown as the slice at mid-width."""
    r = 0.5 * np.asarray(diameter, dtype=float)
    offset = np.asarray(offset, dtype=float)
    cut = np.abs(offset) < r
    return cut, 2.0 * np.sqrt(r[cut] ** 2 - offset[cut] ** 2)
