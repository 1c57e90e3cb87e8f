"""LAMMPS text dumps: the plain numpy reader, the layout scan both readers share, and the two
rewrites a run directory needs (cut back for a resume, column names of another engine).

This parser is the analyses' default reader (mbs.post.reader); MDAnalysis's, selectable there, is
checked against it. Both give the same GrainFrame.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import numpy as np

from .files import replaced, write_atomic
from .frame import GrainFrame

HEADER_LINES = 9            # TIMESTEP, step, NUMBER OF ATOMS, n, BOX BOUNDS, 3 bounds, ATOMS
REQUIRED_COLUMNS = ("id", "type", "radius", "x", "y", "vx", "vy")


# size of the decks' dump (id type radius x y z vx vy vz and the fix's four columns, LAMMPS's
# %g): an atom row averages 100 bytes in the quick bed's 2-D run under the solved flow with its
# lift (every fluid column nonzero; z and vz are 0), rounded up; a 3-D row holds two more numbers
# of about 11 characters. The nine header lines: 283.
ROW_BYTES = {2: 101, 3: 123}
FRAME_HEADER_BYTES = 300


def estimated_size(n_atoms: int, n_frames: int, dimension: int = 2) -> int:
    """Bytes of a text dump of n_frames frames of n_atoms grains."""
    return n_frames * (FRAME_HEADER_BYTES + n_atoms * ROW_BYTES[dimension])


class DumpError(ValueError):
    """The dump is missing, empty, malformed or changes its atom count."""


@dataclass(frozen=True)
class DumpLayout:
    """What a scan of the file says before any frame is parsed."""
    path: Path
    n_atoms: int
    columns: tuple[str, ...]
    n_frames: int               # complete frames
    truncated: bool             # the file ends inside a frame (that frame is not used)

    @property
    def lines_per_frame(self) -> int:
        return self.n_atoms + HEADER_LINES


def _count_lines(path: Path) -> tuple[int, bool]:
    """Number of newline characters and whether the file ends with one."""
    count, last = 0, b"\n"
    with open(path, "rb") as f:
        while chunk := f.read(1 << 22):
            count += chunk.count(b"\n")
            last = chunk[-1:]
    return count, last == b"\n"


def scan_dump(path: str | os.PathLike) -> DumpLayout:
    """Check the header of the first frame and count complete frames; raise DumpError if unusable."""
    path = Path(path)
    if not path.is_file():
        raise DumpError(f"dump file not found: {path}")
    with open(path, "rb") as f:
        head = [f.readline() for _ in range(HEADER_LINES)]
    if not head[0].startswith(b"ITEM: TIMESTEP"):
        raise DumpError(f"{path}: not a LAMMPS text dump (first line {head[0][:40]!r})")
    try:
        n_atoms = int(head[3])
    except ValueError:
        raise DumpError(f"{path}: truncated or malformed header of the first frame") from None
    if not head[8].startswith(b"ITEM: ATOMS"):
        raise DumpError(f"{path}: truncated or malformed header of the first frame")
    columns = tuple(head[8].decode().split()[2:])
    missing = [c for c in REQUIRED_COLUMNS if c not in columns]
    if missing:
        raise DumpError(f"{path}: dump lacks the columns {missing}; it has {list(columns)}")
    n_lines, ends_with_newline = _count_lines(path)
    per_frame = n_atoms + HEADER_LINES
    n_frames = n_lines // per_frame
    truncated = (n_lines % per_frame != 0) or not ends_with_newline
    if n_frames == 0:
        raise DumpError(f"{path}: no complete frame (file ends inside the first frame)")
    return DumpLayout(path, n_atoms, columns, n_frames, truncated)


def parse_box(lines: list[bytes]) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) of an orthogonal box from the three BOX BOUNDS lines."""
    bounds = np.array([line.split()[:2] for line in lines], dtype=float)
    return bounds[:, 0], bounds[:, 1]


def _frame_from_table(step: int, lo: np.ndarray, hi: np.ndarray, columns: tuple[str, ...],
                      table: np.ndarray, dimension: int = 2) -> GrainFrame:
    col = {name: table[:, i] for i, name in enumerate(columns)}
    ids = col["id"].astype(np.int64)
    if np.any(np.diff(ids) < 0):          # the contract says sorted; sort anyway if not
        order = np.argsort(ids, kind="stable")
        col = {k: v[order] for k, v in col.items()}
        ids = ids[order]
    zeros = np.zeros_like(col["x"])
    return GrainFrame(step=step, box_lo=lo, box_hi=hi, ids=ids,
                      types=col["type"].astype(np.int64), diameter=2.0 * col["radius"],
                      x=col["x"], y=col["y"], vx=col["vx"], vy=col["vy"],
                      u_fluid=col.get("u_fluid", zeros), v_fluid=col.get("v_fluid", zeros),
                      drag_u=col.get("drag_u", zeros), drag_v=col.get("drag_v", zeros),
                      dimension=dimension, z=col.get("z", zeros), vz=col.get("vz", zeros))


