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
from mbs.io.datafile import read_data_atoms
from mbs.io.dump import DumpError, estimated_size, iter_numpy_frames, scan_dump, truncate_dump
from mbs.io.rundir import (PackDir, RunDir, Status, config_hash, read_json, release_space,
                           reserve_space, write_json_atomic)
from mbs.io.thermo import truncate_log

from . import config as cfg
from . import render, sorting, stability
from .packing import geometry


# ---------------------------------------------------------------- one transport run

def run_engine_deck(record: dict, run_dir: Path, comm=None, ranks: int = 1,
                    variables: dict | None = None, append_log: bool = False) -> RunResult:
    """Run a run directory's deck with the engine its run.json names.

    An in-process engine (LAMMPS) runs on `comm`; a subprocess engine (LIGGGHTS) on `ranks`
    ranks. Either way the outputs are brought to the common form afterwards (Engine.after_run).
    """
    eng = engines.get(record.get("engine"))
    try:
        return eng.run(RunDir.DECK, run_dir, comm=comm, ranks=ranks, variables=variables,
                       log=record.get("log_file", eng.log_file), append_log=append_log)
    finally:
        eng.after_run(run_dir, record["dump_file"])


def execute_run(run_dir: Path, comm=None, retry_failed: bool = False, ranks: int = 1) -> str:
    """Run (or resume, or skip) the transport run prepared in run_dir; return its status.

    Only rank 0 of `comm` writes files; every rank drives LAMMPS. A LIGGGHTS run (run.json
    engine) has no communicator: it is one subprocess on `ranks` ranks.
    """
    run = RunDir(Path(run_dir).resolve())
    rank = comm.Get_rank() if comm is not None else 0
    record = read_json(run.record)
    if record is None:
        raise FileNotFoundError(f"{run.record} missing: prepare the run first")
    if record["status"] == Status.FINISHED or (record["status"] == Status.FAILED and not retry_failed):
        return record["status"]

    restarts = run.restart_files() if record.get("started") else []
    started = time.time()
    previous_wall = float(record.get("wall_time") or 0.0)
    error = None
    final = None
    for key in CRASH_KEYS:
        record.pop(key, None)
    for step, restart in restarts + [(0, None)]:
        has_frame = 0
        if rank == 0:
            record.update(status=Status.RUNNING, error=None, started=True,
                          resumed_from=restart.name if restart else None)
            if restart is not None:
                has_frame = int(truncate_dump(run.dump, step) == step)
                truncate_log(run.log(record), step)
            else:
                run.dump.unlink(missing_ok=True)
            write_json_atomic(run.record, record)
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
                record["exit_status"] = exc.exit_status
            if restart is not None and "restart" in error.lower():
                continue           # an unreadable (cut-off) restart file: try the previous one
            break

    record["wall_time"] = previous_wall + (time.time() - started)
    _record_outcome(record, run, final, error, rank)
    if rank == 0:
        write_json_atomic(run.record, record)
        release_space(run.path)
    if comm is not None:
        comm.Barrier()
    return record["status"]


def _record_outcome(record: dict, run: RunDir, final: RunResult | None, error: str | None,
                    rank: int) -> None:
    """Set the record's status (finished only if the deck reached the last step) and version."""
    total_steps = record["total_steps"]
    if final is not None:
        record[engines.get(record.get("engine")).version_key] = final.version
    if error is None and final is not None and final.step >= total_steps:
        record.update(status=Status.FINISHED, error=None, final_step=final.step)
        if rank == 0:
            reasons = validity_problems(record, run.path)
            record.update(validity=validity.SUSPECT if reasons else validity.VALID,
                          validity_reasons=reasons)
        # the newest restart file is enough to extend the run later
        for _, stale in run.restart_files()[1:]:
            if rank == 0:
                stale.unlink(missing_ok=True)
    else:
        if error is None:
            error = f"run stopped at step {final.step if final else '?'} of {total_steps}"
        if NO_SPACE not in error and _disk_full(run.path):
            # the engine's own message may not say why (LAMMPS: "I/O error while writing restart")
            error = f"{NO_SPACE} ({error})"
        record.update(status=Status.FAILED, error=error, log_tail=process.last_lines(run.log(record)))


