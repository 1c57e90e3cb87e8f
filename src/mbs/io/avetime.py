"""Files written by `fix ave/time ... mode vector` (e.g. the fluid profile of fix mbs_flow's
global array): one block per output step, a header line `step nrows` then one row per index."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .files import write_atomic


def read_vector_blocks(path: Path) -> dict[int, np.ndarray]:
    """{step: array (rows, columns)}, the row-index column dropped; comment lines skipped."""
    blocks: dict[int, np.ndarray] = {}
    lines = [line for line in Path(path).read_text().splitlines() if not line.startswith("#")]
    i = 0
    while i < len(lines):
        step, nrows = (int(word) for word in lines[i].split()[:2])
        rows = np.array([line.split()[1:] for line in lines[i + 1:i + 1 + nrows]], dtype=float)
        blocks[step] = rows
        i += 1 + nrows
    return blocks


def truncate_vector_blocks(path: Path, before_step: int) -> None:
    """Keep the comment lines and the blocks of steps before `before_step` (a resumed run
    writes the later ones again); a missing file is left missing."""
    path = Path(path)
    if not path.exists():
        return
    lines = path.read_text().splitlines(keepends=True)
    kept, i = [], 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("#"):
            kept.append(line)
            i += 1
            continue
        step, nrows = (int(word) for word in line.split()[:2])
        if step < before_step:
            kept.extend(lines[i:i + 1 + nrows])
        i += 1 + nrows
    write_atomic(path, "".join(kept))
