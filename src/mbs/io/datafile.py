"""LAMMPS data files of atom_style sphere (the random placement, the settled bed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def read_data_atoms(path: Path) -> np.ndarray:
    """Atoms of a sphere-style data file as a structured array (id, type, diameter, x, y, z)."""
    rows = []
    in_atoms = False
    for line in Path(path).read_text().splitlines():
        stripped = line.split("#")[0].strip()
        if line.startswith("Atoms"):
            in_atoms = True
            continue
        if in_atoms:
            if not stripped:
                if rows:
                    break
                continue
            if stripped[0].isalpha():
                break
            f = stripped.split()
            rows.append((int(f[0]), int(f[1]), float(f[2]), float(f[4]), float(f[5]), float(f[6])))
    dtype = [("id", int), ("type", int), ("diameter", float), ("x", float), ("y", float),
             ("z", float)]
    return np.array(sorted(rows), dtype=dtype)
