"""A packed bed of the project's own packing (`mbs pack`), frozen under clear water: the deck,
its run and what it reports (the fluid profile, each grain's drag, the fix's vector), shared by
the clear-water test (tests/fix/test_clear_water_packed_beds.py) and bench/drag_velocity.py.
Nothing is integrated; turbulence is off."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lammps_output import read_ave_time_vector, read_dump, read_thermo
from mbs import geometry, installation
from mbs.io.datafile import read_data_atoms

DEPTH = 0.2      # flow depth, m: the workflow's default (flow.depth)


@dataclass(frozen=True)
class FrozenRun:
    dimension: int
    d: float                 # grain diameter, m
    ustar: float
    crest: float             # crest envelope, m
    crest_grains: np.ndarray   # indices (into the dump's rows) of the grains whose tops make it
    grains: dict             # the dump's columns of the mobile grains (sorted by id)
    vector: dict             # the fix's global vector (thermo row)
    profile: np.ndarray | None   # rans: z, U, phi, F_p, nu_t per cell

    def velocity_at(self, height: float) -> float:
        """The solved U at a height above the crest envelope (linear between cell centres)."""
        z, u = self.profile[:, 0], self.profile[:, 1]
        return float(np.interp(self.crest + height, z, u))


def deck(bed_data: Path, dimension: int, ustar: float, fluid: str, drag: str) -> str:
    boundary = "p f p" if dimension == 2 else "p p f"
    profile = ("fix prof all ave/time 1 1 1 f_flow[1] f_flow[2] f_flow[3] f_flow[4] f_flow[5] "
               "mode vector file prof.txt format \" %.17g\"\n") if fluid == "rans" else ""
    return f"""units si
dimension {dimension}
atom_style sphere
atom_modify map array
boundary {boundary}
read_data {bed_data}
plugin load {installation.plugin_path()}
comm_modify vel yes
group mobile type 1
pair_style zero 0.01
pair_coeff * *
fix flow mobile mbs_flow ustar {ustar!r} depth {DEPTH} turbulence no fluid {fluid} drag {drag}
timestep 1.0e-5
dump d mobile custom 1 dump.txt id x y z radius f_flow[1] f_flow[2] f_flow[3] f_flow[4]
dump_modify d sort id format float %.17g
{profile}thermo_style custom step f_flow[1] f_flow[2] f_flow[3] f_flow[8]
thermo_modify format float %.17g
thermo 1
run 1
"""


def frozen_run(bed_dir: Path, workdir: Path, dimension: int, ustar: float, fluid: str, drag: str,
               run: Callable[[str, Path], object]) -> FrozenRun:
    """Run the frozen bed of `bed_dir` (bed.data of `mbs pack`) with `run(deck, workdir)` (lmp
    on the deck in that folder, log.lammps there) and read what it reports."""
    atoms = read_data_atoms(bed_dir / "bed.data")
    mobile = atoms[atoms["type"] == 1]
    d = float(mobile["diameter"][0])
    run(deck(bed_dir / "bed.data", dimension, ustar, fluid, drag), workdir)
    grains = read_dump(workdir / "dump.txt")[1]
    vertical = "y" if dimension == 2 else "z"
    top = grains[vertical] + grains["radius"]
    length, width = box_size(bed_dir / "bed.data")
    crest, crest_grains = geometry.crest_envelope(
        grains["x"], top, length, d, y=grains["y"] if dimension == 3 else None,
        width=width if dimension == 3 else 0.0)
    profile = None
    if fluid == "rans":
        blocks = read_ave_time_vector(workdir / "prof.txt")
        profile = blocks[max(blocks)]
    return FrozenRun(dimension, d, ustar, crest, crest_grains, grains,
                     read_thermo(workdir / "log.lammps")[-1], profile)


def box_size(bed_data: Path) -> tuple[float, float]:
    """(length, width) of a data file's box: x extent, and y extent (the 3-D width)."""
    extent = {}
    for line in bed_data.read_text().splitlines()[:20]:
        fields = line.split()
        if len(fields) == 4 and fields[2].endswith("lo") and fields[3].endswith("hi"):
            extent[fields[2][0]] = float(fields[1]) - float(fields[0])
    return extent["x"], extent["y"]
