"""The full reproduction's schedule: the calibration and the graded sweep in both flow modes, the
graded sweeps on a bed big enough with five replicates, in an estimated wall time (per-mode cost
per step, packing included) that fits 120 min on 2 ranks."""

from mbs.workflow import config
from mbs.studies.gotoh2000.criteria import ABOVE_THRESHOLD
from mbs.studies.gotoh2000.schedule import (FLUID_MODES, FULL, GRADED_REPLICATES,
                                            LONG_GRADED_CONFIG, QUICK, estimated_cost,
                                            schedule_table, step_seconds)
from mbs.studies.gotoh2000.study import _inputs_dir, plan_config, schedule_costs

BUDGET = 120 * 60.0


def test_graded_sweeps_run_replicates_on_a_bed_three_times_longer_in_both_flow_modes():
    graded = [p for p in FULL.sweeps if p.name.startswith("graded/")]
    assert sorted(p.fluid for p in graded) == sorted(FLUID_MODES)
    short = config.load(_inputs_dir() / "paper_table1.toml")
    for plan in graded:
        assert plan.config == LONG_GRADED_CONFIG
        cfg = plan_config(plan)
        assert cfg["flow"]["fluid"] == plan.fluid
        assert cfg["run"]["replicates"] == GRADED_REPLICATES == 5
        assert cfg["domain"]["length"] >= 3 * short["domain"]["length"] * (1 - 1e-12)
        assert cfg["bed"]["classes"][-1]["n"] >= 48 and cfg["bed"]["classes"][-1]["d"] == 4.47e-3
        # same mixture: every class three times as many grains
        assert [c["n"] for c in cfg["bed"]["classes"]] == [3 * c["n"] for c in short["bed"]["classes"]]


def test_every_sweep_names_its_flow_mode_and_the_log_law_rules_run_in_loglaw():
    for schedule in (FULL, QUICK):
        for plan in schedule.sweeps:
            assert plan.fluid in FLUID_MODES, plan.name
            assert plan_config(plan)["flow"]["fluid"] == plan.fluid
            if any(o.startswith(("flow.shelter", "flow.surface")) for o in plan.overrides):
                assert plan.fluid == "loglaw", plan.name
        for part in ("calibration/", "graded/"):
            assert {p.fluid for p in schedule.sweeps if p.name.startswith(part)} == set(FLUID_MODES)


def test_full_schedule_is_estimated_within_120_minutes_on_two_ranks():
    costs = schedule_costs(FULL, 2)
    assert set(costs) == {p.name for p in FULL.sweeps}
    assert sum(c.seconds for c in costs.values()) <= BUDGET
    for plan in FULL.sweeps:
        c = costs[plan.name]
        assert c.fluid == plan.fluid and c.pack_seconds > 0 and c.run_seconds > 0
    # the page's table prints each sweep's cost and the total
    table = schedule_table(FULL, costs, 2)
    assert all(f"`{p.name}`" in table for p in FULL.sweeps) and "| total |" in table


def test_cost_is_per_mode_linear_in_steps_and_shared_by_the_ranks_in_rounds():
    for mode in FLUID_MODES:
        one = estimated_cost(2610, 1000, 1, 1, mode)
        assert one == step_seconds(mode, 2610) * 1000
        assert estimated_cost(2610, 2000, 4, 2, mode) == 4 * one
        # an odd run out waits a round of its own
        assert estimated_cost(2610, 1000, 3, 2, mode) == 2 * one
    # the fluid solved from the grains costs more than the imposed law on the graded beds
    assert all(step_seconds("rans", n) > step_seconds("loglaw", n) for n in (870, 2610))


def test_reproduce_estimate_prints_each_sweep_with_its_mode_and_runs_nothing(tmp_path):
    import re

    from mbs_cli import run_mbs

    out = tmp_path / "repro"
    proc = run_mbs("reproduce", "--np", "2", "--estimate", "-o", out)
    for plan in FULL.sweeps:
        assert f"cost of {plan.name} ({plan.fluid}):" in proc.stdout
    total = float(re.search(r"estimated total: ([0-9.]+) min on 2 rank", proc.stdout).group(1))
    assert total <= BUDGET / 60
    assert not out.exists()


def test_the_quick_schedule_goes_through_the_spread_and_both_sides_of_the_rates_threshold():
    rans = next(p for p in QUICK.sweeps if p.name == "graded/rans")
    assert plan_config(rans)["run"]["replicates"] == 2
    assert sum(t >= ABOVE_THRESHOLD for t in rans.tau_stars) == 2
    assert sum(t < ABOVE_THRESHOLD for t in rans.tau_stars) == 2
    # the full schedule's default mode has shears on both sides as well
    full = next(p for p in FULL.sweeps if p.name == "graded/rans")
    assert sum(t >= ABOVE_THRESHOLD for t in full.tau_stars) == 3
