"""Rates judged where they can be judged, on a constructed study: a graded sweep of synthetic runs
in the real formats (mbs.post.synthetic) whose three replicate beds move at 0.8, 1.0 and 1.2
times Ashida-Michiue's rate, one bed at rest through its run and one starting late; its report,
then REPRODUCTION.md from it. The split of the rates at the threshold, the between-replicate
errors and the targets, as verdicts and as the page writes them."""

import math

import numpy as np
import pytest

from mbs.io.records import ReproductionRecord, StudySweep
from mbs.post.report import make_report
from mbs.post.synthetic import DT, DUMP_EVERY, make_sweep
from mbs.studies.gotoh2000 import criteria as cr
from mbs.studies.gotoh2000.outputs import analysed, load_runs
from mbs.studies.gotoh2000.page import write_reproduction

FACTORS = (0.8, 1.0, 1.2)
NEAR, ABOVE = (0.06, 0.08), (0.12, 0.2, 0.4)
FRAMES = 60
AT_REST, LATE = (0.2, 2), (0.4, 3)      # (tau*_m, replicate)
LATE_FRAME = 40                         # beyond the first half, where MSER-5 looks


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study") / "repro"
    sweep = make_sweep(out / "graded" / "rans", tau_stars=NEAR + ABOVE, n_frames=FRAMES,
                       replicates=3, bed_factors=FACTORS,
                       starts={AT_REST: FRAMES + 1, LATE: LATE_FRAME})
    make_report(sweep)
    record = ReproductionRecord(schedule="full", converged=True, np=2, sweeps={
        "graded/rans": StudySweep(config="synthetic", tau_star=list(NEAR + ABOVE), status=0,
                                  wall_time=0.0, runs=[])}, estimated_cost={})
    page = write_reproduction(out, record).read_text()
    return analysed(load_runs(sweep)), page


def _at(runs, tau):
    return [r for r in runs if abs(r.tau_star - tau) < 1e-9]


def test_the_rates_split_at_the_threshold_and_the_bed_at_rest_counts_as_zero(study):
    runs, _ = study
    mark = cr.rate_mark(runs)
    # above: ratio 1 at 0.12 and 0.4 (the late bed measured over its moving part), (0.8 + 0 +
    # 1.2)/3 at 0.2 with the bed at rest counted; near: 1 at both shears where A-M moves the class
    expected = (1.0 * (2.0 / 3.0) * 1.0) ** (1 / 3)
    for k, (above, near) in enumerate(zip(mark.above, mark.near)):
        assert above.ratio == pytest.approx(expected, rel=0.02), k
        assert (above.shears, above.of_shears, above.runs, above.not_started) == (3, 3, 9, 1)
        assert near.of_shears == 2 and near.not_started == 0
        if near.shears:
            assert near.ratio == pytest.approx(1.0, rel=0.02)
    assert mark.mark == cr.AGREED           # judged above the threshold alone
    assert cr.ashida_michiue_checks({}, runs).rates.status == cr.MET


def test_the_between_replicate_error_of_each_shear(study):
    runs, _ = study
    rows = {round(s.tau_star, 6): s for s in cr.shears(runs)}
    assert sorted(rows) == sorted(NEAR + ABOVE)
    spread_all = np.std(FACTORS, ddof=1) / math.sqrt(3) / np.mean(FACTORS)     # 11.5 %
    spread_rest = np.std([0.8, 0.0, 1.2], ddof=1) / math.sqrt(3) / (2.0 / 3.0)  # 52.9 %
    for c in rows[0.12].classes + rows[0.4].classes:     # the late bed's 20 frames: 1 % noise
        assert c.beds == 3 and c.relative_se == pytest.approx(spread_all, rel=0.1)
    for c in rows[0.2].classes:
        assert (c.beds, c.not_started) == (3, 1)
        assert c.relative_se == pytest.approx(spread_rest, rel=0.03)
    check = cr.spread_check(runs)
    assert check.status == cr.NOT_MET and check.beds == (3, 3)
    for k, worst, tau, judged, unjudged in check.values:
        assert worst == pytest.approx(spread_rest, rel=0.03) and tau == 0.2, k
        assert (judged, unjudged) == (3, 0)
    # left out instead of counted, the bed at rest would leave 0.8 and 1.2 at 0.2: 20 %, met
    moving = [r for r in runs if r.run_dir.name != "tau_0.2000_r2"]
    assert cr.spread_check(moving).status == cr.MET
    assert max(v[1] for v in cr.spread_check(moving).values) == pytest.approx(0.2, rel=0.05)


