"""Random placement time per grain (mbs.workflow.bed.placement.random_placement on the graded_3d
classes scaled to n grains), and a large bed that is placed, written and started in LAMMPS:
the pack deck of bench/configs/million_3d.toml (10^6 grains) runs its first KE checks, giving
LAMMPS's steps/s and its memory on that bed.

    .venv/bin/python bench/placement.py [--sizes 5000 20000 80000] [--large CONFIG] [--workdir D]
"""

from __future__ import annotations

import argparse
import json
import logging
import resource
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != REPO]

from mbs.workflow.bed import box, placement  # noqa: E402
from mbs.io.thermo import thermo_rows  # noqa: E402
from mbs.workflow import config as cfg  # noqa: E402
from mbs.workflow import packing  # noqa: E402

GRADED_3D = HERE / "configs" / "graded_3d.toml"
MILLION_3D = HERE / "configs" / "million_3d.toml"


def scaled(config: dict, n_grains: int) -> dict:
    """The config with its class counts scaled to n_grains in all (same proportions) on a patch
    scaled with them (the same loose-column height, so the same tries per grain)."""
    total = sum(c["n"] for c in config["bed"]["classes"])
    out = {k: dict(v) for k, v in config.items()}
    side = (n_grains / total) ** 0.5
    out["domain"].update(length=config["domain"]["length"] * side,
                         width=config["domain"]["width"] * side)
    out["bed"]["classes"] = [{"d": c["d"], "n": max(1, round(c["n"] * n_grains / total))}
                             for c in config["bed"]["classes"]]
    return out


def placement_rows(sizes) -> list[dict]:
    base = cfg.load(GRADED_3D)
    rows = []
    for n in sizes:
        config = scaled(base, n)
        geom = box.box(config)
        started = time.perf_counter()
        types, _ = placement.random_placement(config, geom)
        seconds = time.perf_counter() - started
        rows.append({"n_grains": len(types), "seconds": seconds,
                     "us_per_grain": 1e6 * seconds / len(types)})
        print(f"placement {len(types):>8d} grains: {seconds:7.2f} s, "
              f"{rows[-1]['us_per_grain']:6.1f} us/grain", flush=True)
    return rows


def large_bed(path: Path, workdir: Path) -> dict:
    """Place, write and start the pack deck of a large bed; its figures."""
    config = cfg.load(path)
    pack_dir = workdir / config["bed"]["name"]
    started = time.perf_counter()
    packing.prepare_pack(config, pack_dir, str(path))
    prepared = time.perf_counter() - started
    started = time.perf_counter()
    status = packing.execute_pack(pack_dir)
    lammps_seconds = time.perf_counter() - started
    log = pack_dir / "log.lammps"
    text = log.read_text()
    loops = [line for line in text.splitlines() if line.startswith("Loop time of")]
    steps = sum(int(line.split()[8]) for line in loops)
    loop_seconds = sum(float(line.split()[3]) for line in loops)
    memory = [line for line in text.splitlines() if "memory allocation" in line]
    row = {"config": path.name, "n_grains": sum(c["n"] for c in config["bed"]["classes"]),
           "prepare_seconds": prepared, "lammps_seconds": lammps_seconds, "status": status,
           "steps": steps, "steps_per_second": steps / loop_seconds if loop_seconds else None,
           "lammps_memory_line": memory[-1] if memory else None,
           "thermo_rows": len(thermo_rows(log)),
           "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}
    print(f"large bed {row['n_grains']} grains: placed and written in {prepared:.0f} s, "
          f"LAMMPS {steps} steps at {row['steps_per_second'] or 0:.2f} steps/s "
          f"(setup + run {lammps_seconds:.0f} s), peak RSS {row['peak_rss_mb']:.0f} MB; "
          f"{row['lammps_memory_line']}", flush=True)
    return row


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[5000, 20000, 80000])
    parser.add_argument("--large", type=Path, default=None,
                        help=f"a large bed to place and start (e.g. {MILLION_3D.relative_to(REPO)})")
    parser.add_argument("--workdir", type=Path, default=None)
    parser.add_argument("--out", type=Path, default=None, help="write the rows as JSON here")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")
    result = {"placement": placement_rows(args.sizes)}
    if args.large:
        workdir = args.workdir or Path(tempfile.mkdtemp(prefix="mbs-placement-"))
        result["large_bed"] = large_bed(args.large, workdir)
    if args.out:
        args.out.write_text(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
