"""The composition study's schedule: the gravel and its sand, the surface sand fractions, the
packing survey that finds the sand for each, the shears, replicates and run lengths (full and
quick), and what it all costs by the project's cost model.

Every bed is the gravel of inputs/composition/gravel_sand.toml (the Table-1 classes 2.44 and
4.47 mm in Table 1's proportions) with its sand class (0.92 mm) at the count that puts the
sand at a target share of the surface; the F_s = 0 bed has no sand class. The shears are set on
the gravel: tau*_g, the Shields number of the gravel's own d_m, is the same u* in every bed
(tau*_m = tau*_g d_g / d_m of the bed), so the gravel's W* at one tau*_g is the same flow over
beds that differ only in their sand.
"""

from __future__ import annotations

from dataclasses import dataclass

from mbs import physics
from mbs.io.records import ResolvedBed, Settings
from mbs.workflow import config as cfg
from mbs.workflow import render
from mbs.workflow.bed.box import PACK_SECONDS_PER_GRAIN, resolve
from mbs.workflow.render import INPUTS_DIR

from ..gotoh2000.schedule import step_seconds
from ..sorting.cases import CaseCost, ensemble_seconds

CONFIG = "composition/gravel_sand.toml"
SAND_LIMIT = physics.WC_SAND_LIMIT      # sand: the classes finer than this (Wilcock & Crowe)
# F_s by the share of the surface seen from above (mbs.surface_shares.top_shares: the fraction
# of the bed's plan where the topmost grain is sand), the areal share a photograph's point count
# gives of a flume's surface, as Wilcock & Crowe's surface fractions are
SURFACE_MEASURE = "top"
TARGET_SAND_FRACTIONS = (0.0, 0.1, 0.2, 0.3, 0.4)

# The packing survey: one bed at each of these bulk sand fractions (by disc area), packed as the
# study packs its beds; the bulk fraction of each target F_s is read off the measured curve.
# The survey of this schedule (seeds 4300-4306, rans defaults of c407ee1) found F_s 0.068,
# 0.179, 0.213, 0.274, 0.349, 0.431, 0.465: the sand 1.4 times as common from above as in bulk
# (1.8 at 0.1), F_s = 0.4 at a bulk share of 0.28; 0.4 is there in case a later model packs the
# sand lower.
SURVEY_BULK = (0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4)
SURVEY_SEED_OFFSET = 1000       # the survey's beds: packing.seed + this + k (apart from the study's)
# the estimate before the survey has run: bulk = F_s / this (the survey above)
PRIOR_TOP_OVER_BULK = 1.4

# Shears on the gravel's d_m (3.25 mm). Probes of this bed under rans (0.5 s + 2 s, one bed):
# the gravel alone at tau*_g 0.05, 0.1, 0.2 gave q* of the 2.44 mm class 6e-5 (still), 0.0057
# +- 0.002, 0.28 and of the 4.47 mm class nothing above its detection limit even at 0.2 (tau*_i
# 0.145); with sand at F_s 0.30 the 2.44 mm class carried 0.021 at 0.1 (3.7 times the
# gravel-only bed's). Wilcock & Crowe put the gravel's reference shear near tau*_sm 0.036 (F_s 0)
# to 0.021 (sandy). So the sweep spans a factor 8 in seven log-spaced steps, from below the
# gravel's threshold in both pictures to about three times today's (0.1): it holds the gravel's
# threshold and about three times it whichever way the models move it (`--tau-star` sets others).
TAU_STARS_G = (0.04, 0.057, 0.08, 0.113, 0.16, 0.226, 0.32)
# Replicates and windows, from the budget (about 90 min on 2 cores): five beds a F_s, each run
# 1 s of spin-up (beds that start late, as the reproduction's did) and a 4 s window, a frame
# every 0.02 s (200 frames: block errors over at least 8 blocks of 25)
REPLICATES = 5
RUN = ("run.spinup_time=1.0", "run.run_time=4.0", "run.dump_time=0.02", "run.restart_time=1.0")

# Post-processing a run (mbs post in the study's process, one at a time after the runs):
# measured on this bed at a load of 5, 1.1 and 1.5 CPU-s for 201 frames of 388 and 1188 grains
POST_SECONDS = (1.0, 3.0e-6)    # (per run, per grain and frame)


