"""A bed that starts late or not within its run, on constructed sweeps in the runs' real formats
(mbs.post.synthetic): its incubation and rates in summary.json, and how the sweep counts it in the
replicates' mean and spread, both threshold methods, the onset brackets and Fig. 4's bars."""

import json
import math

import numpy as np
import pytest

from mbs.cli import main
from mbs.post import formulas
from mbs.post.incubation import class_rate, incubation, mixture_rate, not_started, observed
from mbs.post.onset import motion_onset
from mbs.post.steady import FIRST_BLOCK
from mbs.post.sweep import between_replicate_errors, class_points, load_sweep, mixture_points
from mbs.post.synthetic import DT, DUMP_EVERY, make_sweep
from mbs.post.thresholds import reference_threshold

FRAME = DT * DUMP_EVERY     # 1 ms between frames
FACTORS = (0.8, 1.0, 1.2)   # each replicate bed's rate over Ashida-Michiue's


def _am(row) -> float:
    return float(formulas.ashida_michiue_class_rate(row.tau_star_i, row.d_over_dm))


@pytest.fixture(scope="module")
def shear(tmp_path_factory):
    """Three beds at tau*_m 0.2 watched for 80 frames: r1 moving from the start, r2 at rest
    throughout, r3 at rest until frame 50 (beyond the first half, where MSER-5 looks)."""
    path = make_sweep(tmp_path_factory.mktemp("late") / "sweep", tau_stars=(0.2,), n_frames=80,
                      replicates=3, bed_factors=FACTORS, starts={(0.2, 2): 99, (0.2, 3): 50})
    runs, notes, _ = load_sweep(path, log=lambda _text: None)
    assert [r.run_dir.name for r in runs] == ["tau_0.2000_r1", "tau_0.2000_r2", "tau_0.2000_r3"]
    return runs


def test_a_bed_moving_from_the_start_has_its_rates_from_the_spin_up_on(shear):
    s = shear[0].summary
    assert s.window["steady"] and s.window["method"] == "spinup+MSER-5" and s.window["moving"]
    assert incubation(s) == 0.0 and observed(s) == pytest.approx(79 * FRAME)
    for row in s.classes:
        assert row.q_star == pytest.approx(FACTORS[0] * _am(row), rel=0.03)


def test_a_bed_that_starts_late_is_measured_over_its_first_steady_block(shear):
    s = shear[2].summary
    assert s.window["method"] == FIRST_BLOCK and s.window["steady"]
    # it starts at frame 50; MSER-5 trims what the drift test lets in to within two batches
    assert 50 * FRAME - 1e-12 <= incubation(s) <= 60 * FRAME + 1e-12
    assert s.window["t_start"] == incubation(s) and not not_started(s)
    for row in s.classes:
        assert row.q_star == pytest.approx(FACTORS[2] * _am(row), rel=0.03)    # the moving part alone
    assert any("first steady block" in m for m in s.messages)


def test_a_bed_at_rest_through_its_run_has_no_rate_and_counts_as_zero(shear):
    s = shear[1].summary
    assert not s.window["steady"] and incubation(s) is None and not s.window["moving"]
    assert not_started(s) and s.total is None
    assert all(row.q_star is None for row in s.classes)     # summary.json invents no rate ...
    assert class_rate(s, 0) == (0.0, 0.0, None, True)       # ... the sweep counts it as 0
    assert mixture_rate(s) == (0.0, 0.0, None, True)
    assert any("no steady motion within t = 0.079 s" in m for m in s.messages)


def test_the_replicates_mean_and_spread_count_the_bed_at_rest(shear):
    for i, row in enumerate(shear[0].summary.classes):
        p = class_points(shear, i)
        am = _am(row)
        beds = [shear[0].summary.classes[i].q_star, 0.0, shear[2].summary.classes[i].q_star]
        assert p["n"][0] == 3 and p["q_star"][0] == pytest.approx(np.mean(beds))
        assert p["q_star"][0] == pytest.approx((FACTORS[0] + FACTORS[2]) / 3 * am, rel=0.03)
        assert p["se_between"][0] == pytest.approx(np.std(beds, ddof=1) / math.sqrt(3))
        # Fig. 4's bar is the spread between the beds, not the runs' block errors
        assert between_replicate_errors(p)["q_star_se"][0] == p["se_between"][0]
        assert p["se_between"][0] > 10 * p["se_within"][0]
    assert mixture_points(shear)["n"][0] == 3


