"""One dump frame as the analyses see it: float64 arrays in SI units, positions in the
simulation's own coordinates (box origin included), sorted by atom id."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class GrainFrame:
    step: int
    box_lo: np.ndarray          # (3,) m
    box_hi: np.ndarray          # (3,) m
    ids: np.ndarray
    types: np.ndarray
    diameter: np.ndarray        # m, 2 * radius
    x: np.ndarray               # m, streamwise
    y: np.ndarray               # m, vertical
    vx: np.ndarray              # m/s
    vy: np.ndarray
    u_fluid: np.ndarray         # m/s, fluid velocity at the grain (fluctuation included)
    v_fluid: np.ndarray
    drag_u: np.ndarray          # N
    drag_v: np.ndarray
    time: float = 0.0           # s, step * dt (set by the source)

    @property
    def length(self) -> float:
        """Streamwise (periodic) box length L."""
        return float(self.box_hi[0] - self.box_lo[0])