@dataclass(frozen=True)
class Schedule:
    label: str
    converged: bool                 # False: a demonstration, the page says so on its first line
    targets: tuple[float, ...]      # surface sand fractions F_s, the first 0
    survey: tuple[float, ...]       # bulk sand fractions of the packing survey
    tau_stars_g: tuple[float, ...]
    replicates: int
    run: tuple[str, ...]            # the run's length overrides
    length: float | None = None     # domain.length (None: the config's)
    gravel_scale: float = 1.0       # the gravel's counts times this (a smaller bed)

    def with_shears(self, tau_stars_g: tuple[float, ...]) -> "Schedule":
        return Schedule(self.label, self.converged, self.targets, self.survey,
                        tuple(tau_stars_g), self.replicates, self.run, self.length,
                        self.gravel_scale)


FULL = Schedule("full", True, TARGET_SAND_FRACTIONS, SURVEY_BULK, TAU_STARS_G, REPLICATES, RUN)
# Through every part of the page in well under a minute on one core: a 30 mm bed, the two ends
# of the F_s range, three shears, two beds each, 0.2 s runs.
QUICK = Schedule("quick", False, (0.0, 0.3), (0.1, 0.25), (0.08, 0.16, 0.32), 2,
                 ("run.spinup_time=0.05", "run.run_time=0.15", "run.dump_time=0.005",
                  "run.restart_time=0.15"), length=0.030, gravel_scale=0.2)
SCHEDULES = {"full": FULL, "quick": QUICK}


def base_config() -> dict:
    return cfg.load(INPUTS_DIR / CONFIG)


def split_classes(classes) -> tuple[list[dict], list[dict]]:
    """(sand, gravel): the classes finer than SAND_LIMIT and the others."""
    sand = [dict(c) for c in classes if c["d"] < SAND_LIMIT]
    return sand, [dict(c) for c in classes if c["d"] >= SAND_LIMIT]


def gravel(schedule: Schedule, config: dict | None = None) -> list[dict]:
    """The gravel classes {d, n} of the schedule's beds."""
    _, found = split_classes(Settings(config or base_config()).bed.classes)
    return [{"d": c["d"], "n": max(1, round(c["n"] * schedule.gravel_scale))} for c in found]


def sand_diameter(config: dict | None = None) -> float:
    sand, _ = split_classes(Settings(config or base_config()).bed.classes)
    if len(sand) != 1:
        raise cfg.ConfigError(str(INPUTS_DIR / CONFIG), "bed.classes",
                              f"needs one class finer than {SAND_LIMIT * 1e3:g} mm (the sand), "
                              f"has {len(sand)}")
    return sand[0]["d"]


def mean_diameter(classes: list[dict], dimension: int = 2) -> float:
    """d_m = sum f_i d_i, f_i by disc area (2-D) or volume (3-D), as config.mean_diameter."""
    solid = [c["n"] * c["d"] ** dimension for c in classes]
    return sum(s * c["d"] for s, c in zip(solid, classes)) / sum(solid)


def gravel_diameter(schedule: Schedule) -> float:
    """d_g, the gravel's own d_m: the diameter of the shears tau*_g."""
    return mean_diameter(gravel(schedule))


def sand_count(schedule: Schedule, bulk: float) -> int:
    """Sand grains that make `bulk` of the bed's solid (disc area): n_s d_s^2 = bulk/(1-bulk)
    sum_gravel n d^2."""
    if not 0 <= bulk < 1:
        raise ValueError(f"a bulk sand fraction must lie in [0, 1), got {bulk}")
    d_s = sand_diameter()
    solid = sum(c["n"] * c["d"] ** 2 for c in gravel(schedule))
    return int(round(bulk / (1.0 - bulk) * solid / d_s ** 2))


def bed_classes(schedule: Schedule, n_sand: int) -> list[dict]:
    """The bed's classes: its sand (none when n_sand is 0) and the gravel."""
    sand = [{"d": sand_diameter(), "n": n_sand}] if n_sand > 0 else []
    return sand + gravel(schedule)


def _toml_classes(classes: list[dict]) -> str:
    return "[" + ", ".join(f"{{d = {c['d']!r}, n = {c['n']}}}" for c in classes) + "]"