def test_one_bed_a_shear_keeps_its_block_error_as_its_bar(tmp_path):
    runs, _, _ = load_sweep(make_sweep(tmp_path / "one", tau_stars=(0.2, 0.4), n_frames=20),
                            log=lambda _text: None)
    p = class_points(runs, 0)
    assert list(p["n"]) == [1, 1] and np.isnan(p["se_between"]).all()
    assert list(between_replicate_errors(p)["q_star_se"]) == list(p["se_within"])


@pytest.fixture(scope="module")
def not_started_shear(tmp_path_factory):
    """Two beds a shear at tau*_m 0.1, 0.2, 0.3, 0.4; both beds at 0.1 at rest through the run."""
    path = make_sweep(tmp_path_factory.mktemp("rest") / "sweep", tau_stars=(0.1, 0.2, 0.3, 0.4),
                      n_frames=24, replicates=2, starts={(0.1, 1): 99, (0.1, 2): 99})
    assert main(["report", str(path)]) == 0
    runs, _, _ = load_sweep(path, log=lambda _text: None)
    return runs, json.loads((path / "report" / "thresholds.json").read_text())


def test_the_report_says_which_beds_did_not_move(shear):
    sweep = shear[0].run_dir.parent
    assert main(["report", str(sweep)]) == 0
    text = (sweep / "report" / "report.md").read_text()
    rows = {ln.split(" | ")[0][2:]: ln for ln in text.splitlines() if ln.startswith("| tau_")}
    assert "the bed not moving within 0.079 s: counted as q* 0" in rows["tau_0.2000_r2"]
    assert "first steady block: the bed started late" in rows["tau_0.2000_r3"]
    assert "(" not in rows["tau_0.2000_r1"].split(" | ")[4]


def test_beds_at_rest_bracket_the_reference_point_from_below(not_started_shear):
    runs, thresholds = not_started_shear
    assert [not_started(r.summary) for r in runs[:2]] == [True, True]
    rows = thresholds["methods"]["reference"]["classes"]
    judged = 0
    for i, row in enumerate(rows):
        tau_i = [r.summary.classes[i].tau_star_i for r in runs[::2]]
        w = [0.0] + [np.mean([r.summary.classes[i].q_star for r in runs[k:k + 2]]) / tau_i[k // 2]
                     ** 1.5 for k in (2, 4, 6)]
        if w[1] < 0.002:            # this class crosses higher up: not the beds at rest's doing
            continue
        # W* rises from the beds at rest's 0 at 0.1 to its mean at 0.2: the crossing is linear in
        # W* between them (post/thresholds.py), where without them W* would stay above 0.002
        expected = math.exp(math.log(tau_i[0]) + 0.002 / w[1] * math.log(tau_i[1] / tau_i[0]))
        assert row["tau_star_ci"]["value"] == pytest.approx(expected, rel=1e-9)
        assert reference_threshold(tau_i[1:], [w_k * t ** 1.5 for w_k, t in zip(w[1:], tau_i[1:])]
                                   ).value is None
        judged += 1
    assert judged == len(rows) == 5
    # the fitted law is fitted where the beds move: the shear at rest (mean q* 0) is left out
    fit = thresholds["methods"]["fit"]["classes"][0]["tau_star_ci"]
    assert fit["n_points"] == 3


def test_beds_at_rest_are_runs_without_motion_in_the_onset_brackets(not_started_shear):
    runs, _ = not_started_shear
    taus = [r.summary.classes[0].tau_star_i for r in runs]
    lo, hi = motion_onset([(t, *class_rate(r.summary, 0)[:2]) for t, r in zip(taus, runs)])
    assert (lo, hi) == (taus[0], taus[2])
    # as the summaries alone give it (no rate at 0.1), the bracket would have no lower end
    alone = motion_onset([(t, r.summary.classes[0].q_star, r.summary.classes[0].q_star_se)
                          for t, r in zip(taus, runs)])
    assert alone == (None, taus[2])
