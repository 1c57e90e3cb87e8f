"""Run a run directory's rendered deck with the engine its run.json names (mbs.engines), and
keep the directory's record: run.json, restart files, resume after a kill.

A run directory holds in.run, bed.data, log.lammps, dump.lammpstrj, run.*.restart and run.json.
Its status goes running -> finished | failed, and is written atomically (temp file +
os.replace), so a killed run is never reported as finished. Resuming a run reads its newest
readable restart file and first cuts the dump and the log back to the steps before it, so a
resumed run leaves the same files as an uninterrupted one.

"""

from __future__ import annotations

import errno
import os
import shutil
import time
from pathlib import Path

import mbs
from mbs import installation, engines
from mbs.provenance import git_revision
from mbs.engines import EngineError, RunResult, process
from mbs.io import validity
from mbs.io.avetime import truncate_vector_blocks
from mbs.io.datafile import read_data_atoms
from mbs.io.dump import DumpError, estimated_size, iter_numpy_frames, scan_dump, truncate_dump
from mbs.io.files import replaced, write_atomic
from mbs.io.records import ABSENT, PackRecord, ResolvedBed, RunRecord, read_record, write_record
from mbs.io.rundir import PackDir, RunDir, Status, config_hash, release_space, reserve_space
from mbs.io.thermo import truncate_log

from . import render, sorting
from .bed.box import resolve


# ---------------------------------------------------------------- one transport run

def run_engine_deck(record: RunRecord, run_dir: Path, comm=None, ranks: int = 1,
                    variables: dict | None = None, append_log: bool = False) -> RunResult:
    """Run a run directory's deck with the engine its run.json names.

    An in-process engine (LAMMPS) runs on `comm`; a subprocess engine (LIGGGHTS) on `ranks`
    ranks. Either way the outputs are brought to the common form afterwards (Engine.after_run).
    """
    eng = engines.get(record.engine_name)
    try:
        return eng.run(RunDir.DECK, run_dir, comm=comm, ranks=ranks, variables=variables,
                       log=record.log_file or eng.log_file, append_log=append_log)
    finally:
        eng.after_run(run_dir, record.dump_file)


def execute_run(run_dir: Path, comm=None, retry_failed: bool = False, ranks: int = 1) -> str:
    """Run (or resume, or skip) the transport run prepared in run_dir; return its status.

    Only rank 0 of `comm` writes files; every rank drives LAMMPS. A LIGGGHTS run (run.json
    engine) has no communicator: it is one subprocess on `ranks` ranks.
    """
    run = RunDir(Path(run_dir).resolve())
    rank = comm.Get_rank() if comm is not None else 0
    record = read_record(run.record, RunRecord)
    if record is None:
        raise FileNotFoundError(f"{run.record} missing: prepare the run first")
    if record.status == Status.FINISHED or (record.status == Status.FAILED and not retry_failed):
        return record.status

    restarts = run.restart_files() if record.started else []
    started = time.time()
    previous_wall = float(record.wall_time or 0.0)
    error = None
    final = None
    record = record.with_fields(**{key: ABSENT for key in CRASH_KEYS})
    for step, restart in restarts + [(0, None)]:
        has_frame = 0
        if rank == 0:
            record = record.with_fields(status=Status.RUNNING, error=None, started=True,
                                        resumed_from=restart.name if restart else None)
            if restart is not None:
                has_frame = int(truncate_dump(run.dump, step) == step)
                truncate_log(run.file(record.log_name), step)
                truncate_vector_blocks(run.file(RunDir.PROFILE), step)
            else:
                run.dump.unlink(missing_ok=True)
                run.file(RunDir.PROFILE).unlink(missing_ok=True)
            write_record(run.record, record)
            reserve_space(run.path)
        if comm is not None:
            has_frame = comm.bcast(has_frame, root=0)
        try:
            # dump_has_step: the kept dump already holds the restart step's frame (the resumed
            # deck then skips its setup frame); not so when the kill came at the spin-up's end
            variables = ({"resume": 1, "restart_file": restart.name, "dump_has_step": has_frame}
                         if restart else {"resume": 0})
            final = run_engine_deck(record, run.path, comm=comm, ranks=ranks, variables=variables,
                                    append_log=restart is not None)
            error = None
            break
        except EngineError as exc:
            error = str(exc)
            if exc.exit_status is not None:
                record = record.with_fields(exit_status=exc.exit_status)
            if restart is not None and "restart" in error.lower():
                continue           # an unreadable (cut-off) restart file: try the previous one
            break

    record = record.with_fields(wall_time=previous_wall + (time.time() - started))
    record = _record_outcome(record, run, final, error, rank)
    if rank == 0:
        write_record(run.record, record)
        release_space(run.path)
    if comm is not None:
        comm.Barrier()
    return record.status


