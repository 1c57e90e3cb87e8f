"""Bed surface per frame, by the flow model's own definition (model.md s5): y_top is the
highest grain centre, the surface grains are those whose centres lie within one largest-class
diameter below y_top, y_b is their mean centre height and k_s their mean diameter. The surface
composition (armouring) is the area fraction of each class among the surface grains."""

from __future__ import annotations

import numpy as np

from .base import FrameAnalysis
from .frame import GrainFrame
from .runinfo import RunInfo, assign_classes


def bed_surface(frame: GrainFrame, class_of: np.ndarray, n_classes: int, d_max: float):
    """(y_top, y_b, k_s, area fraction per class) of one frame."""
    y_top = float(frame.y.max())
    surface = frame.y >= y_top - d_max
    d = frame.diameter[surface]
    area = np.bincount(class_of[surface], weights=d ** 2, minlength=n_classes)
    return y_top, float(frame.y[surface].mean()), float(d.mean()), area / area.sum()


class BedSurface(FrameAnalysis):
    """results.time, results.y_top, results.y_b, results.k_s (n_frames,) in m and
    results.composition (n_frames, n_classes)."""

    def __init__(self, run: RunInfo, window=None):
        super().__init__(window)
        self.run = run

    def _prepare(self):
        self._rows, self._time = [], []
        self._class_of = None
        self._d_max = max(c.d for c in self.run.classes)

    def _single_frame(self, frame: GrainFrame):
        if self._class_of is None:
            self._class_of = assign_classes(frame.diameter, self.run.classes)
        y_top, y_b, k_s, comp = bed_surface(frame, self._class_of, len(self.run.classes),
                                            self._d_max)
        self._time.append(frame.time)
        self._rows.append(np.concatenate([[y_top, y_b, k_s], comp]))

    def _conclude(self):
        rows = np.array(self._rows).reshape(-1, 3 + len(self.run.classes))
        r = self.results
        r.time = np.array(self._time)
        r.y_top, r.y_b, r.k_s = rows[:, 0], rows[:, 1], rows[:, 2]
        r.composition = rows[:, 3:]
