"""The random placement of a bed's grains: seeded, non-overlapping, largest first, in the
loose column of each class (box.py); the same seed gives the same positions."""

from __future__ import annotations

import logging
import time

import numpy as np

from mbs.errors import Failed
from mbs.io.records import Settings

from .. import config as cfg

PLACEMENT_ATTEMPTS = 20000  # random tries per grain before giving up
GRAINS_PER_BLOCK = 128      # grains placed from one block of tries
PROGRESS_SECONDS = 10.0     # a long placement logs its progress this often

log = logging.getLogger(__name__)


class PlacementFailed(Failed):
    """The grains do not fit in their loose column within the tries (a failure, exit 1)."""


def random_placement(config: dict, geom: dict) -> tuple[np.ndarray, np.ndarray]:
    """(types, positions) of the mobile grains: random, non-overlapping, largest first.

    The positions are those of placing one grain at a time: try uniform random positions
    (rng.uniform for x, (y,) the vertical, in that order) until one overlaps no placed grain,
    then the next grain. The tries are drawn and tested in blocks with numpy: every try of a
    block is tested against the grains placed before the block, the tries that pass are tested
    against each other, and a walk along the block in order then accepts a try when it overlaps
    no try accepted before it, which is the one-at-a-time rule; the draws after the block's
    last accepted try are kept for the next block. Tests go only to the grains in the
    neighbouring cells of a grid of cells r + d_max/2 wide for the grains of radius r (re-binned
    for each class: no placed grain farther away can overlap the try), so a bed of n grains
    takes O(n) time.
    """
    rng = np.random.default_rng(Settings(config).packing.seed)
    dim = geom["dimension"]
    vert = 1 if dim == 2 else 2
    classes = cfg.class_table(config)
    types = np.concatenate([np.full(c["n"], c["type"]) for c in reversed(classes)])
    diameters = {c["type"]: c["d"] for c in classes}
    d_max = max(diameters.values())
    grid = _CellGrid(geom, len(types))
    draws = _Uniforms(rng)
    per_try = 3 if dim == 3 else 2
    scale = [geom["length"], geom["width"]] if dim == 3 else [geom["length"]]
    progress = _Progress(len(types))
    run_ends = np.append(np.flatnonzero(np.diff(types)) + 1, len(types))
    tries_per_grain = 2.0           # running estimate, sizes the next block
    k = 0
    while k < len(types):
        t = types[k]
        r = 0.5 * diameters[t]
        same = int(run_ends[np.searchsorted(run_ends, k, side="right")]) - k   # of this class
        if k == 0 or types[k - 1] != t:
            grid.rebin(r + 0.5 * d_max, k)      # the farthest a placed grain can touch a try
            lo, hi = geom["class_columns"][t - 1]
            # a new class (in layered beds a new, empty column) starts afresh: the last grains
            # of the class before needed many tries, and a block that large would be tested
            # pair by pair
            tries_per_grain = 2.0
        wanted = min(same, GRAINS_PER_BLOCK)
        n_tries = int(min(PLACEMENT_ATTEMPTS, 8 + 1.5 * wanted * tries_per_grain))
        while True:
            u = draws.peek(n_tries * per_try).reshape(n_tries, per_try)
            p = np.zeros((n_tries, 3))
            p[:, :per_try - 1] = u[:, :-1] * scale          # rng.uniform(0, L): 0 + L u
            p[:, vert] = (lo + r) + ((hi - r) - (lo + r)) * u[:, -1]
            accepted, used = _accept_in_order(p, r, grid, wanted)
            if accepted or n_tries >= PLACEMENT_ATTEMPTS:
                break
            n_tries = min(PLACEMENT_ATTEMPTS, 2 * n_tries)
        if len(accepted) < wanted and n_tries - used >= PLACEMENT_ATTEMPTS:
            raise PlacementFailed(
                f"could not place grain {k + len(accepted) + 1} of {len(types)} (d = {2 * r} m) "
                f"in the loose column after {PLACEMENT_ATTEMPTS} tries: lower "
                "packing.loose_fraction")
        draws.consume(used * per_try)
        grid.add(np.arange(k, k + len(accepted)), p[accepted], r)
        k += len(accepted)
        tries_per_grain = 0.5 * tries_per_grain + 0.5 * used / len(accepted)
        progress.tick(k)
    return types, grid.positions