# what a failed run's record says beyond `error`: the engine process's return code (negative:
# the signal that ended it) and the last lines of its log
CRASH_KEYS = ("exit_status", "log_tail")


def record_worker_death(run_dir: Path, exit_status: int, worker_log: Path) -> bool:
    """Mark failed a run its worker left `running` when it died (a signal, a non-zero exit):
    how it died, the worker log's last line and the run log's last lines. A run that never
    started stays pending, and one stopped from outside (SIGINT, SIGTERM, SIGHUP) resumable.
    Whether the run was marked."""
    run = RunDir(run_dir)
    record = read_json(run.record)
    if (record is None or record.get("status") != Status.RUNNING or not record.get("started")
            or exit_status == 0 or process.stopped_from_outside(exit_status)):
        return False
    said = process.fatal_line(worker_log)
    error = (f"the engine process {process.exit_text(exit_status)}"
             + (f": {said}" if said else "") + f"; see {worker_log}")
    if (said and NO_SPACE in said) or _disk_full(run.path):
        error = f"no space left on device (the engine process {process.exit_text(exit_status)})"
    record.update(status=Status.FAILED, error=error, exit_status=exit_status,
                  log_tail=process.last_lines(run.log(record)))
    write_json_atomic(run.record, record)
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


def validity_problems(record: dict, run_dir: Path) -> list[str]:
    """Why a finished run is outside the model (mbs.io.validity): its bed from run.json, the
    box top from every dump frame (up to the first that touches it)."""
    domain = record.get("domain") or {}
    reasons = validity.bed_problems(record["classes"], domain.get("dimension", 2),
                                    domain.get("length", 1.0), domain.get("width", 0.0))
    depth = ((record.get("config") or {}).get("flow") or {}).get("depth")
    d_max = max(c["d"] for c in record["classes"])
    shallow = validity.depth_problem(depth, d_max) if depth is not None else None
    reasons += [shallow] if shallow else []
    try:
        layout = scan_dump(run_dir / record["dump_file"])
        for _, frame in iter_numpy_frames(layout, dimension=domain.get("dimension", 2)):  # every frame: grains bounce off the lid
            problem = validity.top_problem(frame)
            if problem:
                reasons.append(problem)
                break
    except DumpError as exc:
        reasons.append(f"the dump cannot be checked: {exc}")
    return reasons


# ---------------------------------------------------------------- preparing a run

DUMP_WARN_BYTES = 1 << 30       # a dump larger than this is said before the run starts


def dump_estimate(config: dict) -> tuple[int, int]:
    """(frames, bytes) of one run's dump: a frame every dump interval of the window and the
    window's first (at the step the config's stable dt gives)."""
    stable, _ = stability.with_stable_dt(config)
    schedule = render.run_schedule(stable)
    frames = schedule["window_steps"] // schedule["dump_steps"] + 1
    grains = sum(c["n"] for c in stable["bed"]["classes"])
    return frames, estimated_size(grains, frames, stable["domain"]["dimension"])


def check_dump_volume(config: dict, out: Path, n_runs: int = 1,
                      free: int | None = None) -> str | None:
    """ValueError if the runs' dumps would not fit in the free space where `out` goes (free:
    bytes, default measured there); the warning to print when they exceed DUMP_WARN_BYTES."""
    frames, size = dump_estimate(config)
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
        raise ValueError(f"run.dump_time = {config['run']['dump_time']:g} s: {what}, would not "
                         f"fit in the {free / 2**30:.3g} GiB free in {out}; dump less often")
    if total > DUMP_WARN_BYTES:
        return f"{what} (run.dump_time = {config['run']['dump_time']:g} s)"
    return None


def bed_surface_shares(config: dict, bed_dir: Path) -> list[dict]:
    """The packed bed's surface shares: from its pack.json, else measured on its bed.data."""
    record = read_json(PackDir(bed_dir).record) or {}
    if record.get("surface_shares"):
        return record["surface_shares"]
    return sorting.bed_shares(config, read_data_atoms(PackDir(bed_dir).bed))


