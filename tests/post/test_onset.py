"""Where motion starts along a sweep: the detection rule, the onset bracket and the pair of runs
around the reference transport rate, on constructed sweeps with known answers."""

from pathlib import Path

import numpy as np

from mbs.post import defaults
from mbs.post.onset import moves, motion_onset, reference_bracket
from mbs.post.sweep import SweepRun
from mbs.post.trend import formula_slope, loglog_slope, power_law, rank_correlation


def test_a_class_moves_beyond_the_detection_sigmas():
    assert defaults.DETECTION_SIGMAS == 2.0
    assert moves(0.21, 0.1) and not moves(0.2, 0.1) and not moves(-1.0, 0.1)
    np.testing.assert_array_equal(moves(np.array([0.3, 0.1]), np.array([0.1, 0.1])), [True, False])


def test_the_onset_bracket_is_the_last_still_and_the_first_moving_run():
    points = [(0.02, 0.001, 0.001), (0.04, 0.002, 0.002), (0.08, 0.05, 0.01), (0.16, 0.4, 0.02)]
    assert motion_onset(points) == (0.04, 0.08)
    assert motion_onset(points[2:]) == (None, 0.08)          # moving from the first run
    assert motion_onset(points[:2]) == (0.04, None)          # never moving
    assert motion_onset([]) == (None, None)


def _run(tau_m, q, detection, tau_i):
    return SweepRun(Path("."), {"tau_star": tau_m, "classes": [
        {"tau_star_i": tau_i, "q_star": q, "q_star_detection": detection}]})


def test_the_reference_bracket_is_the_reference_methods_crossing():
    # W* = q / tau_i^1.5 with tau_i = tau_m: 0.001, 0.0015, then 0.004 at tau_m 0.3 (two replicates
    # 0.003 and 0.005): it rises through 0.002 between 0.2 and 0.3
    runs = [_run(0.1, 0.001 * 0.1 ** 1.5, 1e-6, 0.1), _run(0.2, 0.0015 * 0.2 ** 1.5, 1e-6, 0.2),
            _run(0.3, 0.003 * 0.3 ** 1.5, 2e-4, 0.3), _run(0.3, 0.005 * 0.3 ** 1.5, 1e-4, 0.3)]
    b = reference_bracket(runs, 0)
    assert b.taus == (0.2, 0.3) and b.resolved
    assert b.w_detection[1] == 2e-4 / 0.3 ** 1.5                # the larger replicate's
    above = reference_bracket(runs[2:], 0)
    assert above.taus is None and above.reason == "W* above 0.002 over the sweep"


def test_power_laws_in_log_log():
    x = [0.1, 0.2, 0.5, 1.0]
    b, a = power_law(x, [3.0 * t ** 1.7 for t in x])
    assert abs(b - 1.7) < 1e-12 and abs(a - 3.0) < 1e-12
    # the slope uses only the range asked for and the positive rates
    assert loglog_slope([(0.1, 1.0), (0.2, 4 * 0.04), (1.0, 4.0), (0.5, None), (0.6, -1)],
                        0.2, 1.0) == (power_law([0.2, 1.0], [0.16, 4.0])[0], 2)
    assert loglog_slope([(0.3, 1.0)], 0.2, 1.0) == (None, 1)
    assert abs(formula_slope(lambda t: 8 * t ** 1.5, 0.2, 1.0) - 1.5) < 1e-12
    assert abs(rank_correlation([1, 2, 3, 4], [1, 3, 2, 4]) - 0.8) < 1e-12     # 1 - 6 x 2 / 60
