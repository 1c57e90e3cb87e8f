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


def crest_envelope(x: np.ndarray, top: np.ndarray, length: float, bin_size: float,
                   y: np.ndarray | None = None, width: float = 0.0) -> tuple[float, np.ndarray]:
    """The crest envelope of a bed: the mean, over bins `bin_size` wide along the length (cells
    bin_size x bin_size in 3-D, where `y` and `width` are given), of the highest grain top in
    each bin, a grain counted in the bin of its centre. Returns the envelope's height and, per
    bin that holds a grain, the index of the grain whose top it is (the crest grains)."""
    x = np.asarray(x, dtype=float)
    top = np.asarray(top, dtype=float)
    columns = max(1, int(round(length / bin_size)))
    bins = np.clip(np.floor(x / length * columns).astype(int), 0, columns - 1)
    if y is not None and width > 0.0:
        rows = max(1, int(round(width / bin_size)))
        bins = bins * rows + np.clip(np.floor(np.asarray(y) / width * rows).astype(int), 0, rows - 1)
    crest = [np.flatnonzero(bins == b)[np.argmax(top[bins == b])] for b in np.unique(bins)]
    crest = np.array(crest, dtype=int)
    return float(np.mean(top[crest])), crest
