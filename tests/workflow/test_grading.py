"""Gradings from a sieve curve or from d16/d50/d84 give known classes."""

import numpy as np
import pytest

from mbs.workflow import config, grading

TABLE1_D = np.array([0.35, 0.92, 1.68, 2.44, 4.47]) * 1e-3
TABLE1_N = [493, 154, 126, 81, 16]
TABLE1_F0 = [0.0448, 0.0967, 0.2638, 0.3577, 0.2371]     # printed, area fractions (model.md s6)


def table1_sieves():
    """Sieves whose geometric means are the Table-1 diameters: d_i = sqrt(s_i s_i+1) fixes every
    sieve from the first, 0.2 mm (any first sieve from 0.17 to 0.24 mm keeps them ascending)."""
    sieves = [0.2e-3]
    for d in TABLE1_D:
        sieves.append(d * d / sieves[-1])
    return sieves


def raw_config(grading_table, dimension=2):
    domain = {"dimension": dimension, "length": 0.05}
    if dimension == 3:
        domain["width"] = 0.02
    return {"bed": {"name": "graded"}, "grading": grading_table, "domain": domain,
            "contacts": {"dt": 1e-5},
            "run": {"spinup_time": 0.0, "run_time": 0.1, "dump_time": 0.01}}


def test_table1_from_its_own_cumulative_curve():
    finer = 100.0 * np.concatenate([[0.0], np.cumsum(TABLE1_F0)]) / sum(TABLE1_F0)
    cfg = config.validate(raw_config({"d": table1_sieves(), "percent_finer": finer.tolist(),
                                      "basis": "mass", "n_grains": 870}))
    table = config.class_table(cfg)
    np.testing.assert_allclose([c["d"] for c in table], TABLE1_D, rtol=1e-12)
    assert [c["n"] for c in table] == TABLE1_N
    assert [round(c["f0"], 4) for c in table] == TABLE1_F0
    assert round(config.mean_diameter(cfg) * 1e3, 2) == 2.48


def test_number_basis_keeps_the_counts_in_proportion():
    counts = np.array(TABLE1_N, dtype=float)
    finer = 100.0 * np.concatenate([[0.0], np.cumsum(counts)]) / counts.sum()
    cfg = config.validate(raw_config({"d": table1_sieves(), "percent_finer": finer.tolist(),
                                      "basis": "number", "n_grains": 1740}))
    assert [c["n"] for c in cfg["bed"]["classes"]] == [2 * n for n in TABLE1_N]


def test_lognormal_gives_back_its_median_and_spread():
    d16, d50, d84 = 0.5e-3, 1.0e-3, 2.0e-3          # sigma_phi = 1, phi50 = 0
    d, p = grading.lognormal_fractions(d16, d50, d84, 12)
    x = grading.phi(d)
    assert len(d) == 12 and p.sum() == pytest.approx(1.0)
    # symmetric classes around phi50: the mass-weighted mean phi is phi50, and half the mass is
    # finer than d50 exactly
    assert float(np.sum(p * x)) == pytest.approx(0.0, abs=1e-12)
    assert float(p[:6].sum()) == pytest.approx(0.5, abs=1e-12)
    assert float(np.sqrt(d[5] * d[6])) == pytest.approx(d50, rel=1e-12)   # the middle sieve
    # the spread: a normal cut at +-3 sigma has sd 0.9866 sigma, and classes 0.5 sigma wide add
    # (Sheppard) 0.5^2/12: sd = sqrt(0.97334 + 0.02083) = 0.9971 sigma
    sd = float(np.sqrt(np.sum(p * x ** 2)))
    assert sd == pytest.approx(np.sqrt(0.97334 + 0.25 / 12), rel=2e-3)


def test_lognormal_config_in_3d_counts_by_volume():
    cfg = config.validate(raw_config({"d16": 1e-3, "d50": 1.5e-3, "d84": 2.25e-3,
                                      "n_classes": 4, "n_grains": 5000}, dimension=3))
    d, p = grading.lognormal_fractions(1e-3, 1.5e-3, 2.25e-3, 4)
    table = config.class_table(cfg)
    assert sum(c["n"] for c in table) == pytest.approx(5000, abs=2)
    # volume fractions of the rounded counts are the lognormal's mass fractions to rounding
    np.testing.assert_allclose([c["f0"] for c in table], p, atol=3e-3)


@pytest.mark.parametrize("bad, key", [
    ({"d": [1e-3, 2e-3], "percent_finer": [0, 100]}, "grading.n_grains"),
    ({"d": [2e-3, 1e-3], "percent_finer": [0, 100], "n_grains": 10}, "grading.d"),
    ({"d": [1e-3, 2e-3], "percent_finer": [60, 40], "n_grains": 10}, "grading.percent_finer"),
    ({"d50": 1e-3, "n_grains": 10}, "grading"),
    ({"d": [1e-3, 2e-3], "percent_finer": [0, 100], "d50": 1e-3, "n_grains": 10}, "grading"),
])
def test_bad_gradings_name_the_key(bad, key):
    with pytest.raises(config.ConfigError) as err:
        config.validate(raw_config(bad))
    assert err.value.key == key


def test_classes_and_grading_together_are_refused():
    raw = raw_config({"d": [1e-3, 2e-3], "percent_finer": [0, 100], "n_grains": 10})
    raw["bed"]["classes"] = [{"d": 1e-3, "n": 5}]
    with pytest.raises(config.ConfigError, match="either"):
        config.validate(raw)


@pytest.mark.parametrize("finer, reason", [
    ([0, 50, 90], "ends at 90 %: the 10 % coarser than the last sieve (0.003 m) would be dropped"),
    ([5, 50, 100], "starts at 5 %: the 5 % finer than the first sieve (0.001 m) would be dropped"),
    ([0, float("nan"), 100], "value 2 is nan (not a finite number)"),
])
def test_a_sieve_curve_must_cover_the_whole_sediment(finer, reason):
    """A curve that stops short of 100 % (or starts above 0 %) is refused with the share it would
    drop, instead of being renormalised; a NaN percentage gets its own reason."""
    with pytest.raises(config.ConfigError) as err:
        config.validate(raw_config({"d": [1e-3, 2e-3, 3e-3], "percent_finer": finer,
                                    "n_grains": 100}))
    assert err.value.key == "grading.percent_finer"
    assert reason in err.value.reason
