"""contacts.limit_damping: two grains meeting head-on under the calibration bed's over-damped
contacts (pair damping ratio 1.84), in real LAMMPS with the contact lines of the rendered deck.
With the switch off the dashpot pulls the separating pair together (the closed form of
tests/head_on.py: the force turns negative and the pair never separates); with it on the normal
force is never negative and the pair leaves at the closed form's release speed."""

import numpy as np
import pytest

from mbs import physics
from mbs.io.dump import read_columns
from mbs.workflow import config

from head_on import DT, STEPS, V0, collision, contact_lines, grain_diameter



def deck(mode: str, limit_damping: bool) -> str:
    d = grain_diameter()
    x1, gap = 0.02, 1.0e-5
    return f"""units si
dimension 3
atom_style sphere
atom_modify map array
boundary p p p
region box block 0.0 0.06 0.0 0.02 0.0 0.02
create_box 2 box
comm_modify vel yes
neighbor 5.0e-4 bin
neigh_modify delay 0
create_atoms 1 single {x1!r} 0.01 0.01 units box
create_atoms 1 single {x1 + d + gap!r} 0.01 0.01 units box
set type 1 diameter {d!r} density {physics.inertial_density()!r}
{contact_lines(mode, limit_damping, "lammps")}velocity all set 0 0 0
set atom 1 vx {0.5 * V0!r}
set atom 2 vx {-0.5 * V0!r}
fix move all nve/sphere
timestep {DT!r}
dump d all custom 1 dump.txt id x vx fx
dump_modify d sort id format float %.17g
run {STEPS}
"""


def normal_force(frames) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(contact force pushing the grains apart, centre distance, separating speed) per step:
    the only force on grain 1 (at the smaller x) is the contact's, -F_n along x."""
    steps = sorted(frames)
    force = np.array([-frames[s]["fx"][0] for s in steps])
    distance = np.array([frames[s]["x"][1] - frames[s]["x"][0] for s in steps])
    speed = np.array([frames[s]["vx"][1] - frames[s]["vx"][0] for s in steps])
    return force, distance, speed


@pytest.mark.parametrize("mode", config.CONTACT_MODES)
def test_an_over_damped_dashpot_pulls_the_pair_together_unless_the_force_is_clipped(lammps, tmp_path, mode):
    law = collision(mode)
    assert law.zeta == pytest.approx(1.3 * np.sqrt(2.0), rel=1e-9)     # alpha_cn sqrt(2)
    d = grain_diameter()

    lammps(deck(mode, False), name="pull")
    force, distance, speed = normal_force(read_columns(tmp_path / "pull" / "dump.txt"))
    # attracts: the strongest pull is the closed form's, and the pair is still held at the end
    force_pull = force.min()
    assert force_pull == pytest.approx(law.strongest_pull, rel=5e-3)
    assert law.strongest_pull < 0.0
    assert distance[-1] < d and force[-1] < 0.0

    lammps(deck(mode, True), name="no_pull")
    force, distance, speed = normal_force(read_columns(tmp_path / "no_pull" / "dump.txt"))
    # never attracts: the force is clipped at exactly zero once the dashpot would pull
    assert force.min() == 0.0 and force.max() > 0.0
    touching = np.nonzero(force > 0.0)[0]
    released = touching[-1] + 1
    assert (released - touching[0]) * DT == pytest.approx(law.release_time, abs=2 * DT)
    print(f"{mode}: strongest pull {force_pull:.6g} N (closed form {law.strongest_pull:.6g}), "
          f"release speed {speed[-1]:.6g} m/s (closed form {law.release_speed:.6g})")
    assert speed[-1] == pytest.approx(law.release_speed, rel=5e-3)
    assert np.all(speed[released:] == speed[-1])          # no force after the release
    assert distance[-1] > d
