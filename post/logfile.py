"""Thermo output of log.lammps: every run block's table, joined in step order."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np


class LogError(ValueError):
    """The log is missing or has no thermo table."""


def read_thermo(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """Columns of all thermo blocks, keyed by header name.

    A block starts at a header line beginning with "Step" and ends at the first line that is not
    all numbers ("Loop time ...", a warning, end of file). A step repeated where one block ends
    and the next begins is kept once (the later value). Columns missing from some block are NaN
    there.
    """
    path = Path(path)
    if not path.is_file():
        raise LogError(f"log file not found: {path}")
    blocks: list[tuple[list[str], list[list[float]]]] = []
    header: list[str] | None = None
    rows: list[list[float]] = []
    with open(path, errors="replace") as f:
        for line in f:
            words = line.split()
            if words and words[0] == "Step" and len(words) > 1:
                if header is not None and rows:
                    blocks.append((header, rows))
                header, rows = words, []
                continue
            if header is None:
                continue
            try:
                values = [float(w) for w in words]
            except ValueError:
                values = None
            if values is not None and len(values) == len(header):
                rows.append(values)
            else:
                if rows:
                    blocks.append((header, rows))
                header, rows = None, []
    if header is not None and rows:
        blocks.append((header, rows))
    if not blocks:
        raise LogError(f"{path}: no thermo table found")
    names: list[str] = []
    for head, _ in blocks:
        names += [n for n in head if n not in names]
    table = {n: [] for n in names}
    for head, block_rows in blocks:
        data = np.array(block_rows)
        for n in names:
            table[n].append(data[:, head.index(n)] if n in head else np.full(len(data), np.nan))
    columns = {n: np.concatenate(v) for n, v in table.items()}
    # keep the last row of each repeated step, in step order
    steps = columns["Step"]
    _, last_index = np.unique(steps[::-1], return_index=True)
    keep = np.sort(len(steps) - 1 - last_index)
    return {n: v[keep] for n, v in columns.items()}
