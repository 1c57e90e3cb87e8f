"""drag centre: drag on grains held still above a fixed bed, against 0.5 rho C_D |U| U A2 d^2 with
U from the log law at the centre over the bed level and roughness the fix reports; and the
sheltering rules (which apply with this rule only)."""

import math

import pytest

from mbs import physics

from decks import dump_fix_outputs, grain, header, no_contacts, thermo_fix_vector
from lammps_output import read_dump, read_thermo

USTAR = 0.05
D_BED = 5.0e-3       # a flat row of bed grains, centres at y = 0.1
N_BED = 10
Y_BED = 0.1


def bed_and_probes(probes, shelter="exposed", turbulence="no"):
    """N_BED touching grains in a row, plus probe grains (x, y, d); nothing is integrated."""
    deck = header(box=(0.0, N_BED * D_BED, 0.0, 0.3))
    for k in range(N_BED):
        deck += grain((k + 0.5) * D_BED, Y_BED, D_BED)
    for x, y, d in probes:
        deck += grain(x, y, d)
    # surface highest: the paper's rule, so the probes count in the surface band
    deck += no_contacts() + f"""fix flow all mbs_flow ustar {USTAR} fluid loglaw turbulence {turbulence} shelter {shelter} seed 4 surface highest drag centre
timestep 1.0e-5
{thermo_fix_vector(1)}{dump_fix_outputs(1)}run 0
"""
    return deck


def drag(u_rel: float, d: float) -> float:
    return 0.5 * physics.RHO_WATER * physics.DRAG_COEFF * abs(u_rel) * u_rel * physics.A2 * d * d


def test_drag_on_held_grain_follows_log_law(lammps, tmp_path):
    d, height = 2.0e-3, 3.0e-3
    lammps(bed_and_probes([(0.0125, Y_BED + height, d)]))
    vector = read_thermo(tmp_path / "run" / "log.lammps")[0]
    frame = read_dump(tmp_path / "run" / "dump.txt")[0]

    # surface band = one largest diameter below the top: every grain here
    y_b = (N_BED * Y_BED + Y_BED + height) / (N_BED + 1)
    # k_s weighted by disc area (2-D): sum d^3 / sum d^2
    k_s = (N_BED * D_BED ** 3 + d ** 3) / (N_BED * D_BED ** 2 + d ** 2)
    assert vector["f_flow[1]"] == pytest.approx(y_b, rel=1e-12)
    assert vector["f_flow[2]"] == pytest.approx(k_s, rel=1e-12)
    assert vector["f_flow[3]"] == pytest.approx(Y_BED + height, rel=1e-12)
    assert vector["f_flow[4]"] == pytest.approx(USTAR)
    assert vector["f_flow[5]"] == N_BED + 1

    z = Y_BED + height - y_b
    u_mean = physics.log_law_velocity(z, USTAR, k_s)
    assert u_mean == pytest.approx(USTAR * (math.log(z / k_s) / 0.4 + 8.5))
    probe = N_BED
    assert frame["f_flow[1]"][probe] == pytest.approx(u_mean, rel=1e-12)
    assert frame["f_flow[2]"][probe] == 0.0
    assert frame["f_flow[3]"][probe] == pytest.approx(drag(u_mean, d), rel=1e-12)
    # the total force is the drag plus the submerged weight: nothing else acts
    assert frame["fx"][probe] == pytest.approx(drag(u_mean, d), rel=1e-12)
    assert frame["fy"][probe] == pytest.approx(-physics.submerged_weight(d), rel=1e-12)
    # bed grains sit below z0 = k_s exp(-kappa A_r): no mean flow reaches them
    assert all(frame["f_flow[1]"][:N_BED] == 0.0)


@pytest.mark.parametrize("shelter, factor", [("none", 1.0), ("below", 1.0), ("exposed", 0.75)])
def test_shelter_scales_the_fluid_velocity_of_a_half_buried_grain(lammps, tmp_path, shelter, factor):
    # a 2 mm grain whose centre is 0.5 mm above the bed level: 3/4 of its height is exposed
    d = 2.0e-3
    n = N_BED + 1
    y = Y_BED + 0.5e-3 * n / (n - 1)          # so that y - y_b = 0.5 mm exactly
    lammps(bed_and_probes([(0.0125, y, d)], shelter=shelter))
    vector = read_thermo(tmp_path / "run" / "log.lammps")[0]
    frame = read_dump(tmp_path / "run" / "dump.txt")[0]
    z = y - vector["f_flow[1]"]
    assert z == pytest.approx(0.5e-3, rel=1e-9)
    u_mean = physics.log_law_velocity(z, USTAR, vector["f_flow[2]"])
    assert u_mean > 0.0
    assert frame["f_flow[1]"][N_BED] == pytest.approx(factor * u_mean, rel=1e-12)
    assert frame["f_flow[3]"][N_BED] == pytest.approx(drag(factor * u_mean, d), rel=1e-12)


@pytest.mark.parametrize("shelter, shaken", [("none", True), ("below", False), ("exposed", False)])
def test_buried_grain_sees_turbulence_only_without_shelter(lammps, tmp_path, shelter, shaken):
    # a 1 mm grain whose top lies 2 mm below the bed level
    lammps(bed_and_probes([(0.0125, Y_BED - 3.0e-3, 1.0e-3)], shelter=shelter, turbulence="yes"))
    frame = read_dump(tmp_path / "run" / "dump.txt")[0]
    buried = N_BED
    seen = (frame["f_flow[1]"][buried], frame["f_flow[2]"][buried])
    assert (seen != (0.0, 0.0)) == shaken
