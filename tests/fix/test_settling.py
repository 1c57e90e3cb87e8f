"""Terminal settling velocity in still water: the submerged weight balances quadratic drag,
w_s = sqrt(2 (s-1) g d A3 / (A2 C_D)) (model.md s2); with the solved flow's cd_law newton_stokes
(C_D = 0.44 + 24.4/Re_p) the positive root of 0.5 rho A2 d^2 (0.44 w^2 + 24.4 nu w / d) = W'."""

import pytest

from mbs import physics

from decks import dump_fix_outputs, grain, header, no_contacts
from lammps_output import read_dump

DIAMETERS = [0.35e-3, 1.68e-3, 4.47e-3, 5.0e-3]   # Table-1 fine, middle, coarse; calibration grain


def fall(lammps, tmp_path, flow: str) -> dict:
    """The grains of DIAMETERS after 1.5 s of fall in still water (several relaxation times
    w_s / g' even for the largest grain) under the fix line's `flow` keywords."""
    deck = header(box=(0.0, 0.1, 0.0, 1.0), natoms_types=1)
    for k, d in enumerate(DIAMETERS):
        deck += grain(0.01 + 0.02 * k, 0.9, d)
    deck += no_contacts() + f"""fix flow all mbs_flow ustar 0 turbulence no {flow}
fix move all nve/sphere
fix plane all enforce2d
timestep 1.0e-4
{dump_fix_outputs(15000)}run 15000
"""
    lammps(deck)
    return read_dump(tmp_path / "run" / "dump.txt")[15000]


def test_terminal_velocity_matches_analytic(lammps, tmp_path):
    final = fall(lammps, tmp_path, "fluid loglaw")
    for k, d in enumerate(DIAMETERS):
        expected = physics.settling_velocity(d)
        assert final["radius"][k] == pytest.approx(d / 2)
        assert final["vx"][k] == 0.0
        assert -final["vy"][k] == pytest.approx(expected, rel=0.01), f"d = {d}"
        # at terminal velocity the net vertical force vanishes: drag = submerged weight
        assert final["f_flow[4]"][k] == pytest.approx(physics.submerged_weight(d), rel=0.01)


def test_terminal_velocity_with_the_reynolds_number_law(lammps, tmp_path):
    # still water (u* 0): the column's U stays 0 and the grains fall through it
    final = fall(lammps, tmp_path, "fluid rans cd_law newton_stokes drag centre bottom 0")
    for k, d in enumerate(DIAMETERS):
        expected = physics.settling_velocity_newton_stokes(d)
        # Re_p at w_s from 9 (the 0.35 mm grain, C_D 3.1) to 1000 (5 mm, C_D 0.46)
        assert -final["vy"][k] == pytest.approx(expected, rel=0.01), f"d = {d}"
        assert final["f_flow[4]"][k] == pytest.approx(physics.submerged_weight(d), rel=0.01)
