"""Packing a bed: seeded random placement above a frozen rough bottom, settling in still water
(LAMMPS, the rendered pack deck), the packed bed saved as bed.data with a picture bed.png.

Geometry (2-D; 3-D adds a periodic spanwise y and uses z as the vertical):
  - the box runs from 0 to `length` streamwise (periodic) and from 0 to `top` vertically;
  - the bottom is a row of touching frozen grains (type n+1) of diameter close to
    domain.bottom_d, resting on the box floor; the gaps between them make the bed rough;
  - the mobile grains are dropped at random, non-overlapping positions in a loose column of
    solid fraction packing.loose_fraction above the bottom, largest first; the same seed
    gives the same positions, and on one rank the same settled bed;
  - packing.layout = layered gives each class a loose column of its own, of the same solid
    fraction, stacked by size with the largest at the bottom: settled, a layer of fines lies on
    a bed of coarse grains (their pores are too narrow for fines of less than 6.5 times smaller
    to fall through under gravity alone).
"""

from __future__ import annotations

import logging
import math
import os
import re
import time
from pathlib import Path

import numpy as np

from mbs import engines, physics
from mbs.geometry import plane_section
from mbs.engines import EngineError, RunResult
from mbs.io.datafile import read_data_atoms
from mbs.io.records import BedClass, PackRecord, ResolvedBed, read_record, write_record
from mbs.io.rundir import PackDir, Status

from . import config as cfg
from . import render, sorting, stability

TOP_CLEARANCE = 20          # box top this many largest diameters above the loose column
PLACEMENT_ATTEMPTS = 20000  # random tries per grain before giving up
GRAINS_PER_BLOCK = 128      # grains placed from one block of tries
PROGRESS_SECONDS = 10.0     # a long placement logs its progress this often

# What a bed costs, per grain, measured on the development machine (bench/PERFORMANCE.md,
# bench/placement.py): LAMMPS's peak resident memory on a 3-D bed (2.06 KiB, the larger of 2-D
# and 3-D) plus the placement's (1.7 KiB: arrays, cell lists and their neighbour tables; 612 MB
# at 367 000 grains of the 10^6-grain bed, before the placement worked in blocks; 0.6 KiB traced
# at 10^5 grains since); random placement time (0.06-0.08 ms a grain for 10^5 grains of
# d_max/d_min = 3 and for the 3-D Table-1 bed's 12.8, on 2 shared cores at load 5-6).
BYTES_PER_GRAIN = (2.06 + 1.7) * 1024
PLACEMENT_SECONDS_PER_GRAIN = 1.0e-4
LARGE_BED = 50000           # beds from this size log their estimate before placement
# Settling a bed on one rank: 60 CPU-s for the 2610-grain graded bed (0.8 s settled, 73 s wall
# at load 5), 1 s for the uniform bed: a bound of 25 ms a grain.
PACK_SECONDS_PER_GRAIN = 0.025
# A pack directory on disk: bed.png 270-320 kB, the rest about 0.35 kB a grain (the quick bed,
# 170 grains: 356 kB; Table 1, 870 grains: 593 kB). A prepared run directory: its copy of
# bed.data (0.15 kB a grain), in.run and run.json (11 kB).
PACK_DIR_BYTES = (320e3, 400.0)         # (fixed, per grain)
RUN_DIR_BYTES = (16e3, 200.0)

log = logging.getLogger(__name__)


def resource_estimate(config: dict) -> dict:
    """Memory (bytes) and placement time (s) a config's bed needs, and this machine's memory."""
    n = sum(c["n"] for c in config["bed"]["classes"])
    try:
        memory = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        memory = None
    return {"n_grains": n, "bytes": n * BYTES_PER_GRAIN,
            "placement_seconds": n * PLACEMENT_SECONDS_PER_GRAIN, "machine_bytes": memory}


