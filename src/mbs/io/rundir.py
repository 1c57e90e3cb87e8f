"""The run directory's record (run.json; pack.json is written the same way) and its status
values: written atomically, so a killed run is never reported as finished."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

RUN_JSON = "run.json"
DUMP_FILE = "dump.lammpstrj"
LOG_FILES = {"lammps": "log.lammps", "liggghts": "log.liggghts"}   # each engine's log
STATUS_RUNNING, STATUS_FINISHED, STATUS_FAILED = "running", "finished", "failed"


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


def config_hash(config: dict) -> str:
    """SHA-256 of a config as canonical JSON (sorted keys): the same config, the same hash."""
    text = json.dumps(config, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()
