"""The peer ablation's pieces that need no run (bench/peer/compare.py, variants.py, publish.py):
the variant table gives each variant's overrides, a key the schema lacks stops the ablation
before anything runs, the plan and its estimate, the JSON rows with the ratio and its error, the
targets, and the page written from constructed points."""

from __future__ import annotations

import json
import math

import pytest

from mbs.workflow import config as cfg

from yade_side import settings

import compare  # noqa: E402  (bench/peer, on the path yade_side set)
import publish  # noqa: E402
import variants  # noqa: E402

SCHEDULE = compare.FULL
BASE = settings.overrides(0.0, SCHEDULE)


@pytest.fixture(scope="module")
def config():
    return settings.project_config(0.0, SCHEDULE)


def test_the_variant_table_gives_each_variant_its_overrides(config):
    table = {v.name: v for v in variants.all_variants()}
    assert list(table) == ["today", "yade_all", "defaults", "limit_damping", "cd_law",
                           "drag_centre", "profile_bottom", "dt"]
    # the baseline is the model the comparison found, key by key, whatever the defaults are
    assert table["today"].sets(config) == variants.BEFORE
    assert table["today"].beds == ("project", "yade")
    assert table["defaults"].sets(config) == () and table["defaults"].beds == ("project",)
    # every switch, in the table's order, lift included (YADE runs without it), over the baseline
    assert table["yade_all"].sets(config) == variants.BEFORE + (
        "contacts.limit_damping=true", 'flow.cd_law="newton_stokes"', 'flow.drag="centre"',
        "flow.profile_bottom=true", "flow.lift=0.0", "contacts.dt=2.52e-05")
    assert table["yade_all"].beds == ("project", "yade")
    for name in ("limit_damping", "cd_law", "drag_centre", "profile_bottom", "dt"):
        assert table[name].beds == ("project",) and len(table[name].switches) == 1
    # YADE's step: 0.7 of the stability-checked step the config runs at, with the contact
    # constants of contacts.constants_dt (set in the config) unchanged
    assert config["contacts"]["dt"] == 3.6e-5 and config["contacts"]["constants_dt"] == 2.0e-4
    assert float(table["dt"].sets(config)[-1].split("=")[1]) == pytest.approx(0.7 * 3.6e-5, rel=1e-15)
    assert settings.yade_spec(config, SCHEDULE)["contact"]["dt"] == settings.yade_dt(config)


def test_the_keys_that_exist_load_and_one_the_schema_lacks_stops_the_ablation(config):
    existing = variants.select(["today", "limit_damping", "drag_centre", "dt"])
    variants.check(existing, BASE, config)
    loaded = cfg.load(settings.CONFIG, [*BASE, *existing[1].sets(config)])
    assert loaded["contacts"]["limit_damping"] is True
    unknown = variants.Variant("bogus", "a key nobody made", (variants.Switch(
        "bogus", "nothing", ("flow.no_such_key=1",)),), ("project",))
    with pytest.raises(cfg.ConfigError) as refused:
        variants.check(existing + (unknown,), BASE, config)
    text = str(refused.value)
    assert text.startswith("variant bogus of uniform_6mm_3d.toml: flow.no_such_key: unknown key")
    assert "\n" not in text
    with pytest.raises(ValueError, match="unknown variant 'nope'"):
        variants.select(["today", "nope"])


