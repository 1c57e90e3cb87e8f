"""LAMMPS data files of atom_style sphere (the random placement, the settled bed): written
from a resolved bed, read back as atoms and the box's extents."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mbs import physics

from .files import write_atomic
from .records import ResolvedBed


def write_data(path: Path, bed: ResolvedBed, types: np.ndarray, positions: np.ndarray,
               bottom: np.ndarray, title: str = "") -> None:
    """The random placement as a data file (atom_style sphere: id type diameter density x y
    z): the mobile grains (types, positions), then the frozen bottom grains at `bottom`.
    `title`: the file's first line, if not the random placement's."""
    material, geom = bed.material, bed.box
    density = physics.inertial_density(material.s, material.c_m, material.rho)
    diameters = {c.type: c.d for c in bed.classes}
    n_types = bed.bottom_type
    if geom["dimension"] == 2:
        y_box, z_box = (0.0, geom["top"]), (-0.5 * bed.d_max, 0.5 * bed.d_max)
    else:
        y_box, z_box = (0.0, geom["width"]), (0.0, geom["top"])
    lines = [title or f"mbs random placement of bed '{bed.bed.name}', seed {bed.packing.seed}", "",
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
    write_atomic(path, "\n".join(lines) + "\n")


def data_box(path: Path) -> dict[str, float]:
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


class DataFileError(ValueError):
    """A line of a data file's Atoms section is not an atom of atom_style sphere."""


# the sections LAMMPS's write_data puts after Atoms: where the atoms end
SECTIONS = ("Velocities", "Masses", "Bonds", "Angles", "Dihedrals", "Impropers", "Ellipsoids",
            "Lines", "Triangles", "Bodies", "Pair", "PairIJ", "Bond", "Angle", "Dihedral",
            "Improper")
ATOM_LINE = "id type diameter density x y z [ix iy iz]"


def _atom(path, number: int, stripped: str) -> tuple:
    """One atom line of atom_style sphere; DataFileError naming the file and line otherwise."""
    f = stripped.split()
    try:
        if len(f) not in (7, 10):
            raise ValueError
        return int(f[0]), int(f[1]), float(f[2]), float(f[4]), float(f[5]), float(f[6])
    except ValueError:
        raise DataFileError(f"{path}: line {number}: {stripped[:60]!r} is not an atom line of "
                            f"atom_style sphere ({ATOM_LINE})") from None


def read_data_atoms(path: Path) -> np.ndarray:
    """Atoms of a sphere-style data file as a structured array (id, type, diameter, x, y, z);
    DataFileError naming the line that is not an atom, nor a section that ends them."""
    rows = []
    in_atoms = False
    for number, line in enumerate(Path(path).read_text().splitlines(), 1):
        stripped = line.split("#")[0].strip()
        if line.startswith("Atoms"):
            in_atoms = True
            continue
        if in_atoms:
            if not stripped:
                if rows:
                    break
                continue
            if stripped.split()[0] in SECTIONS:
                break
            rows.append(_atom(path, number, stripped))
    dtype = [("id", int), ("type", int), ("diameter", float), ("x", float), ("y", float),
             ("z", float)]
    return np.array(sorted(rows), dtype=dtype)
