"""The thermo output of a LAMMPS or LIGGGHTS log: every run block's table joined in step order
(a killed run's unfinished block included up to its last whole row), the last row for progress,
and the cut a resumed run starts from."""

from __future__ import annotations

import itertools
import os
import re
from pathlib import Path

import numpy as np

from .files import open_regular, write_atomic


class LogError(ValueError):
    """The log is missing or has no thermo table."""


# lines that end a thermo table (a kill ends it at the end of the file); warnings are printed
# between rows and the table goes on after them
TABLE_ENDS = ("Loop time", "ERROR", "#")
INSIDE_TABLE = ("WARNING",)


def thermo_blocks(lines, bad: list | None = None) -> list[tuple[list[str], list[list[float]]]]:
    """(header, rows) of every thermo block in the lines of a log.

    A block starts at a header line beginning with "Step" and ends at "Loop time ...", an
    ERROR, a "#" line (a resumed run's mark), a blank line or the end of the file (a row cut off
    by a kill included). Any other line inside a block is not a row: it is skipped, the block
    goes on, and `bad` (if given) gets its (1-based line number, text).
    """
    lines = list(lines)
    blocks: list[tuple[list[str], list[list[float]]]] = []
    header: list[str] | None = None
    rows: list[list[float]] = []
    for number, line in enumerate(lines, 1):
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
        text = line.strip()
        if values is not None and values and len(values) == len(header):
            rows.append(values)
        elif text.startswith(INSIDE_TABLE):
            continue
        elif not text or text.startswith(TABLE_ENDS) or _cut_off(lines, number):
            if rows:
                blocks.append((header, rows))
            header, rows = None, []
        elif bad is not None:
            bad.append((number, text))
    if header is not None and rows:
        blocks.append((header, rows))
    return blocks


def _cut_off(lines: list[str], number: int) -> bool:
    """Whether line `number` (1-based) is a row a kill cut off: the file's last line, or the
    last before a resumed run's mark."""
    for line in itertools.islice(lines, number, None):
        if line.strip():
            return line.lstrip().startswith("#")
    return True


def _log_lines(path: str | os.PathLike):
    path = Path(path)
    if not path.is_file():
        raise LogError(f"log file not found: {path}")
    with open(path, errors="replace") as f:
        return f.readlines()


def thermo_rows(path: str | os.PathLike) -> list[dict[str, float]]:
    """Every thermo row of a log in file order (a step repeated between blocks: twice), as dicts
    keyed by the column names."""
    return [dict(zip(head, row)) for head, rows in thermo_blocks(_log_lines(path)) for row in rows]


def read_thermo(path: str | os.PathLike, bad: list | None = None) -> dict[str, np.ndarray]:
    """Columns of all thermo blocks, keyed by header name; `bad` gets the lines inside a table
    that are not rows (thermo_blocks).

    A step repeated where one block ends and the next begins is kept once (the later value).
    Columns missing from some block are NaN there.
    """
    blocks = thermo_blocks(_log_lines(path), bad)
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


THERMO_ROW = re.compile(r"^\s*(\d+)\s+[-+0-9.eE]")

# the fix's global outputs under the names the LAMMPS decks give them (thermo_modify colname);
# engines that cannot name thermo columns get them renamed after the run
FLOW_THERMO_COLUMNS = {"f_flow[1]": "y_b", "f_flow[2]": "k_s", "f_flow[3]": "y_top",
                       "f_flow[4]": "ustar", "f_flow[5]": "n_surf", "c_ke_ratio": "ke_ratio_max"}


def rename_thermo_columns(path: Path, names: dict[str, str]) -> bool:
    """Rename columns in the log's thermo headers by `names` (atomically; True if changed)."""
    if not path.exists():
        return False
    lines = path.read_text().splitlines(keepends=True)
    changed = False
    for k, line in enumerate(lines):
        words = line.split()
        if words[:1] == ["Step"] and any(w in names for w in words):
            lines[k] = " ".join(names.get(w, w) for w in words) + "\n"
            changed = True
    if changed:
        write_atomic(path, "".join(lines))
    return changed


def truncate_log(path: Path, before_step: int) -> None:
    """Cut the log after the thermo row of step before_step (the resumed run writes the later
    ones again, and repeats that row, as every segment of an uninterrupted run does), and mark
    the cut."""
    if not path.exists():
        return
    out = []
    in_thermo = seen_restart_row = False
    for line in path.read_text().splitlines(keepends=True):
        if line.lstrip().startswith("Step "):
            in_thermo = True
        elif in_thermo and not THERMO_ROW.match(line):
            in_thermo = False
        if in_thermo and THERMO_ROW.match(line):
            step = int(line.split()[0])
            if step > before_step or (step == before_step and seen_restart_row):
                break               # a later row, or the killed run's own setup repeat
            seen_restart_row = step == before_step
        out.append(line)
    out.append(f"# mbs: run killed; resumed from the restart file of step {before_step}\n")
    write_atomic(path, "".join(out))


def last_thermo_step(log: Path) -> int | None:
    """Step of the last thermo row in a log (for progress), None if none yet."""
    try:
        with open_regular(log) as handle:       # a FIFO is refused, not waited on
            handle.seek(0, os.SEEK_END)
            size = handle.tell()
            handle.seek(max(0, size - 8192))
            tail = handle.read().decode(errors="replace")
    except FileNotFoundError:
        return None
    for line in reversed(tail.splitlines()):
        if THERMO_ROW.match(line):
            return int(line.split()[0])
    return None


def last_thermo(text: str) -> tuple[int, float]:
    """(step, time) of the last thermo row of a log text (columns Step Time ...); (0, 0.0) if none."""
    blocks = [rows for head, rows in thermo_blocks(text.splitlines()) if head[:2] == ["Step", "Time"]]
    if not blocks:
        return 0, 0.0
    return int(blocks[-1][-1][0]), float(blocks[-1][-1][1])