def check_resources(config: dict, source: str = "<config>") -> dict:
    """Refuse, before any work, a bed whose memory estimate exceeds this machine's memory."""
    est = resource_estimate(config)
    text = (f"{est['n_grains']} grains need about {est['bytes'] / 2 ** 30:.2f} GiB and "
            f"{est['placement_seconds'] / 60:.1f} min of random placement before LAMMPS starts")
    if est["machine_bytes"] and est["bytes"] > est["machine_bytes"]:
        raise cfg.ConfigError(source, "bed.classes",
                              f"{text}; this machine has {est['machine_bytes'] / 2 ** 30:.1f} GiB")
    if est["n_grains"] >= LARGE_BED:
        log.info("%s", text)
    return est


def geometry(config: dict) -> dict:
    """Box and bottom layer of a config (a pure function of the config)."""
    domain = config["domain"]
    dim = domain["dimension"]
    length, width = domain["length"], domain["width"]
    d_wanted = cfg.bottom_diameter(config)
    # a whole number of touching bottom grains per period
    n_x = max(1, int(round(length / d_wanted)))
    d_bottom = length / n_x
    n_y = max(1, int(round(width / d_bottom))) if dim == 3 else 1
    if dim == 3:
        d_bottom = min(d_bottom, width / n_y)
    classes = config["bed"]["classes"]
    # disc area (m^2) or sphere volume (m^3) of each class, and the loose column per unit of it
    solids = [(physics.A2 * c["d"] ** 2 if dim == 2 else physics.A3 * c["d"] ** 3) * c["n"]
              for c in classes]
    solid = sum(solids)
    loose = (length if dim == 2 else length * width) * config["packing"]["loose_fraction"]
    d_max = classes[-1]["d"]
    loose_bottom = d_bottom
    loose_top = loose_bottom + solid / loose + d_max
    columns = [(loose_bottom, loose_top)] * len(classes)
    # a bed recorded before packing.layout existed was mixed
    if config["packing"].get("layout", "mixed") == "layered":
        columns, lo = [None] * len(classes), loose_bottom
        for i in reversed(range(len(classes))):         # the largest at the bottom
            columns[i] = (lo, lo + solids[i] / loose + classes[i]["d"])
            lo = columns[i][1]
        loose_top = lo
    top = domain["height"] or loose_top + TOP_CLEARANCE * d_max
    if top <= loose_top:
        raise cfg.ConfigError("<config>", "domain.height",
                              f"{top} m does not hold the loose column (needs > {loose_top:.4g} m)")
    return {"dimension": dim, "length": length, "width": width,
            "bottom": {"n": n_x * n_y, "n_x": n_x, "n_y": n_y, "d": d_bottom},
            "loose_bottom": loose_bottom, "loose_top": loose_top, "top": top,
            "class_columns": columns, "solid": solid}


def resolve(config: dict, source: str = "<config>") -> ResolvedBed:
    """A validated config resolved for one stage: the stability check (UnstableTimestep if
    dt_policy refuses), its classes with their inertial masses, d_m and the box."""
    stable, report = stability.with_stable_dt(config, source)
    m = stable["material"]
    classes = tuple(BedClass(c["type"], c["d"], c["n"], c["f0"],
                             physics.inertial_mass(c["d"], s=m["s"], c_m=m["c_m"], rho=m["rho"]))
                    for c in cfg.class_table(stable))
    return ResolvedBed(config=stable, requested=config, source=source, classes=classes,
                       d_m=cfg.mean_diameter(stable), box=geometry(stable), dt=report.dt,
                       stability=report)


def bottom_positions(geom: dict) -> np.ndarray:
    b = geom["bottom"]
    d = b["d"]
    xs = (np.arange(b["n_x"]) + 0.5) * d
    if geom["dimension"] == 2:
        return np.column_stack([xs, np.full_like(xs, 0.5 * d), np.zeros_like(xs)])
    ys = (np.arange(b["n_y"]) + 0.5) * d
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    return np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, 0.5 * d)])


class BedMismatchError(ValueError):
    """A packed bed given to a run does not hold the config's grains."""


def _data_box(path: Path) -> dict[str, float]:
    """Box extents (x, y, z) of a data file's header."""
    box = {}
    with open(path) as handle:
        for line in handle:
            words = line.split()
            if len(words) == 4 and words[2][1:] == "lo" and words[2][0] in "xyz":
                box[words[2][0]] = float(words[1]) - float(words[0])
            if line.startswith("Atoms"):
                break
    return box


