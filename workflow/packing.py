"""Packing a bed: the random placement (bed/placement.py) above a frozen rough bottom
(bed/box.py), settling in still water (the rendered pack deck, run by an engine), the packed bed
saved as bed.data with a picture bed.png and its record pack.json."""

from __future__ import annotations

import re
import time
from pathlib import Path

import numpy as np

from mbs import drawing, engines
from mbs.engines import EngineError, RunResult
from mbs.io.datafile import read_data_atoms, write_data
from mbs.io.files import replaced, write_atomic
from mbs.io.records import PackRecord, Settings, read_record, write_record
from mbs.io.rundir import PackDir, Status

from . import config as cfg
from . import render, sorting
from .bed.box import bottom_positions, check_resources, resolve
from .bed.placement import random_placement


def bed_statistics(config: dict, atoms: np.ndarray) -> dict:
    """Bed surface and thickness of a packed bed (vertical centre heights)."""
    settings = Settings(config)
    vert = "y" if settings.dimension == 2 else "z"
    mobile = atoms[atoms["type"] <= len(settings.bed.classes)]
    heights = mobile[vert]
    top = float(heights.max())
    band = settings.bed.classes[-1]["d"]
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
    One collection per class (mbs.drawing)."""
    import matplotlib
    from matplotlib.figure import Figure

    settings = Settings(config)
    classes = cfg.class_table(config)
    n = len(classes)
    three_d = settings.dimension == 3
    vert = "z" if three_d else "y"
    colours = matplotlib.colormaps["viridis"](np.linspace(0.0, 0.9, n))
    length = settings.domain.length
    diameter = atoms["diameter"]
    if three_d:
        cut, diameter = drawing.mid_width_section(atoms["y"], diameter, 0.0, settings.domain.width)
        atoms = atoms[cut]
    top = float((atoms[vert] + 0.5 * atoms["diameter"]).max())
    fig = Figure(figsize=(8.0, max(2.0, 8.0 * top / length * 1.1)))
    ax = fig.subplots()
    for t in range(1, n + 2):
        sel = atoms["type"] == t
        if not sel.any():
            continue
        colour = "0.5" if t == n + 1 else colours[t - 1]
        xs, ys, ds = drawing.periodic_copies(atoms["x"][sel], atoms[vert][sel], diameter[sel],
                                             length)
        drawing.discs(ax, xs * 1e3, ys * 1e3, ds * 1e3, facecolors=colour, edgecolors="k",
                      linewidths=0.2)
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
    ax.set_title(title or f"packed bed '{settings.bed.name}'")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    fig.tight_layout()
    with replaced(path) as tmp:         # whole or not at all, never through a link
        fig.savefig(tmp, dpi=150)


# ---------------------------------------------------------------- the packing job


def prepare_pack(config: dict, pack_dir: Path, config_file: str = "",
                 engine_name: str = "lammps") -> dict:
    """Place the grains, write init.data, render in.pack for the engine (lammps or liggghts)
    and a pack.json (status running).

    Pure Python (no LAMMPS): the settling itself is execute_pack, run by a worker.
    """
    pack = PackDir(pack_dir)
    bed = resolve(config, config_file or "<config>")      # refused before the directory is made
    check_resources(config, config_file or "<config>", bed.box["bottom"]["n"])
    pack.path.mkdir(parents=True, exist_ok=True)
    types, positions = random_placement(bed.config, bed.box)
    write_data(pack.placement, bed, types, positions, bottom_positions(bed.box))
    write_atomic(pack.deck, render.render_pack(bed, config_file, engine_name))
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
        config, settings = record.config, Settings(record.config)
        atoms = read_data_atoms(pack.bed)
        shares = sorting.bed_shares(config, atoms)
        record = record.with_fields(bed=bed_statistics(config, atoms), surface_shares=shares)
        plot_bed(config, atoms, pack.picture,
                 f"bed '{settings.bed.name}' packed (seed {record.seed}, "
                 f"settle {settings.packing.settle}, settled in {settle_time:.3g} s)",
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
