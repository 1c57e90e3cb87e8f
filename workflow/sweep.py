"""Sweeps over tau*: pack once, then an ensemble of transport runs, resumable.

Layout of a sweep directory:
    SWEEP/sweep.json           config, tau* list, status of every run
    SWEEP/pack/                the packed bed (bed.data, bed.png, in.pack, log.lammps, pack.json)
    SWEEP/tau_0.1000/ ...      one run directory per tau* (see runner.py)
  with run.replicates = N > 1 (mbs sweep --replicates N), N independent beds and turbulence seeds:
    SWEEP/pack_r1 .. pack_rN   the beds, packing.seed + 0 .. N-1
    SWEEP/tau_0.1000_r1 .. rN  the runs on them, flow.seed + 0 .. N-1

Running the same command again skips finished runs, resumes unfinished ones from their newest
restart file, and (with --retry-failed) reruns failed ones. A single run (`mbs run`) is a run
directory of its own with the bed in DIR/pack, or a bed given by the user.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import logging
import resource
import shutil
from dataclasses import dataclass
from pathlib import Path

from mbs import engines
from mbs.errors import Failed, Refused
from mbs.io import validity
from mbs.io.records import (PackRecord, RunRecord, Settings, SweepEntry, SweepRecord, read_pack,
                            read_run, read_sweep, write_record)
from mbs.io.files import open_lock, refuse_links
from mbs.io.rundir import LOCK_FILE, WORKER_LOG, PackDir, RunDir, Status, SweepDir, check_folder

from . import config as cfg
from . import packing
from .bed import box
from .bed.box import resolve
from .bed.check import check_bed
from .launch import run_pool, run_worker
from .progress import ProgressMonitor, RunProgress
from .runner import prepare_run, record_worker_death

logger = logging.getLogger(__name__)


def _say(text: str) -> None:
    print(text, flush=True)


class WorkflowError(Refused):
    """A step of the workflow cannot go on (bed not packed, directory in use, ...)."""


class PackingFailed(WorkflowError, Failed):
    """Packing ran and failed (not settled, an engine error): a failure, not bad input."""


def check_run_dir_names(tau_stars: list[float]) -> None:
    """Distinct tau* must get distinct run directories (their names round tau*)."""
    seen: dict[str, float] = {}
    for tau in tau_stars:
        name = SweepDir.run_name(tau)
        if name in seen and seen[name] != tau:
            raise ValueError(f"--tau-star {seen[name]:g} and {tau:g} would share the run "
                             f"directory {name}; choose values that differ in that name")
        seen[name] = tau


def replicate_config(config: dict, replicate: int) -> dict:
    """Replicate k (1..N): an independent bed and turbulence, packing.seed and flow.seed each
    raised by k - 1 (replicate 1 is the config itself)."""
    settings = Settings(config)
    return cfg.with_values(config, {"packing.seed": settings.packing.seed + replicate - 1,
                                    "flow.seed": settings.flow.seed + replicate - 1})


@contextlib.contextmanager
def directory_lock(directory: Path, shared: bool = False, record: str | None = None):
    """Only one mbs command at a time works in a directory; `shared`: a directory read, not
    written (a --bed), that several commands may read while none writes it. `record`: the
    record of the folder's kind (mbs.io.rundir.check_folder: a folder of another kind is
    refused before anything is made). A folder written holds no symbolic link, and the lock
    file is opened without following one."""
    directory = Path(directory)
    if record is not None:
        check_folder(directory, record)
    if not shared:
        try:
            directory.mkdir(parents=True, exist_ok=True)
        except (FileExistsError, NotADirectoryError):
            raise WorkflowError(f"{directory}: a file is in the way (not a directory)") from None
        except PermissionError:
            raise WorkflowError(f"{directory}: cannot create it (permission denied)") from None
        refuse_links(directory)
    try:
        handle = open_lock(directory / LOCK_FILE)
    except PermissionError:
        if shared:          # a read-only bed: nobody writes there either
            yield
            return
        raise WorkflowError(f"{directory}: not writable (permission denied)") from None
    except (FileNotFoundError, NotADirectoryError):
        raise WorkflowError(f"{directory}: not a directory") from None
    with handle:
        try:
            fcntl.flock(handle, (fcntl.LOCK_SH if shared else fcntl.LOCK_EX) | fcntl.LOCK_NB)
        except BlockingIOError:
            raise WorkflowError(f"{directory} is in use by another mbs command") from None
        yield


# preparing a sweep packs its beds here, one after another on one core: before the runs of a
# local sweep, before any job of a --slurm one is submitted
MAX_LOCAL_PACKING = 3600.0          # s
# open files a command keeps besides the locks (its logs, the engine's files, Python's own)
FILES_BESIDES_LOCKS = 64


@dataclass(frozen=True)
class Preparation:
    """What preparing a sweep here costs: the beds still to pack and the directories to write
    (for a sweep far beyond MAX_LOCAL_PACKING, at least these: see preparation)."""
    beds: int
    grains: int
    runs: int
    seconds: float
    bytes: float
    free_bytes: float

    def line(self) -> str:
        return (f"preparing here: packing {self.beds} bed(s) of {self.grains} grains "
                f"~ {self.seconds / 60:.1f} min on one core, {self.runs} run directories, "
                f"~ {self.bytes / 1e6:.1f} MB of {self.free_bytes / 1e6:.0f} MB free")


def preparation(config: dict, sweep_dir: Path, tau_stars: list[float],
                bed_dir: Path | None) -> Preparation:
    """The cost of preparing the sweep in sweep_dir (a finished bed there is reused). The beds
    and runs already there are counted one by one only for a sweep that may pack within
    MAX_LOCAL_PACKING: beyond it, the entries of sweep_dir bound them (100 000 replicates are
    refused at once, not after 100 000 look-ups)."""
    settings = Settings(config)
    n, grains = settings.run.replicates, settings.n_grains
    sweep = SweepDir(sweep_dir)
    present = sum(1 for _ in sweep.path.iterdir()) if sweep.path.is_dir() else 0
    beds = 0 if bed_dir is not None else max(0, n - present)
    runs = max(0, len(tau_stars) * n - present)
    if box.PACK_SECONDS_PER_GRAIN * grains * beds <= MAX_LOCAL_PACKING:
        beds = 0 if bed_dir is not None else sum(
            getattr(read_pack(sweep.pack(k, n).path), "status", None) != Status.FINISHED
            for k in range(1, n + 1))
        runs = sum(not sweep.run(t, k, n).is_run() for t in tau_stars for k in range(1, n + 1))
    size = (beds * (box.PACK_DIR_BYTES[0] + box.PACK_DIR_BYTES[1] * grains)
            + runs * (box.RUN_DIR_BYTES[0] + box.RUN_DIR_BYTES[1] * grains))
    existing = next(p for p in [Path(sweep_dir).resolve(), *Path(sweep_dir).resolve().parents]
                    if p.exists())
    return Preparation(beds, grains, runs, box.PACK_SECONDS_PER_GRAIN * grains * beds,
                       size, shutil.disk_usage(existing).free)


def check_preparation(cost: Preparation, flag: str = "") -> None:
    """Refuse a sweep whose beds would pack here for more than MAX_LOCAL_PACKING, or whose
    directories would not fit on the disk (`flag`: --slurm, whose beds pack before the jobs
    are submitted)."""
    before = f"{flag}: packing {cost.beds} beds here before submitting" if flag else \
        f"packing {cost.beds} beds here before the runs"
    if cost.seconds > MAX_LOCAL_PACKING:
        raise WorkflowError(f"{before} would take ~ {cost.seconds / 3600:.1f} h (more than "
                            f"{MAX_LOCAL_PACKING / 3600:g} h on this machine); use fewer "
                            "--replicates")
    if cost.bytes > cost.free_bytes:
        raise WorkflowError(f"{flag + ': ' if flag else ''}the sweep's beds and run directories "
                            f"need ~ {cost.bytes / 1e6:.0f} MB, only "
                            f"{cost.free_bytes / 1e6:.0f} MB are free")


def check_open_files(config: dict, tau_stars: list[float]) -> None:
    """A local sweep holds a lock (an open file) on its directory, each bed's and each run's
    while it runs: refuse one that would hold more than the process may open."""
    n = Settings(config).run.replicates
    locks = 1 + n + len(tau_stars) * n
    limit = resource.getrlimit(resource.RLIMIT_NOFILE)[0]
    if limit != resource.RLIM_INFINITY and locks + FILES_BESIDES_LOCKS > limit:
        raise WorkflowError(f"the sweep's {len(tau_stars) * n} runs and {n} beds would hold "
                            f"{locks} locks (open files) while it runs, beyond the {limit} open "
                            "files this process may have (ulimit -n); run fewer --replicates "
                            "or tau* at a time, or with --slurm")


def _check_bed_dir(config: dict, bed_dir: Path) -> None:
    """A --bed holds a packed bed of this config and a readable pack.json, if any (before
    anything is written)."""
    if not PackDir(bed_dir).bed.is_file():
        raise WorkflowError(f"--bed {bed_dir}: no {PackDir.BED} there (pack it with mbs pack)")
    check_bed(config, bed_dir)
    read_pack(bed_dir)


def check_subfolder(path: Path, record: str) -> None:
    """A folder a command makes inside its own (a sweep's bed and runs): of its kind
    (check_folder), and not a symbolic link, which would put the folder's files elsewhere."""
    if Path(path).is_symlink():
        raise WorkflowError(f"{path}: a symbolic link where mbs makes a folder of its output; "
                            "nothing written through it (remove it)")
    check_folder(path, record)


def ensure_pack(config: dict, pack_dir: Path, config_file: str = "", say=_say,
                engine_name: str = "lammps") -> PackRecord:
    """The packed bed in pack_dir, packing it first (settling with engine_name) unless a
    finished pack of this config is there (packed by either engine: the same initial bed for
    both is what a cross-engine comparison wants)."""
    pack_dir = Path(pack_dir)
    pack = PackDir(pack_dir)
    check_folder(pack_dir, PackDir.RECORD)
    record = read_pack(pack_dir)
    if record is not None and record.status == Status.FINISHED:
        if record.get("config") != config:
            raise WorkflowError(f"{pack_dir} holds a bed packed from another config")
        say(f"[mbs] packed bed reused: {pack_dir} (settled by {record.engine_name})")
        return record
    say(f"[mbs] packing {Settings(config).n_grains} grains in {pack_dir} "
        f"with {engine_name} ...")
    packing.prepare_pack(config, pack_dir, config_file, engine_name)
    if engines.get(engine_name).in_process:
        run_worker(["pack", str(pack_dir.resolve())], ranks=1, log_path=pack.worker_log)
    else:
        packing.execute_pack(pack_dir)          # an engine subprocess, no MPI worker
    record = read_pack(pack_dir) or PackRecord()
    if record.status != Status.FINISHED:
        raise PackingFailed(f"packing failed in {pack_dir}: "
                            f"{record.get('error') or 'see ' + str(pack.worker_log)}")
    say(f"[mbs] packed: settled in {record.settle_time:.3g} s simulated "
        f"({record.wall_time:.1f} s wall), bed {record.bed['bed_thickness'] * 1e3:.3g} mm thick; "
        f"{pack.picture}")
    return record


def execute_runs(run_dirs: list[Path], ranks: int, ranks_per_run: int, retry_failed: bool,
                 log_dir: Path, label: str = "mbs", on_poll=None) -> dict[Path, str]:
    """Run prepared run dirs on `ranks` MPI ranks in all, groups of ranks_per_run; status of each."""
    if ranks < 1 or ranks_per_run < 1 or ranks % ranks_per_run:
        raise WorkflowError(f"--np {ranks} must be a multiple of --ranks-per-run {ranks_per_run}")
    records = [read_run(d) or RunRecord() for d in run_dirs]
    pending = [d for d, r in zip(run_dirs, records) if r.status != Status.FINISHED
               and (retry_failed or r.status != Status.FAILED)]
    runs = [RunProgress(d.name, d, r.total_steps, r.dt) for d, r in zip(run_dirs, records)]
    monitor = ProgressMonitor(runs, label=label)
    names = {r.engine_name for r in records}
    if len(names) > 1:
        raise WorkflowError(f"runs of both engines in one ensemble: {sorted(names)}")
    if pending and not engines.get(names.pop()).in_process:
        # one LIGGGHTS process per run, ranks / ranks_per_run of them at a time
        monitor.update(force=True)

        def poll_runs():
            monitor.update()
            if on_poll:
                on_poll()
        run_pool(pending, ranks // ranks_per_run, ranks_per_run, retry_failed, poll=poll_runs)
    elif pending:
        ranks_used = min(ranks, ranks_per_run * len(pending))   # no idle groups
        args = ["runs", "--ranks-per-run", str(ranks_per_run)]
        if retry_failed:
            args.append("--retry-failed")
        monitor.update(force=True)

        def poll():
            monitor.update()
            if on_poll:
                on_poll()
        code = run_worker(args + [str(d.resolve()) for d in pending], ranks=ranks_used,
                          poll=poll, log_path=log_dir / WORKER_LOG)
        for d in pending:           # a worker that crashed (in LAMMPS, the fix) left them running
            record_worker_death(d, code, log_dir / WORKER_LOG)
    monitor.update(force=True)
    statuses = {}
    for d in run_dirs:
        record = read_run(d) or RunRecord()
        status = record.get("status", Status.MISSING)
        if status == Status.RUNNING:     # stopped from outside: still resumable
            status = Status.INTERRUPTED if record.started else Status.PENDING
        statuses[d] = status
    return statuses


def _sweep_record(config, tau_stars, config_file, statuses, engine_name,
                  pack_dirs) -> SweepRecord:
    n = len(pack_dirs)
    return SweepRecord(config=config, config_file=config_file, tau_star=tau_stars,
                       engine=engine_name, pack_dir=pack_dirs[0], pack_dirs=pack_dirs,
                       replicates=n,
                       runs=tuple(SweepEntry(tau_star=t, replicate=k,
                                             dir=SweepDir.run_name(t, k, n),
                                             status=statuses.get((t, k), Status.PENDING))
                                  for t in tau_stars for k in range(1, n + 1)))


def check_sweep(config: dict, out_dir: Path, tau_stars: list[float], engine_name: str,
                bed_dir: Path | None) -> SweepRecord | None:
    """Refuse a sweep that cannot go into out_dir (another config or engine there, run
    directory names that clash with its runs, a --bed for replicates) before any directory is
    made; the sweep record already there, if any."""
    resolve(config)             # a config no run could hold (steps, bins, memory) is refused
    check_folder(out_dir, SweepDir.RECORD)
    existing = read_sweep(out_dir)
    if existing is not None and existing.get("config") != config:
        raise WorkflowError(f"{out_dir} holds a sweep of another config; use a fresh directory")
    if existing is not None and existing.get("engine", "lammps") != engine_name:
        raise WorkflowError(f"{out_dir} holds a sweep run with {existing.get('engine', 'lammps')}, "
                            f"not {engine_name}; use a fresh directory")
    if bed_dir is not None:
        _check_bed_dir(config, bed_dir)
    n = Settings(config).run.replicates
    if bed_dir is not None and n > 1:
        raise WorkflowError(f"--bed {bed_dir} gives one bed: replicates need their own beds "
                            f"(run.replicates = {n})")
    sweep = SweepDir(out_dir)
    for k in range(1, n + 1):
        if bed_dir is None:
            check_subfolder(sweep.pack(k, n).path, PackDir.RECORD)
        for tau in tau_stars:
            check_subfolder(sweep.run(tau, k, n).path, RunDir.RECORD)
    try:        # with the runs already in the sweep
        check_run_dir_names(list(dict.fromkeys([*(existing or SweepRecord()).get("tau_star", []),
                                                *tau_stars])))
    except ValueError as exc:
        raise WorkflowError(f"{out_dir}: {exc}") from None
    return existing


def prepare_sweep(config: dict, out_dir: Path, tau_stars: list[float], config_file: str = "",
                  retry_failed: bool = False, say=_say, engine_name: str = "lammps",
                  bed_dir: Path | None = None) -> tuple[list[Path], dict]:
    """Under the sweep directory's lock (held by the caller): sweep.json, the packed bed (or
    bed_dir's) and every run directory with its deck; (run directories, sweep record inputs)."""
    sweep_dir = SweepDir(out_dir)
    existing = check_sweep(config, out_dir, tau_stars, engine_name, bed_dir)
    n = Settings(config).run.replicates
    if bed_dir is not None:
        pack_dirs, pack_names = [Path(bed_dir)], [str(Path(bed_dir).resolve())]
    else:
        pack_names = [SweepDir.pack_name(k, n) for k in range(1, n + 1)]
        pack_dirs = [out_dir / name for name in pack_names]
    before = existing or SweepRecord()
    known = {(r.tau_star, r.get("replicate", 1)): r.status for r in before.get("runs", ())}
    all_taus = list(dict.fromkeys([*before.get("tau_star", []), *tau_stars]))
    write_record(sweep_dir.record, _sweep_record(config, all_taus, config_file, known,
                                                 engine_name, pack_names))
    configs = [replicate_config(config, k) for k in range(1, n + 1)]
    if bed_dir is None:
        for k, pack_dir in enumerate(pack_dirs):
            ensure_pack(configs[k], pack_dir, config_file, say=say, engine_name=engine_name)
    beds = [resolve(c, config_file or "<config>") for c in configs]
    runs = {}
    for tau in tau_stars:
        for k in range(1, n + 1):
            run_dir = sweep_dir.run(tau, k, n).path
            prepare_run(configs[k - 1], run_dir, tau, pack_dirs[k - 1], config_file,
                        retry_failed, engine_name, beds[k - 1])
            runs[(tau, k)] = run_dir
    return list(runs.values()), {"known": known, "all_taus": all_taus, "pack_names": pack_names,
                                 "runs": runs}


def sweep(config: dict, out_dir: Path, tau_stars: list[float], config_file: str = "",
          ranks: int = 1, ranks_per_run: int = 1, retry_failed: bool = False, say=_say,
          engine_name: str = "lammps", bed_dir: Path | None = None) -> int:
    """Pack (once, or use the packed bed in bed_dir) and run every tau* with engine_name;
    0 when all runs finished."""
    out_dir = Path(out_dir)
    # before the locks create any directory (and again under them, in prepare_sweep)
    check_sweep(config, out_dir, tau_stars, engine_name, bed_dir)
    check_preparation(preparation(config, out_dir, tau_stars, bed_dir))
    check_open_files(config, tau_stars)
    with directory_lock(out_dir, record=SweepDir.RECORD), contextlib.ExitStack() as held:
        # the bed and every run directory too, before anything is written there: a command
        # started on one of them alone (mbs pack -o SWEEP/pack, mbs run -o SWEEP/tau_X, a Slurm
        # array task) is refused while the sweep runs
        n = Settings(config).run.replicates
        if bed_dir is not None:
            held.enter_context(directory_lock(Path(bed_dir), shared=True))
        else:
            for k in range(1, n + 1):
                held.enter_context(directory_lock(SweepDir(out_dir).pack(k, n).path))
        for tau in tau_stars:
            for k in range(1, n + 1):
                held.enter_context(directory_lock(SweepDir(out_dir).run(tau, k, n).path))
        run_dirs, rec = prepare_sweep(config, out_dir, tau_stars, config_file, retry_failed, say,
                                      engine_name, bed_dir)
        sweep_json = SweepDir(out_dir).record

        def record_statuses():
            current = dict(rec["known"])
            for key, d in rec["runs"].items():
                r = read_run(d) or RunRecord()
                current[key] = r.get("status", Status.PENDING) if r.started or \
                    r.status != Status.RUNNING else Status.PENDING
            try:
                write_record(sweep_json, _sweep_record(config, rec["all_taus"], config_file,
                                                            current, engine_name,
                                                            rec["pack_names"]))
            except OSError as exc:
                if exc.errno != errno.ENOSPC:
                    raise
                # a full disk: the runs record how they end in their own run.json (in the space
                # each keeps for it); sweep.json is brought up to date by the next command
                logger.warning("%s not updated: no space left on device", sweep_json)

        say(f"[mbs] sweep of {len(run_dirs)} {engine_name} runs on {ranks} rank(s), "
            f"{ranks_per_run} per run")
        statuses = execute_runs(run_dirs, ranks, ranks_per_run, retry_failed, out_dir,
                                label="sweep", on_poll=record_statuses)
        record_statuses()
    valid = True
    for d, status in statuses.items():
        record = read_run(d) or RunRecord()
        detail = f": {record.get('error')}" if status == Status.FAILED else _suspect(record)
        valid = valid and not _suspect(record)
        say(f"[mbs]   {d.name}: {status}{detail}")
    return 0 if valid and all(s == Status.FINISHED for s in statuses.values()) else 1


def _suspect(record: RunRecord) -> str:
    """', suspect: REASONS' for a finished run outside the model's validity, else ''."""
    if record.validity != validity.SUSPECT:
        return ""
    return ", suspect: " + "; ".join(record.validity_reasons or [])


def single_run(config: dict, out_dir: Path, tau_star: float, config_file: str = "",
               ranks: int = 1, bed_dir: Path | None = None, retry_failed: bool = False,
               say=_say, engine_name: str = "lammps") -> int:
    """One transport run in out_dir (domain-decomposed over `ranks` MPI ranks); 0 when finished."""
    out_dir = Path(out_dir)
    resolve(config, config_file or "<config>")      # before the locks make any directory
    if bed_dir is not None:
        _check_bed_dir(config, bed_dir)
    own_pack = RunDir(out_dir).own_pack.path
    check_folder(out_dir, RunDir.RECORD)        # before the lock makes anything
    if bed_dir is None:
        check_subfolder(own_pack, PackDir.RECORD)
    with directory_lock(out_dir, record=RunDir.RECORD), \
            directory_lock(Path(bed_dir) if bed_dir is not None else own_pack,
                           shared=bed_dir is not None):
        if bed_dir is None:
            bed_dir = own_pack
            ensure_pack(config, bed_dir, config_file, say=say, engine_name=engine_name)
        prepare_run(config, out_dir, tau_star, Path(bed_dir), config_file, retry_failed,
                    engine_name)
        statuses = execute_runs([out_dir], ranks, ranks, retry_failed, out_dir, label="run")
    status = statuses[out_dir]
    record = read_run(out_dir) or RunRecord()
    say(f"[mbs] run tau* = {tau_star:g}: {status}"
        + (f": {record.get('error')}" if status == Status.FAILED else _suspect(record)))
    return 0 if status == Status.FINISHED and not _suspect(record) else 1