def check_bed(config: dict, bed_dir: Path, where: str = "--bed") -> None:
    """The bed in bed_dir holds the config's classes (counts and diameters), its bottom layer
    and its box (dimension, length, width); BedMismatchError naming the difference."""
    path = PackDir(bed_dir).bed
    try:
        atoms = read_data_atoms(path)
        box = _data_box(path)
    except (OSError, ValueError, IndexError) as exc:
        raise BedMismatchError(f"{where} {bed_dir}: {path.name} unreadable ({exc})") from None
    geom = geometry(config)
    want = [(c["n"], c["d"]) for c in config["bed"]["classes"]]
    want.append((geom["bottom"]["n"], geom["bottom"]["d"]))
    problems = []
    types = set(int(t) for t in atoms["type"])
    if types - set(range(1, len(want) + 1)):
        problems.append(f"atom types {sorted(types)}, the config has {len(want) - 1} classes "
                        "and the bottom")
    for index, (n, d) in enumerate(want):
        of_type = atoms["diameter"][atoms["type"] == index + 1]
        label = f"class {index + 1}" if index < len(want) - 1 else "the bottom layer"
        if len(of_type) != n:
            problems.append(f"{label}: {len(of_type)} grains, the config has {n}")
        elif n and not np.allclose(of_type, d, rtol=1e-6, atol=0.0):
            problems.append(f"{label}: d = {of_type.min():.6g}..{of_type.max():.6g} m, "
                            f"the config has {d:.6g} m")
    domain = config["domain"]
    dim = domain["dimension"]
    flat = bool(len(atoms)) and bool(np.all(atoms["z"] == 0.0))
    if (dim == 2) != flat:
        problems.append(f"a {2 if flat else 3}-D bed, the config is {dim}-D")
    if not math.isclose(box.get("x", 0.0), domain["length"], rel_tol=1e-9):
        problems.append(f"length {box.get('x')} m, the config has {domain['length']} m")
    if dim == 3 and not math.isclose(box.get("y", 0.0), domain["width"], rel_tol=1e-9):
        problems.append(f"width {box.get('y')} m, the config has {domain['width']} m")
    if problems:
        raise BedMismatchError(f"{where} {bed_dir}: not a bed of this config: " + "; ".join(problems))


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
    rng = np.random.default_rng(config["packing"]["seed"])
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
            raise RuntimeError(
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


def write_data(path: Path, config: dict, geom: dict, types: np.ndarray,
               positions: np.ndarray) -> None:
    """LAMMPS data file (atom_style sphere: id type diameter density x y z)."""
    material = config["material"]
    density = physics.inertial_density(material["s"], material["c_m"], material["rho"])
    diameters = {c["type"]: c["d"] for c in cfg.class_table(config)}
    bottom = bottom_positions(geom)
    n_types = cfg.bottom_type(config)
    dim = geom["dimension"]
    d_max = config["bed"]["classes"][-1]["d"]
    if dim == 2:
        y_box, z_box = (0.0, geom["top"]), (-0.5 * d_max, 0.5 * d_max)
    else:
        y_box, z_box = (0.0, geom["width"]), (0.0, geom["top"])
    lines = [f"mbs random placement of bed '{config['bed']['name']}', "
             f"seed {config['packing']['seed']}", "",
             f"{len(types) + len(bottom)} atoms", f"{n_types} atom types", "",
             f"0 {geom['length']:.17g} xlo xhi",
             f"{y_box[0]:.17g} {y_box[1]:.17g} ylo yhi",
             f"{z_box[0]:.17g} {z_box[1]:.17g} zlo zhi", "", "Atoms # sphere", ""]
    atom_id = 0
    for t, p in zip(types, positions):
        atom_id += 1
        lines.append(f"{atom_id} {t} {diameters[t]:.17g} {density:.17g} "
                     f"{p[0]:.17g} {p[1]:.17g} {p[2]:.17g}")
    for p in bottom:
        atom_id += 1
        lines.append(f"{atom_id} {n_types} {geom['bottom']['d']:.17g} {density:.17g} "
                     f"{p[0]:.17g} {p[1]:.17g} {p[2]:.17g}")
    path.write_text("\n".join(lines) + "\n")


def bed_statistics(config: dict, atoms: np.ndarray) -> dict:
    """Bed surface and thickness of a packed bed (vertical centre heights)."""
    vert = "y" if config["domain"]["dimension"] == 2 else "z"
    mobile = atoms[atoms["type"] <= len(config["bed"]["classes"])]
    heights = mobile[vert]
    top = float(heights.max())
    band = config["bed"]["classes"][-1]["d"]
    surface = heights[heights >= top - band]
    bottom = atoms[atoms["type"] == cfg.bottom_type(config)]
    floor = float((bottom[vert] + 0.5 * bottom["diameter"]).max()) if len(bottom) else 0.0
    return {"n_mobile": int(len(mobile)), "y_top": top, "y_b": float(surface.mean()),
            "bottom_top": floor, "bed_thickness": float(surface.mean()) - floor}


def plot_bed(config: dict, atoms: np.ndarray, path: Path, title: str = "",
             shares: list[dict] | None = None) -> None:
    """Side view of the bed, grains coloured by class (the paper's Fig. 2); in 3-D the section
    at mid-width (the spheres that plane cuts, drawn as their sections). With `shares` the
    legend gives each class's share of the surface seen from above, of the band and of the bed.
    One collection per class, so a bed of a million grains draws in seconds."""
    import matplotlib
    from matplotlib.collections import EllipseCollection
    from matplotlib.figure import Figure

    classes = cfg.class_table(config)
    n = len(classes)
    three_d = config["domain"]["dimension"] == 3
    vert = "z" if three_d else "y"
    colours = matplotlib.colormaps["viridis"](np.linspace(0.0, 0.9, n))
    length = config["domain"]["length"]
    diameter = atoms["diameter"]
    if three_d:
        cut, diameter = plane_section(atoms["y"] - 0.5 * config["domain"]["width"], diameter)
        atoms = atoms[cut]
    top = float((atoms[vert] + 0.5 * atoms["diameter"]).max())
    fig = Figure(figsize=(8.0, max(2.0, 8.0 * top / length * 1.1)))
    ax = fig.subplots()
    for t in range(1, n + 2):
        sel = atoms["type"] == t
        if not sel.any():
            continue
        colour = "0.5" if t == n + 1 else colours[t - 1]
        x, y, d = atoms["x"][sel], atoms[vert][sel], diameter[sel]
        # a grain across the periodic ends is drawn at both ends
        xs = np.concatenate([x - length, x, x + length])
        ys, ds = np.tile(y, 3), np.tile(d, 3)
        shown = (xs > -0.5 * ds) & (xs < length + 0.5 * ds)
        ax.add_collection(EllipseCollection(
            ds[shown] * 1e3, ds[shown] * 1e3, np.zeros(int(shown.sum())), units="xy",
            offsets=np.column_stack([xs[shown], ys[shown]]) * 1e3, transOffset=ax.transData,
            facecolors=colour, edgecolors="k", linewidths=0.2))
        label = "frozen bottom" if t == n + 1 else f"class {t}: {classes[t - 1]['d'] * 1e3:.3g} mm"
        if shares and t <= n:
            s = shares[t - 1]
            label += f"\ntop {s['top']:.2f}, band {s['band']:.2f}, bulk {s['bulk']:.2f}"
        ax.plot([], [], "o", color=colour, label=label)
    ax.set_xlim(0.0, length * 1e3)
    ax.set_ylim(0.0, top * 1e3 * 1.05)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel(f"{vert} (mm)" + (", section at y = W/2" if three_d else ""))
    ax.set_title(title or f"packed bed '{config['bed']['name']}'")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=150)


