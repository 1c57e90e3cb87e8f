"""Per-class vertical profiles of streamwise grain velocity and of concentration (model.md s7).

Heights z = (h - y_b0) / d_m, h the vertical centre coordinate (y in 2-D, z in 3-D) and y_b0 the
initial mean bed level. Bins of PROFILE_BIN_WIDTH_DM with edges on multiples of the width (so
z = 0 is an edge). Each grain is split between the bins it overlaps by its exact solid in each
horizontal slab (disc area in 2-D, sphere volume in 3-D), so a large grain counts in every bin
it crosses:
  concentration c_i(z)  = time mean of (solid of class-i grains in the bin)
                          / (L * bin height)  in 2-D,  / (L * W * bin height)  in 3-D
  velocity      u_i(z)  = sum over frames and class-i grains of (solid in bin * u_p)
                          / sum of (solid in bin)    (solid-weighted mean, m/s)
Accumulators have a fixed size: memory does not grow with the number of frames.
"""

from __future__ import annotations

import math

import numpy as np

from . import defaults
from .base import FrameAnalysis
from mbs.io.frame import GrainFrame
from .runinfo import RunInfo, assign_classes


def disc_area_below(h: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Area of a disc of radius r below the line at height h above its centre."""
    t = np.clip(h / r, -1.0, 1.0)
    return r ** 2 * (t * np.sqrt(1.0 - t ** 2) + np.arcsin(t) + 0.5 * np.pi)


def sphere_volume_below(h: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Volume of a sphere of radius r below the plane at height h above its centre."""
    t = np.clip(h / r, -1.0, 1.0)
    return np.pi * r ** 3 * (2.0 + 3.0 * t - t ** 3) / 3.0


def solid_below(h: np.ndarray, r: np.ndarray, dimension: int) -> np.ndarray:
    """A grain's solid below height h above its centre: disc area (2-D) or sphere volume (3-D)."""
    return disc_area_below(h, r) if dimension == 2 else sphere_volume_below(h, r)


def bin_edges(frame: GrainFrame, y_b0: float, d_m: float, width: float, z_top: float,
              z_bottom: float | None = None) -> np.ndarray:
    """Bin edges in units of d_m above y_b0, on multiples of `width` (z = 0 is an edge), from
    z_bottom (default: the lowest grain bottom of `frame`) up to z_top."""
    if z_bottom is None:
        z_bottom = (float(np.min(frame.height - 0.5 * frame.diameter)) - y_b0) / d_m
    lo = math.floor(z_bottom / width - 1e-9) * width
    hi = math.ceil(z_top / width - 1e-9) * width
    return np.arange(round((hi - lo) / width) + 1) * width + lo


def bin_overlap(frame: GrainFrame, edges_height: np.ndarray) -> np.ndarray:
    """(grains, bins) solid of each grain between consecutive edges (heights in m): disc area
    in 2-D, sphere volume in 3-D, so each grain's solid is split over the bins it spans."""
    # a difference of the solid below the edges; only grains near a bin contribute, but the
    # dense form is small (grains x bins)
    r = 0.5 * frame.diameter
    below = solid_below(edges_height[None, :] - frame.height[:, None], r[:, None],
                        frame.dimension)
    return np.diff(below, axis=1)


class ClassProfiles(FrameAnalysis):
    """results.z_edges, results.z (bin centres, units of d_m), results.velocity (n_classes,
    n_bins) in m/s (NaN where a bin held no class-i area), results.concentration (n_classes,
    n_bins), results.area_weight (n_classes, n_bins) total area-frames behind each velocity,
    results.velocity_all (n_bins) the all-class area-weighted mean, results.fluid_all (n_bins) the
    all-class area-weighted mean fluid velocity u_fluid at the grains (m/s; in `fluid loglaw`
    zero where the grains lie below the log law's zero level, in `fluid rans` the solved profile
    averaged over each grain, which flows into the bed)."""

    def __init__(self, run: RunInfo, y_b0: float, window=None, z_bottom: float | None = None,
                 z_top: float = defaults.PROFILE_TOP_DM,
                 bin_width: float = defaults.PROFILE_BIN_WIDTH_DM, source=None):
        super().__init__(source, window)
        self.run_info, self.y_b0 = run, float(y_b0)
        self.z_bottom, self.z_top, self.bin_width = z_bottom, z_top, bin_width

    def _prepare(self):
        self._class_of = None
        self._edges = None
        self._frames = 0

    def _setup(self, frame: GrainFrame):
        self._class_of = assign_classes(frame.diameter, self.run_info.classes)
        self._edges = bin_edges(frame, self.y_b0, self.run_info.d_m, self.bin_width, self.z_top,
                                self.z_bottom)
        n_classes, n_bins = len(self.run_info.classes), len(self._edges) - 1
        self._area = np.zeros((n_classes, n_bins))
        self._area_u = np.zeros((n_classes, n_bins))
        self._area_per_length = np.zeros((n_classes, n_bins))
        self._area_fluid = np.zeros(n_bins)

    def _single_frame(self, frame: GrainFrame):
        if self._edges is None:
            self._setup(frame)
        overlap = bin_overlap(frame, self.y_b0 + self._edges * self.run_info.d_m)
        n_classes = len(self.run_info.classes)
        self._area_fluid += frame.u_fluid @ overlap
        for i in range(n_classes):
            mine = self._class_of == i
            if not mine.any():
                continue
            a = overlap[mine]
            self._area[i] += a.sum(axis=0)
            self._area_u[i] += frame.vx[mine] @ a
            self._area_per_length[i] += a.sum(axis=0) / frame.bed_area
        self._frames += 1

    def _conclude(self):
        r = self.results
        r.n_frames = self._frames
        if self._edges is None:
            r.z_edges = r.z = np.zeros(0)
            r.velocity = r.concentration = r.area_weight = np.zeros((len(self.run_info.classes), 0))
            r.velocity_all = r.fluid_all = np.zeros(0)
            return
        dz = self.bin_width * self.run_info.d_m
        r.z_edges = self._edges
        r.z = 0.5 * (self._edges[1:] + self._edges[:-1])
        with np.errstate(invalid="ignore", divide="ignore"):
            r.velocity = np.where(self._area > 0, self._area_u / self._area, np.nan)
            total = self._area.sum(axis=0)
            r.velocity_all = np.where(total > 0, self._area_u.sum(axis=0) / total, np.nan)
            r.fluid_all = np.where(total > 0, self._area_fluid / total, np.nan)
        r.concentration = self._area_per_length / (dz * self._frames)
        r.area_weight = self._area
