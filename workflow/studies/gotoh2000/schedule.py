"""The schedule of the study: which sweeps (config, overrides, tau*) make it, full and quick."""

from __future__ import annotations

from dataclasses import dataclass, field

CALIBRATION_CONFIG = "uniform_5mm.toml"
GRADED_CONFIG = "paper_table1.toml"
QUICK_CONFIG = "quick.toml"
CONTACT_MODES_DIR = "contact_modes"      # one sweep per mode, compared with each other
REPRODUCTION_JSON = "reproduction.json"


@dataclass(frozen=True)
class SweepPlan:
    """One sweep of the reproduction: a config, its overrides and its tau* values."""
    name: str                   # directory under the output, e.g. "graded"
    config: str                 # file in inputs/
    tau_stars: tuple[float, ...]
    overrides: tuple[str, ...] = ()
    purpose: str = ""


@dataclass(frozen=True)
class Schedule:
    label: str
    converged: bool             # False: a demonstration schedule, the report says so
    sweeps: tuple[SweepPlan, ...] = field(default_factory=tuple)


# Run lengths. The uniform bed is cheap (200 grains, dt 1e-4 s): 8 s of flow per point. The
# graded bed costs ~36 s wall per simulated second (870 grains, dt 4e-6 s): 4 s of flow per
# point, which gives about 5-10 % block-averaged standard error on the mixture rate above
# threshold on a 50 mm bed (the sweep's report lists each run's error).
_UNIFORM_RUN = ("run.spinup_time=1.0", "run.run_time=6.0", "run.dump_time=0.02")
_GRADED_RUN = ("run.spinup_time=0.5", "run.run_time=2.5", "run.dump_time=0.01")
_CHOICE_RUN = ("run.spinup_time=0.5", "run.run_time=2.0", "run.dump_time=0.01")
# mode scaled needs dt 9.2e-7 s (4.3 times the steps of hooke_history): a shorter window.
# Mode paper needs 2e-8 s (200 times): 0.5 s of flow would take ~1.5 h here, so the full
# schedule leaves it out and REPRODUCTION.md gives its cost instead.
_SCALED_RUN = ("run.spinup_time=0.2", "run.run_time=0.6", "run.dump_time=0.01")
_QUICK_BED_RUN = ("run.spinup_time=0.3", "run.run_time=3.0", "run.dump_time=0.01")

FULL = Schedule("full", True, (
    SweepPlan("calibration/alpha_1.0", CALIBRATION_CONFIG,
              (0.05, 0.07, 0.1, 0.15, 0.25, 0.4, 0.6, 1.0),
              ("material.alpha_cn=1.0", *_UNIFORM_RUN), "alpha_cn calibration on uniform 5 mm"),
    SweepPlan("calibration/alpha_1.3", CALIBRATION_CONFIG,
              (0.05, 0.07, 0.1, 0.15, 0.25, 0.4, 0.6, 1.0),
              ("material.alpha_cn=1.3", *_UNIFORM_RUN), "alpha_cn calibration on uniform 5 mm"),
    SweepPlan("graded", GRADED_CONFIG,
              (0.005, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.08, 0.1, 0.15, 0.2, 0.3, 0.45,
               0.6),
              _GRADED_RUN, "graded Table-1 sweep"),
    SweepPlan("choices/shelter_none", GRADED_CONFIG, (0.06, 0.3),
              ("flow.shelter=none", *_CHOICE_RUN), "sheltering rule: none (vs exposed)"),
    SweepPlan("choices/shelter_below", GRADED_CONFIG, (0.06, 0.3),
              ("flow.shelter=below", *_CHOICE_RUN), "sheltering rule: below (vs exposed)"),
    SweepPlan("choices/surface_highest", GRADED_CONFIG, (0.06, 0.3),
              ("flow.surface=highest", *_CHOICE_RUN),
              "bed level: the paper's literal highest-grain rule (vs packed)"),
    SweepPlan("choices/mode_scaled", GRADED_CONFIG, (0.06, 0.3),
              ("contacts.mode=scaled", "contacts.dt_policy=shorten", *_SCALED_RUN),
              "contact mode: scaled (vs hooke_history)"),
    # the three contact modes side by side where the paper's own mode is affordable: the quick
    # bed (1.5-3 mm) runs mode paper at 3.9e-6 s
    *(SweepPlan(f"{CONTACT_MODES_DIR}/{mode}", QUICK_CONFIG, (0.1, 0.3),
                (f"contacts.mode={mode}", "contacts.dt_policy=shorten", *_QUICK_BED_RUN),
                f"contact mode {mode} on the quick bed")
      for mode in ("hooke_history", "scaled", "paper")),
))

_QUICK_UNIFORM = ("run.spinup_time=0.2", "run.run_time=0.6", "run.dump_time=0.01")
_QUICK_GRADED = ("run.spinup_time=0.04", "run.run_time=0.12", "run.dump_time=0.004")
QUICK = Schedule("quick", False, (
    SweepPlan("calibration/alpha_1.0", CALIBRATION_CONFIG, (0.05, 0.2, 0.8),
              ("material.alpha_cn=1.0", *_QUICK_UNIFORM), "alpha_cn calibration on uniform 5 mm"),
    SweepPlan("calibration/alpha_1.3", CALIBRATION_CONFIG, (0.05, 0.2, 0.8),
              ("material.alpha_cn=1.3", *_QUICK_UNIFORM), "alpha_cn calibration on uniform 5 mm"),
    SweepPlan("graded", GRADED_CONFIG, (0.03, 0.06, 0.2, 0.6), _QUICK_GRADED,
              "graded Table-1 sweep"),
    SweepPlan("choices/shelter_none", GRADED_CONFIG, (0.06, 0.3),
              ("flow.shelter=none", *_QUICK_GRADED), "sheltering rule: none (vs exposed)"),
))

SCHEDULES = {"full": FULL, "quick": QUICK}


def schedule_table(schedule: Schedule) -> str:
    """The schedule as markdown (for REPRODUCTION.md)."""
    rows = ["| sweep | config | tau* | overrides | purpose |", "|---|---|---|---|---|"]
    for p in schedule.sweeps:
        rows.append(f"| `{p.name}` | `{p.config}` | {', '.join(f'{t:g}' for t in p.tau_stars)} | "
                    f"{' '.join(f'`{o}`' for o in p.overrides)} | {p.purpose} |")
    return "\n".join(rows) + "\n"
