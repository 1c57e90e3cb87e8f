"""Replicates combined at one tau*, the bootstrap interval of a threshold over replicates, and a
run's detection limit: constructed inputs with known answers."""

import numpy as np
import pytest

from mbs import physics
from mbs.post import defaults
from mbs.post.summary import detection_limit
from mbs.post.sweep import combine_replicates
from mbs.post.thresholds import bootstrap_interval, reference_threshold


def test_three_replicates_combine_to_their_mean_with_the_larger_error():
    tau = np.array([0.05, 0.05, 0.05, 0.1])
    q = np.array([1.0, 2.0, 3.0, 5.0])
    se = np.array([0.1, 0.1, 0.1, 0.4])
    p = combine_replicates(tau, q, se)
    assert p["tau_star"] == pytest.approx([0.05, 0.1])
    assert p["q_star"] == pytest.approx([2.0, 5.0])
    assert p["n"] == pytest.approx([3, 1])
    # between: std 1 / sqrt 3; within: sqrt(3 x 0.01) / 3
    assert p["se_between"][0] == pytest.approx(1 / np.sqrt(3))
    assert p["se_within"][0] == pytest.approx(np.sqrt(0.03) / 3)
    assert p["q_star_se"] == pytest.approx([1 / np.sqrt(3), 0.4])
    # identical replicates: no spread, the block errors remain
    same = combine_replicates(np.array([0.05, 0.05]), np.array([1.0, 1.0]), np.array([0.2, 0.2]))
    assert same["q_star_se"][0] == pytest.approx(np.sqrt(0.08) / 2)


def test_bootstrap_interval_holds_the_threshold_and_is_a_point_without_spread():
    # W* = q / tau^1.5 crosses 0.002 between tau 0.04 and 0.06 in every replicate
    taus = np.array([0.02, 0.04, 0.06, 0.08])
    w = np.array([1e-4, 1e-3, 4e-3, 1e-2])
    q = w * taus ** 1.5
    exact = reference_threshold(taus, q).value
    flat = bootstrap_interval("reference", np.repeat(taus, 3), np.repeat(q, 3),
                              np.repeat(taus, 3))
    assert flat["low"] == pytest.approx(exact) and flat["high"] == pytest.approx(exact)
    rng = np.random.default_rng(1)
    noisy_q = np.repeat(q, 5) * rng.lognormal(0.0, 0.3, size=20)
    iv = bootstrap_interval("reference", np.repeat(taus, 5), noisy_q, np.repeat(taus, 5))
    assert iv["low"] < exact < iv["high"] and 0.04 < iv["low"] and iv["high"] < 0.06
    assert iv["draws"] == defaults.BOOTSTRAP_DRAWS
    # the same input gives the same interval (fixed seed)
    assert bootstrap_interval("reference", np.repeat(taus, 5), noisy_q, np.repeat(taus, 5)) == iv
    single = bootstrap_interval("reference", taus, q, taus)
    assert single["low"] is None and "2 replicates" in single["reason"]


def test_detection_limit_is_one_grain_step_or_the_noise():
    d, length, duration = 4.47e-3, 0.15, 2.0
    step = physics.A2 * d ** 3 / (length * duration)     # one grain, one diameter, the window
    assert detection_limit(0.0, d, length, duration) == pytest.approx(step)
    assert detection_limit(step, d, length, duration) == pytest.approx(
        defaults.DETECTION_SIGMAS * step)
    assert detection_limit(0.0, d, length, 0.0) == np.inf
