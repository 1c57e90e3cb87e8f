"""Drive LAMMPS (the Python module, optionally on an MPI sub-communicator) through a rendered
deck, and keep a run directory's record: run.json, restart files, resume after a kill.

A run directory holds in.run, bed.data, log.lammps, dump.lammpstrj, run.*.restart and run.json.
Its status goes running -> finished | failed, and is written atomically (temp file +
os.replace), so a killed run is never reported as finished. Resuming a run reads its newest
readable restart file and first cuts the dump and the log back to the steps before it, so a
resumed run leaves the same files as an uninterrupted one.

Everything that imports lammps imports mpi4py first (the wheel's MPICH must be initialised by
mpi4py, not by LAMMPS).
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import time
from pathlib import Path

import mbs
from mbs import engine

from .render import DUMP_FILE, LOG_FILE, RESTART_PATTERN, RUN_DECK

RUN_JSON = "run.json"
STATUS_RUNNING, STATUS_FINISHED, STATUS_FAILED = "running", "finished", "failed"


# ---------------------------------------------------------------- json records

def write_json_atomic(path: Path, data: dict) -> None:
    """Write JSON so that a reader sees the old file or the new one, never a partial one."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data, indent=2, sort_keys=False) + "\n")
    os.replace(tmp, path)


def read_json(path: Path) -> dict | None:
    try:
        return json.loads(Path(path).read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return None


def git_revision() -> str | None:
    """Revision of the source tree this package was installed from (its .venv sits in the
    checkout), '-dirty' if tracked files changed; None if that is not a git checkout."""
    here = Path(__file__).resolve()
    checkout = next((p for p in here.parents if (p / ".git").exists()), None)
    if checkout is None:
        return None
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=checkout, capture_output=True,
                              text=True, timeout=10)
        if head.returncode != 0:
            return None
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=checkout, capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    return head.stdout.strip() + ("-dirty" if dirty.strip() else "")


# ---------------------------------------------------------------- LAMMPS instance

class LammpsError(RuntimeError):
    """LAMMPS stopped with an error; the message is its ERROR line."""


def error_line(exc: BaseException) -> str:
    text = str(exc).strip()
    for line in text.splitlines():
        if "ERROR" in line:
            return line.strip()
    return text.splitlines()[0] if text else type(exc).__name__


# LAMMPS names a granular pair style's contact-history fix NEIGH_HISTORY_HH<k>, k counting every
# Pair ever built in the process (a static), and restores the history from a restart file only
# into a fix of the same name. A worker that runs several decks in one process would write
# HH3 into a restart that a fresh process reads as HH0: the contact history is dropped silently
# and the resumed run leaves the uninterrupted one. Each deck builds exactly one Pair, so
# starting the count at 0 for every instance gives every restart file the name HH0, as plain lmp.
_PAIR_INSTANCE_COUNTER = "_ZN9LAMMPS_NS4Pair14instance_totalE"   # LAMMPS_NS::Pair::instance_total


def _reset_pair_instance_counter() -> None:
    import ctypes

    import lammps
    library = ctypes.CDLL(os.path.join(os.path.dirname(lammps.__file__), "liblammps.so"),
                          mode=ctypes.RTLD_GLOBAL)      # the already-loaded library, same handle
    ctypes.c_int.in_dll(library, _PAIR_INSTANCE_COUNTER).value = 0


def open_lammps(comm=None, log: str | None = None, variables: dict | None = None):
    """A LAMMPS instance on `comm` (None: MPI.COMM_WORLD), quiet on screen."""
    from mpi4py import MPI  # noqa: F401  (before lammps: initialise the wheel's MPICH)
    from lammps import lammps
    _reset_pair_instance_counter()
    args = ["-screen", "none", "-nocite", "-log", "none"]
    for name, value in (variables or {}).items():
        args += ["-var", name, str(value)]
    lmp = lammps(cmdargs=args, comm=comm) if comm is not None else lammps(cmdargs=args)
    if log:
        lmp.command(f"log {log}")
    return lmp


def run_deck(deck: str, workdir: Path, comm=None, variables: dict | None = None,
             log: str = LOG_FILE, append_log: bool = False, extract: tuple[str, ...] = ()):
    """Run the deck file `deck` in `workdir`; return {"step": final step, name: value, ...}.

    `extract` names equal-style variables (v) or string variables (s:name) read at the end.
    Raises LammpsError with LAMMPS's error line.
    """
    workdir = Path(workdir).resolve()
    os.chdir(workdir)
    lmp = None
    try:
        lmp = open_lammps(comm, log=None, variables=variables)
        lmp.command(f"log {log}{' append' if append_log else ''}")
        lmp.file(deck)
        result = {"step": int(lmp.get_thermo("step")), "time": float(lmp.get_thermo("time")),
                  "lammps_version": lammps_version_of(lmp)}
        from lammps import LMP_VAR_EQUAL, LMP_VAR_STRING
        for name in extract:
            if name.startswith("s:"):
                result[name[2:]] = lmp.extract_variable(name[2:], None, LMP_VAR_STRING)
            else:
                result[name] = lmp.extract_variable(name, None, LMP_VAR_EQUAL)
        return result
    except Exception as exc:  # LAMMPS reports every error as a plain Exception
        raise LammpsError(error_line(exc)) from exc
    finally:
        if lmp is not None:
            lmp.close()


