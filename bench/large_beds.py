"""The large beds of the benchmark: built by replicating a small moving bed, not packed whole.

A bed of 50 000 (2-D) or 32 000 (3-D) grains would take longer to pack and to spin up than the
whole benchmark may. So each large bed is the config's "tile" (the same classes divided by the
tile count, the box divided likewise) packed once (cached, bed_cache.py), spun up in transport
at tau* under fix mbs_flow, written out with its velocities and copied nx x ny times by LAMMPS's
`replicate`. The tile's bottom row is a whole number of grains per period, so the copies join
into the large config's own box and bottom; the deck is the one `mbs run` renders for the large
config. Neighbouring copies start identical and decorrelate within a few draws of the
turbulence (every grain draws its own): for throughput only.

    large = build(config, tiles, workdir, tau_star)  -> LargeBed (config, deck, bed.data)
    timing = run_large(large, workdir / "np2", steps, np=2)
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from pathlib import Path

from mbs.io.rundir import PackDir
from mbs.workflow import config as cfg
from mbs.workflow import render
from mbs.workflow.bed.box import resolve

from bed_cache import cached_pack
from bed_throughput import bare_deck
from lammps_timing import Timing, launch, run_deck

OMP_ARGS = ("-sf", "omp", "-pk", "omp", "2")     # gran/hooke/history/omp, nve/sphere/omp


@dataclass
class LargeBed:
    config: dict
    deck: str            # the transport deck `mbs run` renders for the large config
    data: Path           # the moving large bed (positions, velocities)
    grains: int          # mobile grains


def scaled(config: dict, tiles: tuple[int, int], name: str) -> dict:
    """`config` with every class count and the periodic box multiplied by the tile counts."""
    nx, ny = tiles
    big = copy.deepcopy(config)
    for c in big["bed"]["classes"]:
        c["n"] *= nx * ny
    big["domain"]["length"] *= nx
    if big["domain"]["dimension"] == 3:
        big["domain"]["width"] *= ny
    big["bed"]["name"] = name
    big["bed"]["description"] = f"{config['bed']['name']} x {nx} x {ny} (replicated)"
    return big


def tile_of(config: dict, tiles: tuple[int, int]) -> dict:
    """The config's tile: class counts and box divided by nx x ny (the counts must divide)."""
    nx, ny = tiles
    tile = copy.deepcopy(config)
    for c in tile["bed"]["classes"]:
        if c["n"] % (nx * ny):
            raise ValueError(f"class d = {c['d']} m: {c['n']} grains do not split into {nx} x {ny} tiles")
        c["n"] //= nx * ny
    tile["domain"]["length"] /= nx
    if tile["domain"]["dimension"] == 3:
        tile["domain"]["width"] /= ny
    tile["bed"]["name"] = f"{config['bed']['name']}-tile{nx}x{ny}"
    return tile


def transport_deck(config: dict, tau_star: float, config_file: str = "") -> str:
    return render.render_run(resolve(config, config_file or "<config>"), tau_star, config_file)


def _replicate_deck(config: dict, source: Path, tiles: tuple[int, int], out: Path) -> str:
    dim = config["domain"]["dimension"]
    boundary = "p f p" if dim == 2 else "p p f"
    nx, ny = tiles
    return "\n".join([
        "units si", f"dimension {dim}", f"boundary {boundary}", "atom_style sphere",
        f"read_data {source}", f"replicate {nx} {ny if dim == 3 else 1} 1",
        f"write_data {out} nocoeff", ""])


def build(config: dict, tiles: tuple[int, int], workdir: Path, tau_star: float = 0.3,
          spinup_time: float = 0.05, config_file: str = "", name: str | None = None,
          tile_moving: Path | None = None, say=print) -> LargeBed:
    """The large bed `config` x `tiles` set moving at tau*: pack the tile (cached), spin it up
    for spinup_time (or take tile_moving, a data or restart file of the moving tile), replicate."""
    workdir.mkdir(parents=True, exist_ok=True)
    big = scaled(config, tiles, name or f"{config['bed']['name']}-x{tiles[0]}x{tiles[1]}")
    tile = config
    if tile_moving is None:
        pack_dir = cached_pack(config, config_file, say=say)
        spin = workdir / "tile_spinup"
        steps = render.steps(spinup_time, config["contacts"]["dt"])
        deck = bare_deck(transport_deck(tile, tau_star, config_file),
                         f"read_data {(pack_dir / PackDir.BED).resolve()}", steps)
        run_deck(deck + "write_data tile_moving.data nocoeff\n", spin)
        tile_moving = spin / "tile_moving.data"
    elif tile_moving.suffix == ".restart" or ".restart" in tile_moving.name:
        convert = workdir / "tile_from_restart"
        launch(f"read_restart {tile_moving.resolve()}\nwrite_data tile_moving.data nocoeff\n", convert)
        tile_moving = convert / "tile_moving.data"
    data = workdir / "large.data"
    launch(_replicate_deck(config, tile_moving.resolve(), tiles, data.resolve()), workdir / "replicate")
    grains = sum(c["n"] for c in big["bed"]["classes"])
    return LargeBed(big, transport_deck(big, tau_star, config_file), data, grains)


def run_large(bed: LargeBed, workdir: Path, steps: int, np: int = 1, omp: bool | str = False,
              with_fix: bool = True, horizontal_split: bool = False) -> Timing:
    """`steps` transport steps of the large bed on np ranks (omp: 2 OpenMP threads per rank;
    omp="passive": with OMP_WAIT_POLICY=passive, idle threads sleep instead of spinning;
    horizontal_split: `processors` keeps the vertical whole, the ranks split the bed's area
    instead of LAMMPS's default of cutting the longest box side, which in a tall 3-D box is
    the vertical: one rank then holds the bed, the other the water above it)."""
    deck = bed.deck
    if not with_fix:
        from bed_throughput import without_fix
        deck = without_fix(deck, bed.config)
    read = f"read_data {bed.data.resolve()}"
    if horizontal_split:
        grid = "* 1 1" if bed.config["domain"]["dimension"] == 2 else "* * 1"
        read = f"processors {grid}\n{read}"
    text = bare_deck(deck, read, steps)
    if omp:
        env = {"OMP_NUM_THREADS": "2"}
        if omp == "passive":
            env["OMP_WAIT_POLICY"] = "passive"
        return run_deck(text, workdir, np=np, extra_args=OMP_ARGS, env=env)
    return run_deck(text, workdir, np=np)


def tile_config(path: Path, tiles: tuple[int, int], overrides: tuple[str, ...] = ()) -> dict:
    """The tile of the large bed config at `path`."""
    return tile_of(cfg.load(path, list(overrides)), tiles)