def _record_outcome(record: RunRecord, run: RunDir, final: RunResult | None, error: str | None,
                    rank: int) -> RunRecord:
    """The record with its status (finished only if the deck reached the last step) and the
    engine's version."""
    total_steps = record.total_steps
    if final is not None:
        record = record.with_fields(**{engines.get(record.engine_name).version_key: final.version})
    if error is None and final is not None and final.step >= total_steps:
        record = record.with_fields(status=Status.FINISHED, error=None, final_step=final.step)
        if rank == 0:
            reasons = validity_problems(record, run.path)
            record = record.with_fields(validity=validity.SUSPECT if reasons else validity.VALID,
                                        validity_reasons=reasons)
        # the newest restart file is enough to extend the run later
        for _, stale in run.restart_files()[1:]:
            if rank == 0:
                stale.unlink(missing_ok=True)
        return record
    if error is None:
        error = f"run stopped at step {final.step if final else '?'} of {total_steps}"
    if NO_SPACE not in error and _disk_full(run.path):
        # the engine's own message may not say why (LAMMPS: "I/O error while writing restart")
        error = f"{NO_SPACE} ({error})"
    return record.with_fields(status=Status.FAILED, error=error,
                              log_tail=process.last_lines(run.file(record.log_name)))


# what a failed run's record says beyond `error`: the engine process's return code (negative:
# the signal that ended it) and the last lines of its log
CRASH_KEYS = ("exit_status", "log_tail")


def record_worker_death(run_dir: Path, exit_status: int, worker_log: Path) -> bool:
    """Mark failed a run its worker left `running` when it died (a signal, a non-zero exit):
    how it died, the worker log's last line and the run log's last lines. A run that never
    started stays pending, and one stopped from outside (SIGINT, SIGTERM, SIGHUP) resumable.
    Whether the run was marked."""
    run = RunDir(run_dir)
    record = read_record(run.record, RunRecord)
    if (record is None or record.status != Status.RUNNING or not record.started
            or exit_status == 0 or process.stopped_from_outside(exit_status)):
        return False
    said = process.fatal_line(worker_log)
    error = (f"the engine process {process.exit_text(exit_status)}"
             + (f": {said}" if said else "") + f"; see {worker_log}")
    if (said and NO_SPACE in said) or _disk_full(run.path):
        error = f"no space left on device (the engine process {process.exit_text(exit_status)})"
    record = record.with_fields(status=Status.FAILED, error=error, exit_status=exit_status,
                                log_tail=process.last_lines(run.file(record.log_name)))
    write_record(run.record, record)
    release_space(run.path)
    return True


NO_SPACE = os.strerror(errno.ENOSPC)        # "No space left on device"


def _disk_full(directory: Path) -> bool:
    """No block left for a user on the file system of `directory` (a worker that died there
    could not even write its traceback)."""
    try:
        return os.statvfs(directory).f_bavail == 0
    except OSError:
        return False


def validity_problems(record: RunRecord, run_dir: Path) -> list[str]:
    """Why a finished run is outside the model (mbs.io.validity): its bed from run.json, the
    box top from every dump frame (up to the first that touches it)."""
    domain = record.domain or {}
    reasons = validity.bed_problems(record.classes, record.dimension,
                                    domain.get("length", 1.0), domain.get("width", 0.0))
    depth = record.flow.get("depth")
    d_max = max(c["d"] for c in record.classes)
    shallow = validity.depth_problem(depth, d_max) if depth is not None else None
    reasons += [shallow] if shallow else []
    try:
        layout = scan_dump(RunDir(run_dir).file(record.dump_file))
        for _, frame in iter_numpy_frames(layout, dimension=record.dimension):  # every frame: grains bounce off the lid
            problem = validity.top_problem(frame)
            if problem:
                reasons.append(problem)
                break
    except DumpError as exc:
        reasons.append(f"the dump cannot be checked: {exc}")
    return reasons


# ---------------------------------------------------------------- preparing a run

DUMP_WARN_BYTES = 1 << 30       # a dump larger than this is said before the run starts


def dump_estimate(bed: ResolvedBed) -> tuple[int, int]:
    """(frames, bytes) of one run's dump: a frame every dump interval of the window and the
    window's first (at the step the config's stable dt gives)."""
    schedule = render.run_schedule(bed)
    frames = schedule["window_steps"] // schedule["dump_steps"] + 1
    return frames, estimated_size(bed.n_grains, frames, bed.dimension)


def check_dump_volume(bed: ResolvedBed, out: Path, n_runs: int = 1,
                      free: int | None = None) -> str | None:
    """ValueError if the runs' dumps would not fit in the free space where `out` goes (free:
    bytes, default measured there); the warning to print when they exceed DUMP_WARN_BYTES."""
    frames, size = dump_estimate(bed)
    total = n_runs * size
    out = Path(out)
    if free is None:
        where = next(p for p in [out.absolute(), *out.absolute().parents] if p.exists())
        free = shutil.disk_usage(where).free
    # a resumed or repeated command has written part of it already
    written = sum(p.stat().st_size for p in out.rglob(RunDir.DUMP)) if out.is_dir() else 0
    what = (f"{n_runs} dumps of {frames} frames, {total / 2**30:.3g} GiB" if n_runs > 1 else
            f"the dump of {frames} frames, {total / 2**30:.3g} GiB")
    if total - written > free:
        raise ValueError(f"run.dump_time = {bed.run.dump_time:g} s: {what}, would not "
                         f"fit in the {free / 2**30:.3g} GiB free in {out}; dump less often")
    if total > DUMP_WARN_BYTES:
        return f"{what} (run.dump_time = {bed.run.dump_time:g} s)"
    return None


