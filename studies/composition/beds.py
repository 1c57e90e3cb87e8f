"""A packed bed's surface as the composition study reads it: the surface sand fraction F_s (the
sand's share of the surface by the project's surface-share measure), each class's share F_i,
the surface's mean size D_sm (Wilcock & Crowe's, the geometric mean) and the gravel's protrusion
above the surface around it."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from mbs.io.datafile import read_data_atoms
from mbs.io.records import PackRecord, Settings, read_pack
from mbs.io.rundir import PackDir
from mbs.post import formulas
from mbs.surface_shares import top_surface

from .schedule import SAND_LIMIT, SURFACE_MEASURE, mean_diameter


def sand_fraction(shares: list[dict], limit: float = SAND_LIMIT,
                  measure: str = SURFACE_MEASURE) -> float:
    """F_s: the summed share (`measure`: top, seen from above, or band) of the classes finer than
    `limit`, from a bed's per-class shares (workflow.sorting.bed_shares, pack.json's
    surface_shares, run.json's bed_surface_shares)."""
    return float(sum(s[measure] for s in shares if s["d"] < limit))


def gravel_protrusion(config: dict, atoms: np.ndarray, limit: float = SAND_LIMIT) -> float | None:
    """How far the gravel stands out of the surface: over the gravel grains that show from above
    (own part of the surface seen from above), the mean height of their tops over the plan's mean
    surface height, in the gravel's d_m. None without gravel at the surface."""
    settings = Settings(config)
    if settings.dimension != 2:
        raise ValueError("the protrusion is defined on a 2-D bed")
    classes = settings.bed.classes
    mobile = atoms[atoms["type"] <= len(classes)]
    d = mobile["diameter"]
    height, owner = top_surface(d, np.column_stack([mobile["x"], mobile["y"]]),
                                settings.domain.length)
    covered = np.isfinite(height)
    surface = float(height[covered].mean())
    shown = np.unique(owner[covered])
    shown = shown[d[shown] >= limit]
    gravel = [c for c in classes if c["d"] >= limit]
    if not len(shown) or not gravel:
        return None
    tops = mobile["y"][shown] + 0.5 * d[shown]
    return float((tops - surface).mean() / mean_diameter(gravel))


@dataclass(frozen=True)
class PackedSurface:
    """One packed bed's surface: its shares per class (top, band, bulk), F_s and D_sm by
    SURFACE_MEASURE, the gravel's protrusion."""
    pack: str                       # the pack directory, relative to the study's output
    seed: int
    diameters: list
    top: list
    band: list
    bulk: list
    f_s: float
    d_sm: float                     # m
    protrusion: float | None        # gravel d_m

    def as_dict(self) -> dict:
        return asdict(self)


def packed_surface(pack_dir: Path, out_dir: Path) -> PackedSurface:
    """The surface of the finished pack in pack_dir (its pack.json's shares, its bed.data)."""
    pack_dir = Path(pack_dir)
    record = read_pack(pack_dir) or PackRecord()
    shares = record.surface_shares
    diameters = [s["d"] for s in shares]
    surface = [s[SURFACE_MEASURE] for s in shares]
    protrusion = gravel_protrusion(record.config, read_data_atoms(PackDir(pack_dir).bed))
    return PackedSurface(str(pack_dir.relative_to(out_dir)), record.seed, diameters,
                         [s["top"] for s in shares], [s["band"] for s in shares],
                         [s["bulk"] for s in shares], sand_fraction(shares),
                         formulas.surface_mean_diameter(diameters, surface), protrusion)
