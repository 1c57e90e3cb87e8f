"""Drive the LIGGGHTS 3.8 binary (`make liggghts`, fix mbs_flow compiled in) through a rendered
deck: one subprocess per deck, under Debian's Open MPI mpirun when it has several ranks.

LIGGGHTS has no Python module on the wheel's MPICH, so where runner.py drives a LAMMPS instance
in-process, a LIGGGHTS run is `liggghts -in DECK`: the deck's `print "mbs: ..."` lines and the
log carry what LAMMPS would hand back through its library interface. Errors come back as
LiggghtsError with LIGGGHTS's ERROR line, like LammpsError.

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

from .runner import LammpsError

SCREEN_FILE = "liggghts.out"        # stdout/stderr of the process (mpirun's messages, crashes)
DUMP_COLUMN_NAMES = {"f_flow[1]": "u_fluid", "f_flow[2]": "v_fluid", "f_flow[3]": "drag_u",
                     "f_flow[4]": "drag_v"}
MESSAGE = re.compile(r"^mbs: (.*)$")
VERSION_LINE = re.compile(r"^LIGGGHTS \((Version [^)]*)\)")


class LiggghtsError(LammpsError):
    """LIGGGHTS stopped with an error; the message is its ERROR line."""


class LiggghtsInterrupted(RuntimeError):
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


def command(deck: str, np: int = 1, variables: dict | None = None,
            log: str | None = None) -> list[str]:
    """The command line of one LIGGGHTS run (`log` None: no log opened at start-up)."""
    cmd = [str(binary()), "-in", deck, "-screen", "none", "-log", log or "none"]
    for name, value in (variables or {}).items():
        cmd += ["-var", name, str(value)]
    if np > 1:
        cmd = [str(engine.liggghts_mpirun()), "-np", str(np)] + cmd
    return cmd


def _die_with_parent() -> None:
    """In the child before exec: SIGKILL when the process that started it dies (Linux
    PR_SET_PDEATHSIG), so a killed mbs leaves no LIGGGHTS writing into the run directory
    that the resumed run is about to use."""
    import ctypes
    import signal
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)   # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):
        pass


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


def run_deck(deck: str, workdir: Path, np: int = 1, variables: dict | None = None,
             log: str = "log.liggghts", append_log: bool = False) -> dict:
    """Run the deck file `deck` in `workdir` with np ranks; return {"step", "time",
    "engine_version", "messages"} (messages: the text of the deck's `print "mbs: ..."` lines).

    A deck that appends to its log (a resumed run) opens the log itself: LIGGGHTS's -log
    truncates. Raises LiggghtsError with the ERROR line, LiggghtsInterrupted if stopped.
    """
    workdir = Path(workdir).resolve()
    log_path = workdir / log
    start = log_path.stat().st_size if append_log and log_path.exists() else 0
    cmd = command(deck, np, variables, None if append_log else log)
    with open(workdir / SCREEN_FILE, "ab") as screen:
        with _lock:
            if _stopping.is_set():
                raise LiggghtsInterrupted("stopped before LIGGGHTS started")
            proc = subprocess.Popen(cmd, cwd=workdir, env=environment(), stdout=screen,
                                    stderr=subprocess.STDOUT, preexec_fn=_die_with_parent)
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
    return {"step": step, "time": time, "engine_version": f"LIGGGHTS {version}",
            "messages": messages}


def last_thermo(text: str) -> tuple[int, float]:
    """(step, time) of the last thermo row of a log text (columns Step Time ...)."""
    columns = None
    last = (0, 0.0)
    for line in text.splitlines():
        words = line.split()
        if words[:2] == ["Step", "Time"]:
            columns = len(words)
            continue
        if columns and len(words) == columns:
            try:
                last = (int(words[0]), float(words[1]))
            except ValueError:
                columns = None
        elif columns:
            columns = None
    return last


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
    """Rename the f_flow[1..4] columns of a LIGGGHTS dump's ITEM: ATOMS lines to the LAMMPS
    decks' u_fluid v_fluid drag_u drag_v (atomically; True if anything changed)."""
    path = Path(path)
    if not path.exists():
        return False
    with open(path, "rb") as handle:
        if not any(line.startswith(b"ITEM: ATOMS") and b"f_flow[" in line for line in handle):
            return False
    tmp = path.with_name(path.name + ".tmp")
    with open(path) as src, open(tmp, "w") as dst:
        for line in src:
            if line.startswith("ITEM: ATOMS"):
                words = line.split()
                line = " ".join(DUMP_COLUMN_NAMES.get(w, w) for w in words) + "\n"
            dst.write(line)
    os.replace(tmp, path)
    return True
