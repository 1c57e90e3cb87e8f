"""Per-class transport rate time series (model.md s7).

2-D: q_Bi(t) = (1/L)   sum_{k in i} A2 d_k^2 u_pk   [m^2/s]  (disc areas; A2 = pi/4)
3-D: q_Bi(t) = (1/(L W)) sum_{k in i} A3 d_k^3 u_pk  [m^2/s]  (sphere volumes; A3 = pi/6)
q*_Bi   = q_Bi / (f0_i sqrt((s-1) g d_i^3)), f0 by area in 2-D and by volume in 3-D

The 2-D rate is a per-unit-width rate of discs that move as spheres: on a monolayer of spheres
one diameter wide it is A2 d^2 / (A3 d^3 / d) = 1.5 times the spheres' volume rate (model.md s7).

Every grain in the dump counts (the frozen bottom is not in it); resting grains contribute their
(near-zero) velocity. L is the periodic box length of each frame.
"""

from __future__ import annotations

import numpy as np

from mbs import physics

from .base import FrameAnalysis
from mbs.io.frame import GrainFrame
from .runinfo import RunInfo, assign_classes


def grain_measure(diameter: np.ndarray, dimension: int) -> np.ndarray:
    """Solid of each grain: disc area A2 d^2 in 2-D, sphere volume A3 d^3 in 3-D."""
    return physics.A2 * diameter ** 2 if dimension == 2 else physics.A3 * diameter ** 3


class ClassTransport(FrameAnalysis):
    """results.time (n_frames,), results.step, results.q (n_frames, n_classes) in m^2/s,
    results.q_star (same shape; NaN columns where f0 = 0), results.n_grains (n_classes,)."""

    def __init__(self, run: RunInfo, window=None, source=None):
        super().__init__(source, window)
        self.run_info = run

    def _prepare(self):
        self._step, self._q = [], []
        self._class_of = None

    def _single_frame(self, frame: GrainFrame):
        if self._class_of is None:
            self._class_of = assign_classes(frame.diameter, self.run_info.classes)
        weight = grain_measure(frame.diameter, frame.dimension) * frame.vx
        q = np.bincount(self._class_of, weights=weight, minlength=len(self.run_info.classes))
        self._q.append(q / frame.bed_area)
        self._step.append(frame.step)

    def _conclude(self):
        n_classes = len(self.run_info.classes)
        r = self.results
        r.time = self.times
        r.step = np.array(self._step, dtype=np.int64)
        r.q = np.array(self._q).reshape(-1, n_classes)
        r.n_grains = (np.bincount(self._class_of, minlength=n_classes)
                      if self._class_of is not None else np.zeros(n_classes, dtype=int))
        scale = np.array([c.f0 * np.sqrt((self.run_info.s - 1.0) * self.run_info.g * c.d ** 3)
                          for c in self.run_info.classes])
        with np.errstate(divide="ignore", invalid="ignore"):
            r.q_star = np.where(scale > 0, r.q / np.where(scale > 0, scale, 1.0), np.nan)
        # the mixture as one sediment of diameter d_m (sum of f0 is 1): q*_m = sum q_Bi / sqrt((s-1) g d_m^3)
        r.q_total = r.q.sum(axis=1)
        r.q_star_total = r.q_total / np.sqrt((self.run_info.s - 1.0) * self.run_info.g * self.run_info.d_m ** 3)
