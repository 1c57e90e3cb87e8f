"""Ensemble throughput: the same 4-run sweep (`mbs sweep CONFIG --tau-star ...`) on 2 ranks and
on 1, wall time of the whole command each. The bed is packed first by `mbs pack` (the same
command line, so the same config as the sweep's) and copied into both sweep folders, so the
figure is the runs' (and the command's own start-up), not the packing.

    .venv/bin/python bench/ensemble.py [--set run.run_time=1.0]
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

from mbs import installation

TAU_STARS = "0.1,0.2,0.3,0.4"


def mbs_command(sub: str, config_path: Path, out: Path, sets: list[str]) -> list[str]:
    cmd = [str(installation.venv_bin() / "mbs"), sub, str(config_path), "-o", str(out)]
    for item in sets:
        cmd += ["--set", item]
    return cmd


def pack(config_path: Path, out: Path, sets: list[str]) -> Path:
    """`mbs pack` of the config into out (a few seconds for inputs/quick.toml)."""
    proc = subprocess.run(mbs_command("pack", config_path, out, sets), cwd=out.parent,
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"mbs pack failed in {out}:\n{proc.stdout[-2000:]}{proc.stderr[-2000:]}")
    return out


def sweep_wall_time(config_path: Path, out: Path, np: int, sets: list[str], pack: Path) -> float:
    """Wall time of `mbs sweep` over TAU_STARS on np ranks, with the bed already in out/pack."""
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    shutil.copytree(pack, out / "pack", ignore=shutil.ignore_patterns(".mbs.lock"))
    cmd = mbs_command("sweep", config_path, out, sets) + ["--tau-star", TAU_STARS, "--np", str(np)]
    start = time.perf_counter()
    proc = subprocess.run(cmd, cwd=out, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if proc.returncode != 0 or "packed bed reused" not in proc.stdout:
        raise RuntimeError(f"mbs sweep failed (or packed again) in {out}:\n{proc.stdout[-2000:]}{proc.stderr[-2000:]}")
    return wall


def compare(config_path: Path, workdir: Path, sets: list[str] = (), repeats: int = 1) -> dict:
    """The sweep on 1 rank and on 2, alternated `repeats` times, the fastest of each kept;
    speed-up = wall(1) / wall(2)."""
    sets = list(sets)
    workdir.mkdir(parents=True, exist_ok=True)
    bed = pack(config_path, workdir / "pack", sets)
    walls = {1: [], 2: []}
    for _ in range(repeats):
        for np in walls:
            walls[np].append(sweep_wall_time(config_path, workdir / f"np{np}", np, sets, bed))
    wall_1, wall_2 = min(walls[1]), min(walls[2])
    return {"config": str(config_path), "tau_star": TAU_STARS, "set": sets,
            "wall_np1_s": round(wall_1, 2), "wall_np2_s": round(wall_2, 2),
            "speedup": round(wall_1 / wall_2, 3), "all_walls_s": {k: [round(w, 2) for w in v]
                                                                  for k, v in walls.items()}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", type=Path, nargs="?",
                        default=Path(__file__).resolve().parent.parent / "inputs" / "quick.toml")
    parser.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE")
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        print(compare(args.config.resolve(), Path(tmp), args.set, args.repeats))


if __name__ == "__main__":
    main()
