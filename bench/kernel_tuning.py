"""What the decks control in the contact kernel and the neighbour list, measured: the moving
uniform 6 mm 3-D bed (bench/yade_compare.py) run from the same state with one deck setting
changed at a time, alternating with the unchanged deck (A B A B ...), the median ratio of
grain-steps/s to the unchanged deck's and its spread printed per variant.

    .venv/bin/python bench/kernel_tuning.py [--repeats 3] [--steps 5000] [--tiles 1]
"""

from __future__ import annotations

import argparse
import re
import statistics
import sys
import tempfile
from pathlib import Path

import yade_compare
from bed_throughput import bare_deck
from lammps_timing import run_deck

NEIGHBOR = re.compile(r"^neighbor\s+(\S+)\s+(\S+)", re.M)
PAIR = re.compile(r"^pair_style\s+gran/hooke/history\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)", re.M)


def skin(factor: float):
    def change(deck: str) -> str:
        return NEIGHBOR.sub(lambda m: f"neighbor {float(m.group(1)) * factor!r} {m.group(2)}", deck)
    return change


def add_before_run(line: str):
    def change(deck: str) -> str:
        head, tail = deck.rsplit("\nthermo ", 1)
        return f"{head}\n{line}\nthermo {tail}"
    return change


def after_units(line: str):
    def change(deck: str) -> str:
        return re.sub(r"^(units\s+si)$", rf"\1\n{line}", deck, count=1, flags=re.M)
    return change


def granular_style(deck: str) -> str:
    """The same hooke/history law in pair_style granular: hooke k_n with mass-velocity damping
    (F = -m_eff gamma v), linear_history k_t with the tangential damping ratio, mu."""
    m = PAIR.search(deck)
    k_n, k_t, g_n, g_t, mu = (float(x) for x in m.groups()[:5])
    law = (f"pair_style granular\npair_coeff * * hooke {k_n!r} {g_n!r} tangential linear_history "
           f"{k_t!r} {g_t / g_n!r} {mu!r} damping mass_velocity")
    return re.sub(r"^pair_coeff\s+\* \*\s*$", "", PAIR.sub(law, deck), flags=re.M)


VARIANTS = {
    "skin 0.5 d": skin(0.5),
    "skin 1.5 d": skin(1.5),
    "neigh_modify every 2 check yes": add_before_run("neigh_modify delay 0 every 2 check yes"),
    "atom_modify sort off": after_units("atom_modify sort 0 0.0"),
    "atom_modify sort every 100": after_units("atom_modify sort 100 0.0"),
    "newton off": after_units("newton off"),
    "pair_style granular (same law)": granular_style,
}


def measure(bed, workdir: Path, steps: int, repeats: int, variants=VARIANTS, say=print) -> list[dict]:
    base = bare_deck(bed.deck, f"read_data {bed.data.resolve()}", steps)
    rows = []
    for name, change in variants.items():
        ratios, builds = [], []
        for _ in range(repeats):
            a = run_deck(base, workdir / "base")
            b = run_deck(change(base), workdir / re.sub(r"\W+", "_", name))
            ratios.append(b.atom_steps_per_second / a.atom_steps_per_second)
            builds.append((a.neighbor_builds, b.neighbor_builds))
        row = {"variant": name, "ratio": round(statistics.median(ratios), 3),
               "spread": [round(min(ratios), 3), round(max(ratios), 3)],
               "neighbor_builds": builds[-1], "steps": steps}
        say(f"{name:<34} {row['ratio']:.3f} {row['spread']}  list builds (base, variant) {builds[-1]}")
        rows.append(row)
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--tiles", type=int, default=1)
    parser.add_argument("--workdir", type=Path, default=None)
    args = parser.parse_args(argv)
    workdir = args.workdir or Path(tempfile.mkdtemp(prefix="mbs-kernel-"))
    bed = yade_compare.project_bed(args.tiles, workdir / "bed")
    measure(bed, workdir, args.steps, args.repeats)
    return 0


if __name__ == "__main__":
    sys.exit(main())
