"""The directories the workflow writes and the post-processing reads: a run directory, a pack
directory and a sweep directory, with every file name and status value in them; their records
(run.json, pack.json, sweep.json) written atomically, so a killed run is never reported as
finished; a config's hash; the space a running run keeps for its last record on a full disk.

    RUN/   run.json, in.run, bed.data, log.lammps (log.liggghts), dump.lammpstrj, run.*.restart;
           after `mbs post`: summary.json and its CSV tables
    PACK/  pack.json, init.data, in.pack, log.lammps, bed.data, bed.png
    SWEEP/ sweep.json, pack/ (pack_r1 .. pack_rN), tau_0.1000/ (tau_0.1000_r1 ..), report/
"""

from __future__ import annotations

import errno
import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

from mbs.errors import Refused

from .files import RecordError, check_path_length, is_plain_name, open_append, write_atomic


class Status:
    """A record's `status` (run.json, pack.json, sweep.json's runs) and what an ensemble says of
    each run when it ends."""
    RUNNING = "running"             # prepared (not started yet) or under way
    FINISHED = "finished"
    FAILED = "failed"
    PENDING = "pending"             # not started
    INTERRUPTED = "interrupted"     # started, stopped from outside: resumable
    MISSING = "missing"             # no run.json


class State:
    """What `mbs status` shows of a run, from its files alone."""
    DONE = "done"
    RUNNING = "running"             # started, not finished
    FAILED = "failed"
    PENDING = "pending"             # not started
    CORRUPT = "corrupt"             # run.json unreadable
    MISSING = "missing"             # the run directory is gone
    ALL = (DONE, RUNNING, FAILED, PENDING, CORRUPT, MISSING)
    ALWAYS_SHOWN = (DONE, RUNNING, FAILED, PENDING)
    BAD = (FAILED, CORRUPT, MISSING)

    @classmethod
    def of(cls, status: str) -> str:
        """The state of a run whose record says `status` (any other: running)."""
        return {Status.FINISHED: cls.DONE, Status.FAILED: cls.FAILED,
                Status.PENDING: cls.PENDING}.get(status, cls.RUNNING)


LOG_FILES = {"lammps": "log.lammps", "liggghts": "log.liggghts"}   # each engine's log
LOCK_FILE = ".mbs.lock"             # held by the one mbs command working in a directory
WORKER_LOG = "worker.log"           # the worker process's own output (tracebacks, warnings)
# room kept in a running run's directory for its last record: a run that fills the disk (its
# engine stops with "No space left on device") can still be marked failed
RESERVE_FILE = ".mbs.reserve"
RESERVE_BYTES = 1 << 16


def _engine_log(record: dict | None) -> str:
    """The log a record names, else its engine's (LAMMPS for a record older than the choice, or
    for no record)."""
    record = record or {}
    return record.get("log_file") or LOG_FILES[record.get("engine") or "lammps"]


@dataclass(frozen=True)
class _Directory:
    """A directory of the workflow, with its record (RECORD) and its worker's log."""
    path: Path

    RECORD = ""

    def __post_init__(self):
        object.__setattr__(self, "path", Path(self.path))

    @property
    def name(self) -> str:
        return self.path.name

    @property
    def record(self) -> Path:
        return self.path / self.RECORD

    @property
    def worker_log(self) -> Path:
        return self.path / WORKER_LOG

    def file(self, name: str) -> Path:
        """A file of the directory by the name its record gives: a plain name inside the
        directory, not a symbolic link (RecordError naming the record otherwise)."""
        if not is_plain_name(name):
            raise RecordError(f"{self.record}: names the file {name!r}, which is not a plain "
                              f"name inside {self.path}; not read")
        path = self.path / name
        if path.is_symlink():
            raise RecordError(f"{path}: a symbolic link; the files {self.RECORD} names are "
                              "its folder's own, not followed")
        return path