def lammps_version_of(lmp) -> str:
    try:
        version = lmp.extract_global("lammps_version")
        if version:
            return str(version)
    except Exception:  # older modules: no such global
        pass
    return str(lmp.version())


# ---------------------------------------------------------------- resume helpers

def restart_files(run_dir: Path) -> list[tuple[int, Path]]:
    """(step, path) of the run's restart files, newest first."""
    prefix, suffix = RESTART_PATTERN.split("*")
    found = []
    for path in Path(run_dir).glob(RESTART_PATTERN):
        middle = path.name[len(prefix):len(path.name) - len(suffix)]
        if middle.isdigit():
            found.append((int(middle), path))
    return sorted(found, reverse=True)


def truncate_dump(path: Path, before_step: int) -> int:
    """Keep the dump frames with timestep <= before_step (the resumed run writes the later ones;
    the frame of the restart step itself stays the killed run's, written at the end of its
    segment, as in an uninterrupted run); return the number of frames kept."""
    if not path.exists():
        return 0
    kept, frames = [], 0
    with open(path) as handle:
        lines = handle.readlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
            if step > before_step:
                break
            natoms = int(lines[i + 3])
            frame_end = i + 9 + natoms
            if frame_end > len(lines):      # a frame cut off by the kill
                break
            kept.extend(lines[i:frame_end])
            frames += 1
            i = frame_end
        else:
            i += 1
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text("".join(kept))
    os.replace(tmp, path)
    return frames


THERMO_ROW = re.compile(r"^\s*(\d+)\s+[-+0-9.eE]")


def truncate_log(path: Path, before_step: int) -> None:
    """Cut the log after the thermo row of step before_step (the resumed run writes the later
    ones again, and repeats that row, as every segment of an uninterrupted run does), and mark
    the cut."""
    if not path.exists():
        return
    out = []
    in_thermo = seen_restart_row = False
    for line in path.read_text().splitlines(keepends=True):
        if line.lstrip().startswith("Step "):
            in_thermo = True
        elif in_thermo and not THERMO_ROW.match(line):
            in_thermo = False
        if in_thermo and THERMO_ROW.match(line):
            step = int(line.split()[0])
            if step > before_step or (step == before_step and seen_restart_row):
                break               # a later row, or the killed run's own setup repeat
            seen_restart_row = step == before_step
        out.append(line)
    out.append(f"# mbs: run killed; resumed from the restart file of step {before_step}\n")
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text("".join(out))
    os.replace(tmp, path)


def last_thermo_step(log: Path) -> int | None:
    """Step of the last thermo row in a log (for progress), None if none yet."""
    try:
        with open(log, "rb") as handle:
            handle.seek(0, os.SEEK_END)
            size = handle.tell()
            handle.seek(max(0, size - 8192))
            tail = handle.read().decode(errors="replace")
    except FileNotFoundError:
        return None
    for line in reversed(tail.splitlines()):
        if THERMO_ROW.match(line):
            return int(line.split()[0])
    return None


# ---------------------------------------------------------------- one transport run

def run_engine_deck(record: dict, run_dir: Path, comm=None, ranks: int = 1,
                    variables: dict | None = None, append_log: bool = False) -> dict:
    """Run a run directory's deck with the engine its run.json names; {"step", ...}.

    LAMMPS runs in this process on `comm`; LIGGGHTS as a subprocess on `ranks` ranks, after
    which its dump gets the LAMMPS column names (liggghts.rename_dump_columns).
    """
    if record.get("engine", "lammps") == "lammps":
        return run_deck(RUN_DECK, run_dir, comm=comm, variables=variables, append_log=append_log)
    from . import liggghts
    try:
        return liggghts.run_deck(RUN_DECK, run_dir, np=ranks, variables=variables,
                                 log=record["log_file"], append_log=append_log)
    finally:
        liggghts.rename_dump_columns(Path(run_dir) / record["dump_file"])


