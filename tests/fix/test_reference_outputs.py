"""The fix's existing modes reproduce, to the bit, the outputs of the code they came from.

The files under reference/ were written by the plugin of commit f1ab88e (before the fluid
column moved out of the fix and before the `drag` keyword), from the decks below with an empty
`drag` setting. They are inputs of this test, never its outputs: do not regenerate them with
the current code. Today's fix runs the same decks with the rule that reproduces the old one in
each mode (`drag centre` under `fluid loglaw`, `drag volume` under `fluid rans`): dumps (forces
and per-atom outputs at full precision), thermo (the global vector) and the fluid profile must be
identical, character for character.
"""

from pathlib import Path

import pytest

from decks import DENSITY

REFERENCE = Path(__file__).resolve().parent / "reference"

# (name, dimension, fluid, extra keywords): loglaw and rans in 2-D and 3-D, with turbulence,
# contacts and moving grains; the 3-D rans case also exercises the hindrance
CASES = [
    ("loglaw_2d", 2, "loglaw", ""),
    ("rans_2d", 2, "rans", ""),
    ("loglaw_3d", 3, "loglaw", "shelter below"),
    ("rans_3d", 3, "rans", "hindrance 3.1"),
]
OLD_RULE = {"loglaw": "centre", "rans": "volume"}
# the rest of the model the references were written with, named (the fix's defaults now differ)
BEFORE_RULES = "surface packed cd_law constant lift 0 profile_bottom no"


def deck(dimension: int, fluid: str, extra: str, drag: str) -> str:
    """A block of mixed grains in contact, falling under a strong flow onto a frozen wall."""
    if dimension == 2:
        geometry = """dimension 2
boundary p f p
region box block 0 0.03 0 0.05 -0.001 0.001
create_box 2 box
lattice sq 0.0019
region cloud block 0 0.03 0.004 0.016 -0.001 0.001 units box
"""
        wall, enforce = "yplane 0.0 NULL", "fix plane all enforce2d\n"
    else:
        geometry = """dimension 3
boundary p p f
region box block 0 0.012 0 0.008 0 0.05
create_box 2 box
lattice sc 0.0019
region cloud block 0 0.012 0 0.008 0.004 0.012 units box
"""
        wall, enforce = "zplane 0.0 NULL", ""
    profile = ("fix prof all ave/time 100 1 100 f_flow[1] f_flow[2] f_flow[3] f_flow[4] f_flow[5] "
               "mode vector file prof.txt format \" %.17g\"\n") if fluid == "rans" else ""
    return f"""units si
atom_style sphere
atom_modify map array
{geometry}plugin load {{plugin}}
comm_modify vel yes
create_atoms 1 region cloud
set type 1 type/fraction 2 0.4 7
set type 1 diameter 0.002 density {DENSITY}
set type 2 diameter 0.0012 density {DENSITY}
velocity all create 1.0e-9 5 loop geom
pair_style granular
pair_coeff * * hooke 200.0 0.02 tangential linear_history 80.0 0.0 0.577 damping velocity
fix wall all wall/gran granular hooke 200.0 0.02 tangential linear_history 80.0 0.0 0.577 damping velocity {wall}
fix flow all mbs_flow ustar 0.1 turbulence_interval 7 seed 99 fluid {fluid} coupling_every 3 surface_every 4 depth 0.04 {extra} {drag} {BEFORE_RULES}
fix move all nve/sphere
{enforce}timestep 2.0e-6
dump d all custom 100 dump.txt id type radius x y z vx vy vz fx fy fz f_flow[1] f_flow[2] f_flow[3] f_flow[4]
dump_modify d sort id format float %.17g
{profile}thermo_style custom step f_flow[1] f_flow[2] f_flow[3] f_flow[4] f_flow[5] f_flow[6] f_flow[7] f_flow[8]
thermo_modify format float %.17g
thermo 10
run 300
"""


def thermo_lines(log: Path) -> list[str]:
    """The thermo block of a log, verbatim (the timing lines after it vary)."""
    lines = log.read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.split()[:2] == ["Step", "f_flow[1]"])
    end = next(i for i in range(start, len(lines)) if lines[i].startswith("Loop time"))
    return lines[start:end]


def outputs(folder: Path) -> dict[str, list[str]]:
    """A run's dump, thermo block and profile (a reference folder keeps the thermo block alone)."""
    thermo = folder / "thermo.txt"
    found = {"dump": (folder / "dump.txt").read_text().splitlines(),
             "thermo": thermo.read_text().splitlines() if thermo.exists()
             else thermo_lines(folder / "log.lammps")}
    if (folder / "prof.txt").exists():
        found["profile"] = (folder / "prof.txt").read_text().splitlines()
    return found


@pytest.mark.parametrize("name,dimension,fluid,extra", CASES)
def test_outputs_equal_those_of_the_code_before_the_drag_rules(lammps, tmp_path, name, dimension,
                                                              fluid, extra):
    lammps(deck(dimension, fluid, extra, f"drag {OLD_RULE[fluid]}"))
    new = outputs(tmp_path / "run")
    old = outputs(REFERENCE / name)
    assert sorted(new) == sorted(old)
    for kind in old:
        assert len(new[kind]) == len(old[kind]), kind
        for line_new, line_old in zip(new[kind], old[kind]):
            assert line_new == line_old, kind
