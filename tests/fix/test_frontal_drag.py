"""drag frontal and drag volume against independent quadratures: a grain held in the log law over
a fixed row feels 0.5 rho C_D int |U| U w dz over its frontal disc (or the drag of U averaged over
its volume); a grain wholly below z0 feels only the drag of its own motion, in closed form; and
in fluid rans the cells' drag is the grains' (action = reaction)."""

import math

import numpy as np
import pytest

from mbs import physics

from decks import dump_fix_outputs, grain, header, no_contacts, thermo_fix_vector
from lammps_output import read_dump, read_thermo

USTAR, D_BED, N_BED, Y_BED = 0.05, 5.0e-3, 10, 0.1


def row_and_probe(x: float, y: float, d: float, drag: str, velocity: str = "") -> str:
    """N_BED touching grains in a row and one probe grain; nothing is integrated."""
    deck = header(box=(0.0, N_BED * D_BED, 0.0, 0.3))
    for k in range(N_BED):
        deck += grain((k + 0.5) * D_BED, Y_BED, D_BED)
    deck += grain(x, y, d) + no_contacts()
    deck += velocity
    deck += (f"fix flow all mbs_flow ustar {USTAR} fluid loglaw turbulence no seed 4 surface highest "
             f"drag {drag}\ntimestep 1.0e-5\n{thermo_fix_vector(1)}{dump_fix_outputs(1)}run 0\n")
    return deck


def log_law(vector):
    y_b, k_s = vector["f_flow[1]"], vector["f_flow[2]"]
    return lambda y: physics.log_law_velocity(y - y_b, USTAR, k_s)


@pytest.mark.parametrize("height", [-1.0e-3, 0.2e-3, 1.0e-3, 3.0e-3, 10.0e-3])
def test_frontal_drag_is_the_integral_over_the_frontal_disc(lammps, tmp_path, height):
    d = 2.0e-3
    lammps(row_and_probe(0.0125, Y_BED + height, d, "frontal"))
    vector = read_thermo(tmp_path / "run" / "log.lammps")[0]
    frame = read_dump(tmp_path / "run" / "dump.txt")[0]
    expected, _ = physics.frontal_drag(Y_BED + height, d / 2, log_law(vector))
    # the fix's 6 Gauss nodes against a 4000-slice midpoint sum
    assert frame["f_flow[3]"][N_BED] == pytest.approx(expected, rel=2e-3)
    assert frame["fx"][N_BED] == frame["f_flow[3]"][N_BED]
    assert frame["fy"][N_BED] == pytest.approx(-physics.submerged_weight(d), rel=1e-12)
    assert frame["f_flow[4]"][N_BED] == 0.0       # no lift, as in the paper

def test_volume_drag_is_that_of_the_volume_averaged_log_law(lammps, tmp_path):
    d, y = 2.0e-3, Y_BED + 1.5e-3
    lammps(row_and_probe(0.0125, y, d, "volume"))
    vector = read_thermo(tmp_path / "run" / "log.lammps")[0]
    frame = read_dump(tmp_path / "run" / "dump.txt")[0]
    r, points = d / 2, 4000
    u = (np.arange(points) + 0.5) / points * 2 - 1
    weights = 0.75 * (1 - u ** 2) * 2 / points
    mean = float(np.sum(weights * np.array([log_law(vector)(y + r * s) for s in u])))
    assert frame["f_flow[1]"][N_BED] == pytest.approx(mean, rel=1e-3)
    drag = 0.5 * physics.RHO_WATER * physics.DRAG_COEFF * mean ** 2 * physics.A2 * d * d
    assert frame["f_flow[3]"][N_BED] == pytest.approx(drag, rel=2e-3)


@pytest.mark.parametrize("drag", ["frontal", "volume"])
def test_grain_below_z0_feels_the_drag_of_its_own_motion(lammps, tmp_path, drag):
    d, vx, vy = 1.0e-3, 0.02, -0.01
    # a 1 mm grain whose top lies 2 mm below the bed level, moving: still water around it
    lammps(row_and_probe(0.0125, Y_BED - 3.0e-3, d, drag,
                         velocity=f"velocity all set 0 0 0\nset atom {N_BED + 1} vx {vx} vy {vy}\n"))
    frame = read_dump(tmp_path / "run" / "dump.txt")[0]
    c = 0.5 * physics.RHO_WATER * physics.DRAG_COEFF * math.hypot(vx, vy) * physics.A2 * d * d
    assert frame["f_flow[1]"][N_BED] == 0.0 and frame["f_flow[2]"][N_BED] == 0.0
    assert frame["f_flow[3]"][N_BED] == pytest.approx(-c * vx, rel=1e-12)
    assert frame["f_flow[4]"][N_BED] == pytest.approx(-c * vy, rel=1e-12)
