"""The schedule of the study: which sweeps (config, overrides, tau*) make it, full and quick."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from mbs.io.records import ResolvedBed
from mbs.io.rundir import REPRODUCTION_RECORD
from mbs.workflow import render
from mbs.workflow.bed.box import PACK_SECONDS_PER_GRAIN

CALIBRATION_CONFIG = "uniform_5mm.toml"
GRADED_CONFIG = "paper_table1.toml"
LONG_GRADED_CONFIG = "paper_table1_long.toml"   # 3x longer, 48 grains of 4.47 mm
GRADED_REPLICATES = 5                            # independent beds per tau* of the graded sweep
QUICK_CONFIG = "quick.toml"
CONTACT_MODES_DIR = "contact_modes"      # one sweep per mode, compared with each other
REPRODUCTION_JSON = REPRODUCTION_RECORD      # the study's record (mbs.io.rundir names it)
FLUID_MODES = ("rans", "loglaw")         # flow.fluid: the 1-D fluid solved from the grains, the
                                         # paper's imposed log law; every sweep names its own

# Cost of a run: wall seconds per step = overhead + per grain x grains (the bed's classes), per
# flow mode, one rank a run on cores of their own: the straight line through the committed
# reproduction's two beds (results/paper, its cost table, 76 runs from 25bab0e on 2 quiet
# cores, reports included): 200 grains 3.96e-5 (rans) and 3.75e-5 s (loglaw) per step, 2610
# grains 2.66e-4 and 2.21e-4. It predicts the vertical-sorting runs (20 s of the 2610-grain bed)
# at 22.1 min under rans and 18.4 under loglaw, measured 20.7 and 18.5. The earlier figures,
# from bench/fluid_cost.py at load 4.4-5.3 on the 2 cores (2.2e-7 and 1.35e-7 s per
# grain-step), were 2.1-2.3x these: a shared machine's load adds to this as much.
STEP_SECONDS = {"rans": (2.09e-5, 9.38e-8), "loglaw": (2.22e-5, 7.62e-8)}   # (overhead, per grain)


def sweep_fluid(overrides: tuple[str, ...]) -> str | None:
    """The flow.fluid a sweep's overrides name (None if they name none)."""
    for item in overrides:
        key, _, value = item.partition("=")
        if key.strip() == "flow.fluid":
            return value.strip().strip("'\"")
    return None


@dataclass(frozen=True)
class SweepPlan:
    """One sweep of the reproduction: a config, its overrides and its tau* values."""
    name: str                   # directory under the output, e.g. "graded/rans"
    config: str                 # file in inputs/
    tau_stars: tuple[float, ...]
    overrides: tuple[str, ...] = ()
    purpose: str = ""

    @property
    def fluid(self) -> str | None:
        return sweep_fluid(self.overrides)


@dataclass(frozen=True)
class Schedule:
    label: str
    converged: bool             # False: a demonstration schedule, the report says so
    sweeps: tuple[SweepPlan, ...] = field(default_factory=tuple)


def _fluid(mode: str) -> str:
    return f'flow.fluid="{mode}"'