def bed_surface_shares(config: dict, bed_dir: Path) -> list[dict]:
    """The packed bed's surface shares: from its pack.json, else measured on its bed.data."""
    record = read_record(PackDir(bed_dir).record, PackRecord)
    if record is not None and record.surface_shares:
        return record.surface_shares
    return sorting.bed_shares(config, read_data_atoms(PackDir(bed_dir).bed))


def bed_provenance(bed_dir: Path) -> dict | None:
    """Where the bed came from, from its own pack.json (a --bed may be packed from another seed
    or config than the run's): its packing seed, the hash of its config, its config file; None
    for a bed without pack.json."""
    record = read_record(PackDir(bed_dir).record, PackRecord)
    if record is None or not isinstance(record.config, dict):
        return None
    return {"seed": record.get("seed"), "config_hash": config_hash(record.config),
            "config_file": record.get("config_file"), "engine": record.get("engine")}


def prepare_run(config: dict, run_dir: Path, tau_star: float, bed_dir: Path,
                config_file: str = "", retry_failed: bool = False,
                engine_name: str = "lammps", resolved: ResolvedBed | None = None) -> RunRecord:
    """Render in.run for the engine (lammps or liggghts), copy the packed bed and write run.json
    (status running, not started). `resolved`: the config already resolved (bed.box.resolve),
    as a sweep does once for all its runs.

    A run that has started (or finished) is left as it is, so a repeated command resumes it
    with the deck it began with.
    """
    run_dir = Path(run_dir)
    run = RunDir(run_dir)
    existing = read_record(run.record, RunRecord)
    if existing is not None:
        if existing.get("config") != config or existing.get("tau_star") != tau_star:
            raise ValueError(f"{run_dir} holds a run of another config or tau*; "
                             "choose a fresh output directory")
        if existing.engine_name != engine_name:
            raise ValueError(f"{run_dir} holds a run of engine {existing.engine_name}, "
                             f"not {engine_name}; choose a fresh output directory")
        if existing.started or existing.status == Status.FINISHED:
            if not (existing.status == Status.FAILED and retry_failed):
                return existing
    run_dir.mkdir(parents=True, exist_ok=True)
    bed = resolved or resolve(config, config_file or "<config>")
    with replaced(run.bed) as tmp:      # the files a run makes: whole, never through a link
        shutil.copyfile(PackDir(bed_dir).bed, tmp)
    shares = bed_surface_shares(bed.config, Path(bed_dir))
    sorting.check_sorting(bed.config, shares, f"bed {bed_dir}")
    write_atomic(run.deck, render.render_run(bed, tau_star, config_file, engine_name))
    for _, stale in run.restart_files():       # a retried run starts from scratch
        stale.unlink()
    record = new_run_record(bed, tau_star, Path(bed_dir), shares, engine_name, config_file)
    write_record(run.record, record)
    return record


def new_run_record(bed: ResolvedBed, tau_star: float, bed_dir: Path, shares: list[dict],
                   engine_name: str, config_file: str) -> RunRecord:
    """run.json of a prepared run: running, not started."""
    schedule = render.run_schedule(bed)
    dt = bed.dt
    domain = {"length": bed.domain.length, "dimension": bed.dimension}
    if bed.dimension == 3:
        domain["width"] = bed.domain.width
    record = RunRecord(
        status=Status.RUNNING, error=None, started=False,
        tau_star=tau_star, ustar=render.deck_ustar(bed, tau_star),
        seed=bed.flow.seed, d_m=bed.d_m, classes=bed.class_table(),
        domain=domain, dt=dt, dt_requested=bed.stability.dt_requested,
        dump_interval=schedule["dump_steps"],
        spinup_time=schedule["spinup_steps"] * dt, run_time=schedule["window_steps"] * dt,
        spinup_steps=schedule["spinup_steps"], total_steps=schedule["total_steps"],
        thermo_interval=schedule["thermo_steps"], restart_interval=schedule["restart_steps"],
        turbulence_interval=render.turbulence_interval(bed),
        material=bed.material.as_dict(), contact_mode=bed.contacts.mode,
        stability=bed.stability.summary(),
        bed_surface_shares=shares,
        deck=RunDir.DECK, bed_file=RunDir.BED, bed_source=str(bed_dir.resolve()),
        bed_pack=bed_provenance(bed_dir),
        dump_file=RunDir.DUMP, log_file=engines.get(engine_name).log_file,
        engine=engine_name,
        lammps_version=None, plugin=str(installation.plugin_path()),
        plugin_version=mbs.__version__,       # the plugin is built and installed with mbs
        git_revision=git_revision(), wall_time=0.0,
        config=bed.requested, config_file=config_file)
    return record.with_fields(**engines.get(engine_name).run_fields())
