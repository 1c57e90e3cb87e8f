"""contacts.limit_damping in LIGGGHTS (`limitForce on` of hooke/stiffness): two grains meeting
head-on under the calibration bed's over-damped contacts, with the contact lines of the rendered
LIGGGHTS deck, give the closed form of tests/head_on.py as LAMMPS does
(tests/workflow/test_contacts_no_pull.py): a pull with the switch off, none with it on."""

import numpy as np
import pytest

from mbs.workflow import config

from head_on import DT, STEPS, V0, collision, contact_lines, grain_diameter
from liggghts_decks import grain, header, read_dump


def deck(mode: str, limit_damping: bool) -> str:
    d = grain_diameter()
    x1, gap = 0.02, 1.0e-5
    return (header(box=(0.0, 0.06, 0.0, 0.02), ntypes=2, zbox=(0.0, 0.02), dimension=3)
            + "neighbor 5.0e-4 bin\nneigh_modify delay 0\n"
            + contact_lines(mode, limit_damping, "liggghts")
            + grain(1, x1, 0.01, d, z=0.01) + grain(2, x1 + d + gap, 0.01, d, z=0.01)
            + f"""velocity all set 0 0 0
set atom 1 vx {0.5 * V0!r}
set atom 2 vx {-0.5 * V0!r}
fix move all nve/sphere
timestep {DT!r}
dump d all custom 1 dump.txt id x vx fx
dump_modify d sort id format "%d %.17g %.17g %.17g"
run {STEPS}
""")


@pytest.mark.parametrize("mode", config.CONTACT_MODES)
def test_limit_force_stops_the_pull_in_liggghts_as_in_the_closed_form(liggghts, tmp_path, mode):
    law = collision(mode)
    d = grain_diameter()
    for limit, name in ((False, "pull"), (True, "no_pull")):
        liggghts(deck(mode, limit), name=name)
        frames = read_dump(tmp_path / name / "dump.txt")
        steps = sorted(frames)
        force = np.array([-frames[s]["fx"][0] for s in steps])
        distance = np.array([frames[s]["x"][1] - frames[s]["x"][0] for s in steps])
        speed = np.array([frames[s]["vx"][1] - frames[s]["vx"][0] for s in steps])
        if not limit:
            assert force.min() == pytest.approx(law.strongest_pull, rel=5e-3)
            assert distance[-1] < d and force[-1] < 0.0
        else:
            assert force.min() == 0.0 and force.max() > 0.0
            assert speed[-1] == pytest.approx(law.release_speed, rel=5e-3)
            assert distance[-1] > d
