"""Small LAMMPS decks for the fix's tests: grains placed by hand, contacts off (pair zero) unless
a test needs them, so every force on a grain is the fix's and has an analytic value."""

from __future__ import annotations

from mbs import physics

DENSITY = physics.inertial_density()  # rmass = rho (s + C_M) V: the paper's inertial mass


def header(dimension: int = 2, box=(0.0, 0.05, 0.0, 0.5), natoms_types: int = 1,
           zbox=(-0.001, 0.001)) -> str:
    """units si, atom_style sphere, a box with all-periodic boundaries, the plugin loaded."""
    xlo, xhi, ylo, yhi = box
    zlo, zhi = zbox
    return f"""units si
dimension {dimension}
atom_style sphere
atom_modify map array
boundary p p p
region box block {xlo} {xhi} {ylo} {yhi} {zlo} {zhi}
create_box {natoms_types} box
plugin load {{plugin}}
comm_modify vel yes
"""


def grain(x: float, y: float, d: float, z: float = 0.0, atom_type: int = 1) -> str:
    """One grain of diameter d at (x, y, z) with the paper's inertial density."""
    return (f"create_atoms {atom_type} single {x!r} {y!r} {z!r} units box\n"
            f"set atom $(count(all)) diameter {d!r} density {DENSITY!r}\n")


def no_contacts(cutoff: float = 0.01) -> str:
    return f"pair_style zero {cutoff}\npair_coeff * *\n"


def dump_fix_outputs(every: int, path: str = "dump.txt") -> str:
    """Per-atom output of the fix plus the total force, sorted by id."""
    return (f"dump d all custom {every} {path} id type radius x y z vx vy vz fx fy fz "
            "f_flow[1] f_flow[2] f_flow[3] f_flow[4]\n"
            "dump_modify d sort id format float %.17g\n")


def thermo_fix_vector(every: int) -> str:
    return ("thermo_style custom step time f_flow[1] f_flow[2] f_flow[3] f_flow[4] f_flow[5]\n"
            "thermo_modify format float %.17g\n"
            f"thermo {every}\n")
