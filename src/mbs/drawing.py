"""Grains drawn in side view, to scale in mm: the discs of one matplotlib collection, the
grains that cross the periodic ends drawn at both, a 3-D bed as the section at mid-width. One
helper for bed.png (the packing), Fig. 2 (the report) and the movie; matplotlib is loaded by the
function that draws, not by importing this module."""

from __future__ import annotations

import numpy as np

from .geometry import plane_section


def mid_width_section(y: np.ndarray, diameter: np.ndarray, y_lo: float,
                      y_hi: float) -> tuple[np.ndarray, np.ndarray]:
    """(which spheres, the diameters drawn) of a 3-D bed between y_lo and y_hi shown as the
    plane at mid-width cuts it."""
    return plane_section(y - 0.5 * (y_lo + y_hi), diameter)


def periodic_copies(x: np.ndarray, y: np.ndarray, d: np.ndarray,
                    length: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x, y, d) of the grains with a copy one period to each side, those that show in
    [0, length]: a grain across a periodic end is drawn at both ends."""
    xs = np.concatenate([x - length, x, x + length])
    ys, ds = np.tile(y, 3), np.tile(d, 3)
    shown = (xs > -0.5 * ds) & (xs < length + 0.5 * ds)
    return xs[shown], ys[shown], ds[shown]


def discs(ax, x_mm, y_mm, d_mm, **style):
    """Discs of diameters d_mm centred at (x_mm, y_mm), in the axes' data units, added to ax
    as one collection (a bed of a million grains draws in seconds); style: facecolors,
    edgecolors, linewidths. The collection, for move_discs."""
    from matplotlib.collections import EllipseCollection

    offsets = np.column_stack([x_mm, y_mm]) if len(x_mm) else np.zeros((0, 2))
    collection = EllipseCollection(d_mm, d_mm, np.zeros(len(d_mm)), units="xy", offsets=offsets,
                                   transOffset=ax.transData, **style)
    ax.add_collection(collection)
    return collection


def move_discs(collection, x_mm, y_mm, d_mm, facecolors) -> None:
    """Show other discs in a collection made by discs (a movie's next frame)."""
    collection.set_offsets(np.column_stack([x_mm, y_mm]))
    collection.set_widths(d_mm)
    collection.set_heights(d_mm)
    collection.set_angles(np.zeros_like(d_mm))
    collection.set_facecolors(facecolors)
