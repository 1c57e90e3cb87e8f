"""Sorting of a packed bed: each class's share of the bed surface next to its share of the bed.

Three shares per class, all fractions that sum to 1 over the classes:
  - `top`: the surface seen from above, the fraction of the bed's plan (length in 2-D, area in
    3-D) where the topmost grain surface belongs to that class; a veneer of fines over buried
    coarse grains shows here first;
  - `band`: the class's solid share (d^2 in 2-D, d^3 in 3-D) among the surface-band grains, those
    with centres within one largest diameter below the highest centre (the flow model's band);
  - `bulk`: the class's solid share among all mobile grains.
A class is sorted when its surface share (packing.sorted_share: `band` by default, or `top`) is
off its `bulk` share by more than packing.sorted_factor either way. The band share is the default
because the share from above is high for the fines even in a mixed bed (they fill the hollows
between larger grains: 2.3-3.6x their bulk share on five beds settled with every grain falling
alike, whose band shares were 0.6-1.4x bulk); a bed settled with quadratic drag has the fines at
2.7x and the coarsest class at 0 in the band.
"""

from __future__ import annotations

import logging

import numpy as np

from mbs.io.records import Settings
from mbs.surface_shares import solid_shares, top_shares

log = logging.getLogger(__name__)


class SortedBed(RuntimeError):
    """The packed bed's surface is sorted and the config refuses to run on it."""


def bed_shares(config: dict, atoms: np.ndarray) -> list[dict]:
    """Per class: d, top, band and bulk shares of a packed bed (atoms as read_data_atoms)."""
    settings = Settings(config)
    domain, dim = settings.domain, settings.dimension
    classes = settings.bed.classes
    n = len(classes)
    vert = "y" if dim == 2 else "z"
    mobile = atoms[atoms["type"] <= n]
    axes = ("x", vert) if dim == 2 else ("x", "y", vert)
    positions = np.column_stack([mobile[a] for a in axes])
    top = top_shares(mobile["type"], mobile["diameter"], positions, n,
                     domain.length, domain.width if dim == 3 else 0.0)
    band_sel = mobile[vert] >= mobile[vert].max() - classes[-1]["d"]
    band = solid_shares(mobile["type"][band_sel], mobile["diameter"][band_sel], n, dim)
    bulk = solid_shares(mobile["type"], mobile["diameter"], n, dim)
    return [{"class": i + 1, "d": c["d"], "top": float(top[i]), "band": float(band[i]),
             "bulk": float(bulk[i])} for i, c in enumerate(classes)]


def sorted_classes(shares: list[dict], factor: float, share: str = "band") -> list[dict]:
    """The classes whose surface share (`band` or `top`) is off their bulk share by more than
    `factor` (either way)."""
    out = []
    for s in shares:
        if s["bulk"] <= 0:
            continue
        ratio = s[share] / s["bulk"]
        if ratio > factor or ratio < 1.0 / factor:
            out.append(s)
    return out


def describe(sorted_ones: list[dict]) -> str:
    return "; ".join(f"class {s['class']} ({s['d'] * 1e3:.3g} mm): {s['band']:.3f} of the surface "
                     f"band, {s['top']:.3f} of the surface seen from above, {s['bulk']:.3f} of the "
                     "bed" for s in sorted_ones)


def check_sorting(config: dict, shares: list[dict] | None, where: str) -> list[dict]:
    """Warn (packing.on_sorted = warn) or refuse (refuse) a bed whose surface is sorted."""
    if not shares:
        return []
    packing = Settings(config).packing
    found = sorted_classes(shares, packing.sorted_factor, packing.sorted_share)
    if found and packing.get("layout", "mixed") == "layered":      # older records: mixed
        log.info("%s: layered bed (packing.layout = layered), sorted by design: %s", where,
                 describe(found))
    elif found:
        message = (f"{where}: sorted bed surface ({packing.sorted_share} share off bulk by more "
                   f"than {packing.sorted_factor:g}x): {describe(found)}")
        if packing.on_sorted == "refuse":
            raise SortedBed(message + " (packing.on_sorted = refuse)")
        log.warning(message)
    return found


def shares_table(shares: list[dict]) -> str:
    """Plain-text table of the shares (for logs and picture captions)."""
    rows = ["class  d (mm)   top    band   bulk"]
    rows += [f"{s['class']:>5}  {s['d'] * 1e3:6.3g}  {s['top']:.3f}  {s['band']:.3f}  {s['bulk']:.3f}"
             for s in shares]
    return "\n".join(rows)


def seeds_table(shares: dict[int, list[dict] | None]) -> str:
    """Markdown table, one row per packing seed: each class's share of the surface seen from
    above and of the surface band, with the bulk share in the header."""
    first = next((s for s in shares.values() if s), None)
    if first is None:
        return "No surface shares recorded."
    head = " | ".join(f"class {s['class']} ({s['d'] * 1e3:.3g} mm, bulk {s['bulk']:.3f}): top, band"
                      for s in first)
    rows = [f"| seed | {head} |", "|---|" + "---|" * len(first)]
    for seed, per_class in shares.items():
        cells = " | ".join(f"{s['top']:.3f}, {s['band']:.3f}" for s in per_class or [])
        rows.append(f"| {seed} | {cells} |")
    return "\n".join(rows)
