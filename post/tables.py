"""CSV and JSON writing that never emits a bare NaN: missing numbers are empty CSV cells and
JSON nulls, and the summary says why."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from mbs.io.files import replaced, write_atomic


def jsonable(value):
    """numpy scalars/arrays to Python; NaN and inf to None."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.floating, float)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, (np.bool_,)):
        return bool(value)
    if isinstance(value, Path):
        return str(value)
    return value


def write_json(path: Path, data: dict) -> None:
    """Whole or not at all (a temporary file renamed over it, never through a link)."""
    write_atomic(path, json.dumps(jsonable(data), indent=2, allow_nan=False) + "\n")


def write_csv(path: Path, header: list[str], columns: list) -> None:
    """Columns of equal length; non-finite floats become empty cells. Whole or not at all: on a
    full disk the old table stays and no empty one is left."""
    rows = zip(*[np.asarray(c).tolist() for c in columns])
    with replaced(path) as tmp, open(tmp, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        for row in rows:
            writer.writerow(["" if isinstance(v, float) and not math.isfinite(v) else
                             (f"{v:.9g}" if isinstance(v, float) else v) for v in row])


def read_csv(path: Path) -> dict[str, np.ndarray]:
    """Columns as float arrays (empty cells -> NaN)."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [[float(v) if v != "" else np.nan for v in row] for row in reader]
    data = np.array(rows, dtype=float).reshape(-1, len(header))
    return {name: data[:, i] for i, name in enumerate(header)}
