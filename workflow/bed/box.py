"""The box of a bed and what packing it costs; a config resolved once for a stage (resolve).

Geometry (2-D; 3-D adds a periodic spanwise y and uses z as the vertical):
  - the box runs from 0 to `length` streamwise (periodic) and from 0 to `top` vertically;
  - the bottom is a row of touching frozen grains (type n+1) of diameter close to
    domain.bottom_d, resting on the box floor; the gaps between them make the bed rough;
  - the mobile grains are dropped in a loose column of solid fraction packing.loose_fraction
    above the bottom (placement.py);
  - packing.layout = layered gives each class a loose column of its own, of the same solid
    fraction, stacked by size with the largest at the bottom: settled, a layer of fines lies on
    a bed of coarse grains (their pores are too narrow for fines of less than 6.5 times smaller
    to fall through under gravity alone).
"""

from __future__ import annotations

import logging
import os

import numpy as np

from mbs import physics
from mbs.io.records import BedClass, ResolvedBed, Settings

from .. import config as cfg
from .. import render, stability

TOP_CLEARANCE = 20          # box top this many largest diameters above the loose column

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


def resource_estimate(config: dict, bottom: int = 0) -> dict:
    """Memory (bytes) and placement time (s) a config's bed needs (with `bottom` frozen grains
    under it), and this machine's memory."""
    n = Settings(config).n_grains
    try:
        memory = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        memory = None
    return {"n_grains": n, "bytes": (n + bottom) * BYTES_PER_GRAIN,
            "placement_seconds": n * PLACEMENT_SECONDS_PER_GRAIN, "machine_bytes": memory}


def _resource_text(est: dict, bottom: int) -> str:
    return (f"{est['n_grains']} grains" + (f" and {bottom} bottom grains" if bottom else "")
            + f" need about {est['bytes'] / 2 ** 30:.2f} GiB and "
            f"{est['placement_seconds'] / 60:.1f} min of random placement before LAMMPS starts")


def _memory_problem(est: dict, bottom: int) -> str | None:
    if est["machine_bytes"] and est["bytes"] > est["machine_bytes"]:
        return (f"{_resource_text(est, bottom)}; this machine has "
                f"{est['machine_bytes'] / 2 ** 30:.1f} GiB")
    return None


def check_resources(config: dict, source: str = "<config>", bottom: int = 0) -> dict:
    """Refuse, before any work, a bed whose memory estimate exceeds this machine's memory; log
    the estimate of a large bed."""
    est = resource_estimate(config, bottom)
    problem = _memory_problem(est, bottom)
    if problem:
        raise cfg.ConfigError(source, "bed.classes", problem)
    if est["n_grains"] >= LARGE_BED:
        log.info("%s", _resource_text(est, bottom))
    return est


def box(config: dict, source: str = "<config>") -> dict:
    """Box and bottom layer of a config (a pure function of the config)."""
    settings = Settings(config)
    domain, packing = settings.domain, settings.packing
    dim = domain.dimension
    length, width = domain.length, domain.width
    d_wanted = cfg.bottom_diameter(config)
    # a whole number of touching bottom grains per period
    n_x = max(1, int(round(length / d_wanted)))
    d_bottom = length / n_x
    n_y = max(1, int(round(width / d_bottom))) if dim == 3 else 1
    if dim == 3:
        d_bottom = min(d_bottom, width / n_y)
    classes = settings.bed.classes
    # disc area (m^2) or sphere volume (m^3) of each class, and the loose column per unit of it
    solids = [(physics.A2 * c["d"] ** 2 if dim == 2 else physics.A3 * c["d"] ** 3) * c["n"]
              for c in classes]
    solid = sum(solids)
    loose = (length if dim == 2 else length * width) * packing.loose_fraction
    d_max = classes[-1]["d"]
    loose_bottom = d_bottom
    loose_top = loose_bottom + solid / loose + d_max
    columns = [(loose_bottom, loose_top)] * len(classes)
    # a bed recorded before packing.layout existed was mixed
    if packing.get("layout", "mixed") == "layered":
        columns, lo = [None] * len(classes), loose_bottom
        for i in reversed(range(len(classes))):         # the largest at the bottom
            columns[i] = (lo, lo + solids[i] / loose + classes[i]["d"])
            lo = columns[i][1]
        loose_top = lo
    top = domain.height or loose_top + TOP_CLEARANCE * d_max
    if top <= loose_top:
        raise cfg.ConfigError(source, "domain.height",
                              f"{top} m does not hold the loose column (needs > {loose_top:.4g} m)")
    return {"dimension": dim, "length": length, "width": width,
            "bottom": {"n": n_x * n_y, "n_x": n_x, "n_y": n_y, "d": d_bottom},
            "loose_bottom": loose_bottom, "loose_top": loose_top, "top": top,
            "class_columns": columns, "solid": solid}