@dataclass(frozen=True)
class _DeckDir(_Directory):
    """A directory an engine runs a deck in: the deck, the bed, the engine's log."""

    DECK = ""
    BED = "bed.data"

    @property
    def deck(self) -> Path:
        return self.path / self.DECK

    @property
    def bed(self) -> Path:
        return self.path / self.BED

    def log(self, record: dict | None = None) -> Path:
        """The engine's log the record names (no record: LAMMPS's)."""
        return self.path / _engine_log(record)


@dataclass(frozen=True)
class PackDir(_DeckDir):
    """A packed bed: the random placement, the settling deck and its record, the settled bed
    (BED, bed.data)."""

    RECORD = "pack.json"
    DECK = "in.pack"
    PLACEMENT = "init.data"         # random placement, the deck's input
    PICTURE = "bed.png"

    @property
    def placement(self) -> Path:
        return self.path / self.PLACEMENT

    @property
    def picture(self) -> Path:
        return self.path / self.PICTURE


@dataclass(frozen=True)
class RunDir(_DeckDir):
    """A transport run: its record, deck, bed (BED, a copy of the packed bed.data), log, dump
    and restart files, and what `mbs post` writes there."""

    RECORD = "run.json"
    DECK = "in.run"
    DUMP = "dump.lammpstrj"
    PROFILE = "fluid_profile.txt"   # the solved flow's cells over the window (run.profile_time)
    RESTARTS = "run.*.restart"      # the deck's restart files, * the step
    OWN_PACK = "pack"               # the bed of a run packed for it alone (`mbs run` without --bed)
    SUMMARY = "summary.json"
    CLASSES_CSV = "classes.csv"
    TRANSPORT_CSV = "transport.csv"
    SURFACE_CSV = "surface.csv"
    PROFILES_CSV = "profiles.csv"
    THERMO_CSV = "thermo.csv"
    COMPOSITION_CSV = "composition.csv"             # per frame: surface shares, d_s, centres of mass
    COMPOSITION_DEPTH_CSV = "composition_depth.csv"  # per frame and depth bin: each class's solid
    EXCHANGE_FLUX_CSV = "exchange_flux.csv"         # per frame: solid below the exchange layer
    MOVIE = "movie.gif"

    @property
    def dump(self) -> Path:
        return self.path / self.DUMP

    @property
    def summary(self) -> Path:
        return self.path / self.SUMMARY

    @property
    def own_pack(self) -> PackDir:
        return PackDir(self.path / self.OWN_PACK)

    @property
    def movie(self) -> Path:
        return self.path / self.MOVIE

    def restart_files(self) -> list[tuple[int, Path]]:
        """(step, path) of the run's restart files, newest first."""
        prefix, suffix = self.RESTARTS.split("*")
        found = []
        for path in self.path.glob(self.RESTARTS):
            middle = path.name[len(prefix):len(path.name) - len(suffix)]
            if middle.isdigit():
                found.append((int(middle), path))
        return sorted(found, reverse=True)

    def summary_inputs(self) -> list[Path]:
        """The files summary.json is computed from (either engine's log): a summary older than
        any of them is out of date."""
        return [self.record, self.dump, *(self.path / log for log in LOG_FILES.values())]

    def is_run(self) -> bool:
        return self.record.is_file()


