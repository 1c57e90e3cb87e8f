"""Per-class q* of one run over a window [t0, t1] from its transport.csv, with the standard
error of 8 equal blocks, for runs that `mbs post` refuses as unsteady (and, for a like-for-like
comparison, the runs it accepts). Usage: python blocks.py RUN_DIR T0 T1"""

import csv
import statistics
import sys

N_BLOCKS = 8


def main(run_dir: str, t0: float, t1: float) -> None:
    with open(f"{run_dir}/transport.csv") as f:
        rows = [r for r in csv.DictReader(f) if t0 <= float(r["time"]) <= t1]
    cells = []
    for key in [k for k in rows[0] if k.startswith("q_star_")]:
        x = [float(r[key]) for r in rows]
        n = len(x) // N_BLOCKS
        blocks = [sum(x[i * n:(i + 1) * n]) / n for i in range(N_BLOCKS)]
        half = len(x) // 2
        se = statistics.stdev(blocks) / N_BLOCKS ** 0.5
        cells.append(f"{key[7:]} {sum(x) / len(x):.3g}+-{se:.2g} "
                     f"(halves {sum(x[:half]) / half:.3g}, {sum(x[half:]) / (len(x) - half):.3g})")
    print(f"{run_dir} [{t0}, {t1}] {len(rows)} frames | " + " | ".join(cells))


if __name__ == "__main__":
    main(sys.argv[1], float(sys.argv[2]), float(sys.argv[3]))
