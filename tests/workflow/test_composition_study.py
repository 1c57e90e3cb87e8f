"""`mbs composition`: the surface sand fraction and the gravel's protrusion on constructed beds,
the packing survey's reading, the schedule and its cost (nothing run), and the quick study end
to end on real LAMMPS, its page and composition.json written and read back field for field."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mbs.io.records import CompositionRecord, CompositionStudyRecord, RunRecord, Settings
from mbs.post import formulas
from mbs.studies.composition import schedule as sch
from mbs.studies.composition.beds import gravel_protrusion, sand_fraction
from mbs.studies.composition.study import estimate, plan_beds
from mbs.studies.composition.survey import bulk_for, non_decreasing
from mbs.workflow import config
from mbs.workflow.sorting import bed_shares
from mbs.workflow.sweep import WorkflowError

from mbs_cli import run_mbs

GRAVEL_D, SAND_D, LENGTH = 4e-3, 1e-3, 0.02


def _bed(sand_on_top: bool):
    """A constructed 2-D bed 20 mm long: five touching 4 mm gravel discs in a row (centres at
    y = 2 mm), and five touching 1 mm sand discs either over x in [0, 5) mm, above the gravel's
    tops (centres at y = 4.5 mm), or buried out of sight (y = -10 mm)."""
    raw = {"bed": {"name": "constructed", "classes": [{"d": SAND_D, "n": 5},
                                                      {"d": GRAVEL_D, "n": 5}]},
           "domain": {"length": LENGTH}, "contacts": {"dt": 1e-5},
           "run": {"spinup_time": 0.0, "run_time": 1.0, "dump_time": 0.1}}
    cfg = config.validate(raw)
    dtype = [("type", int), ("diameter", float), ("x", float), ("y", float), ("z", float)]
    sand_y = 4.5e-3 if sand_on_top else -10e-3
    rows = [(2, GRAVEL_D, (2 + 4 * k) * 1e-3, 2e-3, 0.0) for k in range(5)]
    rows += [(1, SAND_D, (0.5 + k) * 1e-3, sand_y, 0.0) for k in range(5)]
    return cfg, np.array(rows, dtype=dtype)


def test_the_surface_sand_fraction_and_the_gravels_protrusion_on_constructed_beds():
    cfg, atoms = _bed(sand_on_top=True)
    shares = bed_shares(cfg, atoms)
    # seen from above the sand owns x in [0, 5) mm of the 20 mm: F_s = 0.25 exactly (the plan's
    # 160 samples at 1/8 mm: 40 under the sand discs)
    assert sand_fraction(shares) == pytest.approx(0.25, abs=1e-12)
    # by solid the sand is 5 x 1^2 of 5 x 1^2 + 5 x 4^2 (disc areas): 5/85 of the bed
    assert sand_fraction(shares, measure="bulk") == pytest.approx(5 / 85)
    # sand is finer than 2 mm: a limit below the sand's diameter counts none
    assert sand_fraction(shares, limit=0.5e-3) == 0.0

    buried, atoms = _bed(sand_on_top=False)
    assert sand_fraction(bed_shares(buried, atoms)) == 0.0
    # the gravel alone: the surface over each disc is 2 + sqrt(4 - x^2) mm, whose mean over
    # the disc's width is 2 + pi/2 mm; the tops are at 4 mm: (4 - 2 - pi/2) / 4 = 0.1073 of d_g
    # (to the plan's sampling: 32 samples a gravel diameter miss a little of each cap's edge)
    alone = gravel_protrusion(buried, atoms)
    assert alone == pytest.approx((2 - math.pi / 2) / 4, rel=1e-2)
    # sand over the gravel raises the surface around it: the gravel stands out less
    assert gravel_protrusion(cfg, _bed(sand_on_top=True)[1]) < alone


def test_the_survey_reads_the_bulk_sand_of_each_target_off_a_non_decreasing_curve():
    # pool-adjacent-violators: 0.3 then 0.2 pool to their mean 0.25
    assert non_decreasing([0.1, 0.3, 0.2, 0.4]) == pytest.approx([0.1, 0.25, 0.25, 0.4])
    points = [(0.1, 0.15), (0.2, 0.35), (0.3, 0.30)]
    # with (0, 0): F_s 0, 0.15, 0.325, 0.325 at bulk 0, 0.1, 0.2, 0.3; the flat stretch's bulk
    # pooled to 0.25; F_s 0.2 lies 0.05/0.175 of the way from (0.15, 0.1) to (0.325, 0.25):
    # 0.1 + 0.15 * 0.05 / 0.175 = 0.142857
    assert bulk_for(points, 0.2) == pytest.approx(0.142857, abs=1e-6)
    assert bulk_for(points, 0.0) == 0.0
    assert bulk_for(points, 0.15) == pytest.approx(0.1)
    with pytest.raises(WorkflowError, match="reach F_s 0.325 at most"):
        bulk_for(points, 0.35)


def test_the_schedule_sets_one_flow_on_every_bed_and_fits_the_budget():
    full = sch.FULL
    assert full.targets == (0.0, 0.1, 0.2, 0.3, 0.4) and full.replicates >= 3
    beds = plan_beds(full, None)
    d_g = sch.gravel_diameter(full)
    for bed in beds:
        cfg = config.load(sch.INPUTS_DIR / sch.CONFIG, sch.bed_overrides(full, bed["n_sand"]))
        settings = Settings(cfg)
        classes = settings.bed.classes
        # the same gravel in every bed, the sand finer than 2 mm, none in the bed of F_s 0
        assert [c for c in classes if c["d"] >= 2e-3] == sch.gravel(full)
        assert (bed["n_sand"] == 0) == (bed["f_s_target"] == 0) == (len(classes) == 2)
        # one u* on every bed: tau*_m d_m is tau*_g d_g at each shear
        d_m = config.mean_diameter(cfg)
        for tau_g, tau_m in zip(full.tau_stars_g, bed["tau_star_m"]):
            assert tau_m * d_m == pytest.approx(tau_g * d_g, rel=1e-5)
        # the workflow's default flow mode: neither the config nor the study names one
        assert settings.flow.fluid == config.SCHEMA["flow"]["fluid"].default
        assert settings.run.replicates == full.replicates
    assert not any(o.startswith("flow.") for o in sch.bed_overrides(full, 100))
    assert "fluid" not in (sch.INPUTS_DIR / sch.CONFIG).read_text().split("[flow]")[1]
    # the sand count gives back its bulk fraction by disc area
    n = sch.sand_count(full, 0.2)
    gravel = sum(c["n"] * c["d"] ** 2 for c in sch.gravel(full))
    assert n * sch.sand_diameter() ** 2 / (n * sch.sand_diameter() ** 2 + gravel) == \
        pytest.approx(0.2, abs=2e-4)
    # the shears span the gravel from below its threshold to past three times it
    assert full.tau_stars_g[-1] / full.tau_stars_g[0] >= 6
    lines = []
    costs, seconds = estimate(full, 2, beds, False, say=lines.append)
    assert seconds <= 90 * 60 and len(costs) == 5 and "estimated total" in lines[-1]
    assert [c.runs for c in costs] == [len(full.tau_stars_g) * full.replicates] * 5
    # more sand, more grains, dearer runs
    assert all(a.run_seconds < b.run_seconds for a, b in zip(costs, costs[1:]))
    _, quick = estimate(sch.QUICK, 1, plan_beds(sch.QUICK, None), False, say=lambda _: None)
    assert quick < 60


def test_the_estimate_runs_nothing_and_bad_shears_are_refused(tmp_path):
    proc = run_mbs("composition", "--estimate", "--np", "2", "-o", tmp_path / "c")
    assert "estimated total" in proc.stdout and "prior rule" in proc.stdout
    assert not (tmp_path / "c").exists()
    for bad in ("0.1,0.2", "0.2,0.1,0.3"):
        proc = run_mbs("composition", "--estimate", "--tau-star", bad, check=False)
        assert proc.returncode == 2 and "--tau-star" in proc.stderr
    # a page from a directory that holds no study: refused in one line, nothing written
    proc = run_mbs("composition", "--page-only", "-o", tmp_path / "none", check=False)
    assert proc.returncode == 2 and "holds no composition study" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and not (tmp_path / "none").exists()


def test_the_quick_study_end_to_end(tmp_path):
    out, page = tmp_path / "runs", tmp_path / "page"
    proc = run_mbs("composition", "--quick", "--np", "1", "-o", out, "--publish", page,
                   timeout=300)
    # the cost is printed before anything is packed
    assert proc.stdout.index("estimated total") < proc.stdout.index("[mbs] packing")
    text = (page / "README.md").read_text()
    assert text.startswith("**NOT CONVERGED")
    assert "targets met" in text and text.count("**met**") + text.count("**missed**") + \
        text.count("**no data**") == 4
    for name in ("w_star_phi.png", "tau_rm.png", "bed_fs_0.png", "bed_fs_0.3.png",
                 "frame_highest_fs.png"):
        assert (page / name).read_bytes()[:4] == b"\x89PNG", name
    # composition.json read and written again is the same text, field for field
    data = json.loads((page / "composition.json").read_text())
    record = CompositionRecord.from_json(data)
    assert json.dumps(record.to_json(), indent=2) == json.dumps(data, indent=2)
    assert record.extra == {} and all(r.extra == {} for r in record.rows)
    study = json.loads((out / "study.json").read_text())
    assert json.dumps(CompositionStudyRecord.from_json(study).to_json()) == json.dumps(study)
    zero, sandy = record.rows
    # no sand in the bed of F_s 0; each row's F_s the mean of its beds'; theirs by the formula
    assert zero.f_s == 0.0 and zero.n_sand == 0 and sandy.n_sand > 0 and sandy.f_s > 0
    assert sandy.f_s == pytest.approx(np.mean(sandy.f_s_beds))
    for row in record.rows:
        assert row.tau_star_rm_wc == pytest.approx(
            float(formulas.wilcock_crowe_reference_shields(row.f_s)))
        assert row.tau_star_rm["method"] in ("reference", "fit", "onset", None)
        assert row.tau_star_rm["value"] is not None or row.tau_star_rm["reason"]
    assert zero.tau_star_rm_ratio_wc == 1.0 and sandy.tau_star_rm_ratio_wc < 1.0
    assert record.tau_star_g == list(sch.QUICK.tau_stars_g) and len(record.targets) == 3
    # a run's F_i are its bed's shares as packed, the bed the study measured
    run = RunRecord.from_json(json.loads(
        next((page / "fs_0.3").glob("tau_*_r1/run.json")).read_text()))
    packed = json.loads((page / "fs_0.3" / "pack_r1" / "pack.json").read_text())
    assert run.bed_surface_shares == packed["surface_shares"]
    assert sand_fraction(packed["surface_shares"]) == pytest.approx(sandy.f_s_beds[0])
    # the page's directory gets the runs' records, never a dump
    assert not list(page.rglob("*.lammpstrj")) and not list(page.rglob("*.restart"))
    # --page-only writes the same page and record from the runs
    (page / "README.md").unlink()
    run_mbs("composition", "--quick", "-o", out, "--page-only", "--publish", page)
    assert (page / "README.md").read_text() == text
    assert json.loads((page / "composition.json").read_text()) == data