@dataclass(frozen=True)
class SweepDir(_Directory):
    """A sweep over tau*: its record, its packed beds, a run directory per tau* (and replicate),
    the report."""

    RECORD = "sweep.json"
    REPORT = "report"
    REPORT_MD = "report.md"
    THRESHOLDS = "thresholds.json"
    SLURM = "slurm"                 # the batch scripts of a --slurm sweep
    RUNS = "tau_*"                  # the run directories' names (run_name)

    @staticmethod
    def run_name(tau_star: float, replicate: int = 1, replicates: int = 1) -> str:
        """tau_0.1000 for a single bed; tau_0.1000_r1 .. _rN for replicate k of N > 1."""
        base = f"tau_{tau_star:.4f}"
        return base if replicates == 1 else f"{base}_r{replicate}"

    @staticmethod
    def pack_name(replicate: int = 1, replicates: int = 1) -> str:
        """pack for a single bed; pack_r1 .. pack_rN for replicate k of N > 1."""
        return "pack" if replicates == 1 else f"pack_r{replicate}"

    def run(self, tau_star: float, replicate: int = 1, replicates: int = 1) -> RunDir:
        return RunDir(self.path / self.run_name(tau_star, replicate, replicates))

    def pack(self, replicate: int = 1, replicates: int = 1) -> PackDir:
        return PackDir(self.path / self.pack_name(replicate, replicates))

    def run_dirs(self) -> list[RunDir]:
        """Every subdirectory holding a run.json, by name (a link to a folder elsewhere is not
        the sweep's own: linked_runs)."""
        return [RunDir(p) for p in sorted(self.path.iterdir())
                if p.is_dir() and not p.is_symlink() and RunDir(p).is_run()]

    def linked_runs(self) -> list[Path]:
        """Links in the sweep to folders holding a run.json: not followed."""
        return [p for p in sorted(self.path.iterdir())
                if p.is_symlink() and p.is_dir() and RunDir(p).is_run()]

    @property
    def report(self) -> Path:
        return self.path / self.REPORT

    @property
    def report_md(self) -> Path:
        return self.report / self.REPORT_MD

    @property
    def thresholds(self) -> Path:
        return self.report / self.THRESHOLDS

    @property
    def slurm(self) -> Path:
        return self.path / self.SLURM


# the records of the studies' output folders (studies/gotoh2000, studies/sorting)
REPRODUCTION_RECORD = "reproduction.json"
CASE_SET_RECORD = "cases.json"
COMPOSITION_RECORD = "study.json"    # the composition study (studies/composition)
# what a folder is, by the record it holds: a command writes only into a folder of its own kind
FOLDER_KINDS = {RunDir.RECORD: "a run", PackDir.RECORD: "a packed bed",
                SweepDir.RECORD: "a sweep", REPRODUCTION_RECORD: "the paper's reproduction",
                CASE_SET_RECORD: "a set of study cases",
                COMPOSITION_RECORD: "the composition study"}


def check_folder(path, record: str, flag: str = "") -> None:
    """Refused (nothing written) unless `path` can be the folder of `record` (a key of
    FOLDER_KINDS; "" for a folder of none, as `mbs pack --seeds` writes): a path the file system
    can hold that is not there yet, or a folder (not a file) that holds no other kind's record.
    `flag`: the option that named the path, for the message."""
    path = Path(path)
    label = f"{flag} {path}" if flag else str(path)
    check_path_length(path, flag)
    if path.exists() and not path.is_dir():
        raise Refused(f"{label}: a file is in the way (not a directory)")
    if not path.is_dir():
        return
    for other, kind in FOLDER_KINDS.items():
        if other != record and os.path.lexists(path / other):
            wanted = FOLDER_KINDS[record] if record else "a folder of the command's own"
            raise Refused(f"{label}: holds {other} ({kind}), so it is not {wanted}; nothing "
                          "written (use another folder)")


def reserve_space(directory: Path) -> None:
    """Keep RESERVE_BYTES in `directory` (real blocks, not a sparse file) for write_json_atomic."""
    with open_append(Path(directory) / RESERVE_FILE) as handle:
        handle.truncate(0)
        handle.write(bytes(RESERVE_BYTES))


def release_space(directory: Path) -> None:
    (Path(directory) / RESERVE_FILE).unlink(missing_ok=True)


def write_json_atomic(path: Path, data: dict) -> None:
    """Write JSON so that a reader sees the old file or the new one, never a partial one, and
    never through a link (mbs.io.files.write_atomic). On a full disk the directory's reserved
    space (reserve_space) is given up for it; the temporary file never stays behind."""
    path = Path(path)
    text = json.dumps(data, indent=2, sort_keys=False) + "\n"
    for attempt in (1, 2):
        try:
            write_atomic(path, text)
            return
        except OSError as exc:
            reserve = path.parent / RESERVE_FILE
            if attempt == 2 or exc.errno != errno.ENOSPC or not reserve.exists():
                raise
            reserve.unlink()


def config_hash(config: dict) -> str:
    """SHA-256 of a config as canonical JSON (sorted keys): the same config, the same hash."""
    text = json.dumps(config, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()