def bottom_positions(geom: dict) -> np.ndarray:
    """Centres of the frozen bottom grains: touching, resting on the box floor."""
    b = geom["bottom"]
    d = b["d"]
    xs = (np.arange(b["n_x"]) + 0.5) * d
    if geom["dimension"] == 2:
        return np.column_stack([xs, np.full_like(xs, 0.5 * d), np.zeros_like(xs)])
    ys = (np.arange(b["n_y"]) + 0.5) * d
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    return np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, 0.5 * d)])


# LAMMPS bins the whole box for its neighbour lists (one set of bins per size class with
# `neighbor multi`) and clears every bin at each rebuild of the lists, so their cost grows with
# the box, not the grains; it stops above 2^31 bins a set. The Table-1 bed in a 100 m tall box
# needs 6e7.
MAX_NEIGHBOUR_BINS = 1.0e8


def neighbour_bins(bed: ResolvedBed) -> float:
    """The neighbour bins LAMMPS makes over the box: bins half a cut-off (the contact distance
    plus the skin) wide, per class with `neighbor multi`."""
    geometry, settings = bed.box, render.neighbour_settings(bed)
    extent = [geometry["length"], geometry["top"]]
    if bed.dimension == 3:
        extent.append(geometry["width"])
    sizes = ([c.d for c in bed.classes] if settings["neighbor_style"] == "multi"
             else [bed.d_max])
    return sum(float(np.prod([e / (0.5 * (d + settings["skin"])) for e in extent]))
               for d in sizes)


def derived_problems(bed: ResolvedBed) -> list[tuple[str, str]]:
    """(key, reason) of each quantity derived from several keys that no run could hold: grains
    (with the bottom layer) and their memory, neighbour bins, step counts beyond a C int."""
    problems = []
    bottom = bed.box["bottom"]["n"]
    if bottom > cfg.MAX_GRAINS:
        problems.append(("domain.bottom_d", f"a bottom layer of {bottom} grains "
                         f"({bed.box['bottom']['d']:.3g} m over the box), more than "
                         f"{cfg.MAX_GRAINS}"))
    bins = neighbour_bins(bed)
    if bins > MAX_NEIGHBOUR_BINS:
        problems.append(("domain.height" if bed.domain.height else "domain.length",
                         f"the box ({bed.box['length']:.3g}"
                         + (f" x {bed.box['width']:.3g}" if bed.dimension == 3 else "")
                         + f" x {bed.box['top']:.3g} m high) needs ~{bins:.2g} neighbour bins "
                         f"of LAMMPS for grains of "
                         f"{bed.d_min:.3g} m, more than {MAX_NEIGHBOUR_BINS:.0e}"))
    pack = render.pack_schedule(bed)
    for name, key in (("check_steps", "packing.check_time"), ("max_checks", "packing.max_time")):
        if pack[name] > cfg.C_INT_MAX:
            problems.append((key, f"{pack[name]} {name.replace('_', ' ')} at dt = {bed.dt:.3g} s, "
                             f"beyond a C int ({cfg.C_INT_MAX}): LAMMPS cannot run them"))
    if set(cfg.SCHEMA["run"]) <= set(bed.run):      # a stage that runs
        steps = render.run_schedule(bed)
        for name, key in (("total_steps", "run.run_time"), ("dump_steps", "run.dump_time"),
                          ("thermo_steps", "run.thermo_time"),
                          ("restart_steps", "run.restart_time")):
            if steps[name] > cfg.C_INT_MAX:
                problems.append((key, f"{steps[name]} steps ({name.split('_')[0]}) at dt = "
                                 f"{bed.dt:.3g} s, beyond a C int ({cfg.C_INT_MAX}): LAMMPS "
                                 "cannot run them"))
    return problems


def resolve(config: dict, source: str = "<config>") -> ResolvedBed:
    """A validated config resolved for one stage: the stability check (UnstableTimestep if
    dt_policy refuses), its classes with their inertial masses, d_m and the box; ConfigError
    (every problem) if a quantity derived from the keys cannot be run (derived_problems) or the
    bed would not fit in this machine's memory."""
    stable, report = stability.with_stable_dt(config, source)
    m = Settings(stable).material
    classes = tuple(BedClass(c["type"], c["d"], c["n"], c["f0"],
                             physics.inertial_mass(c["d"], s=m.s, c_m=m.c_m, rho=m.rho))
                    for c in cfg.class_table(stable))
    bed = ResolvedBed(config=stable, requested=config, source=source, classes=classes,
                      d_m=cfg.mean_diameter(stable), box=box(stable, source), dt=report.dt,
                      stability=report)
    problems = derived_problems(bed)
    memory = _memory_problem(resource_estimate(config, bed.box["bottom"]["n"]),
                             bed.box["bottom"]["n"])
    if memory:
        problems.append(("bed.classes", memory))
    if problems:
        raise cfg.ConfigError.of([cfg.ConfigError(source, key, reason)
                                  for key, reason in problems])
    return bed
