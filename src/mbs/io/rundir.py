"""The run directory's record (run.json; pack.json is written the same way) and its status
values: written atomically, so a killed run is never reported as finished."""

from __future__ import annotations

import errno
import hashlib
import json
import os
from pathlib import Path

RUN_JSON = "run.json"
DUMP_FILE = "dump.lammpstrj"
LOG_FILES = {"lammps": "log.lammps", "liggghts": "log.liggghts"}   # each engine's log
STATUS_RUNNING, STATUS_FINISHED, STATUS_FAILED = "running", "finished", "failed"


# room kept in a running run's directory for its last record: a run that fills the disk (its
# engine stops with "No space left on device") can still be marked failed
RESERVE_FILE = ".mbs.reserve"
RESERVE_BYTES = 1 << 16


def reserve_space(directory: Path) -> None:
    """Keep RESERVE_BYTES in `directory` (real blocks, not a sparse file) for write_json_atomic."""
    with open(Path(directory) / RESERVE_FILE, "wb") as handle:
        handle.write(bytes(RESERVE_BYTES))


def release_space(directory: Path) -> None:
    (Path(directory) / RESERVE_FILE).unlink(missing_ok=True)


def write_json_atomic(path: Path, data: dict) -> None:
    """Write JSON so that a reader sees the old file or the new one, never a partial one. On a
    full disk the directory's reserved space (reserve_space) is given up for it; the temporary
    file never stays behind."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    text = json.dumps(data, indent=2, sort_keys=False) + "\n"
    for attempt in (1, 2):
        try:
            tmp.write_text(text)
            os.replace(tmp, path)
            return
        except OSError as exc:
            tmp.unlink(missing_ok=True)
            reserve = path.parent / RESERVE_FILE
            if attempt == 2 or exc.errno != errno.ENOSPC or not reserve.exists():
                raise
            reserve.unlink()


def read_json(path: Path) -> dict | None:
    try:
        return json.loads(Path(path).read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return None


def config_hash(config: dict) -> str:
    """SHA-256 of a config as canonical JSON (sorted keys): the same config, the same hash."""
    text = json.dumps(config, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()
