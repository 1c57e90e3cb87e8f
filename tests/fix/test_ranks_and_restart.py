"""The forcing is the same on 1 and 2 MPI ranks, and a restart continues the same sequence:
draws are keyed on (seed, atom ID, step / interval), never on rank or history."""

import numpy as np
import pytest

from decks import DENSITY, dump_fix_outputs, grain, header, no_contacts

COLUMNS = ["fx", "fy", "f_flow[1]", "f_flow[2]", "f_flow[3]", "f_flow[4]"]


FLUIDS = ["loglaw", "rans"]


def falling_bed_deck(steps: int, fluid: str = "loglaw") -> str:
    """A lattice of mixed grains, pressed together and falling under flow onto a wall."""
    deck = f"""units si
dimension 2
atom_style sphere
atom_modify map array
boundary p f p
region box block 0 0.04 0 0.05 -0.001 0.001
create_box 2 box
plugin load {{plugin}}
comm_modify vel yes
lattice sq 0.0019   # 2 mm grains overlap their neighbours: contacts from step 0
region cloud block 0 0.04 0.004 0.03 -0.001 0.001 units box
create_atoms 1 region cloud
set type 1 type/fraction 2 0.4 7
set type 1 diameter 0.002 density {DENSITY}
set type 2 diameter 0.0012 density {DENSITY}
velocity all create 1.0e-9 5 loop geom
pair_style granular
pair_coeff * * hooke 200.0 0.02 tangential linear_history 80.0 0.0 0.577 damping velocity
fix wall all wall/gran granular hooke 200.0 0.02 tangential linear_history 80.0 0.0 0.577 damping velocity yplane 0.0 NULL
fix flow all mbs_flow ustar 0.05 turbulence_interval 5 seed 99 fluid {fluid} coupling_every 3
fix move all nve/sphere
fix plane all enforce2d
timestep 2.0e-6
{dump_fix_outputs(10)}run {steps}
"""
    return deck


@pytest.mark.mpi
@pytest.mark.parametrize("fluid", FLUIDS)
def test_same_forces_on_one_and_two_ranks(lammps, tmp_path, fluid):
    from lammps_output import read_dump
    lammps(falling_bed_deck(30, fluid), np=1, name="np1")
    lammps(falling_bed_deck(30, fluid), np=2, name="np2")
    one = read_dump(tmp_path / "np1" / "dump.txt")
    two = read_dump(tmp_path / "np2" / "dump.txt")
    assert sorted(one) == sorted(two) == [0, 10, 20, 30]
    assert one[0]["id"].size > 100
    for step in one:
        for column in COLUMNS:
            a, b = one[step][column], two[step][column]
            scale = np.abs(a).max()
            if fluid == "rans" and column == "f_flow[2]":
                # the lattice is denser than phi_max: no eddy viscosity, no fluctuation in it
                assert scale == 0.0 and np.all(b == 0.0)
                continue
            assert scale > 0.0, column
            # same physics and draws; only the order of floating-point sums may differ
            np.testing.assert_allclose(b, a, rtol=0, atol=1e-9 * scale, err_msg=f"{column} @ {step}")


def held_grains_deck(part: str, fluid: str = "loglaw") -> str:
    """Grains held in place (not integrated): their forcing depends on the step only."""
    deck = header(box=(0.0, 0.05, 0.0, 0.05)) if part != "second" else """units si
dimension 2
atom_modify map array
plugin load {plugin}
read_restart half.restart
"""
    if part != "second":
        for k in range(12):
            deck += grain(0.002 + 0.004 * k, 0.010 + 0.0003 * k, 1.0e-3 + 1.0e-4 * k)
    deck += no_contacts()
    # the second half names no seed: the fix takes it from the restart file
    seed = "" if part == "second" else "seed 777"
    deck += (f"fix flow all mbs_flow ustar 0.03 turbulence_interval 4 band 0.01 shelter none {seed} "
             f"fluid {fluid} coupling_every 4\n")
    deck += "timestep 1.0e-5\n" + dump_fix_outputs(3)
    if part == "whole":
        return deck + "run 60\n"
    if part == "first":
        return deck + "run 30\nwrite_restart half.restart\n"
    return deck + "run 30\n"


@pytest.mark.parametrize("fluid", FLUIDS)
def test_restart_continues_the_same_turbulence_sequence(lammps, tmp_path, fluid):
    """In fluid rans the restart file also carries the fluid profile, coupled on steps that are
    multiples of 4 (30 is not one: the resumed run starts between two fluid steps)."""
    from lammps_output import read_dump
    lammps(held_grains_deck("whole", fluid), name="whole")
    lammps(held_grains_deck("first", fluid), name="split")
    lammps(held_grains_deck("second", fluid), name="split")
    whole = read_dump(tmp_path / "whole" / "dump.txt")
    resumed = read_dump(tmp_path / "split" / "dump.txt")   # the second run rewrote the dump
    assert min(resumed) == 30 and max(resumed) == 60
    for step in resumed:
        for column in COLUMNS[2:]:
            assert np.array_equal(resumed[step][column], whole[step][column]), f"{column} @ {step}"
    # and the sequence did change over the run: the test would catch a frozen generator
    assert not np.array_equal(whole[30]["f_flow[2]"], whole[60]["f_flow[2]"])


def test_restart_with_another_depth_is_refused(lammps, tmp_path):
    """The fluid grid of a restart file ends at its free surface: another depth cannot resume it."""
    lammps(held_grains_deck("first", "rans"), name="split")
    deck = held_grains_deck("second", "rans").replace("fluid rans", "fluid rans depth 0.1")
    proc = lammps(deck, name="split", check=False)
    assert proc.returncode != 0
    assert "fix mbs_flow depth 0.1 differs from the restart file's 0.2" in proc.stdout
