"""Running the study: every sweep of a schedule, its reports, REPRODUCTION.md, and publishing
the light results."""

from __future__ import annotations

import time
from dataclasses import asdict
from pathlib import Path

from mbs import installation
from mbs.io.files import RecordError
from mbs.io.records import (ReproductionRecord, RunRecord, StudySweep, read_record,
                             write_record)
from mbs.io.rundir import PackDir, RunDir, SweepDir, check_folder
from mbs.post.report import make_report
from mbs.provenance import git_revision
from mbs.workflow import config as cfg
from mbs.io.records import ResolvedBed
from mbs.workflow.bed.box import resolve
from mbs.workflow.config import ConfigError
from mbs.workflow.render import INPUTS_DIR
from mbs.workflow.sweep import sweep

from ..publishing import publish_set
from .page import write_reproduction
from .schedule import REPRODUCTION_JSON, PlanCost, Schedule, plan_cost


def _inputs_dir() -> Path:
    return INPUTS_DIR


def plan_bed(plan) -> ResolvedBed:
    """The sweep's config, its file with its overrides, resolved (dt the stability check's)."""
    path = _inputs_dir() / plan.config
    return resolve(cfg.load(path, plan.overrides), str(path))


def plan_config(plan) -> dict:
    """The sweep's config: its file with its overrides, dt the stability check's."""
    return plan_bed(plan).config


def schedule_costs(schedule: Schedule, ranks: int) -> dict[str, PlanCost]:
    """The estimated cost of every sweep of the schedule on `ranks` ranks, by sweep name."""
    return {plan.name: plan_cost(plan, plan_bed(plan), ranks) for plan in schedule.sweeps}


def write_page(out_dir: Path, say=print) -> int:
    """Write REPRODUCTION.md again from the runs and reports already in out_dir (after a change
    to the page, without running anything); 0 if written."""
    check_folder(out_dir, REPRODUCTION_JSON, "-o")
    record = read_record(Path(out_dir) / REPRODUCTION_JSON, ReproductionRecord)
    if not record:
        raise ConfigError(str(out_dir), "--page-only", f"{out_dir} holds no {REPRODUCTION_JSON}: "
                          "run the reproduction first")
    say(f"[reproduce] wrote {write_reproduction(Path(out_dir), record)}")
    return 0


def reproduce(out_dir: Path, schedule: Schedule, ranks: int = 1, only: tuple[str, ...] = (),
              say=print, estimate_only: bool = False) -> int:
    """Run every sweep of the schedule, report each, then write REPRODUCTION.md; 0 if all ok.
    estimate_only: check every config and print each sweep's estimated cost, nothing else."""
    unknown = set(only) - {p.name for p in schedule.sweeps}
    if unknown:
        raise ValueError(f"--only {', '.join(sorted(unknown))}: not a sweep of the "
                         f"'{schedule.label}' schedule ({', '.join(p.name for p in schedule.sweeps)})")
    plans = [p for p in schedule.sweeps if not only or p.name in only]
    check_folder(out_dir, REPRODUCTION_JSON, "-o")     # before anything is made
    # every config is checked before the first run starts
    configs, beds = {}, {}
    for plan in plans:
        path = _inputs_dir() / plan.config
        configs[plan.name] = cfg.load(path, plan.overrides)
        beds[plan.name] = resolve(configs[plan.name], str(path))
    total = 0.0
    for plan in plans:
        estimate = plan_cost(plan, beds[plan.name], ranks)
        total += estimate.seconds
        say(f"[reproduce] cost of {estimate.line(plan.name, ranks)}")
    say(f"[reproduce] estimated total: {total / 60:.1f} min on {ranks} rank(s), packing included "
        "(on cores of their own: a shared machine's load adds to it)")
    if estimate_only:
        return 0
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    record_path = out_dir / REPRODUCTION_JSON
    record = read_record(record_path, ReproductionRecord) or ReproductionRecord()
    if record.get("schedule") not in (None, schedule.label):
        raise ConfigError(str(out_dir), "--quick",
                          f"{out_dir} holds a '{record.schedule}' reproduction; use another -o")
    sweeps = record.get("sweeps", {})
    record = record.with_fields(
        schedule=schedule.label, converged=schedule.converged, np=ranks,
        lammps_version=installation.lammps_version(), git_revision=git_revision(), sweeps=sweeps,
        # the whole schedule's estimate, for the page's schedule table
        estimated_cost={name: asdict(c) for name, c in schedule_costs(schedule, ranks).items()})
    started = time.time()
    failures = 0
    for k, plan in enumerate(plans, 1):
        say(f"[reproduce] {k}/{len(plans)} {plan.name}: {plan.purpose}, tau* = "
            f"{', '.join(f'{t:g}' for t in plan.tau_stars)}")
        t0 = time.time()
        sweep_dir = out_dir / plan.name
        code = sweep(configs[plan.name], sweep_dir, list(plan.tau_stars),
                     str(_inputs_dir() / plan.config), ranks=ranks)
        code = make_report(sweep_dir, reader="numpy") or code
        failures += code != 0
        entry = sweeps.get(plan.name) or StudySweep()
        sweeps = {**sweeps, plan.name: entry.with_fields(
            config=plan.config, overrides=list(plan.overrides), tau_star=list(plan.tau_stars),
            purpose=plan.purpose, status=code,
            wall_time=entry.get("wall_time", 0.0) + time.time() - t0, runs=_run_costs(sweep_dir))}
        record = record.with_fields(sweeps=sweeps)
        write_record(record_path, record)
    record = record.with_fields(wall_time_this_call=time.time() - started)
    write_record(record_path, record)
    write_reproduction(out_dir, record)
    say(f"[reproduce] wrote {out_dir / 'REPRODUCTION.md'} ({time.time() - started:.0f} s)")
    return 1 if failures else 0


# what `--publish` copies: the records, summaries and PNG figures (no dumps, restart files,
# logs, PDFs or time series): a few MB that can live in the repository
PUBLISHED = ("REPRODUCTION.md", REPRODUCTION_JSON, "calibration.png",
             f"graded/*/pack*/{PackDir.PICTURE}", *(f"**/{SweepDir.REPORT}/*.{suffix}"
                                                   for suffix in ("png", "md", "json")),
             f"**/{SweepDir.RECORD}", *(f"**/{SweepDir.RUNS}/{name}" for name in (
                 RunDir.RECORD, RunDir.SUMMARY, RunDir.CLASSES_CSV)))


def publish(out_dir: Path, dest: Path) -> int:
    """Copy the light results (tables, figures, records) of a reproduction to dest, in place of
    those an earlier publish left there: a published reproduction is one set, and the sweeps of
    an older schedule must not stay beside it (other files in dest are left alone)."""
    return publish_set(out_dir, dest, PUBLISHED, REPRODUCTION_JSON)


def _run_costs(sweep_dir: Path) -> list[dict]:
    """Per run: tau*, simulated time, steps, wall time (from run.json)."""
    rows = []
    for run_json in sorted(sweep_dir.glob(f"{SweepDir.RUNS}/{RunDir.RECORD}")):
        try:
            r = read_record(run_json, RunRecord) or RunRecord()
        except RecordError as exc:      # one bad record: its row says so, the others are kept
            rows.append({"run": run_json.parent.name, "status": None, "error": str(exc)})
            continue
        rows.append({"run": run_json.parent.name, "tau_star": r.get("tau_star"),
                     "status": r.get("status"), "dt": r.get("dt"),
                     "simulated_time": (r.spinup_time or 0) + (r.run_time or 0),
                     "steps": r.get("total_steps"), "wall_time": r.get("wall_time")})
    return rows
