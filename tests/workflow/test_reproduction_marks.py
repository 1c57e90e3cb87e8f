"""The criteria REPRODUCTION.md marks the reproduction by, on constructed threshold tables and
sweeps with known answers: the verdicts alone, without the page's text."""

from pathlib import Path

import pytest

from mbs.post import formulas
from mbs.post.sweep import SweepRun
from mbs.studies.gotoh2000 import criteria as cr


def _data(reference: dict, fit: dict) -> dict:
    return {"methods": {"reference": {"classes": [{"class": 1, **reference}]},
                        "fit": {"classes": [{"class": 1, **fit}]}}}


def test_the_reference_method_is_used_where_it_gives_a_ratio():
    data = _data({"tau_star_ci": {"value": 0.03}, "ratio": 0.9},
                 {"tau_star_ci": {"value": 0.04}, "ratio": 1.1})
    assert cr.class_threshold(data, 1).method == "reference"


def test_a_reference_threshold_without_a_ratio_gives_way_to_the_fitted_law():
    # no tau*_cm by the reference method: its tau*_ci alone cannot be judged as a ratio
    data = _data({"tau_star_ci": {"value": 0.024}, "ratio": None},
                 {"tau_star_ci": {"value": 0.05}, "ratio": 0.79})
    method, row, _ = cr.class_threshold(data, 1)
    assert method == "fit" and row["ratio"] == 0.79
    only_reference = _data({"tau_star_ci": {"value": 0.024}, "ratio": None},
                           {"tau_star_ci": {"value": None}})
    assert cr.class_threshold(only_reference, 1).method == "reference"


def test_a_threshold_at_or_below_zero_is_none():
    data = _data({"tau_star_ci": {"value": None}}, {"tau_star_ci": {"value": -0.076}, "ratio": -14.2})
    assert cr.class_threshold(data, 1) == (None, {}, {})


def test_agreement_within_the_tolerance_or_two_informative_standard_errors():
    assert cr.agrees(1.2, None, 1.0)                  # 20 % off
    assert cr.agrees(1.4, 0.25, 1.0)                  # 40 % off, s.e. 18 % of the ratio
    assert not cr.agrees(1.4, 0.15, 1.0)              # 40 % off, 2.7 s.e.
    assert not cr.agrees(1.46, 1.5, 1.01)             # s.e. 100 %: tells nothing, agrees with nothing


# ----------------------------------------------------------------------------- constructed sweeps

D_RATIOS = (0.3, 1.0, 2.0)


def _thresholds(ratios, tau_cm=0.05) -> dict:
    """thresholds.json of a three-class sweep whose fitted law gives these tau*_ci/tau*_cm."""
    am = [float(formulas.ashida_michiue_ratio(d)) for d in D_RATIOS]
    rows = [{"class": k + 1, "d": d * 1e-3, "ratio": r, "ratio_uncertainty": None,
             "tau_star_ci": {"value": r * tau_cm},
             "tau_star_ci_interval": {"low": 0.9 * r * tau_cm, "high": 1.1 * r * tau_cm}}
            for k, (d, r) in enumerate(zip(D_RATIOS, ratios))]
    return {"classes": [{"class": k + 1, "d_over_dm": d, "ashida_michiue": a}
                        for k, (d, a) in enumerate(zip(D_RATIOS, am))],
            "methods": {"fit": {"classes": rows, "tau_star_cm": {"value": tau_cm}},
                        "reference": {"classes": [], "tau_star_cm": {"value": None}}}}


def _run(tau_m: float, factor: float = 1.0, se: float = 1e-4) -> SweepRun:
    """A run whose every class moves at `factor` times Ashida-Michiue's rate."""
    classes = []
    for k, d in enumerate(D_RATIOS):
        tau_i = tau_m / d
        q = factor * float(formulas.ashida_michiue_class_rate(tau_i, d))
        classes.append({"class": k + 1, "d_over_dm": d, "tau_star_i": tau_i, "q_star": q,
                        "q_star_se": se, "q_star_detection": 2 * se})
    return SweepRun(Path("."), {"tau_star": tau_m, "ok": True, "classes": classes,
                                "total": {"q_star": sum(c["q_star"] for c in classes),
                                          "q_star_se": se}})