def bed_overrides(schedule: Schedule, n_sand: int, seed_offset: int = 0,
                  replicates: int | None = None) -> tuple[str, ...]:
    """The overrides of a bed of the schedule with n_sand grains of sand: its classes, the
    bed's length, the packing seed (+ seed_offset), replicates and run length."""
    out = [f"bed.classes={_toml_classes(bed_classes(schedule, n_sand))}",
           f"run.replicates={schedule.replicates if replicates is None else replicates}",
           *schedule.run]
    if schedule.length is not None:
        out.append(f"domain.length={schedule.length!r}")
    if seed_offset:
        out.append(f"packing.seed={Settings(base_config()).packing.seed + seed_offset}")
    return tuple(out)


def bed_resolved(overrides: tuple[str, ...]) -> ResolvedBed:
    path = INPUTS_DIR / CONFIG
    return resolve(cfg.load(path, overrides), str(path))


def bed_name(f_s: float) -> str:
    """The directory of a target F_s's sweep, e.g. fs_0.3."""
    return f"fs_{f_s:g}"


def shears_m(schedule: Schedule, classes: list[dict]) -> list[float]:
    """tau*_m of each shear tau*_g on a bed of these classes (the same u* on every bed)."""
    ratio = gravel_diameter(schedule) / mean_diameter(classes)
    return [float(f"{t * ratio:.6g}") for t in schedule.tau_stars_g]


def prior_sand_counts(schedule: Schedule) -> dict[float, int]:
    """Each target's sand before the survey has measured it: bulk = F_s / PRIOR_TOP_OVER_BULK."""
    return {f: sand_count(schedule, f / PRIOR_TOP_OVER_BULK) for f in schedule.targets}


@dataclass(frozen=True)
class BedCost:
    """The estimated cost of one target's sweep: its runs (one rank each), its beds' packing
    and the runs' post-processing."""
    name: str
    n_sand: int
    grains: int
    fluid: str
    runs: int
    steps: int
    run_seconds: float          # one run on a rank of its own
    pack_seconds: float         # all its beds, one after the other
    post_seconds: float         # all its runs, one after the other

    def line(self) -> str:
        return (f"{self.name} ({self.fluid}): {self.n_sand} sand grains, {self.grains} in all, "
                f"{self.runs} runs x {self.steps} steps ~ {self.run_seconds / 60:.2f} min each "
                f"on one rank; packing ~ {self.pack_seconds / 60:.1f} min, post ~ "
                f"{self.post_seconds / 60:.1f} min")


def bed_cost(schedule: Schedule, f_s: float, n_sand: int) -> BedCost:
    bed = bed_resolved(bed_overrides(schedule, n_sand))
    sched = render.run_schedule(bed)
    steps, grains = sched["total_steps"], bed.n_grains
    runs = len(schedule.tau_stars_g) * schedule.replicates
    frames = sched["window_steps"] // sched["dump_steps"] + sched["spinup_steps"] // \
        sched["dump_steps"] + 1
    return BedCost(bed_name(f_s), n_sand, grains, bed.flow.fluid, runs, steps,
                   step_seconds(bed.flow.fluid, grains) * steps,
                   PACK_SECONDS_PER_GRAIN * grains * schedule.replicates,
                   runs * (POST_SECONDS[0] + POST_SECONDS[1] * grains * frames))


def survey_seconds(schedule: Schedule) -> float:
    """Packing the survey's beds, one after the other."""
    return sum(PACK_SECONDS_PER_GRAIN * bed_resolved(bed_overrides(
        schedule, sand_count(schedule, b), replicates=1)).n_grains for b in schedule.survey)


def total_seconds(costs: list[BedCost], ranks: int, survey: float = 0.0) -> float:
    """The study's wall seconds: every run in one ensemble on `ranks` ranks (each run started
    on the first rank free, the longest first), after the survey and the beds are packed one by
    one, then the runs post-processed one by one."""
    per_run = [CaseCost(c.name, c.grains, c.steps, 2, c.fluid, c.run_seconds, 0.0)
               for c in costs for _ in range(c.runs)]
    return (ensemble_seconds(per_run, ranks) + survey + sum(c.pack_seconds for c in costs)
            + sum(c.post_seconds for c in costs))


def check_shears(values: tuple[float, ...]) -> tuple[float, ...]:
    """--tau-star of the gravel (each a valid tau*, by mbs.workflow.arguments): at least 3
    shears (the fit), ascending."""
    if len(values) < 3 or any(b <= a for a, b in zip(values, values[1:])) or values[0] <= 0:
        raise ValueError(f"--tau-star needs at least 3 ascending shears > 0 (the fit's "
                         f"minimum), got {','.join(f'{v:g}' for v in values)}")
    return values
