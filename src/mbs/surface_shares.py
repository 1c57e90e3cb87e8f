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


CHUNK = 256                 # grains whose samples are handled together (and between floors)


def _ranges(centre: np.ndarray, radius: np.ndarray, n: int,
            period: float) -> tuple[np.ndarray, np.ndarray]:
    """Per grain (first sample index, number of samples) of a range holding every sample
    within its radius, one wider each side (the exact test is made on the pairs)."""
    step = period / n
    lo = np.floor((centre - radius) / step - 0.5).astype(int) - 1
    hi = np.ceil((centre + radius) / step - 0.5).astype(int) + 1
    return lo, np.minimum(hi - lo + 1, n)


def _expand(starts: np.ndarray, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(owner row, offset in its range) of every element of the concatenated ranges."""
    owner = np.repeat(np.arange(len(counts)), counts)
    offset = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
    return owner, offset


def top_shares(types: np.ndarray, diameters: np.ndarray, positions: np.ndarray,
               n_classes: int, length: float, width: float = 0.0) -> np.ndarray:
    """Fraction of the plan where the topmost grain surface belongs to each class (1..n).

    positions are (x, vertical) in 2-D (width 0) or (x, y, vertical) in 3-D; x (and y) periodic.
    The plan is sampled as `top_surface` samples it; a sample counts for the class of the grain
    whose surface above it is highest.
    """
    height, grain = top_surface(diameters, positions, length, width)
    covered = np.isfinite(height)
    counts = np.bincount(np.asarray(types)[grain[covered]],
                         minlength=n_classes + 1)[1:n_classes + 1]
    return counts / max(1, counts.sum())


def top_surface(diameters: np.ndarray, positions: np.ndarray, length: float,
                width: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The bed's surface seen from above: at each sample of the plan, the height of the topmost
    grain surface (-inf where no grain lies over the sample) and the index of that grain.

    The plan is sampled SAMPLES_PER_D_MIN times per smallest diameter along each axis (x, then
    y in 3-D, the samples in that order); a tie goes to the grain listed first. The grains are
    taken from the highest top down, CHUNK at a time (each chunk's samples at once), and the
    visit stops once the plan is covered and the next grain's top lies below the lowest surface
    found: no deeper grain can show.
    """
    dim = 3 if width > 0 else 2
    spacing = float(diameters.min()) / SAMPLES_PER_D_MIN
    xs = _sample_axis(length, spacing)
    ys = _sample_axis(width, spacing) if dim == 3 else np.zeros(1)
    n_x, n_y = len(xs), len(ys)
    best = np.full(n_x * n_y, -np.inf)
    first = np.full(n_x * n_y, len(diameters))           # list index of the owner
    radius = 0.5 * diameters
    top = positions[:, -1] + radius
    order = np.argsort(-top, kind="stable")
    floor = -np.inf
    for start in range(0, len(order), CHUNK):
        grains = order[start:start + CHUNK]
        grains = grains[top[grains] > floor]
        if len(grains) == 0:
            break
        flat, height = _pairs(grains, positions, radius, xs, ys, length, width)
        _keep_highest(flat, height, grains, best, first)
        if len(grains) < CHUNK and start + CHUNK < len(order):
            break                       # the chunk was cut at the floor: nothing deeper shows
        if np.isfinite(best).all():
            floor = float(best.min())
    return best, first


def _pairs(grains, positions, radius, xs, ys, length, width):
    """(flat sample index, height of the grain's surface there, row of `grains`) of every
    sample strictly within a grain's radius (minimum image)."""
    p, r = positions[grains], radius[grains]
    sx, cx = _ranges(p[:, 0], r, len(xs), length)
    if width > 0:
        sy, cy = _ranges(p[:, 1], r, len(ys), width)
    else:
        sy, cy = np.zeros(len(grains), dtype=int), np.ones(len(grains), dtype=int)
    row, offset = _expand(sx, cx * cy)
    ix = (sx[row] + offset // cy[row]) % len(xs)
    iy = (sy[row] + offset % cy[row]) % len(ys)
    dx = (xs[ix] - p[row, 0] + 0.5 * length) % length - 0.5 * length
    inside = np.abs(dx) < r[row]
    rho2 = dx ** 2
    if width > 0:
        dy = (ys[iy] - p[row, 1] + 0.5 * width) % width - 0.5 * width
        inside &= np.abs(dy) < r[row]
        rho2 = rho2 + dy ** 2
    inside &= rho2 < r[row] ** 2
    row, rho2 = row[inside], rho2[inside]
    height = p[row, -1] + np.sqrt(np.maximum(r[row] * r[row] - rho2, 0.0))
    return ix[inside] * len(ys) + iy[inside], (height, row)


def _keep_highest(flat, found, grains, best, first) -> None:
    """Give each sample the highest of the candidates and of its owner so far (a tie: the
    grain listed first)."""
    height, row = found
    index = grains[row]
    pick = np.lexsort((index, -height, flat))
    flat, height, index = flat[pick], height[pick], index[pick]
    lead = np.ones(len(flat), dtype=bool)
    lead[1:] = flat[1:] != flat[:-1]
    flat, height, index = flat[lead], height[lead], index[lead]
    higher = (height > best[flat]) | ((height == best[flat]) & (index < first[flat]))
    flat, height, index = flat[higher], height[higher], index[higher]
    best[flat], first[flat] = height, index


def solid_shares(types: np.ndarray, diameters: np.ndarray, n_classes: int,
                 dim: int) -> np.ndarray:
    """Each class's solid share (area of discs in 2-D, volume of spheres in 3-D)."""
    solid = np.bincount(types, weights=diameters ** dim, minlength=n_classes + 1)[1:n_classes + 1]
    return solid / max(solid.sum(), np.finfo(float).tiny)
