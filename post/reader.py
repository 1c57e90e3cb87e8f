"""Frame sources over a LAMMPS dump: the plain numpy parser (default, the faster) or
MDAnalysis's LAMMPSDUMP reader, which gives the same frames. Either yields GrainFrame objects one at a time, so memory does not grow with the
number of frames.

MDAnalysis details this module undoes (checked against the raw file in tests/post/test_reader.py):
- positions come as float32 and shifted so that the box's lower corner is the origin: we read
  each frame's BOX BOUNDS ourselves (a 9-line seek) and add lo back, in float64;
- the dump reader applies no unit conversion to positions or velocities (values arrive as
  written, here metres and m/s); its ts.time is step * its own dt in ps, so we ignore it and use
  step * dt from run.json.
"""

from __future__ import annotations

import os
import warnings
from typing import Iterator

import numpy as np

from mbs.io.dump import DumpError, DumpLayout, iter_numpy_frames, read_frame_header, scan_dump
from mbs.io.frame import GrainFrame

EXTRA_COLUMNS = ("radius", "u_fluid", "v_fluid", "drag_u", "drag_v")
READERS = ("mdanalysis", "numpy")


class DumpSource:
    """A dump, the time step that turns steps into seconds and the run's dimension (2 or 3,
    from run.json: the vertical axis is y in 2-D and z in 3-D)."""

    def __init__(self, path: str | os.PathLike, dt: float, reader: str = "numpy",
                 dimension: int = 2):
        if reader not in READERS:
            raise ValueError(f"reader must be one of {READERS}, got {reader!r}")
        if dimension not in (2, 3):
            raise ValueError(f"dimension must be 2 or 3, got {dimension!r}")
        self.layout: DumpLayout = scan_dump(path)
        self.dimension = dimension
        if dimension == 3:
            missing = [c for c in ("z", "vz") if c not in self.layout.columns]
            if missing:
                raise DumpError(f"{self.layout.path}: a 3-D run's dump needs the columns "
                                f"{missing}; it has {list(self.layout.columns)}")
        self.dt = float(dt)
        self.reader = reader
        self._universe = None

    @property
    def n_frames(self) -> int:
        return self.layout.n_frames

    @property
    def truncated(self) -> bool:
        return self.layout.truncated

    def _open_universe(self):
        if self._universe is None:
            import MDAnalysis as mda
            extra = [c for c in EXTRA_COLUMNS if c in self.layout.columns]
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")     # MDAnalysis warns about guessed masses etc.
                self._universe = mda.Universe(str(self.layout.path), format="LAMMPSDUMP",
                                              additional_columns=extra,
                                              dt=self.dt * 1e12)  # MDAnalysis time is in ps
            # n_frames of MDAnalysis counts a truncated last frame too; we stop before it
            self._offsets = self._universe.trajectory._offsets \
                if hasattr(self._universe.trajectory, "_offsets") else None
        return self._universe

    def frames(self, start: int = 0, stop: int | None = None,
               step: int = 1) -> Iterator[tuple[int, GrainFrame]]:
        """Yield (frame index, GrainFrame) over complete frames start:stop:step."""
        stop = self.n_frames if stop is None else min(stop, self.n_frames)
        source = self._mda_frames if self.reader == "mdanalysis" else \
            lambda a, b, c: iter_numpy_frames(self.layout, a, b, c, self.dimension)
        for index, frame in source(start, stop, step):
            frame.time = frame.step * self.dt
            yield index, frame

    def _mda_frames(self, start: int, stop: int, step: int) -> Iterator[tuple[int, GrainFrame]]:
        u = self._open_universe()
        traj = u.trajectory
        _ = traj.n_frames                     # builds the byte offsets of the frames
        offsets = traj._offsets
        ids = u.atoms.ids.astype(np.int64)
        order = np.argsort(ids, kind="stable")  # the reader sorts atoms by id; topology may not
        ids, types = ids[order], u.atoms.types.astype(np.int64)[order]
        try:
            for ts in traj[start:stop:step]:
                step_number, lo, hi = read_frame_header(self.layout, offsets[ts.frame])
                pos = ts.positions.astype(np.float64)
                vel = ts.velocities.astype(np.float64)
                data = ts.data
                zeros = np.zeros(len(ids))
                yield ts.frame, GrainFrame(
                    step=step_number, box_lo=lo, box_hi=hi, ids=ids, types=types,
                    diameter=2.0 * np.asarray(data["radius"], dtype=np.float64),
                    x=pos[:, 0] + lo[0], y=pos[:, 1] + lo[1], vx=vel[:, 0], vy=vel[:, 1],
                    u_fluid=np.asarray(data.get("u_fluid", zeros), dtype=np.float64),
                    v_fluid=np.asarray(data.get("v_fluid", zeros), dtype=np.float64),
                    drag_u=np.asarray(data.get("drag_u", zeros), dtype=np.float64),
                    drag_v=np.asarray(data.get("drag_v", zeros), dtype=np.float64),
                    dimension=self.dimension, z=pos[:, 2] + lo[2], vz=vel[:, 2])
        except ValueError as exc:
            if "Number of atoms" in str(exc):
                raise DumpError(f"{self.layout.path}: the atom count changes between frames; "
                                "a dump must keep a constant atom count") from None
            raise

    def frame(self, index: int) -> GrainFrame:
        """One frame by index (negative counts from the end)."""
        if index < 0:
            index += self.n_frames
        if not 0 <= index < self.n_frames:
            raise IndexError(f"frame {index} out of range (0..{self.n_frames - 1})")
        for _, frame in self.frames(index, index + 1):
            return frame
        raise DumpError(f"{self.layout.path}: frame {index} unreadable")