# Run lengths and replicates, from the budget: 120 min on 2 ranks for the whole reproduction.
# `mbs reproduce --np 2 --estimate`: the calibration 2.7 min, graded/rans 42.0, graded/loglaw
# 35.8 (with their 5 packs each), the two choices 5.7, the contact modes 0.8: 87.0 min, which
# leaves 33 min for what the models' changes add to a step.
#
# Five replicate beds, not longer windows: each class's rate at tau*_m >= 0.12 is to carry a
# between-replicate standard error of at most 30 % of its mean, and in the committed reproduction
# (results/paper, 3 beds of 1.8 s windows, 25bab0e) the beds' spread there was 1.4-10 times
# (median 4.4) what their runs' block errors give, over the 14 classes and shears that moved:
# the beds differ by about 18 times the variance of a window's noise, which is all a longer
# window shrinks (as 1/T), while more beds shrink both (as 1/N). So the cost of two more beds a
# shear buys a s.e. 0.77 times the three beds', and the same cost spent on windows 1.8 times as
# long buys 0.99 times. All six shears get the five: a sweep gives every shear the same beds (one
# config), and the low shears' onsets and threshold intervals gain as much. A bed that has not
# started moving within its run is counted at its shear (post/incubation.py).
#
# What a window buys is the detection limit of each run (post/summary.py): the larger of 2
# block errors of q* and one grain stepping one diameter in the window,
# q*_det = A2 d_i^2 / (f_i L T sqrt((s-1) g d_i)) = C_i / T, on the 150 mm bed with
# C_i = 1.9e-4, 3.8e-4, 3.4e-4, 4.4e-4, 1.6e-3 s (0.35 .. 4.47 mm). A window of T on L costs
# as much as T/3 on L/3 and tells the same q*: the limit is set by L x T summed over the runs,
# which the budget fixes; the 150 mm bed keeps 7-10 coarse grains at the surface, the
# replicates give the bootstrap intervals.
#
# W*_i = 0.002 is out of reach of one run at any affordable T. The one-grain term puts it
# above the limit only from tau*_i = (C_i / (0.002 T))^(2/3) on: with T = 1.8 s from tau*_m =
# 0.020, 0.082, 0.14, 0.24, 1.07 (classes 1-5); the 4.47 mm class's reference point at
# Ashida-Michiue's tau*_m 0.063 would need T = 130 s. The block errors are larger still: 0.8 s
# probes at tau* 0.05 (one bed, 1 rank) gave W* detection limits 0.15-0.44 (rans) and 0.55-4.2
# (loglaw), 2 orders above 0.002, falling only as T^-1/2. So the windows are as long as the
# budget allows and the page states, per class and mode, the detection limit of the runs that
# bracket the reference point; the fitted law, the onset brackets and the bootstrap intervals
# carry the thresholds.
#
# what REPRODUCTION.md says of the choice (the numbers above)
REPLICATES_CHOICE = (
    f"The graded sweeps run {GRADED_REPLICATES} replicate beds a shear, not longer windows: in the "
    "reproduction before this schedule (3 beds, 1.8 s windows) the beds' rates at tau*_m >= 0.12 "
    "spread 1.4-10 times (median 4.4) more than their runs' block errors give, so the same cost "
    "buys a between-replicate error 0.77 times the three beds' in five beds and 0.99 times in "
    "windows 1.8 times as long (the cost section gives the same figure for these runs).")

# The uniform bed is cheap (200 grains at 3e-5 s): 1 s of spin-up and 6 s of window per point.
_UNIFORM_RUN = ("run.spinup_time=1.0", "run.run_time=6.0", "run.dump_time=0.02")
# The graded windows: 1.8 s after 0.4 s of spin-up (the probes' steady windows began at
# 0.3-0.4 s).
_GRADED_RUN = ("run.spinup_time=0.4", "run.run_time=1.8", "run.dump_time=0.01")
_CHOICE_RUN = ("run.spinup_time=0.4", "run.run_time=1.5", "run.dump_time=0.01")
# Contact mode paper needs 2e-8 s on the graded bed (200 times the steps of hooke_history):
# the full schedule runs it on the quick bed only and REPRODUCTION.md gives its cost.
_QUICK_BED_RUN = ("run.spinup_time=0.3", "run.run_time=3.0", "run.dump_time=0.01")

# The uniform calibration: 0.05-0.1 where MPM and Wong-Parker start (0.047, 0.0495), 0.2-1 for
# the log-log slope of q* (MPM and Wong-Parker 1.7 over 0.2-1, 1.5 far above); 8 points: 4
# rounds of 2.
_UNIFORM_TAUS = (0.05, 0.07, 0.1, 0.15, 0.2, 0.3, 0.5, 1.0)
# The graded sweeps, 6 shears each (30 runs: 15 rounds of 2), placed where each flow mode's
# classes start to move. Ashida-Michiue put every class's reference point at tau*_m =
# tau*_cm (tau*_ci/tau*_cm) d_i/d_m = 0.042 (0.35, 0.92 mm), 0.045 (1.68 mm), 0.050 (2.44 mm),
# 0.063 (4.47 mm). The probes at tau*_m = 0.05 (0.8 s windows) found the two modes on either
# side of that: under rans only the 1.68 mm class's W* (0.18) was just above its detection
# limit (0.17), the others below theirs (0.15-0.44); under loglaw every class moved (W* 20-26,
# the 4.47 mm class 0.9).
# rans: 0.04 and 0.06 bracket Ashida-Michiue's points (and the probe's still bed), 0.08 is the
# done-when's upper tau*_cm, 0.12 and 0.2 bracket the reference points rans puts above, 0.2
# and 0.4 the 4.47 mm class's rate at tau*_m >= 0.1.
# Probes with the frontal drag rule (flow.drag's default; the 50 mm bed, one bed, 0.4 s spin-up +
# 0.8 s window at tau*_m 0.01, 0.02, 0.04, 0.08, 0.15, 0.3) put the onsets where the schedule
# already had them: under rans no class beyond 2 s.e. at 0.04, the 0.92 mm class at 0.08 (q*
# 0.24 +- 0.06), every class but the 4.47 mm one at 0.15 (the 50 mm bed of seed 2000 has no
# 4.47 mm grain at its surface): rans keeps its six shears.
_RANS_TAUS = (0.04, 0.06, 0.08, 0.12, 0.2, 0.4)
# loglaw with the frontal rule: on the 150 mm bed (one bed, 0.4 s + 1.2 s) no class beyond its
# detection limit at 0.01, the fines at 0.02 (q* 0.60 +- 0.05), classes 2-4 by 0.04 and the 4.47
# mm class between 0.04 (0.0014 +- 0.0013, limit 0.0026) and 0.08 (0.036 +- 0.006), where the
# centre rule had moved every class by 0.02: 0.01-0.04 bracket classes 1-4, 0.04-0.1 the 4.47 mm
# class (Ashida-Michiue's 0.063), 0.2 its rate well above.
_LOGLAW_TAUS = (0.01, 0.02, 0.04, 0.06, 0.1, 0.2)
GRADED_TAUS = {"rans": _RANS_TAUS, "loglaw": _LOGLAW_TAUS}