def test_the_plan_runs_every_variant_on_its_beds_and_yade_on_each(tmp_path):
    full = compare.Plan(variants.all_variants(), compare.SHIELDS, SCHEDULE, tmp_path, 0.0)
    # as found and every switch on both beds, the defaults and each switch alone on the project's
    assert len(full.project_points()) == (2 * 2 + 1 + 5) * 5 == 50
    assert full.yade_points() == [(b, t) for b in ("project", "yade") for t in compare.SHIELDS]
    smoke = compare.Plan(variants.select(list(compare.SMOKE_VARIANTS)), compare.SMOKE_SHIELDS,
                         compare.SMOKE, tmp_path, 0.0)
    assert smoke.project_points() == [("project", "today", 0.4), ("yade", "today", 0.4),
                                      ("project", "limit_damping", 0.4)]
    assert smoke.bed_file("yade") == tmp_path / "yade" / "bed.json"
    assert smoke.bed_file("project") == tmp_path / "beds" / "project.json"
    # the estimate: the longest-first schedule on the cores, within the budget
    assert compare._makespan([5.0, 4.0, 3.0, 3.0], 2) == 8.0
    est = compare.estimate(full, 2)
    assert est["project_runs"] == 50 and est["yade_runs"] == 10
    assert est["total_s"] < 60 * compare.BUDGET_MIN
    assert est["runs_s"] >= (est["project_core_s"] + est["yade_core_s"]) / 2


def test_the_command_prints_its_estimate_first_and_refuses_bad_input(capsys):
    assert compare.main(["--estimate", "--variants", "today,limit_damping"]) == 0
    assert capsys.readouterr().out.startswith("[peer] estimate on 2 cores: 15 project runs")
    assert compare.main(["--variants", "today,nope"]) == 2
    assert "compare.py: --variants: unknown variant 'nope'" in capsys.readouterr().err
    assert compare.main(["--np", "0"]) == 2


def point(q, se, **extra):
    return {"q_star": q, "q_star_se": se, "steady": True, "steady_reason": "", "n_blocks": 8,
            "n_samples": 150, "wall_s": 30.0, **extra}


def test_the_rows_hold_both_rates_and_their_ratio_with_its_error(tmp_path):
    plan = compare.Plan(variants.select(["today", "limit_damping"]), (0.1, 0.2), SCHEDULE,
                        tmp_path, 0.0)
    project = {("project", "today", 0.1): point(2e-6, 2.3e-6),
               ("yade", "today", 0.1): point(1e-5, 1e-5),
               ("project", "today", 0.2): point(0.2, 0.01),
               ("yade", "today", 0.2): point(0.1, 0.004),
               ("project", "limit_damping", 0.1): point(0.0, 0.0),
               ("project", "limit_damping", 0.2): point(0.3, 0.012)}
    other = {("project", 0.1): point(0.054, 0.0016), ("project", 0.2): point(0.4, 0.02),
             ("yade", 0.1): point(0.05, 0.002), ("yade", 0.2): point(0.25, 0.005)}
    rows = publish.rows_of(plan, project, other)
    assert [(r["bed"], r["variant"], r["shields"]) for r in rows] == [
        ("project", "today", 0.1), ("project", "today", 0.2), ("yade", "today", 0.1),
        ("yade", "today", 0.2), ("project", "limit_damping", 0.1),
        ("project", "limit_damping", 0.2)]
    row = rows[1]
    for key in ("bed", "variant", "shields", "q_star_project", "q_star_project_se", "q_star_yade",
                "q_star_yade_se", "q_ratio", "q_ratio_se"):
        assert key in row
    # 0.2 +- 0.01 over 0.4 +- 0.02: 0.5, 5 % and 5 % in quadrature
    assert row["q_ratio"] == pytest.approx(0.5, rel=1e-15)
    assert row["q_ratio_se"] == pytest.approx(0.5 * math.hypot(0.05, 0.05), rel=1e-15)
    assert math.isnan(rows[4]["q_ratio"]) and math.isnan(rows[4]["q_ratio_se"])    # q* = 0
    # at rest against moving (the detection rule), and moving against moving
    assert not rows[0]["moves_project"] and rows[0]["moves_yade"]
    effect = publish.effects(rows)
    assert [(e["variant"], e["shields"]) for e in effect] == [("limit_damping", 0.1),
                                                             ("limit_damping", 0.2)]
    assert effect[1]["factor"] == pytest.approx(1.5, rel=1e-15)
    assert effect[1]["factor_se"] == pytest.approx(1.5 * math.hypot(0.04, 0.05), rel=1e-15)
    assert publish.carriers(effect) == [("limit_damping", pytest.approx(1.5), 1)]


