"""Frames per second reading and analysing an 870-grain dump (Table 1 bed): MDAnalysis's
LAMMPSDUMP reader against the plain numpy parser, each feeding the same analyses
(ClassTransport + BedSurface + ClassProfiles in one pass).

    .venv/bin/python bench/post_read.py [--frames 300]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from mbs.post import synthetic as syn
from mbs.post.base import run_together
from mbs.post.profiles import ClassProfiles
from mbs.post.reader import DumpSource
from mbs.post.runinfo import load_run_info
from mbs.post.surface import BedSurface
from mbs.post.transport import ClassTransport


def make_dump(run_dir: Path, n_frames: int) -> None:
    rng = np.random.default_rng(0)
    n = sum(syn.TABLE1_N)

    def positions(step):
        return base + rng.normal(0, 1e-5, (n, 2))

    def velocities(step):
        return rng.normal(0.01, 0.01, (n, 2))
    types, radius, base = syn.random_bed(list(syn.TABLE1_N), list(syn.TABLE1_D), 0.1, rng, 0.002)
    steps = np.arange(n_frames) * 1000
    syn.write_dump(run_dir / "dump.lammpstrj", steps, types, radius, positions, velocities,
                   (0, 0, -1e-3), (0.1, 0.05, 1e-3),
                   extra=rng.normal(0, 0.1, (n, 4)), precision=8)
    syn.write_run_json(run_dir / "run.json", syn.class_list(syn.TABLE1_D, syn.TABLE1_N), 1e-6, 0.1)


def time_pass(run_dir: Path, reader: str, analyse: bool) -> float:
    info = load_run_info(run_dir)
    source = DumpSource(run_dir / "dump.lammpstrj", info.dt, reader=reader)
    start = time.perf_counter()
    if analyse:
        run_together(source, [ClassTransport(info), BedSurface(info), ClassProfiles(info, 0.01)])
    else:
        for _ in source.frames():
            pass
    return source.n_frames / (time.perf_counter() - start)


READERS = ("mdanalysis", "numpy")


def measure(frames: int = 300) -> dict:
    """Frames/s of each reader, read only and read + analyse, on a synthetic 870-grain dump."""
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(tmp)
        make_dump(run_dir, frames)
        size = (run_dir / "dump.lammpstrj").stat().st_size / 1e6
        fps = {}
        for reader in READERS:
            # the first pass of a reader also indexes the file (MDAnalysis caches the offsets):
            # timed apart, as "first read"
            first = time_pass(run_dir, reader, analyse=False)
            fps[reader] = {"first_read": first, "read": time_pass(run_dir, reader, analyse=False),
                           "analyse": time_pass(run_dir, reader, analyse=True)}
    return {"grains": sum(syn.TABLE1_N), "frames": frames, "dump_mb": round(size, 1),
            "frames_per_s": {r: {k: round(v, 1) for k, v in f.items()} for r, f in fps.items()}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=300)
    args = parser.parse_args()
    result = measure(args.frames)
    print(f"{result['grains']} grains, {args.frames} frames, {result['dump_mb']:.1f} MB text dump")
    print(f"{'reader':<12} {'first read [frames/s]':>22} {'read only [frames/s]':>22} "
          f"{'read + analyse [frames/s]':>27}")
    for reader, fps in result["frames_per_s"].items():
        print(f"{reader:<12} {fps['first_read']:22.0f} {fps['read']:22.0f} {fps['analyse']:27.0f}")


if __name__ == "__main__":
    main()