FULL = Schedule("full", True, (
    *(SweepPlan(f"calibration/{mode}/alpha_{alpha}", CALIBRATION_CONFIG, _UNIFORM_TAUS,
                (_fluid(mode), f"material.alpha_cn={alpha}", *_UNIFORM_RUN),
                f"alpha_cn calibration on uniform 5 mm, flow {mode}")
      for mode in FLUID_MODES for alpha in ("1.0", "1.3")),
    *(SweepPlan(f"graded/{mode}", LONG_GRADED_CONFIG, GRADED_TAUS[mode],
                (_fluid(mode), f"run.replicates={GRADED_REPLICATES}", *_GRADED_RUN),
                f"graded Table-1 sweep, 150 mm bed, {GRADED_REPLICATES} replicates, flow {mode}")
      for mode in FLUID_MODES),
    # the sheltering and bed-level rules act only on the imposed log law: loglaw, at 0.04 where
    # every class moves near its threshold (hiding matters most there), against graded/loglaw.
    # Left out: shelter = "below" (between "none" and "exposed"; 4.4 min with its packing) and
    # contact mode scaled on the 50 mm bed (3.9 min): the quick bed's contact-mode sweeps below
    # compare scaled with hooke_history (and paper) in the same flow mode.
    SweepPlan("choices/loglaw/shelter_none", LONG_GRADED_CONFIG, (0.04,),
              (_fluid("loglaw"), "flow.shelter=none", *_CHOICE_RUN),
              "sheltering rule: none (vs exposed)"),
    SweepPlan("choices/loglaw/surface_highest", LONG_GRADED_CONFIG, (0.04,),
              (_fluid("loglaw"), "flow.surface=highest", *_CHOICE_RUN),
              "bed level: the paper's literal highest-grain rule (vs packed)"),
    # the three contact modes side by side where the paper's own mode is affordable: the quick
    # bed (1.5-3 mm) runs mode paper at 3.9e-6 s; under the log law (the paper's), because under
    # rans this bed does not move at tau* 0.1 (docs/model.md s9) and the comparison would be empty
    *(SweepPlan(f"{CONTACT_MODES_DIR}/loglaw/{mode}", QUICK_CONFIG, (0.1, 0.3),
                (_fluid("loglaw"), f"contacts.mode={mode}", "contacts.dt_policy=shorten",
                 *_QUICK_BED_RUN), f"contact mode {mode} on the quick bed, flow loglaw")
      for mode in ("hooke_history", "scaled", "paper")),
))

