"""Steady window and block-averaged standard error."""

import numpy as np
import pytest

from mbs.post.steady import FIRST_BLOCK, block_average, find_steady_window, first_steady_block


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


def _moving(limit):
    """The caller's detection rule: the window's mean beyond `limit` and 2 block errors."""
    return lambda est, duration: est.mean > max(limit, 2 * est.standard_error)


def test_a_bed_that_starts_late_has_its_first_steady_block_from_where_it_moves():
    # at rest to t = 1.5 s of 2 s (frames every 0.01 s after a 0.4 s spin-up), then moving at
    # 1 +- 5 %: beyond the half MSER-5 searches, the spin-up window's trend fails; the block from
    # 1.5 s is steady
    rng = np.random.default_rng(4)
    t = 0.4 + np.arange(161) * 0.01
    x = np.where(t < 1.5 - 1e-9, 1e-6 * (t - 0.4), 1.0 + rng.normal(0, 0.05, 161))
    assert not find_steady_window(t, x, spinup_time=0.4).steady
    block = first_steady_block(t, x, _moving(0.01), spinup_time=0.4)
    assert block.steady and block.method == FIRST_BLOCK and block.i_end == 161
    assert 1.5 - 1e-9 <= block.t_start <= 1.6     # MSER-5 trims the frames at rest, a batch or two
    assert block_average(x[block.i_start:]).mean == pytest.approx(1.0, rel=0.02)


def test_a_bed_at_rest_or_moving_from_the_start():
    t = np.arange(200) * 0.01
    rest = 1e-6 * t                                  # creeping, below any detection limit
    assert first_steady_block(t, rest, _moving(0.01)) is None
    # at rest until its last 10 frames: fewer than a window's 16 frames, not within the run
    late = np.where(t > 1.895, 1.0, 0.0)
    assert first_steady_block(t, late, _moving(0.01)) is None
    moving = first_steady_block(t, np.ones(200), _moving(0.01), spinup_time=0.5)
    assert moving.t_start == pytest.approx(0.5) and moving.n_frames == 150
