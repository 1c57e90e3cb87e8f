"""Threshold estimates on data with known thresholds; too few points give a reason, not NaN."""

import numpy as np
import pytest

from mbs.post.thresholds import (fitted_law_threshold, reference_threshold, threshold_ratio,
                                 Threshold)


def test_fit_recovers_threshold_of_exact_law():
    t = np.array([0.05, 0.07, 0.1, 0.2])
    est = fitted_law_threshold(t, 5.0 * (t - 0.04) ** 1.5)
    assert est.value == pytest.approx(0.04, rel=1e-10)
    assert est.uncertainty == pytest.approx(0.0, abs=1e-9)
    assert est.n_points == 4


def test_fit_ignores_runs_without_transport_and_reports_uncertainty():
    t = np.array([0.03, 0.05, 0.07, 0.1, 0.2])
    q = np.clip(5.0 * np.clip(t - 0.04, 0, None) ** 1.5, 0, None) * np.array([1, 1.05, 0.95, 1.02, 1])
    est = fitted_law_threshold(t, q)
    assert est.n_points == 4
    assert abs(est.value - 0.04) < 0.01 and est.uncertainty > 0


def test_reference_crossing_of_power_law():
    t = np.array([0.03, 0.05, 0.08, 0.12])
    w = 0.002 * (t / 0.06) ** 4                 # W* = 0.002 exactly at tau* = 0.06
    est = reference_threshold(t, w * t ** 1.5)
    assert est.value == pytest.approx(0.06, rel=1e-12)
    assert est.uncertainty == 0.0
    # a standard error widens the estimate
    wide = reference_threshold(t, w * t ** 1.5, 0.2 * w * t ** 1.5)
    assert wide.value == pytest.approx(0.06, rel=1e-12) and wide.uncertainty > 0


def test_too_few_or_unbracketed_points():
    one = reference_threshold([0.1], [0.01])
    assert one.value is None and "at least 2" in one.reason
    two = fitted_law_threshold([0.1, 0.2], [0.01, 0.05])
    assert two.value is None and "at least 3" in two.reason
    low = reference_threshold([0.02, 0.03], [1e-8, 2e-8])
    assert low.value is None and "does not bracket" in low.reason


def test_ratio_propagates_relative_errors():
    r, u, why = threshold_ratio(Threshold(0.06, 0.006, "fit", 4), Threshold(0.05, 0.005, "fit", 4))
    assert r == pytest.approx(1.2) and u == pytest.approx(1.2 * np.sqrt(0.02)) and why == ""
    r, u, why = threshold_ratio(Threshold(None, None, "fit", 1, "too few"), Threshold(0.05, 0, "fit", 4))
    assert r is None and "too few" in why
