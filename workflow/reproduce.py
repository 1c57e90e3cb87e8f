"""`mbs reproduce`: the paper's study in one command (issue: reproduce the paper).

  (a) calibration: the uniform 5-mm bed swept over tau* for each alpha_cn of the schedule;
  (b) the graded Table-1 bed swept from tau* = 0.005 to 0.6, dense near the thresholds (all
      five fall near tau*_m 0.04-0.08 if the mixture follows Egiazaroff: equal mobility; the
      low end is for the fines, which move far earlier in the simulation);
  (c) the open choices: the contact-constant mode and the sheltering rule, each varied alone
      at two shear stresses of the graded bed;
  then `mbs report` on every sweep and REPRODUCTION.md, the point-by-point comparison
  (mbs.post.reproduction).

Every sweep is resumable (the sweep machinery skips finished runs), so a killed reproduction
started again with the same command goes on where it stopped. `--quick` runs the same
pipeline on a shortened schedule in a few minutes: its numbers are not converged and
REPRODUCTION.md says so on its first line.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from .commands import _errors
from .config import ConfigError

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


def _inputs_dir() -> Path:
    from .render import INPUTS_DIR
    return INPUTS_DIR


def reproduce(out_dir: Path, schedule: Schedule, np: int = 1, only: tuple[str, ...] = (),
              say=print) -> int:
    """Run every sweep of the schedule, report each, then write REPRODUCTION.md; 0 if all ok."""
    from mbs import engine
    from mbs.post.report import make_report
    from mbs.post.reproduction import write_reproduction

    from . import config as cfg
    from . import stability
    from .runner import git_revision, read_json, write_json_atomic
    from .sweep import sweep

    unknown = set(only) - {p.name for p in schedule.sweeps}
    if unknown:
        raise ValueError(f"--only {', '.join(sorted(unknown))}: not a sweep of the "
                         f"'{schedule.label}' schedule ({', '.join(p.name for p in schedule.sweeps)})")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    record_path = out_dir / REPRODUCTION_JSON
    record = read_json(record_path) or {}
    if record.get("schedule") not in (None, schedule.label):
        raise ConfigError(str(out_dir), "--quick",
                          f"{out_dir} holds a '{record['schedule']}' reproduction; use another -o")
    record.update(schedule=schedule.label, converged=schedule.converged, np=np,
                  lammps_version=engine.lammps_version(), git_revision=git_revision(),
                  sweeps=record.get("sweeps", {}))
    plans = [p for p in schedule.sweeps if not only or p.name in only]
    # every config is checked before the first run starts
    configs = {}
    for plan in plans:
        path = _inputs_dir() / plan.config
        configs[plan.name] = cfg.load(path, plan.overrides)
        stability.with_stable_dt(configs[plan.name], str(path))
    started = time.time()
    failures = 0
    for k, plan in enumerate(plans, 1):
        say(f"[reproduce] {k}/{len(plans)} {plan.name}: {plan.purpose}, tau* = "
            f"{', '.join(f'{t:g}' for t in plan.tau_stars)}")
        t0 = time.time()
        sweep_dir = out_dir / plan.name
        code = sweep(configs[plan.name], sweep_dir, list(plan.tau_stars),
                     str(_inputs_dir() / plan.config), np=np)
        code = make_report(sweep_dir, reader="numpy") or code
        failures += code != 0
        entry = record["sweeps"].get(plan.name, {})
        entry.update(config=plan.config, overrides=list(plan.overrides),
                     tau_star=list(plan.tau_stars), purpose=plan.purpose, status=code,
                     wall_time=entry.get("wall_time", 0.0) + time.time() - t0)
        entry["runs"] = _run_costs(sweep_dir)
        record["sweeps"][plan.name] = entry
        write_json_atomic(record_path, record)
    record["wall_time_this_call"] = time.time() - started
    write_json_atomic(record_path, record)
    write_reproduction(out_dir, record)
    say(f"[reproduce] wrote {out_dir / 'REPRODUCTION.md'} ({time.time() - started:.0f} s)")
    return 1 if failures else 0


# what `--publish` copies: the records, summaries and PNG figures (no dumps, restart files,
# logs, PDFs or time series): a few MB that can live in the repository
PUBLISHED = ("REPRODUCTION.md", "reproduction.json", "calibration.png", "graded/pack/bed.png",
             "**/report/*.png", "**/report/*.md", "**/report/*.json", "**/sweep.json",
             "**/tau_*/run.json", "**/tau_*/summary.json", "**/tau_*/classes.csv")


def publish(out_dir: Path, dest: Path) -> int:
    """Copy the light results (tables, figures, records) of a reproduction to dest."""
    import shutil
    out_dir, dest = Path(out_dir), Path(dest)
    copied = 0
    for pattern in PUBLISHED:
        for src in out_dir.glob(pattern):
            if src.is_file():
                target = dest / src.relative_to(out_dir)
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(src, target)
                copied += 1
    return copied


def _run_costs(sweep_dir: Path) -> list[dict]:
    """Per run: tau*, simulated time, steps, wall time (from run.json)."""
    from .runner import read_json
    rows = []
    for run_json in sorted(sweep_dir.glob("tau_*/run.json")):
        r = read_json(run_json) or {}
        rows.append({"run": run_json.parent.name, "tau_star": r.get("tau_star"),
                     "status": r.get("status"), "dt": r.get("dt"),
                     "simulated_time": (r.get("spinup_time") or 0) + (r.get("run_time") or 0),
                     "steps": r.get("total_steps"), "wall_time": r.get("wall_time")})
    return rows


@_errors
def cmd_reproduce(args) -> int:
    schedule = QUICK if args.quick else FULL
    out = Path(args.output or ("runs/reproduce-quick" if args.quick else "runs/reproduce"))
    code = reproduce(out, schedule, np=args.np, only=tuple(args.only or ()))
    if args.publish:
        n = publish(out, args.publish)
        print(f"[reproduce] published {n} files to {args.publish}")
    return code


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "reproduce", help="the paper's study: calibration, graded sweep, open choices, report",
        description="Run the uniform calibration sweeps, the graded Table-1 sweep and the "
                    "open-choice variants, report each, and write REPRODUCTION.md. Resumable.")
    p.add_argument("--quick", action="store_true",
                   help="a shortened schedule (minutes; not converged, labelled so)")
    p.add_argument("--np", type=int, default=1, help="MPI ranks for each sweep's ensemble")
    p.add_argument("--only", action="append", metavar="SWEEP",
                   help="run only this sweep of the schedule (e.g. graded); repeatable")
    p.add_argument("-o", "--output", type=Path, help="output directory")
    p.add_argument("--publish", type=Path, metavar="DIR",
                   help="then copy the tables, figures and records (no dumps) to DIR, "
                        "e.g. results/paper")
    p.set_defaults(func=cmd_reproduce)


def schedule_table(schedule: Schedule) -> str:
    """The schedule as markdown (for REPRODUCTION.md)."""
    rows = ["| sweep | config | tau* | overrides | purpose |", "|---|---|---|---|---|"]
    for p in schedule.sweeps:
        rows.append(f"| `{p.name}` | `{p.config}` | {', '.join(f'{t:g}' for t in p.tau_stars)} | "
                    f"{' '.join(f'`{o}`' for o in p.overrides)} | {p.purpose} |")
    return "\n".join(rows) + "\n"

