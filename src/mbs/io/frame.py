"""One dump frame as the analyses see it: float64 arrays in SI units, positions in the
simulation's own coordinates (box origin included), sorted by atom id.

The vertical axis is the run's: y in 2-D (discs in the x-y plane), z in 3-D (y spanwise). The
reader sets `dimension` from run.json; the analyses use `height`, `v_height` and `bed_area`, so
one code path serves both."""

from __future__ import annotations

from dataclasses import dataclass, field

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
    y: np.ndarray               # m, vertical in 2-D, spanwise in 3-D
    vx: np.ndarray              # m/s
    vy: np.ndarray
    u_fluid: np.ndarray         # m/s, fluid velocity at the grain (fluctuation included)
    v_fluid: np.ndarray         # m/s, vertical fluid velocity
    drag_u: np.ndarray          # N
    drag_v: np.ndarray          # N, vertical
    time: float = 0.0           # s, step * dt (set by the source)
    dimension: int = 2          # of the run (run.json domain.dimension)
    z: np.ndarray = field(default_factory=lambda: np.zeros(0))    # m, vertical in 3-D
    vz: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def vertical(self) -> int:
        """Index of the vertical axis: 1 (y) in 2-D, 2 (z) in 3-D."""
        return 1 if self.dimension == 2 else 2

    @property
    def height(self) -> np.ndarray:
        """Vertical centre coordinate of each grain, m."""
        return self.y if self.dimension == 2 else self.z

    @property
    def v_height(self) -> np.ndarray:
        """Vertical velocity of each grain, m/s."""
        return self.vy if self.dimension == 2 else self.vz

    @property
    def length(self) -> float:
        """Streamwise (periodic) box length L."""
        return float(self.box_hi[0] - self.box_lo[0])

    @property
    def width(self) -> float:
        """Spanwise (periodic) box width W in 3-D; 1 in 2-D (quantities per unit width)."""
        return float(self.box_hi[1] - self.box_lo[1]) if self.dimension == 3 else 1.0

    @property
    def bed_area(self) -> float:
        """Plan area of the bed: L in 2-D, L W in 3-D."""
        return self.length * self.width
