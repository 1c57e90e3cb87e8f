"""The command line's numbers: one parser and one check of --tau-star, --np, --ranks-per-run,
--replicates and --seeds for every command that takes them (`mbs run`, `sweep`, `pack`,
`reproduce`, `sorting`), run before the command reads its config or writes anything.

A number is spelled as a plain decimal (`0.1`, `1e-3`, `+2`): Python's float() and int() also
take `1_0` (ten), `nan`, `inf`, full-width and other scripts' digits and surrounding blanks, none of
which a user means as a Shields number or a rank count. `-0` is 0."""

from __future__ import annotations

import math
import os
import re

from mbs import installation

from .config import C_INT_MAX, SEED_MAX
from .sweep import check_run_dir_names

_DECIMAL = re.compile(r"[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?", re.ASCII)
_INTEGER = re.compile(r"[+-]?\d+", re.ASCII)
# tau* of a run: far beyond this the flow throws the bed at the lid (sheet flow starts near 1)
TAU_STAR_MAX = 100.0
# a sweep's run directories: far more than any study runs, and each holds a lock (an open file)
# while a local sweep runs
MAX_TAU_STARS = 1000
MAX_SEEDS = 1000               # beds one `mbs pack --seeds` packs
# ranks a local command starts per core of this machine: each MPI rank polls a core of its own,
# so more only slow the runs, and a mistyped count would start that many processes
MAX_RANKS_PER_CORE = 4


def number(text: str, flag: str) -> float:
    """A finite decimal number as the user typed it (ValueError naming flag)."""
    text = str(text)
    if not _DECIMAL.fullmatch(text):
        raise ValueError(f"{flag} {text!r}: not a number (write it as 0.1, 1e-3, ...)")
    value = float(text) + 0.0       # + 0.0: -0 is 0
    if not math.isfinite(value):
        raise ValueError(f"{flag} {text!r}: beyond the largest float")
    mantissa = text.lower().split("e")[0]
    if value == 0.0 and any(ch in "123456789" for ch in mantissa):
        raise ValueError(f"{flag} {text!r}: below the smallest float (it would be read as 0)")
    return value


def integer(text: str, flag: str, low: int = 1, high: int = C_INT_MAX) -> int:
    """A decimal integer in [low, high] (ValueError naming flag)."""
    text = str(text)
    if not _INTEGER.fullmatch(text):
        raise ValueError(f"{flag} {text!r}: not an integer")
    value = int(text)
    if value < low:
        raise ValueError(f"{flag} must be >= {low}, got {value}")
    if value > high:
        raise ValueError(f"{flag} must be at most {high}, got {value}")
    return value


def tau_star(text: str, flag: str = "--tau-star") -> float:
    """One Shields number: a number in [0, TAU_STAR_MAX]."""
    value = number(text, flag)
    if not 0 <= value <= TAU_STAR_MAX:
        raise ValueError(f"{flag} must be a number in [0, {TAU_STAR_MAX:g}] (far beyond it the "
                         f"flow throws the bed at the lid), got {value:g}")
    return value


def tau_stars(text: str, flag: str = "--tau-star") -> list[float]:
    """'0.03,0.05,0.1' or 'a:b:n' (n values log-spaced from a to b, a and b > 0) -> the list of
    tau*; both forms pass the same checks (each value as tau_star, no repeats, at most
    MAX_TAU_STARS, distinct run directory names)."""
    text = str(text).strip()
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise ValueError(f"{flag} {text!r}: give 'x,y,...' or 'a:b:n' (n values "
                             "log-spaced from a to b)")
        a, b = (tau_star(p.strip(), f"{flag} {text!r}: the range's end") for p in parts[:2])
        n = integer(parts[2].strip(), f"{flag} {text!r}: the number of values", 1,
                    MAX_TAU_STARS)
        if a <= 0 or b <= 0:
            raise ValueError(f"{flag} {text!r}: a log-spaced range needs a, b > 0")
        values = [a] if n == 1 else [float(f"{a * (b / a) ** (i / (n - 1)):.6g}")
                                     for i in range(n)]
    else:
        parts = text.split(",")
        if len(parts) > MAX_TAU_STARS:
            raise ValueError(f"{flag}: {len(parts)} values, more than {MAX_TAU_STARS} "
                             "in one sweep")
        if not text or any(not p.strip() for p in parts):
            raise ValueError(f"{flag} {text!r}: give 'x,y,...' (no empty values) or 'a:b:n'")
        values = [tau_star(p.strip(), flag) for p in parts]
    if len(set(values)) != len(values):
        raise ValueError(f"{flag} has repeated values: {text!r} gives {values}")
    check_run_dir_names(values)
    return values


def usable_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def ranks(text: str, flag: str = "--np", local: bool = True) -> int:
    """A rank count >= 1; locally at most MAX_RANKS_PER_CORE per usable core."""
    value = integer(text, flag)
    cores = usable_cores()
    if local and value > MAX_RANKS_PER_CORE * cores:
        raise ValueError(f"{flag} {value}: more than {MAX_RANKS_PER_CORE} MPI ranks a core on "
                         f"this machine's {cores} core(s); each rank polls a core of its own")
    return value


def check_ranks(np: int, ranks_per_run: int = 1, local: bool = True) -> None:
    """--np a multiple of --ranks-per-run; a launcher of several ranks (MBS_MPIRUN) that does
    not exist is refused too (locally: a Slurm task sets its own)."""
    if np % ranks_per_run:
        raise ValueError(f"--np {np} is not a multiple of --ranks-per-run {ranks_per_run}")
    if np > 1 and local:
        installation.check_launcher()


def replicates(text: str | None) -> int | None:
    """--replicates N, or None where not given (the config's run.replicates)."""
    return None if text is None else integer(text, "--replicates")


def seeds(text: str) -> list[int]:
    """'1-5' or '1,4,9' (or both, '1-3,7') as a list of packing seeds, each once, each in
    1..SEED_MAX."""
    usage = f"--seeds {text!r}: give packing seeds as 1-5 or 1,4,9"
    found: list[int] = []
    for part in str(text).split(","):
        lo, dash, hi = part.strip().partition("-")
        if not _INTEGER.fullmatch(lo) or (dash and not _INTEGER.fullmatch(hi)):
            raise ValueError(usage)
        first, last = int(lo), int(hi if dash else lo)
        if not 1 <= first <= last <= SEED_MAX:
            raise ValueError(f"{usage} (each seed in 1..{SEED_MAX}, a range low-high)")
        if len(found) + last - first + 1 > MAX_SEEDS:
            raise ValueError(f"--seeds {text!r}: more than {MAX_SEEDS} beds")
        found += range(first, last + 1)
    return list(dict.fromkeys(found))