# the uniform bed at tau* 0.8 needs about 0.5 s to bring its transport up to a steady rate
_QUICK_UNIFORM = ("run.spinup_time=0.5", "run.run_time=1.0", "run.dump_time=0.01")
_QUICK_GRADED = ("run.spinup_time=0.04", "run.run_time=0.12", "run.dump_time=0.004")
# small but through every part of the page: both flow modes (loglaw at two shears only), two
# beds a shear under rans (the spread between replicates; two shears on each side of the
# threshold of the rates) and one loglaw choice against its loglaw baseline; estimated 2.1 min on
# 2 ranks, the calibration at the two ends of its range (one round of 2 runs)
QUICK = Schedule("quick", False, (
    *(SweepPlan(f"calibration/{mode}/alpha_1.3", CALIBRATION_CONFIG, (0.05, 0.8),
                (_fluid(mode), "material.alpha_cn=1.3", *_QUICK_UNIFORM),
                f"alpha_cn calibration on uniform 5 mm, flow {mode}") for mode in FLUID_MODES),
    SweepPlan("graded/rans", GRADED_CONFIG, (0.03, 0.06, 0.2, 0.6),
              (_fluid("rans"), "run.replicates=2", *_QUICK_GRADED),
              "graded Table-1 sweep, 2 replicates, flow rans"),
    SweepPlan("graded/loglaw", GRADED_CONFIG, (0.06, 0.3),
              (_fluid("loglaw"), *_QUICK_GRADED), "graded Table-1 sweep, flow loglaw"),
    SweepPlan("choices/loglaw/shelter_none", GRADED_CONFIG, (0.06,),
              (_fluid("loglaw"), "flow.shelter=none", *_QUICK_GRADED),
              "sheltering rule: none (vs exposed)"),
))

SCHEDULES = {"full": FULL, "quick": QUICK}


def step_seconds(fluid: str, n_grains: int) -> float:
    """CPU-seconds of one step of a bed of n_grains in flow mode `fluid` (STEP_SECONDS)."""
    overhead, per_grain = STEP_SECONDS[fluid]
    return overhead + per_grain * n_grains


def estimated_cost(n_grains: int, total_steps: int, runs: int, ranks: int,
                   fluid: str = "rans") -> float:
    """Wall seconds of `runs` runs of `total_steps` steps on a bed of n_grains, one rank a run
    and `ranks` of them at a time (the sweep's ensemble: equal runs go in ceil(runs/ranks)
    rounds)."""
    return step_seconds(fluid, n_grains) * total_steps * math.ceil(runs / max(1, ranks))


@dataclass(frozen=True)
class PlanCost:
    """Estimated cost of one sweep: its runs on the ranks, then its beds packed one by one."""
    runs: int
    steps: int
    grains: int
    fluid: str
    beds: int
    run_seconds: float
    pack_seconds: float

    @property
    def seconds(self) -> float:
        return self.run_seconds + self.pack_seconds

    def line(self, name: str, ranks: int) -> str:
        return (f"{name} ({self.fluid}): {self.runs} runs x {self.steps} steps x {self.grains} "
                f"grains ~ {self.run_seconds / 60:.1f} min on {ranks} rank(s), packing "
                f"{self.beds} bed(s) ~ {self.pack_seconds / 60:.1f} min")


def plan_cost(plan: SweepPlan, bed: ResolvedBed, ranks: int) -> PlanCost:
    """The cost of a sweep from its resolved config (overrides applied, dt the stability
    check's)."""
    beds = bed.run.replicates
    runs = len(plan.tau_stars) * beds
    steps = render.run_schedule(bed)["total_steps"]
    grains = bed.n_grains
    fluid = bed.flow.fluid
    return PlanCost(runs, steps, grains, fluid, beds,
                    estimated_cost(grains, steps, runs, ranks, fluid),
                    PACK_SECONDS_PER_GRAIN * grains * beds)


def schedule_table(schedule: Schedule, costs: dict[str, PlanCost] | None = None,
                   ranks: int = 1) -> str:
    """The schedule as markdown (for REPRODUCTION.md), with each sweep's estimated cost."""
    costs = costs or {}
    rows = ["| sweep | flow | config | tau* | overrides | purpose | estimated min "
            f"(runs + packing, {ranks} rank(s)) |", "|---|---|---|---|---|---|---|"]
    total = 0.0
    for p in schedule.sweeps:
        c = costs.get(p.name)
        total += c.seconds if c else 0.0
        cost = f"{c.run_seconds / 60:.1f} + {c.pack_seconds / 60:.1f}" if c else "—"
        rows.append(f"| `{p.name}` | {p.fluid or '—'} | `{p.config}` | "
                    f"{', '.join(f'{t:g}' for t in p.tau_stars)} | "
                    f"{' '.join(f'`{o}`' for o in p.overrides)} | {p.purpose} | {cost} |")
    if costs:
        rows.append(f"| total | | | | | | **{total / 60:.1f}** |")
    return "\n".join(rows) + "\n"
