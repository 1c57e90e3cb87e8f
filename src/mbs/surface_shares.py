"""Each class's share of a bed's surface, from the grains' positions and diameters alone: the
surface seen from above (which class owns the topmost grain surface over each point of the plan)
and the solid share (disc area in 2-D, sphere volume in 3-D) of a set of grains. The packing's
sorting check and the post-processing's composition over time both use these.

Classes are numbered 1..n in `types` (0 and anything above n are not counted)."""

from __future__ import annotations

import numpy as np

SAMPLES_PER_D_MIN = 8     # plan resolution of `top`: samples per smallest diameter


def _sample_axis(period: float, spacing: float) -> np.ndarray:
    n = max(1, int(np.ceil(period / spacing)))
    return (np.arange(n) + 0.5) * period / n


def top_shares(types: np.ndarray, diameters: np.ndarray, positions: np.ndarray,
               n_classes: int, length: float, width: float = 0.0) -> np.ndarray:
    """Fraction of the plan where the topmost grain surface belongs to each class (1..n).

    positions are (x, vertical) in 2-D (width 0) or (x, y, vertical) in 3-D; x (and y) periodic.
    The grains are visited from the highest top down, and the visit stops once the plan is covered
    and the next grain's top lies below the lowest surface found: no deeper grain can show. A tie
    goes to the grain listed first, as in a visit in list order.
    """
    dim = 3 if width > 0 else 2
    spacing = float(diameters.min()) / SAMPLES_PER_D_MIN
    xs = _sample_axis(length, spacing)
    ys = _sample_axis(width, spacing) if dim == 3 else np.zeros(1)
    best = np.full((len(xs), len(ys)), -np.inf)
    owner = np.zeros((len(xs), len(ys)), dtype=int)
    first = np.full((len(xs), len(ys)), len(types))     # list index of the owner
    radius = 0.5 * diameters
    order = np.argsort(-(positions[:, -1] + radius), kind="stable")
    floor = -np.inf
    for k, i in enumerate(order):
        r, p = radius[i], positions[i]
        if p[-1] + r <= floor:
            break
        dx = (xs - p[0] + 0.5 * length) % length - 0.5 * length     # minimum image
        ix = np.nonzero(np.abs(dx) < r)[0]
        if dim == 3:
            dy = (ys - p[1] + 0.5 * width) % width - 0.5 * width
            iy = np.nonzero(np.abs(dy) < r)[0]
            rho2 = dx[ix, None] ** 2 + dy[None, iy] ** 2
        else:
            iy = np.zeros(1, dtype=int)
            rho2 = dx[ix, None] ** 2
        height = p[-1] + np.sqrt(np.maximum(r * r - rho2, 0.0))
        height[rho2 >= r * r] = -np.inf
        block = np.ix_(ix, iy)
        here = best[block]
        higher = (height > here) | ((height == here) & (i < first[block]) & np.isfinite(height))
        best[block] = np.where(higher, height, here)
        owner[block] = np.where(higher, types[i], owner[block])
        first[block] = np.where(higher, i, first[block])
        if k % 256 == 255 and np.isfinite(best).all():
            floor = float(best.min())
    counts = np.bincount(owner[np.isfinite(best)], minlength=n_classes + 1)[1:n_classes + 1]
    return counts / max(1, counts.sum())


def solid_shares(types: np.ndarray, diameters: np.ndarray, n_classes: int,
                 dim: int) -> np.ndarray:
    """Each class's solid share (area of discs in 2-D, volume of spheres in 3-D)."""
    solid = np.bincount(types, weights=diameters ** dim, minlength=n_classes + 1)[1:n_classes + 1]
    return solid / max(solid.sum(), np.finfo(float).tiny)