def settled_energy_ok(ke_per_grain: float, limit: float) -> bool:
    return math.isfinite(ke_per_grain) and ke_per_grain < limit


# ---------------------------------------------------------------- the packing job


def prepare_pack(config: dict, pack_dir: Path, config_file: str = "",
                 engine_name: str = "lammps") -> dict:
    """Place the grains, write init.data, render in.pack for the engine (lammps or liggghts)
    and a pack.json (status running).

    Pure Python (no LAMMPS): the settling itself is execute_pack, run by a worker.
    """
    pack = PackDir(pack_dir)
    pack.path.mkdir(parents=True, exist_ok=True)
    check_resources(config, config_file or "<config>")
    bed = resolve(config, config_file or "<config>")
    types, positions = random_placement(bed.config, bed.box)
    write_data(pack.placement, bed.config, bed.box, types, positions)
    pack.deck.write_text(render.render_pack(bed, config_file, engine_name))
    record = PackRecord(status=Status.RUNNING, error=None, seed=bed.packing.seed, dt=bed.dt,
                        stability=bed.stability.summary(), ke_tolerance=bed.packing.ke_tolerance,
                        settle=render.settle_criterion(bed), geometry=bed.box,
                        data_file=PackDir.BED, picture=PackDir.PICTURE, deck=PackDir.DECK,
                        log_file=engines.get(engine_name).log_file, engine=engine_name,
                        config=config, config_file=config_file)
    write_record(pack.record, record)
    return record


