"""How exposed each grain of a size class is, frame by frame: where it sits against the bed at
rest around it and the grains upstream of it, what water it sees and what force that gives
against its weight, how many grains it touches and how far it travels.

The bed at rest is the set of grains slower than `rest_speed` u* (the run's u*): a grain in
flight or rolling moves at a good fraction of u*, one resting in its pocket far slower. Per
frame and per grain i of the class:

- `top_above_rest`: its top above the highest top of the resting grains (of other classes)
  whose centres lie within one of its diameters streamwise (periodic), the local surface of the
  bed at rest around it;
- `protrusion`: its top above the highest top of the grains whose centres lie within one of its
  diameters upstream (the grains that shelter it), any speed;
- `u_fluid` / u*: the fluid velocity the fix reports for it (the drag rule's velocity);
- `drag_ratio`: streamwise fluid force over its submerged weight W' = (s - 1) rho g A3 d^3;
- `contacts`: the grains it overlaps (any class; the frozen bottom is not in the dump);
- `speed` / u*.

`results` holds, per frame, the class's grains' values (arrays n_frames x n_grains of the class,
ordered by atom id) and its displacement over the frames seen (the streamwise distance travelled,
unwrapped across the periodic boundary)."""

from __future__ import annotations

import numpy as np

from mbs import physics

from .base import FrameAnalysis
from mbs.io.frame import GrainFrame
from .runinfo import RunInfo, assign_classes

REST_SPEED = 0.1        # in u*: a grain slower than this rests in the bed (a rolling grain moves
                        # at about u*, the grains inside a bed at rest at 0.01-0.05 u*)


def local_rest_top(frame: GrainFrame, i: int, resting: np.ndarray) -> float:
    """The highest top of the resting grains within one diameter of grain i streamwise."""
    length = frame.length
    dx = (frame.x - frame.x[i] + 0.5 * length) % length - 0.5 * length
    near = resting & (np.abs(dx) <= frame.diameter[i])
    near[i] = False
    if not near.any():
        return float("nan")
    return float((frame.height[near] + 0.5 * frame.diameter[near]).max())


def upstream_top(frame: GrainFrame, i: int) -> float:
    """The highest top of the grains whose centres lie within one diameter upstream of i."""
    length = frame.length
    behind = (frame.x[i] - frame.x) % length
    up = (behind > 0.0) & (behind <= frame.diameter[i])
    up[i] = False
    if not up.any():
        return float("nan")
    return float((frame.height[up] + 0.5 * frame.diameter[up]).max())


def overlaps(frame: GrainFrame) -> np.ndarray:
    """Contacts per grain: the grains it overlaps (periodic streamwise; and spanwise in 3-D)."""
    pos = np.stack([frame.x, frame.y] + ([frame.z] if frame.dimension == 3 else []), axis=1)
    delta = pos[:, None, :] - pos[None, :, :]
    delta[..., 0] -= frame.length * np.round(delta[..., 0] / frame.length)
    if frame.dimension == 3:
        delta[..., 1] -= frame.width * np.round(delta[..., 1] / frame.width)
    distance = np.sqrt((delta ** 2).sum(axis=2))
    reach = 0.5 * (frame.diameter[:, None] + frame.diameter[None, :])
    touching = distance < reach
    np.fill_diagonal(touching, False)
    return touching.sum(axis=1)


class ClassExposure(FrameAnalysis):
    """results.time (n_frames,); results.top_above_rest, .protrusion, .u_fluid, .drag_ratio,
    .contacts, .speed (n_frames, n_grains of the class; u_fluid and speed in u*, lengths in m);
    results.travel (n_grains,): streamwise distance each grain travelled, m; results.ids."""

    def __init__(self, run: RunInfo, class_index: int, window=None, source=None,
                 rest_speed: float = REST_SPEED):
        super().__init__(source, window)
        if run.ustar is None or not run.ustar > 0.0:
            raise ValueError(f"{run.run_dir}: the run's u* is not recorded or not positive")
        self.run_info = run
        self.class_index = class_index
        self.rest_speed = rest_speed

    def _prepare(self):
        self._rows = {k: [] for k in ("top_above_rest", "protrusion", "u_fluid", "drag_ratio",
                                      "contacts", "speed")}
        self._class_of = None
        self._x_prev = None
        self._travel = None

    def _single_frame(self, frame: GrainFrame):
        run = self.run_info
        if self._class_of is None:
            self._class_of = assign_classes(frame.diameter, run.classes)
            self._members = np.flatnonzero(self._class_of == self.class_index - 1)
            self.results.ids = frame.ids[self._members]
        ustar = run.ustar
        speed = np.sqrt(frame.vx ** 2 + frame.v_height ** 2
                        + (frame.vy ** 2 if frame.dimension == 3 else 0.0)) / ustar
        resting = (speed < self.rest_speed) & (self._class_of != self.class_index - 1)
        weight = ((run.s - 1.0) * physics.RHO_WATER * run.g * physics.A3
                  * frame.diameter ** 3)
        contacts = overlaps(frame)
        row = {k: [] for k in self._rows}
        for i in self._members:
            top = frame.height[i] + 0.5 * frame.diameter[i]
            row["top_above_rest"].append(top - local_rest_top(frame, i, resting))
            row["protrusion"].append(top - upstream_top(frame, i))
            row["u_fluid"].append(frame.u_fluid[i] / ustar)
            row["drag_ratio"].append(frame.drag_u[i] / weight[i])
            row["contacts"].append(contacts[i])
            row["speed"].append(speed[i])
        for key, values in row.items():
            self._rows[key].append(values)
        x = frame.x[self._members]
        if self._x_prev is None:
            self._travel = np.zeros(len(x))
        else:
            step = (x - self._x_prev + 0.5 * frame.length) % frame.length - 0.5 * frame.length
            self._travel += step
        self._x_prev = x

    def _conclude(self):
        r = self.results
        r.time = self.times
        n = len(self._members) if self._class_of is not None else 0
        for key, rows in self._rows.items():
            r[key] = np.array(rows, dtype=float).reshape(-1, n)
        r.travel = self._travel if self._travel is not None else np.zeros(0)
