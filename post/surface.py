"""Bed surface per frame, by the flow model's own definition (model.md s5, fixes/README.md):
the surface grains are those whose centres lie within one largest-class diameter below y_top
(and not above it), y_b is their mean centre height (number mean) and k_s their mean diameter,
weighted as the run's `flow.roughness` rule says: `fraction` (the default) by each grain's share
of the bed, d^2 in 2-D and d^3 in 3-D (sum d^3 / sum d^2 or sum d^4 / sum d^3, the paper's
d_m = sum f_i d_i), `number` the plain mean (what runs made before the rule existed used). y_top follows
the run's `flow.surface` rule: `highest`, the highest grain centre (the paper's rule, and what
runs made before the rule existed used), or `packed`, the highest centre in the packed bed: the
solid area fraction is profiled in horizontal strips of height d_max/4 from the box floor, each
disc spread over its strips with the sphere's cumulative volume (2 + 3u - u^3)/4 exactly as
fix mbs_flow does, and a grain counts if its centre's strip holds at least `packed_fraction`;
or `contact`, the highest centre of a grain touching another (the bed's grains: one in flight
touches none; the frozen bottom is not in the dump, so a grain touching it alone does not count
here, which only the lowest layer can do).
The surface composition (armouring) is the area (2-D) or volume (3-D) fraction of each class
among the surface grains. Heights are along the run's vertical axis (y in 2-D, z in 3-D)."""

from __future__ import annotations

import numpy as np

from scipy.spatial import cKDTree

from .base import FrameAnalysis
from mbs.io.frame import GrainFrame
from .runinfo import RunInfo, assign_classes

STRIPS_PER_BAND = 4.0      # as in fix mbs_flow


def surface_rule(run: RunInfo) -> tuple[str, float]:
    """(rule, packed_fraction) the run's fix used."""
    return run.flow.get("surface", "highest"), float(run.flow.get("packed_fraction", 0.2))


def roughness_rule(run: RunInfo) -> str:
    """The k_s weighting the run's fix used: fraction or number."""
    return run.flow.get("roughness", "number")


def packed_top(frame: GrainFrame, band: float, packed_fraction: float) -> float | None:
    """Highest centre in the packed bed, or None if no strip is packed."""
    vert = frame.vertical
    lo, h = float(frame.box_lo[vert]), band / STRIPS_PER_BAND
    n = int(np.ceil((frame.box_hi[vert] - lo) / h))
    r, y = 0.5 * frame.diameter, frame.height
    # a grain's solid: disc area in 2-D, sphere volume in 3-D (as the fix)
    grain_solid = np.pi * r ** 2 if frame.dimension == 2 else 4.0 / 3.0 * np.pi * r ** 3
    solid = np.zeros(n)
    first = np.floor((y - r - lo) / h).astype(int)
    last = np.floor((y + r - lo) / h).astype(int)
    below = np.zeros_like(y)
    for k_offset in range(int((last - first).max()) + 1):
        k = first + k_offset
        active = k <= last
        top = np.minimum(lo + (k + 1) * h, y + r)
        u = (top - y) / r
        cumulative = 0.25 * (2.0 + 3.0 * u - u ** 3)
        share = np.where(active, grain_solid * (cumulative - below), 0.0)
        inside = active & (k >= 0) & (k < n)
        np.add.at(solid, k[inside], share[inside])
        below = np.where(active, cumulative, below)
    packed = solid >= packed_fraction * h * frame.bed_area
    strip = np.clip(np.floor((y - lo) / h).astype(int), 0, n - 1)
    candidates = y[packed[strip]]
    return float(candidates.max()) if candidates.size else None


CONTACT_SLACK = 1.0e-9     # as fix mbs_flow: touching within round-off of the sum of radii


def touching(frame: GrainFrame) -> np.ndarray:
    """Whether each grain overlaps another (periodic streamwise, and spanwise in 3-D): centres
    closer than (r_i + r_j)(1 + CONTACT_SLACK)."""
    r = 0.5 * frame.diameter
    pos = np.stack([frame.x, frame.height] + ([frame.y] if frame.dimension == 3 else []), axis=1)
    reach = 2.0 * r.max() * (1.0 + CONTACT_SLACK)
    # periodic images of the grains within reach of a periodic face, with the index they copy
    periods = [frame.length] + ([frame.width] if frame.dimension == 3 else [])
    axes = [0] + ([2] if frame.dimension == 3 else [])
    points, owner = [pos], [np.arange(len(r))]
    for axis, period in zip(axes, periods):
        lo = float(frame.box_lo[0 if axis == 0 else 1])
        base, base_owner = np.concatenate(points), np.concatenate(owner)
        for shift, near in ((period, base[:, axis] < lo + reach),
                            (-period, base[:, axis] > lo + period - reach)):
            copy = base[near].copy()
            copy[:, axis] += shift
            points.append(copy), owner.append(base_owner[near])
    points, owner = np.concatenate(points), np.concatenate(owner)
    pairs = cKDTree(points).query_pairs(reach, output_type="ndarray")
    i, j = owner[pairs[:, 0]], owner[pairs[:, 1]]
    distance = np.linalg.norm(points[pairs[:, 0]] - points[pairs[:, 1]], axis=1)
    hit = (i != j) & (distance < (r[i] + r[j]) * (1.0 + CONTACT_SLACK))
    out = np.zeros(len(r), dtype=bool)
    out[i[hit]] = True
    out[j[hit]] = True
    return out


def bed_surface(frame: GrainFrame, class_of: np.ndarray, n_classes: int, d_max: float,
                rule: str = "highest", packed_fraction: float = 0.2, roughness: str = "fraction"):
    """(y_top, y_b, k_s, area (2-D) or volume (3-D) fraction per class) of one frame."""
    height = frame.height
    y_top = float(height.max())
    if rule == "packed":
        top = packed_top(frame, d_max, packed_fraction)
        y_top = y_top if top is None else top
    elif rule == "contact":
        resting = touching(frame)
        y_top = float(height[resting].max()) if resting.any() else y_top
    surface = (height >= y_top - d_max) & (height <= y_top)
    d = frame.diameter[surface]
    weight = d ** frame.dimension          # a grain's share of the bed: area in 2-D, volume in 3-D
    solid = np.bincount(class_of[surface], weights=weight, minlength=n_classes)
    k_s = float((weight * d).sum() / weight.sum()) if roughness == "fraction" else float(d.mean())
    return y_top, float(height[surface].mean()), k_s, solid / solid.sum()


class BedSurface(FrameAnalysis):
    """results.time, results.y_top, results.y_b, results.k_s (n_frames,) in m and
    results.composition (n_frames, n_classes)."""

    def __init__(self, run: RunInfo, window=None, source=None):
        super().__init__(source, window)
        self.run_info = run

    def _prepare(self):
        self._rows = []
        self._class_of = None
        self._d_max = max(c.d for c in self.run_info.classes)

    def _single_frame(self, frame: GrainFrame):
        if self._class_of is None:
            self._class_of = assign_classes(frame.diameter, self.run_info.classes)
        y_top, y_b, k_s, comp = bed_surface(frame, self._class_of, len(self.run_info.classes),
                                            self._d_max, *surface_rule(self.run_info),
                                            roughness_rule(self.run_info))
        self._rows.append(np.concatenate([[y_top, y_b, k_s], comp]))

    def _conclude(self):
        rows = np.array(self._rows).reshape(-1, 3 + len(self.run_info.classes))
        r = self.results
        r.time = self.times
        r.y_top, r.y_b, r.k_s = rows[:, 0], rows[:, 1], rows[:, 2]
        r.composition = rows[:, 3:]
