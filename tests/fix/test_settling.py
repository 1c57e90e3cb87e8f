"""Terminal settling velocity in still water: the submerged weight balances quadratic drag,
w_s = sqrt(2 (s-1) g d A3 / (A2 C_D)) (model.md s2)."""

import pytest

from mbs import physics

from decks import dump_fix_outputs, grain, header, no_contacts
from lammps_output import read_dump

DIAMETERS = [0.35e-3, 1.68e-3, 4.47e-3, 5.0e-3]   # Table-1 fine, middle, coarse; calibration grain


def test_terminal_velocity_matches_analytic(lammps, tmp_path):
    deck = header(box=(0.0, 0.1, 0.0, 1.0), natoms_types=1)
    for k, d in enumerate(DIAMETERS):
        deck += grain(0.01 + 0.02 * k, 0.9, d)
    # 1.5 s of fall: several relaxation times w_s / g' even for the largest grain
    deck += no_contacts() + f"""fix flow all mbs_flow ustar 0 fluid loglaw turbulence no
fix move all nve/sphere
fix plane all enforce2d
timestep 1.0e-4
{dump_fix_outputs(15000)}run 15000
"""
    lammps(deck)
    final = read_dump(tmp_path / "run" / "dump.txt")[15000]
    for k, d in enumerate(DIAMETERS):
        expected = physics.settling_velocity(d)
        assert final["radius"][k] == pytest.approx(d / 2)
        assert final["vx"][k] == 0.0
        assert -final["vy"][k] == pytest.approx(expected, rel=0.01), f"d = {d}"
        # at terminal velocity the net vertical force vanishes: drag = submerged weight
        assert final["f_flow[4]"][k] == pytest.approx(physics.submerged_weight(d), rel=0.01)