def execute_pack(pack_dir: Path, comm=None) -> str:
    """Settle the prepared bed with LAMMPS; write bed.data, bed.png and the final pack.json."""
    pack = PackDir(Path(pack_dir).resolve())
    record = read_record(pack.record, PackRecord)
    if record is None:
        raise FileNotFoundError(f"{pack.record} missing: prepare the pack first")
    if record.status == Status.FINISHED:
        return Status.FINISHED
    rank = comm.Get_rank() if comm is not None else 0
    started = time.time()
    eng = engines.get(record.engine_name)
    try:
        result = eng.run(PackDir.DECK, pack.path, comm=comm, log=record.log_file,
                         extract=("ke_per_grain", "ke_ratio_max", "s:settled"))
        values = result.values or _settled_message(result, pack.file(record.log_file))
    except EngineError as exc:
        record = record.with_fields(status=Status.FAILED, error=str(exc),
                                    wall_time=time.time() - started)
        if rank == 0:
            write_record(pack.record, record)
        return Status.FAILED
    settle_time = values.get("time", result.time)
    record = record.with_fields(wall_time=time.time() - started, settle_time=settle_time,
                                settle_steps=result.step, ke_per_grain=values["ke_per_grain"],
                                ke_ratio_max=values["ke_ratio_max"],
                                **{eng.version_key: result.version})
    if rank == 0:
        config = record.config
        atoms = read_data_atoms(pack.bed)
        shares = sorting.bed_shares(config, atoms)
        record = record.with_fields(bed=bed_statistics(config, atoms), surface_shares=shares)
        plot_bed(config, atoms, pack.picture,
                 f"bed '{config['bed']['name']}' packed (seed {record.seed}, "
                 f"settle {config['packing']['settle']}, settled in {settle_time:.3g} s)",
                 shares)
        sorting.check_sorting(config, shares, str(pack.path))
        if values["settled"] == "yes":
            record = record.with_fields(status=Status.FINISHED, error=None)
        else:
            record = record.with_fields(
                status=Status.FAILED,
                error=f"not settled after {settle_time:.3g} s: the largest grain KE / (W d) "
                      f"is {values['ke_ratio_max']:.3g} > {record.ke_tolerance:.3g} "
                      "(raise packing.max_time or packing.ke_tolerance)")
        write_record(pack.record, record)
    return record.status


# the pack deck's last line: print "mbs: settled ${settled} at t = $(time) s, max KE/(W d) ..."
SETTLED_MESSAGE = re.compile(r"settled (\w+) at t = (\S+) s, max KE/\(W d\) (\S+) .*"
                             r"mean KE per grain (\S+) J")


def _settled_message(result: RunResult, log: Path) -> dict:
    """The values LAMMPS hands back through its library interface, read instead from the pack
    deck's closing message (an engine that runs as a subprocess)."""
    found = [m for text in result.messages if (m := SETTLED_MESSAGE.match(text))]
    if not found:
        raise EngineError(f"the pack deck ended without its 'mbs: settled' line (see {log})")
    settled, t, ratio, ke = found[-1].groups()
    return {"settled": settled, "time": float(t), "ke_ratio_max": float(ratio),
            "ke_per_grain": float(ke)}