def iter_numpy_frames(layout: DumpLayout, start: int = 0, stop: int | None = None,
                      step: int = 1, dimension: int = 2) -> Iterator[tuple[int, GrainFrame]]:
    """Yield (frame index, GrainFrame) for the selected complete frames, one frame in memory;
    dimension (the run's, from run.json) says which axis is vertical."""
    stop = layout.n_frames if stop is None else min(stop, layout.n_frames)
    n, ncol = layout.n_atoms, len(layout.columns)
    with open(layout.path, "rb") as f:
        for index in range(stop):
            line = index * layout.lines_per_frame + 1           # of the frame's first line
            where = f"{layout.path}: frame {index} (line {line})"
            head = [f.readline() for _ in range(HEADER_LINES)]
            if not head[0].startswith(b"ITEM: TIMESTEP"):
                raise DumpError(f"{where} does not start with ITEM: TIMESTEP (a line missing or "
                                "added before it?)")
            try:
                count, timestep = int(head[3]), int(head[1])
                lo, hi = parse_box(head[5:8])
            except (ValueError, IndexError):
                raise DumpError(f"{where}: malformed frame header") from None
            _check_step(timestep, where)
            if count != n:
                raise DumpError(f"{layout.path}: atom count changes from {n} to {count} "
                                f"at frame {index} (line {line + 3}); a dump must keep a "
                                "constant atom count")
            wanted = index >= start and (index - start) % step == 0
            if not wanted:
                for _ in range(n):
                    f.readline()
                continue
            rows = [f.readline() for _ in range(n)]
            try:
                values = np.array(b"".join(rows).split(), dtype=float)
            except ValueError:
                bad = next(k for k, row in enumerate(rows) if not _numeric(row))
                if rows[bad].startswith(b"ITEM:"):
                    raise DumpError(f"{where} has {bad} atom rows, not {n}: line "
                                    f"{line + HEADER_LINES + bad} starts the next frame (an "
                                    "atom line missing?)") from None
                raise DumpError(f"{layout.path}: line {line + HEADER_LINES + bad}: not a row of "
                                f"numbers: {rows[bad][:60]!r}") from None
            if values.size != n * ncol:
                raise DumpError(f"{where} has a malformed atom table ({values.size} numbers "
                                f"for {n} atoms x {ncol} columns)")
            yield index, _frame_from_table(timestep, lo, hi, layout.columns,
                                           values.reshape(n, ncol), dimension)


# LAMMPS counts steps in a signed 64-bit integer (bigint): a TIMESTEP beyond it was not written
STEP_MAX = 2 ** 63 - 1


def _check_step(step: int, where: str) -> None:
    if not 0 <= step <= STEP_MAX:
        raise DumpError(f"{where}: TIMESTEP {str(step)[:24]} is outside the steps LAMMPS "
                        f"counts (0 to {STEP_MAX}, a 64-bit integer)")


def _numeric(row: bytes) -> bool:
    try:
        np.array(row.split(), dtype=float)
    except ValueError:
        return False
    return True


def read_frame_header(layout: DumpLayout, offset: int) -> tuple[int, np.ndarray, np.ndarray]:
    """(step, box lo, box hi) of the frame starting at byte offset."""
    with open(layout.path, "rb") as f:
        f.seek(offset)
        head = [f.readline() for _ in range(HEADER_LINES)]
    lo, hi = parse_box(head[5:8])
    step = int(head[1])
    _check_step(step, f"{layout.path}: the frame at byte {offset}")
    return step, lo, hi


def read_columns(path: str | os.PathLike) -> dict[int, dict[str, np.ndarray]]:
    """Every complete frame of a dump with all its columns, as written: {step: {column: array}}
    (rows in file order). For small dumps (the fix's tests, deck checks); the analyses use the
    frame readers above."""
    frames: dict[int, dict[str, np.ndarray]] = {}
    lines = Path(path).read_text().splitlines()
    i = 0
    while i + HEADER_LINES <= len(lines) and lines[i].startswith("ITEM: TIMESTEP"):
        step, natoms = int(lines[i + 1]), int(lines[i + 3])
        columns = lines[i + 8].split()[2:]
        body = lines[i + HEADER_LINES:i + HEADER_LINES + natoms]
        if len(body) < natoms:          # a frame cut off by a kill
            break
        rows = np.array([line.split() for line in body], dtype=float).reshape(natoms, len(columns))
        frames[step] = {name: rows[:, k] for k, name in enumerate(columns)}
        i += HEADER_LINES + natoms
    return frames


def truncate_dump(path: Path, before_step: int) -> int | None:
    """Keep the dump frames with timestep <= before_step (the resumed run writes the later ones;
    the frame of the restart step itself stays the killed run's, written at the end of its
    segment, as in an uninterrupted run); return the timestep of the last frame kept (None: no
    frame). A run killed at the end of its spin-up has no frame of the restart step yet: the
    resumed run must write that one."""
    if not path.exists():
        return None
    kept, last = [], None
    with open(path) as handle:
        lines = handle.readlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
            if step > before_step:
                break
            natoms = int(lines[i + 3])
            frame_end = i + 9 + natoms
            if frame_end > len(lines):      # a frame cut off by the kill
                break
            kept.extend(lines[i:frame_end])
            last = step
            i = frame_end
        else:
            i += 1
    write_atomic(path, "".join(kept))
    return last


# the fix's per-atom outputs under the names the LAMMPS decks give them (dump_modify colname);
# engines that cannot name dump columns get them renamed after the run
FLOW_DUMP_COLUMNS = {"f_flow[1]": "u_fluid", "f_flow[2]": "v_fluid", "f_flow[3]": "drag_u",
                     "f_flow[4]": "drag_v"}


def rename_columns(path: Path, names: dict[str, str]) -> bool:
    """Rename columns of the dump's ITEM: ATOMS lines by `names` (atomically; True if anything
    changed)."""
    path = Path(path)
    if not path.exists():
        return False
    heads = [name.encode() for name in names]
    with open(path, "rb") as handle:
        if not any(line.startswith(b"ITEM: ATOMS") and any(h in line for h in heads)
                   for line in handle):
            return False
    with replaced(path) as tmp, open(path) as src, open(tmp, "w") as dst:
        for line in src:
            if line.startswith("ITEM: ATOMS"):
                words = line.split()
                line = " ".join(names.get(w, w) for w in words) + "\n"
            dst.write(line)
    return True
