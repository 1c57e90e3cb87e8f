"""The full reproduction's schedule: the graded sweep on a bed big enough, with replicates, in an
estimated wall time that fits 2 hours on 2 ranks."""

from mbs.workflow import config, render, stability
from mbs.workflow.studies.gotoh2000.schedule import FULL, LONG_GRADED_CONFIG, estimated_cost
from mbs.workflow.studies.gotoh2000.study import _inputs_dir

TWO_HOURS = 7200.0


def _plan_config(plan):
    cfg = config.load(_inputs_dir() / plan.config, plan.overrides)
    return stability.with_stable_dt(cfg)[0]


def test_graded_sweep_runs_replicates_on_a_bed_three_times_longer():
    graded = next(p for p in FULL.sweeps if p.name == "graded")
    assert graded.config == LONG_GRADED_CONFIG
    cfg = _plan_config(graded)
    short = config.load(_inputs_dir() / "paper_table1.toml")
    assert cfg["run"]["replicates"] >= 3
    assert cfg["domain"]["length"] >= 3 * short["domain"]["length"] * (1 - 1e-12)
    assert cfg["bed"]["classes"][-1]["n"] >= 48 and cfg["bed"]["classes"][-1]["d"] == 4.47e-3
    # same mixture: every class three times as many grains
    assert [c["n"] for c in cfg["bed"]["classes"]] == [3 * c["n"] for c in short["bed"]["classes"]]


def test_full_schedule_is_estimated_within_two_hours_on_two_ranks():
    total = 0.0
    for plan in FULL.sweeps:
        cfg = _plan_config(plan)
        runs = len(plan.tau_stars) * cfg["run"]["replicates"]
        steps = render.run_schedule(cfg)["total_steps"]
        total += estimated_cost(sum(c["n"] for c in cfg["bed"]["classes"]), steps, runs, 2)
    assert total < TWO_HOURS
    # the cost is linear in grains, steps and runs, shared by the ranks
    assert estimated_cost(200, 1000, 3, 2) == estimated_cost(100, 1000, 3, 1)
