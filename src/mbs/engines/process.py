"""One engine process per deck (LIGGGHTS, a LAMMPS binary): start it, wait for it, read its log
back, and stop every such process when a pool is interrupted."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import threading
from pathlib import Path

from mbs import installation

# processes started by run() and still alive; stop_all() ends them (a pool interrupted by
# Ctrl-C must not leave an engine running behind it)
_live: set[subprocess.Popen] = set()
_lock = threading.Lock()
_stopping = threading.Event()
MESSAGE = re.compile(r"^mbs: (.*)$")     # a deck's `print "mbs: ..."` line in the log
# a process ended by one of these was stopped from outside (Ctrl-C, kill, a batch system's time
# limit): its run stays resumable. Any other signal (SIGSEGV, SIGABRT, SIGKILL of the OOM
# killer, ...) or a non-zero exit is a crash, and the run failed.
STOP_SIGNALS = frozenset({signal.SIGINT, signal.SIGTERM, signal.SIGHUP})
TAIL_LINES = 5                            # lines of a log a failed run's record keeps


def stopped_from_outside(code: int) -> bool:
    """Whether a return code (negative: the signal) says the process was stopped, not crashed."""
    return code < 0 and -code in STOP_SIGNALS


def exit_text(code: int) -> str:
    """How a process ended, from its return code: 'was killed by SIGSEGV (signal 11)', 'ended
    with exit status 3'."""
    if code >= 0:
        return f"ended with exit status {code}"
    try:
        name = signal.Signals(-code).name
    except ValueError:
        name = "a signal"
    return f"was killed by {name} (signal {-code})"


# a line that says why a process died: faulthandler's 'Fatal Python error: Segmentation fault',
# an exception ('OSError: [Errno 28] ...'), an engine's ERROR, mpirun's '... (signal 11)'
FATAL = re.compile(r"Fatal Python error|Error:|ERROR|\(signal \d+\)")


def fatal_line(path: Path, count: int = 40) -> str | None:
    """The last line among a log's last `count` that says why a process died."""
    for line in reversed(last_lines(path, count)):
        if FATAL.search(line):
            return line.strip()
    return None


def last_lines(path: Path, count: int = TAIL_LINES) -> list[str]:
    """The last `count` non-empty lines of a text file ([] if it is missing or empty)."""
    return [line.rstrip() for line in tail(path, 1 << 13).splitlines() if line.strip()][-count:]


def messages(text: str) -> tuple[str, ...]:
    """The text of the deck's `print "mbs: ..."` lines in a log text."""
    return tuple(m.group(1) for line in text.splitlines() if (m := MESSAGE.match(line)))


def error_line(texts: list[str]) -> str | None:
    for text in texts:
        for line in reversed(text.splitlines()):
            if "ERROR" in line:
                return line.strip()
    return None


def tail(path: Path, size: int = 1 << 16) -> str:
    try:
        with open(path, "rb") as handle:
            handle.seek(0, os.SEEK_END)
            handle.seek(max(0, handle.tell() - size))
            return handle.read().decode(errors="replace")
    except FileNotFoundError:
        return ""


def run(cmd: list[str], workdir: Path, log_path: Path, append_log: bool, env: dict,
        screen_file: str, error: type, interrupted: type, name: str,
        launched: bool = False) -> str:
    """Run `cmd` in workdir (stdout and stderr appended to screen_file); the text the run added
    to log_path. Raises `interrupted` if stopped from outside, `error` with the engine's ERROR
    line if it failed. `launched`: cmd starts with an MPI launcher (mpirun), which is stopped,
    not killed, if we die (it then ends and reaps its ranks)."""
    start = log_path.stat().st_size if append_log and log_path.exists() else 0
    with open(workdir / screen_file, "ab") as screen:
        with _lock:
            if _stopping.is_set():
                raise interrupted(f"stopped before {name} started")
            proc = subprocess.Popen(cmd, cwd=workdir, env=env, stdout=screen,
                                    stderr=subprocess.STDOUT,
                                    preexec_fn=installation.stop_with_parent if launched
                                    else installation.die_with_parent)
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
    if _stopping.is_set() or stopped_from_outside(code):
        raise interrupted(f"{name} stopped from outside ({exit_text(code)})")
    found = error_line([text, tail(workdir / screen_file)])
    if code != 0 or found:
        raise error(found or f"{name} {exit_text(code)}: see {workdir / screen_file}",
                    exit_status=code)
    return text


def stop_all() -> None:
    """End every engine process started here (and refuse new ones)."""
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
