"""One grain in a pocket, 2-D, fluid loglaw, drag frontal, turbulence off: a mobile grain of
diameter d resting on two frozen touching grains of D = 5 mm, u* raised slowly. It rolls out over
the downstream support when the drag's moment about the pivot (the contact with that support)
exceeds the submerged weight's,

    F_x (z_c - z_p) = W' (x_p - x_c),     W' = (s - 1) rho g A3 d^3,

with F_x the frontal integral of the log law over the grain (computed here by a midpoint sum,
physics.frontal_drag, on the y_b and k_s the fix reports) acting at the centre: the fix applies
no torque from the fluid. At that onset the contact force lies along the contact normal, so
friction (mu = 0.577) does not enter. The grain has left when its centre passes the downstream
support's centre; u* is an equal-style ramp of 1 % of the predicted critical u* per 0.1 s from
0.95 of it."""

import math
import re

import pytest

from mbs import physics

from decks import grain, header, thermo_fix_vector
from lammps_output import read_thermo

D = 5.0e-3                 # the supports
Z_SUPPORT = 0.02           # height of their centres, m
DT = 1.0e-5
RAMP = 0.01 / 0.1          # of the predicted u*, per second
START = 0.95


def pocket_deck(d: float, ustar: str, steps: int) -> str:
    r, big = d / 2, D / 2
    z_c = Z_SUPPORT + math.sqrt((big + r) ** 2 - big ** 2)
    deck = header(box=(-0.05, 0.05, 0.0, 0.3))
    deck += grain(-big, Z_SUPPORT, D) + grain(big, Z_SUPPORT, D) + grain(0.0, z_c, d)
    deck += f"""group supports id 1 2
group mobile id 3
pair_style granular
pair_coeff * * hooke 1.0e4 0.5 tangential linear_history 4.0e3 0.5 {physics.FRICTION_COEFF}
{ustar}
fix flow all mbs_flow ustar v_ustar turbulence no surface highest fluid loglaw drag frontal
fix move mobile nve/sphere
fix plane all enforce2d
timestep {DT}
variable xc equal x[3]
fix halt all halt 100 v_xc > {big} error continue
{thermo_fix_vector(100).replace("f_flow[5]", "f_flow[5] v_xc")}run {steps}
"""
    return deck


def hand_value(d: float, y_b: float, k_s: float) -> float:
    """The critical u* of the moment balance about the downstream pivot."""
    r, big = d / 2, D / 2
    rise = math.sqrt((big + r) ** 2 - big ** 2)          # centre above the supports' centres
    z_c = Z_SUPPORT + rise
    lever_weight = big * r / (big + r)                   # x_p - x_c
    lever_drag = rise * r / (big + r)                    # z_c - z_p
    unit, _ = physics.frontal_drag(
        z_c, r, lambda z: physics.log_law_velocity(z - y_b, 1.0, k_s), points=20000)
    return math.sqrt(physics.submerged_weight(d) * lever_weight / (lever_drag * unit))


@pytest.mark.parametrize("ratio", [0.5, 1.0, 2.0])
def test_grain_leaves_the_pocket_at_the_moment_balance(lammps, tmp_path, ratio):
    d = ratio * D
    # the bed level and roughness the fix reports for the grain at rest in its pocket
    lammps(pocket_deck(d, "variable ustar equal 0.0", 0), name="rest")
    rest = read_thermo(tmp_path / "rest" / "log.lammps")[0]
    predicted = hand_value(d, rest["f_flow[1]"], rest["f_flow[2]"])

    ramp = f"variable ustar equal {predicted * START!r}+{predicted * RAMP!r}*time"
    steps = int(round(2.0 * (1.0 - START) / RAMP / DT))       # up to twice the time to the hand value
    lammps(pocket_deck(d, ramp, steps), name="ramp")
    log = (tmp_path / "ramp" / "log.lammps").read_text()
    assert read_thermo(tmp_path / "ramp" / "log.lammps")[0]["f_flow[1]"] == rest["f_flow[1]"]
    halted = re.search(r"Fix halt condition for fix-id halt met on step (\d+)", log)
    assert halted, "the grain did not leave the pocket by twice the time to the hand value"
    measured = predicted * (START + RAMP * int(halted.group(1)) * DT)
    print(f"d/D {ratio}: critical u* {measured:.5f} m/s, hand value {predicted:.5f} "
          f"({measured / predicted - 1:+.2%})")
    assert measured == pytest.approx(predicted, rel=0.05)
    # and not before the flow reached the hand value: it rested in the pocket until then
    assert measured > predicted
