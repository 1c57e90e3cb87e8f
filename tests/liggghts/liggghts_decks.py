"""Small LIGGGHTS 3.8 decks for the fix's tests, and readers for their outputs.

The same grains as tests/fix/decks.py, in LIGGGHTS syntax: atom_style granular, `communicate
single vel yes`, `newton off`, and the mass set explicitly after the diameter. LIGGGHTS's `set
density` in 2-D gives the disc mass pi r^2 rho (LAMMPS gives the sphere mass), so the deck
overwrites it with the paper's inertial mass rho (s + C_M) A3 d^3.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mbs import physics
from mbs.io.dump import read_columns
from mbs.io.thermo import thermo_rows

DENSITY = physics.inertial_density()
DUMP_COLUMNS = ("id type radius mass x y z vx vy vz fx fy fz "
                "f_flow[1] f_flow[2] f_flow[3] f_flow[4]").split()


def header(box=(0.0, 0.05, 0.0, 0.5), ntypes: int = 1, zbox=(-0.001, 0.001),
           dimension: int = 2) -> str:
    xlo, xhi, ylo, yhi = box
    zlo, zhi = zbox
    return f"""units si
atom_style granular
atom_modify map array sort 0 0
dimension {dimension}
boundary p p p
newton off
communicate single vel yes
region box block {xlo!r} {xhi!r} {ylo!r} {yhi!r} {zlo!r} {zhi!r} units box
create_box {ntypes} box
"""


def grain(atom_id: int, x: float, y: float, d: float, z: float = 0.0, atom_type: int = 1,
          mass: float | None = None) -> str:
    """Grain `atom_id` (ids are given in creation order, from 1) with the sphere's inertial mass."""
    m = physics.inertial_mass(d) if mass is None else mass
    return (f"create_atoms {atom_type} single {x!r} {y!r} {z!r} units box\n"
            f"set atom {atom_id} diameter {d!r} density {DENSITY!r}\n"
            f"set atom {atom_id} mass {m!r}\n")


def no_contacts() -> str:
    return "pair_style none\nneighbor 1.0e-4 nsq\n"


def dump_fix_outputs(every: int, path: str = "dump.txt") -> str:
    fmt = " ".join(["%d", "%d"] + ["%.17g"] * (len(DUMP_COLUMNS) - 2))
    return (f"dump d all custom {every} {path} {' '.join(DUMP_COLUMNS)}\n"
            f'dump_modify d sort id format "{fmt}"\n')


def thermo_fix_vector(every: int) -> str:
    return ("thermo_style custom step time f_flow[1] f_flow[2] f_flow[3] f_flow[4] f_flow[5]\n"
            "thermo_modify format float %.17g\n"
            f"thermo {every}\n")


def read_dump(path: Path) -> dict[int, dict[str, np.ndarray]]:
    """All frames of a text dump (LAMMPS or LIGGGHTS): {step: {column: array}}."""
    return read_columns(path)


def read_thermo(log: Path) -> list[dict[str, float]]:
    """Thermo rows of a log. LIGGGHTS prints fix columns without the f_ prefix (flow[1]); the
    keys are given the LAMMPS names (f_flow[1]) so the tests read the same in both engines."""
    return [{("f_" + k if k.startswith("flow[") else k): v for k, v in row.items()}
            for row in thermo_rows(log)]