def bed_provenance(bed_dir: Path) -> dict | None:
    """Where the bed came from, from its own pack.json (a --bed may be packed from another seed
    or config than the run's): its packing seed, the hash of its config, its config file; None
    for a bed without pack.json."""
    record = read_json(PackDir(bed_dir).record)
    if not isinstance(record, dict) or not isinstance(record.get("config"), dict):
        return None
    return {"seed": record.get("seed"), "config_hash": config_hash(record["config"]),
            "config_file": record.get("config_file"), "engine": record.get("engine")}


def prepare_run(config: dict, run_dir: Path, tau_star: float, bed_dir: Path,
                config_file: str = "", retry_failed: bool = False,
                engine_name: str = "lammps") -> dict:
    """Render in.run for the engine (lammps or liggghts), copy the packed bed and write run.json
    (status running, not started).

    A run that has started (or finished) is left as it is, so a repeated command resumes it
    with the deck it began with.
    """
    run_dir = Path(run_dir)
    run = RunDir(run_dir)
    existing = read_json(run.record)
    if existing is not None:
        if existing.get("config") != config or existing.get("tau_star") != tau_star:
            raise ValueError(f"{run_dir} holds a run of another config or tau*; "
                             "choose a fresh output directory")
        if existing.get("engine", "lammps") != engine_name:
            raise ValueError(f"{run_dir} holds a run of engine {existing.get('engine', 'lammps')}, "
                             f"not {engine_name}; choose a fresh output directory")
        if existing.get("started") or existing["status"] == Status.FINISHED:
            if not (existing["status"] == Status.FAILED and retry_failed):
                return existing
    run_dir.mkdir(parents=True, exist_ok=True)
    stable, report = stability.with_stable_dt(config, config_file or "<config>")
    geom = geometry(stable)
    shutil.copyfile(PackDir(bed_dir).bed, run.bed)
    shares = bed_surface_shares(stable, Path(bed_dir))
    sorting.check_sorting(stable, shares, f"bed {bed_dir}")
    run.deck.write_text(render.render_run(stable, report, geom, tau_star, config_file,
                                          engine_name))
    for _, stale in run.restart_files():       # a retried run starts from scratch
        stale.unlink()
    schedule = render.run_schedule(stable)
    dt = stable["contacts"]["dt"]
    d_m = cfg.mean_diameter(stable)
    domain = {"length": stable["domain"]["length"], "dimension": stable["domain"]["dimension"]}
    if domain["dimension"] == 3:
        domain["width"] = stable["domain"]["width"]
    record = {
        "status": Status.RUNNING, "error": None, "started": False,
        "tau_star": tau_star, "ustar": render.deck_ustar(stable, tau_star),
        "seed": stable["flow"]["seed"], "d_m": d_m, "classes": cfg.class_table(stable),
        "domain": domain, "dt": dt, "dt_requested": config["contacts"]["dt"],
        "dump_interval": schedule["dump_steps"],
        "spinup_time": schedule["spinup_steps"] * dt, "run_time": schedule["window_steps"] * dt,
        "spinup_steps": schedule["spinup_steps"], "total_steps": schedule["total_steps"],
        "thermo_interval": schedule["thermo_steps"], "restart_interval": schedule["restart_steps"],
        "turbulence_interval": render.turbulence_interval(stable),
        "material": stable["material"], "contact_mode": stable["contacts"]["mode"],
        "stability": report.summary(),
        "bed_surface_shares": shares,
        "deck": RunDir.DECK, "bed_file": RunDir.BED, "bed_source": str(Path(bed_dir).resolve()),
        "bed_pack": bed_provenance(Path(bed_dir)),
        "dump_file": RunDir.DUMP, "log_file": engines.get(engine_name).log_file,
        "engine": engine_name,
        "lammps_version": None, "plugin": str(installation.plugin_path()),
        "plugin_version": mbs.__version__,       # the plugin is built and installed with mbs
        "git_revision": git_revision(), "wall_time": 0.0,
        "config": config, "config_file": config_file,
    }
    record.update(engines.get(engine_name).run_fields())
    write_json_atomic(run.record, record)
    return record
