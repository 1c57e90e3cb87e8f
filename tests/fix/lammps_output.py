"""Readers for the small outputs the fix's tests produce (dump frames, thermo rows)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def read_dump(path: Path) -> dict[int, dict[str, np.ndarray]]:
    """All frames of a text dump: {step: {column: array}}, rows sorted by id."""
    frames: dict[int, dict[str, np.ndarray]] = {}
    lines = Path(path).read_text().splitlines()
    i = 0
    while i < len(lines):
        assert lines[i].startswith("ITEM: TIMESTEP"), lines[i]
        step = int(lines[i + 1])
        natoms = int(lines[i + 3])
        columns = lines[i + 8].split()[2:]
        rows = np.array([line.split() for line in lines[i + 9:i + 9 + natoms]], dtype=float)
        rows = rows.reshape(natoms, len(columns))
        frames[step] = {name: rows[:, k] for k, name in enumerate(columns)}
        i += 9 + natoms
    return frames


def read_thermo(log: Path) -> list[dict[str, float]]:
    """Rows of every thermo block in a LAMMPS log, as dicts keyed by column name."""
    rows: list[dict[str, float]] = []
    columns = None
    for line in Path(log).read_text().splitlines():
        words = line.split()
        if words and words[0] == "Step":
            columns = words
            continue
        if columns is not None:
            if len(words) == len(columns):
                try:
                    rows.append(dict(zip(columns, map(float, words))))
                    continue
                except ValueError:
                    pass
            columns = None
    return rows


def read_ave_time_vector(path: Path) -> dict[int, np.ndarray]:
    """Blocks of a `fix ave/time ... mode vector` file: {step: array (rows, columns)}, the row
    index column dropped."""
    blocks: dict[int, np.ndarray] = {}
    lines = [line for line in Path(path).read_text().splitlines() if not line.startswith("#")]
    i = 0
    while i < len(lines):
        step, nrows = (int(word) for word in lines[i].split()[:2])
        rows = np.array([line.split()[1:] for line in lines[i + 1:i + 1 + nrows]], dtype=float)
        blocks[step] = rows
        i += 1 + nrows
    return blocks
