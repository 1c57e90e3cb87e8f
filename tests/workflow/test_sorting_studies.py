"""`mbs sorting`: the estimate prints the cost and runs nothing; the segregation benchmark and
the vertical-sorting page run end to end on shortened cases of the real configs (real LAMMPS),
their pages written from the runs with each target marked."""

from __future__ import annotations

import dataclasses
import json

import pytest

from mbs.studies.sorting import segregation, vertical
from mbs.studies.sorting.cases import (LIGHT_FILES, LIGHT_PACK_FILES, Case,
                                               ensemble_seconds, estimate, publish_runs,
                                               run_cases)

from mbs_cli import run_mbs

SHORT = ("run.spinup_time=0.0", "run.run_time=1.0", "run.dump_time=0.05",
         "run.restart_time=1.0")


def _short(cases):
    """The cases for 1 s on a patch of 30 x 18 mm, 4 coarse diameters deep (0.15 of the
    grains): the pipeline, not the physics."""
    from mbs.workflow import config
    from mbs.studies.sorting.cases import inputs_dir
    out = []
    for c in cases:
        fine, coarse = config.load(inputs_dir() / c.config)["bed"]["classes"]
        classes = (f"bed.classes=[{{d={fine['d']!r},n={round(0.3 * fine['n'])}}},"
                   f"{{d={coarse['d']!r},n={round(0.15 * coarse['n'])}}}]")
        out.append(dataclasses.replace(c, overrides=SHORT + (
            classes, "domain.length=0.03", "domain.width=0.018")))
    return out


def test_the_estimate_runs_nothing(tmp_path):
    for study in ("segregation", "vertical"):
        proc = run_mbs("sorting", study, "--estimate", "--np", "2", "-o", tmp_path / study)
        assert "estimated total" in proc.stdout and not (tmp_path / study).exists()
    proc = run_mbs("sorting", "segregation", "--tau-star", "0.1", check=False)
    assert proc.returncode == 2 and "--tau-star" in proc.stderr


def test_the_estimate_of_the_committed_cases_fits_the_budget():
    _, seconds = estimate(segregation.cases(), 2, say=lambda _: None)
    assert seconds <= 30 * 60
    costs, seconds = estimate(vertical.cases(), 2, say=lambda _: None)
    assert seconds <= 40 * 60 and [c.pack_seconds > 0 for c in costs] == [True, False]
    # the coarse grains see one Shields number in every segregation case
    for case in segregation.cases():
        from mbs.studies.sorting.cases import case_config
        from mbs.workflow import config
        cfg = case_config(case)
        d_coarse = cfg["bed"]["classes"][-1]["d"]
        assert case.tau_star * config.mean_diameter(cfg) / d_coarse == pytest.approx(
            segregation.COARSE_SHIELDS, rel=1e-4)


def test_ensemble_seconds_starts_each_run_on_the_first_free_rank():
    from mbs.studies.sorting.cases import CaseCost
    costs = [CaseCost(n, 1, 1, 3, "loglaw", s, 1.0) for n, s in (("a", 10.0), ("b", 8.0),
                                                                  ("c", 7.0))]
    assert ensemble_seconds(costs, 2) == 15.0 + 3.0 and ensemble_seconds(costs, 1) == 28.0


def test_the_segregation_benchmark_end_to_end(tmp_path):
    cases = _short(segregation.cases())
    out, page = tmp_path / "runs", tmp_path / "results"
    runs = run_cases(cases, out, 2, say=lambda _: None)
    readme = segregation.write_readme(out, page, cases).read_text()
    targets = json.loads((page / "targets.json").read_text())["targets"]
    assert len(targets) == 8
    for t in targets:
        assert f"**{'met' if t['met'] else 'missed'}**: {t['target']}" in readme
    assert f"{sum(t['met'] for t in targets)} of 8 targets met" in readme
    assert "Cost: estimated" in readme and (page / segregation.DESCENT_FIG).is_file()
    for run_dir in runs.values():
        assert json.loads((run_dir / "summary.json").read_text())["composition"]["n_frames"] == 21
    # the page's directory gets each run's records, tables and figures, never its dump
    assert publish_runs(cases, out, page) == 1 + 3 * (len(LIGHT_FILES) + len(LIGHT_PACK_FILES))
    assert not list(page.rglob("*.lammpstrj")) and not list(page.rglob("*.restart"))
    assert (page / "r2_n1" / "tau_0.3091" / "summary.json").is_file()


def test_the_vertical_page_from_short_runs_of_the_quick_bed(tmp_path):
    cases = [Case(f"tau_{t:g}", "quick.toml", t, SHORT, "test", "quick") for t in (0.1, 0.3)]
    out = tmp_path / "runs"
    run_cases(cases, out, 2, say=lambda _: None)
    text = vertical.write_readme(out, tmp_path / "page", cases).read_text()
    assert "periodic along the flow" in text and "not armouring" in text
    assert text.count("**What sorted**") == 2 and "Hirano" in text
    assert (tmp_path / "page" / "tau_0.3" / "composition_depth.png").is_file()
    assert (out / "quick" / "tau_0.1000").is_dir() and (out / "quick" / "tau_0.3000").is_dir()