def test_thresholds_are_agreed_partly_or_not():
    am = [float(formulas.ashida_michiue_ratio(d)) for d in D_RATIOS]
    agreed = cr.threshold_mark(_thresholds([1.1 * a for a in am]), [])
    assert (agreed.mark, agreed.agreeing, agreed.judged, agreed.decreasing) == (cr.AGREED, 3, 3, True)
    partly = cr.threshold_mark(_thresholds([2 * a for a in am]), [])      # off, but decreasing
    assert (partly.mark, partly.agreeing, partly.decreasing) == (cr.PARTLY, 0, True)
    assert cr.threshold_mark(_thresholds([1.0, 2.0, 3.0]), []).mark == cr.NOT
    assert cr.threshold_mark({}, []) is None                                # no report


def test_rates_at_the_formula_are_agreed_at_three_times_partly_at_ten_not():
    runs = [_run(t) for t in (0.2, 0.4, 0.8)]
    exact = cr.rate_mark(runs)
    assert exact.mark == cr.AGREED and exact.ratios == pytest.approx((1.0, 1.0, 1.0), rel=1e-12)
    assert cr.rate_mark([_run(t, 3.0) for t in (0.2, 0.4)]).mark == cr.PARTLY
    assert cr.rate_mark([_run(t, 10.0) for t in (0.2, 0.4)]).mark == cr.NOT
    # below its threshold a class has no ratio (the coarsest at tau*_m 0.05)
    low = cr.rate_points([_run(0.05)])[0]
    assert low[2].ashida_michiue == 0.0 and low[2].ratio is None     # tau*_i 0.025 < 0.033


def test_an_exchange_layer_thickening_as_a_power_law_is_agreed():
    def run(tau, thickness):
        return SweepRun(Path("."), {"tau_star": tau, "exchange_layer": {"thickness_over_dm": thickness}})
    taus = (0.1, 0.2, 0.4, 0.8)
    mark = cr.exchange_mark([run(t, 2.0 * t ** 0.5) for t in taus])
    assert mark.mark == cr.AGREED and mark.n_runs == 4
    assert mark.exponent == pytest.approx(0.5, rel=1e-12) and mark.prefactor == pytest.approx(2.0)
    assert mark.rank_correlation == pytest.approx(1.0)
    thinning = cr.exchange_mark([run(t, 2.0 * t ** -0.5) for t in taus])
    assert thinning.mark == cr.NOT
    too_few = cr.exchange_mark([run(0.1, 1.0), run(0.2, 0.0), run(0.4, None)])
    assert (too_few.mark, too_few.n_runs, too_few.exponent) == (cr.NOT, 1, None)


def test_the_checks_against_ashida_michiue():
    am = [float(formulas.ashida_michiue_ratio(d)) for d in D_RATIOS]
    runs = [_run(t) for t in (0.05, 0.1, 0.2)]
    met = cr.ashida_michiue_checks(_thresholds(am), runs)
    assert met.intervals.status == cr.MET and met.intervals.with_interval == (1, 2, 3)
    assert met.coarse.status == cr.MET and [v[0] for v in met.coarse.values] == [2, 3]
    # the fine class: tau_ci/tau_cm = A-M's 0.85 d_m/d_i times d_i/d_m
    assert met.fine.status == cr.MET and met.fine.values[0][1] == pytest.approx(0.85)
    assert met.tau_cm.status == cr.MET
    assert (met.coarsest.status, met.coarsest.moving, met.coarsest.runs) == (cr.MET, 2, 2)
    off = cr.ashida_michiue_checks(_thresholds([a * 1.5 for a in am], tau_cm=0.1), runs)
    assert (off.coarse.status, off.tau_cm.status) == (cr.NOT_MET, cr.NOT_MET)
    assert off.fine.status == cr.MET                    # 1.5 x 0.85 = 1.275 is inside 0.5-1.5
    empty = cr.ashida_michiue_checks({}, [])
    assert {empty.intervals.status, empty.coarse.status, empty.tau_cm.status,
            empty.coarsest.status} == {cr.NO_DATA}


def test_the_calibration_picks_the_alpha_closest_to_meyer_peter_mueller():
    def points(factor):
        return [(t, factor * float(formulas.meyer_peter_mueller(t)), 0.01) for t in (0.05, 0.2, 0.5, 1.0)]
    fits = [cr.calibration_fit("loglaw", 1.0, points(0.5)), cr.calibration_fit("loglaw", 1.3, points(1.5))]
    assert fits[0].ratio_to_mpm == pytest.approx(0.5) and fits[0].n_points == 3   # tau* >= 0.1
    assert fits[0].n_slope == 3
    assert cr.chosen_alpha(fits) == 1.3                  # |log 1.5| < |log 0.5|
    assert cr.chosen_alpha([cr.calibration_fit("rans", 1.0, [])]) is None