def _accept_in_order(p: np.ndarray, r: float, grid: "_CellGrid",
                     wanted: int) -> tuple[list[int], int]:
    """The tries (rows of p, grains of radius r) that one-at-a-time placement accepts, at most
    `wanted`, and how many tries that takes (one past the last accepted)."""
    passed = np.flatnonzero(grid.clear(p, r))
    # the passing tries against each other: pairs closer than 2r (minimum image)
    delta = p[passed][None, :, :] - p[passed][:, None, :]
    for axis in grid.periodic_axes:
        delta[..., axis] -= grid.period[axis] * np.round(delta[..., axis] / grid.period[axis])
    later, earlier = np.nonzero(np.tril(np.einsum("ijk,ijk->ij", delta, delta) < (2 * r) ** 2, -1))
    conflicts: dict[int, list[int]] = {}
    for a, e in zip(later.tolist(), earlier.tolist()):
        conflicts.setdefault(a, []).append(e)
    taken = [False] * len(passed)
    accepted, used = [], 0
    for a, i in enumerate(passed.tolist()):
        if i - used >= PLACEMENT_ATTEMPTS:     # the grain's tries ran out before this one
            break
        if any(taken[e] for e in conflicts.get(a, ())):
            continue
        taken[a] = True
        accepted.append(i)
        used = i + 1
        if len(accepted) == wanted:
            break
    return accepted, used


class _Uniforms:
    """The generator's uniform doubles in the order one-at-a-time draws take them, drawn in
    chunks; what a block of tries does not use stays for the next."""

    CHUNK = 1 << 14

    def __init__(self, rng: np.random.Generator):
        self.rng, self.buffer, self.at = rng, np.empty(0), 0

    def peek(self, n: int) -> np.ndarray:
        if self.at + n > len(self.buffer):
            rest = self.buffer[self.at:]
            self.buffer = np.concatenate([rest, self.rng.random(max(n - len(rest), self.CHUNK))])
            self.at = 0
        return self.buffer[self.at:self.at + n]

    def consume(self, n: int) -> None:
        self.at += n