def test_the_targets_of_every_switch_as_yade_s():
    rows = [{"bed": "project", "variant": "yade_all", "shields": 0.1, "q_ratio": 0.1,
             "moves_project": False, "moves_yade": False},
            {"bed": "project", "variant": "yade_all", "shields": 0.2, "q_ratio": 1.0 / 1.29,
             "moves_project": True, "moves_yade": True},
            {"bed": "yade", "variant": "yade_all", "shields": 0.1, "q_ratio": 1.0,
             "moves_project": False, "moves_yade": True},
            {"bed": "yade", "variant": "yade_all", "shields": 0.4, "q_ratio": 1.31,
             "moves_project": True, "moves_yade": True}]
    assert publish.targets(rows) == [
        {"bed": "project", "met": True, "points": [{"shields": 0.1, "met": True},
                                                   {"shields": 0.2, "met": True}]},
        {"bed": "yade", "met": False, "points": [{"shields": 0.1, "met": False},
                                                 {"shields": 0.4, "met": False}]}]


def test_the_page_and_the_json_are_written_from_the_points(tmp_path, config):
    plan = compare.Plan(variants.select(["today", "yade_all", "dt"]), (0.1, 0.4), SCHEDULE,
                        tmp_path, 0.0)
    spec = settings.yade_spec(config, SCHEDULE)
    grid = {"cells": 176, "dz": 1.494e-3, "z_ref": 4.17e-3, "surface": 0.2671, "y_b": 0.06712}
    yade = {"grid": grid, "fluid_spinup": {"fluid_time": 136.0, "relative_change_last_s": 1e-5,
                                           "converged": True}, "z_max": 0.0938,
            "yade_version": "2023.02a"}
    project = {p: point(0.1 * p[2], 0.004, git_revision="abc", lammps_version="22 Jul 2025",
                        plugin_version="0.1.0", validity="valid")
               for p in plan.project_points()}
    other = {p: point(0.2 * p[1], 0.006, **yade) for p in plan.yade_points()}
    packing = {"phi_bulk": 0.583, "packed_top_below_y_b_d": 4.26, "y_b": 0.067,
               "thickness_d": 10.2}
    shared = {"same_grains": {"project": True, "yade": True},
              "packings": {"project": packing, "yade": packing},
              "yade_deposit": {"settle_time": 0.76, "settle_wall_s": 45.0, "ke_ratio_max": 1e-4}}
    cost = {"estimate": compare.estimate(plan, 2), "beds_wall_s": 60.0, "runs_wall_s": 600.0,
            "total_wall_s": 660.0, "cores": 2, "command": "bench/peer/compare.py --np 2"}
    publish.write(tmp_path / "out", config, spec, plan, project, other, cost, shared)
    data = json.loads((tmp_path / "out" / publish.JSON_FILE).read_text())
    assert data["same_bed"] is True
    assert len(data["rows"]) == len(plan.project_points()) == 10
    assert [r["q_ratio"] for r in data["rows"]] == [pytest.approx(0.5)] * 10
    assert data["variants"][1]["sets"][-1] == "contacts.dt=2.52e-05"
    page = (tmp_path / "out" / "README.md").read_text()
    # 0.04 +- 0.004 over 0.08 +- 0.006 at Shields 0.4: 0.5 +- 0.5 hypot(0.1, 0.075)
    assert "| project | yade_all | 0.5 ± 0.25 | 0.5 ± 0.062 |" in page
    assert "by the geometric mean of its factor on the project's q* at Shields >= 0.15: `dt` " \
        "x1.00 (1 points)." in page
    assert "HydroForceEngine.cpp:192-265" in page and "ViscoelasticPM.cpp:130-139" in page
    assert (tmp_path / "out" / f"{publish.FIGURE}.png").stat().st_size > 10_000
