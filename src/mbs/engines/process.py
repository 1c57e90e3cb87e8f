"""One engine process per deck (LIGGGHTS, a LAMMPS binary): start it, wait for it, read its log
back, and stop every such process when a pool is interrupted."""

from __future__ import annotations

import os
import re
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
        screen_file: str, error: type, interrupted: type, name: str) -> str:
    """Run `cmd` in workdir (stdout and stderr appended to screen_file); the text the run added
    to log_path. Raises `interrupted` if stopped from outside, `error` with the engine's ERROR
    line if it failed."""
    start = log_path.stat().st_size if append_log and log_path.exists() else 0
    with open(workdir / screen_file, "ab") as screen:
        with _lock:
            if _stopping.is_set():
                raise interrupted(f"stopped before {name} started")
            proc = subprocess.Popen(cmd, cwd=workdir, env=env, stdout=screen,
                                    stderr=subprocess.STDOUT, preexec_fn=installation.die_with_parent)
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
        raise interrupted(f"{name} stopped by signal (exit {code})")
    found = error_line([text, tail(workdir / screen_file)])
    if code != 0 or found:
        raise error(found or f"{name} exited with status {code}: see {workdir / screen_file}")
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