class _CellGrid:
    """Placed grains binned in cells at least `cell` wide, periodic along x (and y in 3-D): a
    table of each cell's members (-1 padded) and of each cell's neighbour cells. A grain farther
    than one cell from a try is not tested: the cell must be at least the try's radius plus the
    largest placed radius."""

    TRIES_PER_TEST = 2048       # tries tested together (bounds the temporary arrays)

    def __init__(self, geom: dict, capacity: int):
        dim = geom["dimension"]
        self.vert = 1 if dim == 2 else 2
        self.period = np.array([geom["length"], geom["width"] if dim == 3 else 0.0, 0.0])
        self.periodic_axes = (0, 1) if dim == 3 else (0,)
        self.extent = np.ones(3)
        # every try lies in the loose column
        self.extent[0], self.extent[self.vert] = geom["length"], geom["loose_top"]
        if dim == 3:
            self.extent[1] = geom["width"]
        self.positions = np.zeros((capacity, 3))
        self.radii = np.zeros(capacity)

    def rebin(self, cell: float, n_placed: int) -> None:
        """Cells at least `cell` wide, holding the first n_placed grains."""
        extent = self.extent
        self.n = np.maximum(1, np.floor(extent / cell).astype(int))
        self.n[extent == 1.0] = 1
        self.inv_size = self.n / extent
        self.stride = np.array([self.n[1] * self.n[2], self.n[2], 1])
        n_cells = int(np.prod(self.n))
        # row n_cells is an empty cell standing for the neighbours beyond the bottom and top
        self.near = self._neighbour_table(self.vert, n_cells)
        self.members = np.full((n_cells + 1, 4), -1, dtype=np.int64)
        self.count = np.zeros(n_cells + 1, dtype=np.int64)
        self._bin(np.arange(n_placed), self.positions[:n_placed])

    def _neighbour_table(self, vert: int, n_cells: int) -> np.ndarray:
        nx, ny, nz = (int(v) for v in self.n)
        i, j, k = np.unravel_index(np.arange(n_cells), (nx, ny, nz))
        steps = [(-1, 0, 1) if (axis in self.periodic_axes or axis == vert) else (0,)
                 for axis in range(3)]
        columns = []
        for a in steps[0]:
            for b in steps[1]:
                for c in steps[2]:
                    kk = k + c
                    key = (((i + a) % nx) * ny + (j + b) % ny) * nz + kk
                    columns.append(np.where((kk >= 0) & (kk < nz), key, n_cells))
        return np.column_stack(columns)

    def _cells(self, p: np.ndarray) -> np.ndarray:
        ijk = np.minimum((p * self.inv_size).astype(int), self.n - 1)
        return ijk @ self.stride

    def clear(self, p: np.ndarray, r: float) -> np.ndarray:
        """For each try (rows of p, radius r): overlaps no placed grain (minimum image)."""
        out = np.ones(len(p), dtype=bool)
        for start in range(0, len(p), self.TRIES_PER_TEST):
            q = p[start:start + self.TRIES_PER_TEST]
            near = self.near[self._cells(q)]
            width = int(self.count[near].max())
            if width == 0:
                continue
            members = self.members[near, :width].reshape(len(q), -1)
            tries, slot = np.nonzero(members >= 0)
            grains = members[tries, slot]
            delta = self.positions[grains] - q[tries]
            for axis in self.periodic_axes:
                delta[:, axis] -= self.period[axis] * np.round(delta[:, axis] / self.period[axis])
            contact = self.radii[grains] + r
            hit = np.einsum("ij,ij->i", delta, delta) < contact * contact
            out[start + tries[hit]] = False
        return out

    def add(self, index: np.ndarray, p: np.ndarray, r: float) -> None:
        self.positions[index], self.radii[index] = p, r
        self._bin(index, p)

    def _bin(self, index: np.ndarray, p: np.ndarray) -> None:
        cells = self._cells(p)
        order = np.argsort(cells, kind="stable")
        sorted_cells = cells[order]
        first = np.searchsorted(sorted_cells, sorted_cells, side="left")
        slot = np.empty(len(cells), dtype=np.int64)
        slot[order] = self.count[sorted_cells] + np.arange(len(cells)) - first
        if len(slot) and slot.max() >= self.members.shape[1]:
            grown = np.full((len(self.members), 2 * int(slot.max()) + 1), -1, dtype=np.int64)
            grown[:, :self.members.shape[1]] = self.members
            self.members = grown
        self.members[cells, slot] = index
        np.add.at(self.count, cells, 1)


class _Progress:
    """Log the placement's progress every PROGRESS_SECONDS on long packings."""

    def __init__(self, total: int):
        self.total, self.clock = total, time.monotonic
        self.start = self.last = self.clock()

    def tick(self, done: int) -> None:
        now = self.clock()
        if now - self.last < PROGRESS_SECONDS and done < self.total:
            return
        if now - self.start >= PROGRESS_SECONDS:
            rate = done / max(now - self.start, 1e-9)
            log.info("placed %d of %d grains (%.0f %%), %.0f grains/s, %.0f s to go", done,
                     self.total, 100.0 * done / self.total, rate, (self.total - done) / rate)
        self.last = now
