"""`make bench`: throughput figures measured in one run on this machine, printed as a table and
written as JSON (bench/results/latest.json). Machines are noisy: compare the ratios.

    .venv/bin/python bench/run.py [--quick] [--out FILE]
"""

from __future__ import annotations

import argparse
import json
import platform
import os
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
# the installed package (plugin, mbs.workflow), never the source folder of the checkout
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != REPO]
sys.path.insert(0, str(HERE))

from mbs import engine  # noqa: E402

import bed_throughput  # noqa: E402
from chute import run_chute  # noqa: E402

FIX_SHARE_TARGET = 0.10


def machine() -> dict:
    return {"host": platform.node(), "cpu": _cpu_model(), "cores": os.cpu_count(),
            "python": platform.python_version(), "lammps": engine.lammps_version()}


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def row(name: str, timing, chute_rate: float) -> dict:
    rate = timing.atom_steps_per_second
    return {"case": name, "grains": timing.atoms, "ranks": timing.procs, "steps": timing.steps,
            "loop_time_s": round(timing.loop_time, 4), "grain_steps_per_s": round(rate),
            "ratio_to_chute": round(rate / chute_rate, 3), "sections_percent": timing.sections}


def print_table(rows: list[dict], extra: list[tuple[str, str]]) -> None:
    header = f"{'case':<46} {'grains':>7} {'steps':>7} {'loop s':>8} {'Mgrain-steps/s':>15} {'x chute':>8}"
    print(header)
    print("-" * len(header))
    for r in rows:
        print(f"{r['case']:<46} {r['grains']:>7} {r['steps']:>7} {r['loop_time_s']:>8.3f} "
              f"{r['grain_steps_per_s'] / 1e6:>15.3f} {r['ratio_to_chute']:>8.3f}")
    for name, value in extra:
        print(f"{name:<46} {value}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="shorter runs (noisier figures)")
    parser.add_argument("--out", type=Path, default=HERE / "results" / "latest.json")
    parser.add_argument("--workdir", type=Path, default=None, help="keep run folders here")
    args = parser.parse_args(argv)

    start = time.perf_counter()
    workdir = args.workdir or Path(tempfile.mkdtemp(prefix="mbs-bench-"))
    chute_steps = 300 if args.quick else 1000
    print(f"[bench] chute ({chute_steps} steps) ...", flush=True)
    chute = run_chute(workdir / "chute", steps=chute_steps)
    print("[bench] Table-1 bed at tau* = 0.3: pack, spin-up, with/without fix mbs_flow ...", flush=True)
    bed = bed_throughput.run_bed(REPO / "inputs" / "paper_table1.toml", workdir / "table1",
                                 spinup_time=0.05 if args.quick else 0.1,
                                 window_time=0.02 if args.quick else 0.04,
                                 repeats=2 if args.quick else 3)
    share = bed_throughput.fix_share(bed)

    rate = chute.atom_steps_per_second
    rows = [row("in.chute (LAMMPS bench, 3-D, gran/hooke/history)", chute, rate),
            row("Table-1 bed, tau* 0.3, fix mbs_flow", bed["with_fix"], rate),
            row("Table-1 bed, gravity only (same contacts)", bed["gravity_only"], rate)]
    extra = [("fix mbs_flow share of the step (held bed)",
              f"{100 * share:.1f} %  (target <= {100 * FIX_SHARE_TARGET:.0f} %: "
              f"{'met' if share <= FIX_SHARE_TARGET else 'MISSED'})")]
    print()
    print_table(rows, extra)
    result = {"machine": machine(), "quick": args.quick, "rows": rows,
              "fix_share": round(share, 4), "fix_share_target": FIX_SHARE_TARGET,
              "wall_time_s": round(time.perf_counter() - start, 1), "workdir": str(workdir)}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"\n[bench] {result['wall_time_s']} s; figures in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