def test_a_class_that_never_beats_its_errors_hardly_moves():
    runs = [_run(t) for t in (0.05, 0.1, 0.2, 0.4)]
    for r in runs:
        classes = list(r.summary.classes)
        classes[2] = classes[2].with_fields(q_star=1e-4)  # within 2 s.e. (1e-4) of zero
        r.summary = r.summary.with_fields(classes=tuple(classes))
    assert [h.number for h in cr.hardly_moving(runs)] == [3]
    ratios = cr.high_shear_ratios(runs)                  # the run at tau*_m 0.4 only
    assert ratios[1] == pytest.approx(1.0) and cr.rate_groups(ratios)["within a factor 2"][:2] == [1, 2]


def test_rates_are_judged_from_where_every_class_is_well_above_its_threshold():
    # the Table-1 bed: each class's Ashida-Michiue threshold in tau*_m lies at 1/1.9 of
    # ABOVE_THRESHOLD or below, the coarsest's at 0.063
    d_ratios = [d / 2.48e-3 for d in (0.35e-3, 0.92e-3, 1.68e-3, 2.44e-3, 4.47e-3)]
    onsets = [float(formulas.ashida_michiue_class_threshold(x)) * x for x in d_ratios]
    assert max(onsets) == pytest.approx(0.0626, abs=5e-4)
    assert cr.ABOVE_THRESHOLD >= 1.9 * max(onsets) and cr.ABOVE_THRESHOLD > 2 * 0.05
    # a class without a rate above the threshold is not judged agreed, whatever the others do
    runs = [_run(t) for t in (0.2, 0.4)]
    for r in runs:
        classes = list(r.summary.classes)
        classes[2] = classes[2].with_fields(q_star=None)
        r.summary = r.summary.with_fields(classes=tuple(classes))
    mark = cr.rate_mark(runs)
    assert mark.ratios[:2] == pytest.approx((1.0, 1.0)) and mark.ratios[2] is None
    assert mark.mark == cr.NOT and cr.rate_check(mark).status == cr.NOT_MET


def test_how_far_a_rate_misses_its_target():
    assert cr.missed_by(1.0, 2.0) == 1.0 and cr.missed_by(0.5, 2.0) == 1.0
    assert cr.missed_by(0.05, 2.0) == pytest.approx(10.0)       # ten times below 1/2
    assert cr.missed_by(6.0, 2.0) == pytest.approx(3.0)         # three times above 2
    assert cr.missed_by(None, 2.0) is None


def test_how_a_bed_moved_in_words():
    from mbs.studies.gotoh2000.sections import run_note

    def state(window, total):
        return cr.run_state(SweepRun(Path("tau_0.2000_r1"), {
            "tau_star": 0.2, "ok": True, "classes": [], "total": total, "window": window}))
    rate = {"q_star": 0.1, "q_star_se": 0.01}
    assert run_note(state({"steady": True, "method": "spinup+MSER-5", "incubation": 0.4,
                           "observed": 2.2, "moving": True}, rate)) == "steady from 0.4 s"
    assert run_note(state({"steady": True, "method": "first steady block", "incubation": 1.35,
                           "observed": 2.2, "moving": True}, rate)) == "steady from 1.35 s (started late)"
    assert run_note(state({"steady": True, "method": "spinup+MSER-5", "incubation": None,
                           "observed": 2.2, "moving": False}, rate)) == \
        "steady, no motion beyond its detection limit within 2.2 s"
    rest = state({"steady": False, "incubation": None, "observed": 2.2, "moving": False}, None)
    assert rest.not_started and run_note(rest) == "not moving within 2.2 s"
    unsteady = state({"steady": False, "incubation": None, "observed": 2.2, "moving": True}, None)
    assert not unsteady.not_started and run_note(unsteady) == "moving, not steadily within 2.2 s"
    # a summary made before the incubation was recorded: no rate, and nothing counted for it
    old = state({"steady": False}, None)
    assert not old.not_started and run_note(old) == "no steady window"