def execute_run(run_dir: Path, comm=None, retry_failed: bool = False, ranks: int = 1) -> str:
    """Run (or resume, or skip) the transport run prepared in run_dir; return its status.

    Only rank 0 of `comm` writes files; every rank drives LAMMPS. A LIGGGHTS run (run.json
    engine) has no communicator: it is one subprocess on `ranks` ranks.
    """
    run_dir = Path(run_dir).resolve()
    rank = comm.Get_rank() if comm is not None else 0
    record = read_json(run_dir / RUN_JSON)
    if record is None:
        raise FileNotFoundError(f"{run_dir / RUN_JSON} missing: prepare the run first")
    if record["status"] == STATUS_FINISHED or (record["status"] == STATUS_FAILED and not retry_failed):
        return record["status"]

    restarts = restart_files(run_dir) if record.get("started") else []
    total_steps = record["total_steps"]
    started = time.time()
    previous_wall = float(record.get("wall_time") or 0.0)
    error = None
    final = None
    for step, restart in restarts + [(0, None)]:
        if rank == 0:
            record.update(status=STATUS_RUNNING, error=None, started=True,
                          resumed_from=restart.name if restart else None)
            if restart is not None:
                truncate_dump(run_dir / DUMP_FILE, step)
                truncate_log(run_dir / record.get("log_file", LOG_FILE), step)
            else:
                for stale in (run_dir / DUMP_FILE,):
                    stale.unlink(missing_ok=True)
            write_json_atomic(run_dir / RUN_JSON, record)
        if comm is not None:
            comm.Barrier()
        try:
            final = run_engine_deck(record, run_dir, comm=comm, ranks=ranks,
                                    variables={"resume": 1, "restart_file": restart.name}
                                    if restart else {"resume": 0},
                                    append_log=restart is not None)
            error = None
            break
        except LammpsError as exc:
            error = str(exc)
            if restart is not None and "restart" in error.lower():
                continue           # an unreadable (cut-off) restart file: try the previous one
            break

    record["wall_time"] = previous_wall + (time.time() - started)
    if final is not None:
        if "lammps_version" in final:
            record["lammps_version"] = final["lammps_version"]
        else:
            record["liggghts_version"] = final["engine_version"]
    if error is None and final is not None and final["step"] >= total_steps:
        record.update(status=STATUS_FINISHED, error=None, final_step=final["step"])
        # the newest restart file is enough to extend the run later
        for _, stale in restart_files(run_dir)[1:]:
            if rank == 0:
                stale.unlink(missing_ok=True)
    else:
        if error is None:
            error = f"run stopped at step {final['step'] if final else '?'} of {total_steps}"
        record.update(status=STATUS_FAILED, error=error)
    if rank == 0:
        write_json_atomic(run_dir / RUN_JSON, record)
    if comm is not None:
        comm.Barrier()
    return record["status"]


# ---------------------------------------------------------------- preparing a run

def prepare_run(config: dict, run_dir: Path, tau_star: float, bed_dir: Path,
                config_file: str = "", retry_failed: bool = False,
                engine_name: str = "lammps") -> dict:
    """Render in.run for the engine (lammps or liggghts), copy the packed bed and write run.json
    (status running, not started).

    A run that has started (or finished) is left as it is, so a repeated command resumes it
    with the deck it began with.
    """
    import shutil

    from . import config as cfg
    from . import render, stability
    from .packing import geometry

    run_dir = Path(run_dir)
    existing = read_json(run_dir / RUN_JSON)
    if existing is not None:
        if existing.get("config") != config or existing.get("tau_star") != tau_star:
            raise ValueError(f"{run_dir} holds a run of another config or tau*; "
                             "choose a fresh output directory")
        if existing.get("engine", "lammps") != engine_name:
            raise ValueError(f"{run_dir} holds a run of engine {existing.get('engine', 'lammps')}, "
                             f"not {engine_name}; choose a fresh output directory")
        if existing.get("started") or existing["status"] == STATUS_FINISHED:
            if not (existing["status"] == STATUS_FAILED and retry_failed):
                return existing
    run_dir.mkdir(parents=True, exist_ok=True)
    stable, report = stability.with_stable_dt(config, config_file or "<config>")
    geom = geometry(stable)
    shutil.copyfile(Path(bed_dir) / render.BED_DATA, run_dir / render.BED_DATA)
    (run_dir / RUN_DECK).write_text(render.render_run(stable, report, geom, tau_star, config_file,
                                                      engine_name))
    for _, stale in restart_files(run_dir):       # a retried run starts from scratch
        stale.unlink()
    schedule = render.run_schedule(stable)
    dt = stable["contacts"]["dt"]
    d_m = cfg.mean_diameter(stable)
    domain = {"length": stable["domain"]["length"], "dimension": stable["domain"]["dimension"]}
    if domain["dimension"] == 3:
        domain["width"] = stable["domain"]["width"]
    record = {
        "status": STATUS_RUNNING, "error": None, "started": False,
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
        "deck": RUN_DECK, "bed_file": render.BED_DATA, "bed_source": str(Path(bed_dir).resolve()),
        "dump_file": DUMP_FILE, "log_file": render.LOG_FILES[engine_name],
        "engine": engine_name,
        "lammps_version": None, "plugin": str(engine.plugin_path()),
        "plugin_version": mbs.__version__,       # the plugin is built and installed with mbs
        "git_revision": git_revision(), "wall_time": 0.0,
        "config": config, "config_file": config_file,
    }
    if engine_name == "liggghts":               # the fix is compiled into the binary
        built = engine.liggghts_record()
        record.update(lammps_version=None, plugin=None, liggghts=str(engine.liggghts_path()),
                      liggghts_version=None, liggghts_build_key=built.get("key"),
                      mpirun=str(engine.liggghts_mpirun()))
    write_json_atomic(run_dir / RUN_JSON, record)
    return record
