"""Drive the LIGGGHTS 3.8 binary (`make liggghts`, fix mbs_flow compiled in) through a rendered
deck: one subprocess per deck, under Debian's Open MPI mpirun when it has several ranks.

LIGGGHTS has no Python module on the wheel's MPICH, so where the LAMMPS engine drives an
instance in-process, a LIGGGHTS run is `liggghts -in DECK`: the deck's `print "mbs: ..."` lines
and the log carry what LAMMPS would hand back through its library interface. Errors come back as
LiggghtsError (an EngineError) with LIGGGHTS's ERROR line.

LIGGGHTS has no dump_modify colname: its dumps head the fix's per-atom columns f_flow[1..4].
rename_dump_columns gives them the LAMMPS decks' names, so that mbs post reads both engines'
run directories alike.
"""

from __future__ import annotations

import os
import re
import subprocess
import threading
from pathlib import Path

from mbs import engine
from mbs.io.dump import rename_columns
from mbs.io.rundir import LOG_FILES
from mbs.io.thermo import last_thermo

from .base import Engine, EngineError, EngineInterrupted, RunResult

LOG_FILE = LOG_FILES["liggghts"]
SCREEN_FILE = "liggghts.out"        # stdout/stderr of the process (mpirun's messages, crashes)
DUMP_COLUMN_NAMES = {"f_flow[1]": "u_fluid", "f_flow[2]": "v_fluid", "f_flow[3]": "drag_u",
                     "f_flow[4]": "drag_v"}
MESSAGE = re.compile(r"^mbs: (.*)$")
VERSION_LINE = re.compile(r"^LIGGGHTS \((Version [^)]*)\)")


class LiggghtsError(EngineError):
    """LIGGGHTS stopped with an error; the message is its ERROR line."""


class LiggghtsInterrupted(EngineInterrupted):
    """The LIGGGHTS process was stopped from outside (Ctrl-C, stop_all): the run stays resumable."""


# processes started by run_deck and still alive; stop_all() ends them (a pool interrupted by
# Ctrl-C must not leave LIGGGHTS running behind it)
_live: set[subprocess.Popen] = set()
_lock = threading.Lock()
_stopping = threading.Event()


def binary() -> Path:
    path = engine.liggghts_path()
    if path is None:
        raise FileNotFoundError("LIGGGHTS is not built: run `make liggghts` (tools/build_liggghts.py)")
    return path


def command(deck: str, ranks: int = 1, variables: dict | None = None,
            log: str | None = None) -> list[str]:
    """The command line of one LIGGGHTS run (`log` None: no log opened at start-up)."""
    cmd = [str(binary()), "-in", deck, "-screen", "none", "-log", log or "none"]
    for name, value in (variables or {}).items():
        cmd += ["-var", name, str(value)]
    if ranks > 1:
        cmd = [str(engine.liggghts_mpirun()), "-np", str(ranks)] + cmd
    return cmd


def environment() -> dict:
    env = dict(os.environ, OMP_NUM_THREADS="1")
    # Open MPI refuses root unless told (CI containers run as root) and more ranks than cores
    env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1")
    return env


def _error_line(texts: list[str]) -> str | None:
    for text in texts:
        for line in reversed(text.splitlines()):
            if "ERROR" in line:
                return line.strip()
    return None


def _tail(path: Path, size: int = 1 << 16) -> str:
    try:
        with open(path, "rb") as handle:
            handle.seek(0, os.SEEK_END)
            handle.seek(max(0, handle.tell() - size))
            return handle.read().decode(errors="replace")
    except FileNotFoundError:
        return ""


def run_deck(deck: str, workdir: Path, ranks: int = 1, variables: dict | None = None,
             log: str = LOG_FILE, append_log: bool = False) -> RunResult:
    """Run the deck file `deck` in `workdir` on `ranks` MPI ranks (RunResult.messages: the text of the
    deck's `print "mbs: ..."` lines).

    A deck that appends to its log (a resumed run) opens the log itself: LIGGGHTS's -log
    truncates. Raises LiggghtsError with the ERROR line, LiggghtsInterrupted if stopped.
    """
    workdir = Path(workdir).resolve()
    log_path = workdir / log
    start = log_path.stat().st_size if append_log and log_path.exists() else 0
    cmd = command(deck, ranks, variables, None if append_log else log)
    with open(workdir / SCREEN_FILE, "ab") as screen:
        with _lock:
            if _stopping.is_set():
                raise LiggghtsInterrupted("stopped before LIGGGHTS started")
            proc = subprocess.Popen(cmd, cwd=workdir, env=environment(), stdout=screen,
                                    stderr=subprocess.STDOUT, preexec_fn=engine.die_with_parent)
            _live.add(proc)
        try:
            code = proc.wait()
        finally:
            with _lock:
                _live.discard(proc)
    text = ""
    if log_path.exists():
        with open(log_path, "rb") as handle:
            handle.seek(start)
            text = handle.read().decode(errors="replace")
    if _stopping.is_set() or code < 0:
        raise LiggghtsInterrupted(f"LIGGGHTS stopped by signal (exit {code})")
    error = _error_line([text, _tail(workdir / SCREEN_FILE)])
    if code != 0 or error:
        raise LiggghtsError(error or f"LIGGGHTS exited with status {code}: see {workdir / SCREEN_FILE}")
    messages = [m.group(1) for line in text.splitlines() if (m := MESSAGE.match(line))]
    version = next((m.group(1) for line in text.splitlines() if (m := VERSION_LINE.match(line))),
                   engine.liggghts_record().get("version"))
    step, time = last_thermo(text)
    return RunResult(step=step, time=time, version=f"LIGGGHTS {version}", messages=tuple(messages))


def stop_all() -> None:
    """End every LIGGGHTS process started here (and refuse new ones)."""
    _stopping.set()
    with _lock:
        procs = list(_live)
    for proc in procs:
        if proc.poll() is None:
            proc.terminate()
    for proc in procs:
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()


def accept_new() -> None:
    """Start processes again after a stop_all (a new pool in the same Python process)."""
    _stopping.clear()


def rename_dump_columns(path: Path) -> bool:
    """Give a LIGGGHTS dump's f_flow[1..4] columns the LAMMPS decks' names (True if changed)."""
    return rename_columns(path, DUMP_COLUMN_NAMES)


class Liggghts(Engine):
    name = "liggghts"
    log_file = LOG_FILE
    template_prefix = "liggghts/"
    version_key = "liggghts_version"
    in_process = False

    def run_fields(self) -> dict:
        built = engine.liggghts_record()       # the fix is compiled into the binary
        return dict(lammps_version=None, plugin=None, liggghts=str(engine.liggghts_path()),
                    liggghts_version=None, liggghts_build_key=built.get("key"),
                    mpirun=str(engine.liggghts_mpirun()))

    def after_run(self, run_dir: Path, dump_file: str) -> None:
        rename_dump_columns(Path(run_dir) / dump_file)

    def run(self, deck, workdir, *, comm=None, ranks=1, variables=None, log=None,
            append_log=False, extract=()) -> RunResult:
        return run_deck(deck, workdir, ranks=ranks, variables=variables, log=log or LOG_FILE,
                        append_log=append_log)


LIGGGHTS = Liggghts()
