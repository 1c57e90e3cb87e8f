"""Monte-Carlo turbulence: Gaussian u', v' with Nezu's rms 2.30 u* and 1.27 u* times exp(-z/h),
mean zero, held for `interval` steps and redrawn exactly at multiples of it (read at the grains'
centres: drag centre, no sheltering; under the other rules the same draw enters the drag)."""

import numpy as np
import pytest

from mbs import physics

from decks import dump_fix_outputs, grain, header, no_contacts, thermo_fix_vector
from lammps_output import read_dump, read_thermo

USTAR = 0.04
INTERVAL = 7
N_GRAINS = 2000
N_DRAWS = 4


def probe_deck(n_grains: int, steps: int, dump_every: int, drag: str = "centre",
               interval: str = f"turbulence_interval {INTERVAL}", dt: float = 1.0e-5) -> str:
    """Grains held still at heights spread over 0.3 m; all of them form the 'surface' (band 1 m),
    so y_b is their mean height and the heights above it span about -0.15..0.15 m."""
    rng = np.random.default_rng(11)
    deck = header(box=(0.0, 1.0, 0.0, 0.4))
    heights = rng.uniform(0.02, 0.32, n_grains)
    for k, h in enumerate(heights):
        deck += grain((k + 0.5) / n_grains, float(h), 1.0e-3)
    deck += no_contacts(1e-4) + f"""fix flow all mbs_flow ustar {USTAR} fluid loglaw {interval} band 1.0 shelter none seed 2024 drag {drag}
timestep {dt!r}
{thermo_fix_vector(dump_every)}{dump_fix_outputs(dump_every)}run {steps}
"""
    return deck


def test_fluctuations_have_nezu_rms_profile_and_zero_mean(lammps, tmp_path):
    lammps(probe_deck(N_GRAINS, INTERVAL * (N_DRAWS - 1), INTERVAL))
    rows = read_thermo(tmp_path / "run" / "log.lammps")
    frames = read_dump(tmp_path / "run" / "dump.txt")
    assert len(frames) == N_DRAWS
    xi_u, xi_v, heights = [], [], []
    for row, frame in zip(rows, frames.values()):
        z = frame["y"] - row["f_flow[1]"]
        mean = np.array([physics.log_law_velocity(zk, USTAR, row["f_flow[2]"]) for zk in z])
        scale = USTAR * np.exp(-np.maximum(z, 0.0) / physics.FLOW_DEPTH)
        xi_u.append((frame["f_flow[1]"] - mean) / scale)
        xi_v.append(frame["f_flow[2]"] / scale)
        heights.append(z)
    xi_u, xi_v, z = map(np.concatenate, (xi_u, xi_v, heights))
    n = xi_u.size
    # mean zero within 4 standard errors; rms within 4 standard errors of the rms (sigma/sqrt(2n))
    assert abs(xi_u.mean()) < 4 * physics.NEZU_U_RMS / np.sqrt(n)
    assert abs(xi_v.mean()) < 4 * physics.NEZU_V_RMS / np.sqrt(n)
    assert xi_u.std() == pytest.approx(physics.NEZU_U_RMS, abs=4 * physics.NEZU_U_RMS / np.sqrt(2 * n))
    assert xi_v.std() == pytest.approx(physics.NEZU_V_RMS, abs=4 * physics.NEZU_V_RMS / np.sqrt(2 * n))
    # the exp(-z/h) profile: the normalised rms is the same high above the bed and near it
    high, low = z > 0.07, (z > 0.0) & (z < 0.03)
    for part in (high, low):
        m = part.sum()
        assert xi_u[part].std() == pytest.approx(physics.NEZU_U_RMS, abs=4 * physics.NEZU_U_RMS / np.sqrt(2 * m))
    # u' and v' are independent, and so are successive draws of one grain
    assert abs(np.corrcoef(xi_u, xi_v)[0, 1]) < 4 / np.sqrt(n)
    per_draw = xi_v.reshape(N_DRAWS, N_GRAINS)
    assert abs(np.corrcoef(per_draw[0], per_draw[1])[0, 1]) < 4 / np.sqrt(N_GRAINS)
    # Gaussian: the fourth moment is 3 sigma^4 (a uniform draw would give 1.8)
    kurtosis = np.mean(xi_v ** 4) / np.mean(xi_v ** 2) ** 2
    assert kurtosis == pytest.approx(3.0, abs=0.25)


@pytest.mark.parametrize("drag", ["centre", "volume", "frontal"])
def test_draws_change_exactly_every_interval_steps(lammps, tmp_path, drag):
    steps = 4 * INTERVAL
    lammps(probe_deck(20, steps, 1, drag))
    frames = read_dump(tmp_path / "run" / "dump.txt")
    for step in range(1, steps + 1):
        changed = not np.array_equal(frames[step]["f_flow[2]"], frames[step - 1]["f_flow[2]"])
        assert changed == (step % INTERVAL == 0), f"step {step}"


@pytest.mark.parametrize("dt", [1.0e-3, 2.5e-3])
def test_without_the_keyword_a_draw_is_held_the_workflows_steps(lammps, tmp_path, dt):
    """No turbulence_interval: as `mbs run` without flow.turbulence_interval, a draw is held
    0.02 s (the paper's 50 Hz), physics.turbulence_interval(dt) steps: 20 at 1 ms, 8 at 2.5 ms."""
    interval = physics.turbulence_interval(dt)
    assert interval == round(0.02 / dt)
    lammps(probe_deck(20, 3 * interval, 1, interval="", dt=dt))
    frames = read_dump(tmp_path / "run" / "dump.txt")
    for step in range(1, 3 * interval + 1):
        changed = not np.array_equal(frames[step]["f_flow[2]"], frames[step - 1]["f_flow[2]"])
        assert changed == (step % interval == 0), f"step {step}"