def test_how_each_bed_moved(study):
    runs, _ = study
    states = {r.run_dir.name: cr.run_state(r) for r in runs}
    rest = states["tau_0.2000_r2"]
    assert rest.not_started and rest.incubation is None
    assert rest.observed == pytest.approx((FRAMES - 1) * DT * DUMP_EVERY)
    late = states["tau_0.4000_r3"]
    assert late.late and not late.not_started
    assert LATE_FRAME * DT * DUMP_EVERY - 1e-12 <= late.incubation <= (LATE_FRAME + 10) * DT * DUMP_EVERY
    others = [s for n, s in states.items() if n not in ("tau_0.2000_r2", "tau_0.4000_r3")]
    assert not any(s.not_started or s.late or s.unsteady for s in others)


def test_the_page_gives_the_split_the_spread_and_the_beds_that_did_not_move(study):
    runs, page = study
    mark = cr.rate_mark(runs)
    section = page.split("## Fractional transport rates (Fig. 4)")[1].split("\n## ")[0]
    for k, (above, near) in enumerate(zip(mark.above, mark.near), 1):
        row = next(ln for ln in section.splitlines() if ln.startswith(f"| {k} | "))
        assert f"**{above.ratio:.3g}** (3 of 3 shears, 9 runs, 1 not started)" in row
        assert f"(of {near.of_shears} shears" not in row and f"of {near.of_shears} shears" in row
    assert "| 0.2 | 3, 1 not started |" in section and "| 0.12 | 3 |" in section
    at_rest = next(ln for ln in section.splitlines() if ln.startswith("| tau_0.2000_r2 |"))
    assert "not moving within 0.059 s" in at_rest and at_rest.count("0 (not within 0.059 s)") == 5
    late = next(ln for ln in section.splitlines() if ln.startswith("| tau_0.4000_r3 |"))
    assert "steady from 0.0" in late and "(started late)" in late and "—" not in late
    first = next(ln for ln in section.splitlines() if ln.startswith("| tau_0.1200_r1 |"))
    assert "| steady from 0 s |" in first
    checks = page.split("## Thresholds and rates against Ashida–Michiue")[1].split("\n## ")[0]
    rates = next(ln for ln in checks.splitlines() if ln.startswith("| rates above the threshold"))
    assert "**met**" in rates and "missed" not in rates
    assert "(the target of the default mode, rans)" in rates      # flow.fluid's default
    spread = next(ln for ln in checks.splitlines() if ln.startswith("| between-replicate s.e."))
    assert "**not met**" in spread and "53% (tau*_m 0.2)" in spread and "(3 beds a shear)" in spread
    finding = next(ln for ln in page.splitlines() if "agree with Ashida" in ln)
    assert "**agreed**" in finding and "above the threshold (tau*_m >= 0.12)" in finding


def test_beds_that_differ_more_than_their_windows_call_for_more_beds(study, tmp_path):
    runs, page = study
    differing = cr.beds_against_windows(runs)
    assert differing.n >= 10 and differing.median > 5       # 20 % between beds, ~1 % a window
    assert "so more beds, not longer windows, shrink it" in page
    # beds that differ only by their windows' noise: the ratio is near 1
    same = load_runs(make_sweep(tmp_path / "same", tau_stars=(0.2, 0.4), n_frames=40,
                                replicates=4, noise=0.2))
    alike = cr.beds_against_windows(analysed(same))
    assert alike.n == 10 and 0.3 < alike.median < 2
