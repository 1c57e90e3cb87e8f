"""Running the composition study: its cost first, the packing survey, every bed's replicates,
all runs in one ensemble, and publishing the light results. Resumable: the survey and every
finished pack and run are kept, and the same command goes on where it stopped."""

from __future__ import annotations

import contextlib
import time
from dataclasses import asdict
from pathlib import Path

from mbs import installation
from mbs.io.records import CompositionStudyRecord, read_record, write_record
from mbs.io.rundir import COMPOSITION_RECORD, PackDir, RunDir, Status, SweepDir
from mbs.provenance import git_revision
from mbs.workflow import config as cfg
from mbs.workflow.config import ConfigError
from mbs.workflow.render import INPUTS_DIR
from mbs.workflow.sweep import WorkflowError, directory_lock, execute_runs, prepare_sweep

from ..publishing import publish_set
from .beds import packed_surface
from .schedule import (CONFIG, SURFACE_MEASURE, BedCost, Schedule, bed_cost, bed_name,
                       bed_overrides, bed_classes, prior_sand_counts, sand_count, shears_m,
                       survey_seconds, total_seconds)
from .survey import SURVEY_DIR, bulk_for, run_survey, survey_points

STUDY_JSON = COMPOSITION_RECORD


def read_study(out_dir: Path) -> CompositionStudyRecord:
    """The study's record in out_dir (an empty one where there is none)."""
    return read_record(Path(out_dir) / STUDY_JSON, CompositionStudyRecord) or \
        CompositionStudyRecord()


def plan_beds(schedule: Schedule, survey: list[dict] | None) -> list[dict]:
    """Each target's bed: name, target, bulk sand fraction and sand count (from the survey, or
    the prior rule before it has run) and tau*_m of each shear."""
    if survey:
        points = survey_points(survey)
        bulks = {f: bulk_for(points, f) for f in schedule.targets}
        counts = {f: sand_count(schedule, b) for f, b in bulks.items()}
    else:
        counts = prior_sand_counts(schedule)
        bulks = {f: None for f in schedule.targets}
    return [{"name": bed_name(f), "f_s_target": f, "sand_bulk": bulks[f], "n_sand": counts[f],
             "tau_star_m": shears_m(schedule, bed_classes(schedule, counts[f]))}
            for f in schedule.targets]


def bed_config(schedule: Schedule, bed: dict) -> dict:
    return cfg.load(INPUTS_DIR / CONFIG, bed_overrides(schedule, bed["n_sand"]))


def estimate(schedule: Schedule, ranks: int, beds: list[dict], surveyed: bool,
             say=print) -> tuple[list[BedCost], float]:
    """Check every bed's config and print each bed's cost and the total; (costs, seconds)."""
    costs = [bed_cost(schedule, b["f_s_target"], b["n_sand"]) for b in beds]
    survey = 0.0 if surveyed else survey_seconds(schedule)
    for c in costs:
        say(f"[composition] cost of {c.line()}")
    say(f"[composition] the packing survey: {len(schedule.survey)} beds ~ {survey / 60:.1f} min"
        + (" (done)" if surveyed else "; the sand counts above are the prior rule's until it "
           "has run"))
    total = total_seconds(costs, ranks, survey)
    say(f"[composition] estimated total: {total / 60:.1f} min on {ranks} rank(s), packing and "
        "post-processing included (on cores of their own: a shared machine's load adds to it)")
    return costs, total


def _check_record(record: CompositionStudyRecord, schedule: Schedule, out_dir: Path) -> None:
    if record.get("schedule") not in (None, schedule.label):
        raise ConfigError(str(out_dir), "--quick", f"{out_dir} holds a '{record.schedule}' "
                          "composition study; use another -o")
    done = record.get("tau_star_g")
    if done is not None and tuple(done) != schedule.tau_stars_g:
        raise ConfigError(str(out_dir), "--tau-star",
                          f"{out_dir} holds the study at tau*_g {','.join(f'{t:g}' for t in done)};"
                          " use another -o for other shears")


def run_study(out_dir: Path, schedule: Schedule, ranks: int = 1, say=print,
              estimate_only: bool = False) -> CompositionStudyRecord:
    """The cost (and nothing more with estimate_only), then the survey, the beds and every run;
    the study's record. WorkflowError if a run did not finish."""
    out_dir = Path(out_dir)
    record = read_study(out_dir)
    _check_record(record, schedule, out_dir)
    beds = plan_beds(schedule, record.get("survey"))
    for bed in beds:                    # every config checked before anything runs
        bed_config(schedule, bed)
    estimate(schedule, ranks, beds, bool(record.get("survey")), say)
    if estimate_only:
        return record
    started = time.time()
    with directory_lock(out_dir), contextlib.ExitStack() as held:
        survey = record.get("survey") or run_survey(schedule, out_dir, say)
        beds = plan_beds(schedule, survey)
        costs, surveyed = estimate(schedule, ranks, beds, True, say)
        record = record.with_fields(
            schedule=schedule.label, converged=schedule.converged, np=ranks,
            git_revision=git_revision(), lammps_version=installation.lammps_version(),
            surface_measure=SURFACE_MEASURE, survey=survey, beds=beds,
            tau_star_g=list(schedule.tau_stars_g),
            # the estimate of the beds as surveyed, printed before the first run started
            estimated_seconds=record.get("estimated_seconds", surveyed),
            estimated={c.name: asdict(c) for c in costs})
        write_record(out_dir / STUDY_JSON, record)
        run_dirs = []
        for bed in beds:
            held.enter_context(directory_lock(out_dir / bed["name"]))
            dirs, _ = prepare_sweep(bed_config(schedule, bed), out_dir / bed["name"],
                                    bed["tau_star_m"], str(INPUTS_DIR / CONFIG), say=say)
            run_dirs += dirs
        for bed in beds:
            sweep = SweepDir(out_dir / bed["name"])
            bed["packs"] = [packed_surface(sweep.pack(k, schedule.replicates).path,
                                           out_dir).as_dict()
                            for k in range(1, schedule.replicates + 1)]
        record = record.with_fields(beds=beds)
        write_record(out_dir / STUDY_JSON, record)
        statuses = execute_runs(run_dirs, ranks, 1, False, out_dir, label="composition")
        record = record.with_fields(wall_time=record.get("wall_time", 0.0) + time.time() - started)
        write_record(out_dir / STUDY_JSON, record)
    failed = [d.name for d, s in statuses.items() if s != Status.FINISHED]
    if failed:
        raise WorkflowError(f"{out_dir}: runs not finished: {', '.join(failed)} (run the same "
                            "command again to resume)")
    return record


# what --publish copies besides the page: the records, tables and pictures of the runs and
# their beds (no dumps, restart files or logs)
PUBLISHED = (STUDY_JSON, f"{SURVEY_DIR}/*/{PackDir.RECORD}", f"{SURVEY_DIR}/*/{PackDir.PICTURE}",
             f"fs_*/{SweepDir.RECORD}", f"fs_*/pack*/{PackDir.RECORD}",
             f"fs_*/pack*/{PackDir.PICTURE}",
             *(f"fs_*/{SweepDir.RUNS}/{name}" for name in (RunDir.RECORD, RunDir.SUMMARY,
                                                            RunDir.CLASSES_CSV)))


def publish(out_dir: Path, dest: Path) -> int:
    """Copy the light files of the runs (PUBLISHED) from out_dir to dest, in place of those an
    earlier publish left there; how many were copied."""
    return publish_set(out_dir, dest, PUBLISHED, STUDY_JSON)
