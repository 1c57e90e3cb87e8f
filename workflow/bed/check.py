"""Whether a packed bed holds a config's grains: its classes (counts and diameters), its bottom
layer and its box, checked before a run starts on it."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from mbs.io.datafile import data_box, read_data_atoms
from mbs.io.records import Settings
from mbs.io.rundir import PackDir

from .box import box


class BedMismatchError(ValueError):
    """A packed bed given to a run does not hold the config's grains."""


def check_bed(config: dict, bed_dir: Path, where: str = "--bed") -> None:
    """The bed in bed_dir holds the config's classes (counts and diameters), its bottom layer
    and its box (dimension, length, width); BedMismatchError naming the difference."""
    path = PackDir(bed_dir).bed
    try:
        atoms = read_data_atoms(path)
        extents = data_box(path)
    except (OSError, ValueError, IndexError) as exc:
        raise BedMismatchError(f"{where} {bed_dir}: {path.name} unreadable ({exc})") from None
    settings = Settings(config)
    bottom = box(config)["bottom"]
    want = [(c["n"], c["d"]) for c in settings.bed.classes]
    want.append((bottom["n"], bottom["d"]))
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
    domain = settings.domain
    dim = domain.dimension
    flat = bool(len(atoms)) and bool(np.all(atoms["z"] == 0.0))
    if (dim == 2) != flat:
        problems.append(f"a {2 if flat else 3}-D bed, the config is {dim}-D")
    if not math.isclose(extents.get("x", 0.0), domain.length, rel_tol=1e-9):
        problems.append(f"length {extents.get('x')} m, the config has {domain.length} m")
    if dim == 3 and not math.isclose(extents.get("y", 0.0), domain.width, rel_tol=1e-9):
        problems.append(f"width {extents.get('y')} m, the config has {domain.width} m")
    if problems:
        raise BedMismatchError(f"{where} {bed_dir}: not a bed of this config: " + "; ".join(problems))
