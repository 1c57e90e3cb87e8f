"""The rule REPRODUCTION.md marks thresholds by, on constructed threshold tables."""

from mbs.studies.gotoh2000.page import _agrees, _class_threshold


def _data(reference: dict, fit: dict) -> dict:
    return {"methods": {"reference": {"classes": [{"class": 1, **reference}]},
                        "fit": {"classes": [{"class": 1, **fit}]}}}


def test_the_reference_method_is_used_where_it_gives_a_ratio():
    data = _data({"tau_star_ci": {"value": 0.03}, "ratio": 0.9},
                 {"tau_star_ci": {"value": 0.04}, "ratio": 1.1})
    assert _class_threshold(data, 1)[0] == "reference"


def test_a_reference_threshold_without_a_ratio_gives_way_to_the_fitted_law():
    # no tau*_cm by the reference method: its tau*_ci alone cannot be judged as a ratio
    data = _data({"tau_star_ci": {"value": 0.024}, "ratio": None},
                 {"tau_star_ci": {"value": 0.05}, "ratio": 0.79})
    method, row, _ = _class_threshold(data, 1)
    assert method == "fit" and row["ratio"] == 0.79
    only_reference = _data({"tau_star_ci": {"value": 0.024}, "ratio": None},
                           {"tau_star_ci": {"value": None}})
    assert _class_threshold(only_reference, 1)[0] == "reference"


def test_a_threshold_at_or_below_zero_is_none():
    data = _data({"tau_star_ci": {"value": None}}, {"tau_star_ci": {"value": -0.076}, "ratio": -14.2})
    assert _class_threshold(data, 1) == (None, {}, {})


def test_agreement_within_the_tolerance_or_two_informative_standard_errors():
    assert _agrees(1.2, None, 1.0)                  # 20 % off
    assert _agrees(1.4, 0.25, 1.0)                  # 40 % off, s.e. 18 % of the ratio
    assert not _agrees(1.4, 0.15, 1.0)              # 40 % off, 2.7 s.e.
    assert not _agrees(1.46, 1.5, 1.01)             # s.e. 100 %: tells nothing, agrees with nothing
