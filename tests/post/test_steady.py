"""Steady window and block-averaged standard error."""

import numpy as np
import pytest

from mbs.post.steady import block_average, find_steady_window


def test_block_average_of_constant():
    est = block_average(np.full(64, 2.5))
    assert est.mean == 2.5 and est.standard_error == 0.0


def test_block_average_white_noise_matches_naive_error():
    rng = np.random.default_rng(1)
    x = rng.normal(0, 1, 4096)
    est = block_average(x)
    naive = x.std(ddof=1) / np.sqrt(len(x))
    assert naive <= est.standard_error < 1.6 * naive


def test_block_average_sees_correlation():
    rng = np.random.default_rng(2)
    x = np.zeros(8192)
    for k in range(1, len(x)):                 # AR(1), phi = 0.9: true SE ~ sqrt(19) x naive
        x[k] = 0.9 * x[k - 1] + rng.normal()
    est = block_average(x)
    naive = x.std(ddof=1) / np.sqrt(len(x))
    assert est.standard_error > 3.0 * naive


def test_window_skips_the_ramp():
    rng = np.random.default_rng(3)
    t = np.arange(400) * 0.01
    x = np.where(t < 1.0, t, 1.0) + rng.normal(0, 0.02, 400)
    w = find_steady_window(t, x)
    assert w.steady
    assert 0.8 <= w.t_start <= 1.3
    assert w.i_end == 400


def test_spinup_and_drift():
    t = np.arange(200) * 0.01
    w = find_steady_window(t, np.ones(200), spinup_time=0.5)
    assert w.t_start == pytest.approx(0.5) and w.steady
    drift = find_steady_window(t, 1.0 + t)
    assert not drift.steady and "trend" in drift.reason
    short = find_steady_window(t, np.ones(200), spinup_time=1.95)
    assert not short.steady and "too short" in short.reason
