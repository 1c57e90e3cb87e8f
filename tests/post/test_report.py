"""mbs report on a synthetic sweep with a known answer (Ashida-Michiue transport)."""

import json

import pytest

from mbs.cli import main
from mbs.post import formulas
from mbs.post.synthetic import make_sweep

FIGURES = ["fig1_uniform_transport", "fig2_bed_by_class", "fig3_thresholds",
           "fig4_fractional_transport", "fig5_velocity_profiles", "fig6_exchange_layer"]


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    path = make_sweep(tmp_path_factory.mktemp("sweep") / "sweep", n_frames=24)
    (path / "pack").mkdir()                     # the packed bed: no run.json, ignored
    assert main(["report", str(path)]) == 0
    return path


def test_all_figures_and_report_written(sweep):
    for name in FIGURES:
        for ext in ("png", "pdf"):
            assert (sweep / "report" / f"{name}.{ext}").stat().st_size > 5000
    text = (sweep / "report" / "report.md").read_text()
    assert text.count("| 0.") >= 7 and "Egiazaroff" in text


def test_run_summaries_follow_ashida_michiue(sweep):
    run = json.loads((sweep / "tau_0.2000" / "summary.json").read_text())
    for row in run["classes"]:
        expected = formulas.ashida_michiue_bedload(
            row["tau_star_i"], formulas.ashida_michiue_class_threshold(row["d_over_dm"]))
        assert row["q_star"] == pytest.approx(expected, rel=0.05)   # 5 % per-frame jitter


def test_reference_thresholds_lie_between_bracketing_runs(sweep):
    th = json.loads((sweep / "report" / "thresholds.json").read_text())
    ref = th["methods"]["reference"]["classes"]
    assert th["n_runs"] == 7
    for row in ref:
        tc_am = formulas.ashida_michiue_class_threshold(row["d_over_dm"])
        assert row["tau_star_ci"]["value"] is not None
        # W* = 0.002 is crossed just above the Ashida-Michiue threshold, within the sweep's spacing
        assert 0.6 * tc_am < row["tau_star_ci"]["value"] < 1.6 * tc_am
    fit = th["methods"]["fit"]["classes"]
    fitted = [r for r in fit if r["tau_star_ci"]["value"] is not None]
    assert len(fitted) >= 4
    assert all(r["tau_star_ci"]["uncertainty"] > 0 for r in fitted)
    for r in fit:
        if r["tau_star_ci"]["value"] is None:
            assert "at least 3" in r["tau_star_ci"]["reason"]


def test_sweep_with_one_run_reports_missing_thresholds(tmp_path, capsys):
    path = make_sweep(tmp_path / "one", tau_stars=(0.2,), n_frames=20)
    assert main(["report", str(path)]) == 0
    th = json.loads((path / "report" / "thresholds.json").read_text())
    for method in ("reference", "fit"):
        for row in th["methods"][method]["classes"]:
            assert row["ratio"] is None and row["ratio_missing_reason"]
    text = (path / "report" / "report.md").read_text()
    assert "missing" in text and "at least" in text
    assert "nan" not in (path / "report" / "thresholds.json").read_text().lower()


def test_empty_sweep_dir(tmp_path, capsys):
    assert main(["report", str(tmp_path)]) == 1
    assert "no run directories" in capsys.readouterr().err
