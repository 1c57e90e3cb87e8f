"""Sampling profile of a benchmark deck with Linux `perf` (if installed): where the step goes,
by function, beyond LAMMPS's own Pair/Neigh/Comm/Modify breakdown.

    profile_deck(deck_dir, np=1) -> {"samples": N, "top": [[share, dso, symbol], ...],
                                     "by_dso": {...}, "fix_mbs_flow": share, ...}

The deck is the in.bench a benchmark run left in deck_dir (bench/lammps_timing.py); its run is
profiled whole (setup included: a few per cent on these lengths). Under mpirun every rank is
sampled (perf follows the children). Shares are of all samples of the process tree.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

from mbs import installation

LINE = re.compile(r"^\s*([0-9.]+)%\s+(\S+)\s+\[[.k]\]\s+(.+?)(?:\s+-)*\s*$")
MPI_DSOS = ("libmpi", "libfabric", "libucp", "libucs")
# the engine's own work: LAMMPS, the fix, and the C/maths libraries they call (not the Python
# launcher of the wheel's lmp, the dynamic loader, the kernel or MPI's polling)
ENGINE_DSOS = ("liblammps", "mbsflowplugin", "libm.", "libm-", "libc.", "libc-", "libstdc++", "libgomp")


def have_perf() -> bool:
    if shutil.which("perf") is None:
        return False
    return subprocess.run(["perf", "stat", "-e", "task-clock", "true"], capture_output=True).returncode == 0


def profile_deck(deck_dir: Path, np: int = 1, frequency: int = 499, top: int = 12,
                 extra_args: tuple[str, ...] = ()) -> dict:
    """perf record the deck in deck_dir/in.bench (np ranks); the top symbols and the shares of
    fix mbs_flow (the plugin), the pair style, neighbour lists and MPI."""
    deck_dir = Path(deck_dir)
    data = deck_dir / "perf.data"
    cmd = [str(installation.lmp_path()), "-in", "in.bench", "-log", "log.perf", "-nocite",
           "-screen", "none", *extra_args]
    if np > 1:
        cmd = [str(installation.mpirun_path()), "-np", str(np)] + cmd
    record = subprocess.run(["perf", "record", "-q", "-F", str(frequency), "-o", str(data), "--", *cmd],
                            cwd=deck_dir, env=installation.run_env(), capture_output=True, text=True)
    if record.returncode != 0:
        raise RuntimeError(f"perf record failed in {deck_dir}: {record.stderr[-1000:]}")
    return read_report(data, np, top)


def read_report(data: Path, np: int = 1, top: int = 12) -> dict:
    """The shares of a perf.data file (see profile_deck)."""
    report = subprocess.run(["perf", "report", "-i", str(data), "--no-children", "--stdio",
                             "--sort", "dso,symbol"], capture_output=True, text=True)
    rows = []
    for line in report.stdout.splitlines():
        match = LINE.match(line)
        if match:
            rows.append((float(match.group(1)), match.group(2), match.group(3)))
    count = re.search(r"Samples: (\S+)", report.stdout)
    by_dso: dict[str, float] = {}
    for share, dso, _ in rows:
        by_dso[dso] = by_dso.get(dso, 0.0) + share

    def share_of(test) -> float:
        return round(sum(s for s, dso, sym in rows if test(dso, sym)), 2)

    engine_total = sum(s for s, dso, _ in rows if dso.startswith(ENGINE_DSOS))
    fix_total = sum(s for s, dso, _ in rows if dso.startswith("mbsflowplugin"))
    return {"np": np, "samples": count.group(1) if count else None,
            "fix_mbs_flow_of_engine": round(100 * fix_total / engine_total, 2) if engine_total else None,
            "top": [[round(s, 2), dso, sym] for s, dso, sym in rows[:top]],
            "by_dso": {k: round(v, 2) for k, v in sorted(by_dso.items(), key=lambda kv: -kv[1])[:8]},
            "fix_mbs_flow": share_of(lambda dso, sym: dso.startswith("mbsflowplugin")),
            "fix_mbs_flow_packed_top": share_of(lambda dso, sym: "packed_top" in sym),
            "pair": share_of(lambda dso, sym: sym.startswith("LAMMPS_NS::Pair")),
            "neighbor": share_of(lambda dso, sym: "NPair" in sym or "NBin" in sym or "Neighbor::" in sym),
            "mpi": share_of(lambda dso, sym: dso.startswith(MPI_DSOS)),
            "kernel": share_of(lambda dso, sym: dso.startswith("[kernel")),
            "other_fixes": share_of(lambda dso, sym: "LAMMPS_NS::Fix" in sym
                                    and not dso.startswith("mbsflowplugin"))}


def summary(name: str, prof: dict) -> str:
    top = ", ".join(f"{sym.split('(')[0].replace('LAMMPS_NS::', '')} {s:.1f}%"
                    for s, _, sym in prof["top"][:5])
    return (f"{name}: fix mbs_flow {prof['fix_mbs_flow']:.1f}% "
            f"(packed_top {prof['fix_mbs_flow_packed_top']:.1f}%; {prof['fix_mbs_flow_of_engine']:.1f}% of "
            f"the engine's samples), pair {prof['pair']:.1f}%, "
            f"neighbour {prof['neighbor']:.1f}%, other fixes {prof['other_fixes']:.1f}%, "
            f"MPI {prof['mpi']:.1f}%, kernel {prof['kernel']:.1f}% | top: {top}")
