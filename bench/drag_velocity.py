"""What the top row of a packed bed feels under each drag rule and flow mode: the effective drag
velocity sqrt(F_x / (0.5 rho C_D A2 d^2)) of the crest grains, in units of u*, on the frozen
clear-water beds of the clear-water test (tests/fix/test_clear_water_packed_beds.py: the 2-D
inputs/uniform_5mm.toml and the 3-D bench/configs/uniform_6mm_3d.toml, packed by `mbs pack`,
turbulence off, u* of tau* = 0.1).

The crest grains are the grains whose tops make the crest envelope: the highest grain top in each
bin one diameter wide (d x d cells in 3-D), 20 grains in 2-D and 100 in 3-D. Under drag frontal
the table also gives the moment about the centre that the distributed drag would add (the fix
applies none), int (z - z_c) dF_x, as its lever e = moment / F_x in radii and as a fraction of
the submerged weight's moment W' r.

    .venv/bin/python bench/drag_velocity.py
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(REPO / "tests" / "fix"))      # the frozen-bed deck of the clear-water test

from mbs import physics  # noqa: E402
from mbs.workflow import config as cfg  # noqa: E402

from bed_cache import cached_pack  # noqa: E402
from frozen_bed import frozen_run  # noqa: E402
from lammps_timing import launch  # noqa: E402

BEDS = {2: REPO / "inputs" / "uniform_5mm.toml", 3: HERE / "configs" / "uniform_6mm_3d.toml"}
MODES = ("loglaw", "rans")
RULES = ("centre", "volume", "frontal")
TAU_STAR = 0.1


def profile_of(run, fluid: str):
    """U(z) the grains see: the log law over the fix's y_b and k_s, or the solved cells."""
    if fluid == "loglaw":
        y_b, k_s = run.vector["f_flow[1]"], run.vector["f_flow[2]"]
        return lambda z: physics.log_law_velocity(z - y_b, run.ustar, k_s)
    z, u = run.profile[:, 0], run.profile[:, 1]
    h = z[1] - z[0]
    return lambda height: float(u[min(max(int((height - (z[0] - h / 2)) // h), 0), len(u) - 1)])


def measure(workdir: Path, say=print) -> list[dict]:
    rows = []
    for dimension, config_path in BEDS.items():
        pack = cached_pack(cfg.load(config_path), str(config_path), say=lambda text: None)
        vertical = "y" if dimension == 2 else "z"
        for fluid in MODES:
            for rule in RULES:
                d = cfg.load(config_path)["bed"]["classes"][0]["d"]
                ustar = physics.shear_velocity(TAU_STAR, d)
                run = frozen_run(pack, workdir / f"{dimension}d_{fluid}_{rule}", dimension, ustar,
                                 fluid, rule, run=launch)
                crest = run.crest_grains
                drag = run.grains["f_flow[3]"][crest]
                area = physics.A2 * d * d
                speed = np.sqrt(np.maximum(drag, 0.0) / (0.5 * physics.RHO_WATER *
                                                         physics.DRAG_COEFF * area)) / ustar
                row = {"dimension": dimension, "fluid": fluid, "drag": rule, "grains": len(crest),
                       "mean": float(speed.mean()), "min": float(speed.min()),
                       "max": float(speed.max())}
                if rule == "frontal":
                    velocity = profile_of(run, fluid)
                    levers, moments = [], []
                    for z_c in run.grains[vertical][crest]:
                        force, moment = physics.frontal_drag(z_c, d / 2, velocity, points=2000)
                        levers.append(moment / force / (d / 2) if force > 0 else 0.0)
                        moments.append(moment / (physics.submerged_weight(d) * d / 2))
                    row["lever"] = float(np.mean(levers))
                    row["moment_of_weight"] = float(np.mean(moments))
                rows.append(row)
                say(f"{dimension}-D {fluid:6s} {rule:7s}: {row['mean']:.2f} u* "
                    f"[{row['min']:.2f}, {row['max']:.2f}]")
    return rows


def table(rows: list[dict]) -> list[str]:
    lines = ["| bed | fluid | drag | crest grains | drag velocity / u*: mean | min | max | "
             "moment lever e/r | moment / (W' r) |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        extra = (f"{r['lever']:.3f} | {r['moment_of_weight']:.3f}" if "lever" in r else "- | -")
        lines.append(f"| {r['dimension']}-D | {r['fluid']} | {r['drag']} | {r['grains']} | "
                     f"{r['mean']:.2f} | {r['min']:.2f} | {r['max']:.2f} | {extra} |")
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--workdir", type=Path, default=None, help="keep the run folders here")
    args = parser.parse_args(argv)
    workdir = args.workdir or Path(tempfile.mkdtemp(prefix="mbs-drag-velocity-"))
    rows = measure(workdir, say=lambda text: None)
    print(f"effective drag velocity of the crest grains, frozen clear-water beds, tau* {TAU_STAR}:")
    print("\n".join(table(rows)))
    mean = {(r["dimension"], r["fluid"], r["drag"]): r["mean"] for r in rows}
    for dimension in BEDS:
        before = mean[(dimension, "loglaw", "centre")] / mean[(dimension, "rans", "volume")]
        after = mean[(dimension, "loglaw", "frontal")] / mean[(dimension, "rans", "frontal")]
        print(f"{dimension}-D: loglaw/rans drag velocity {before:.2f} with the old rules "
              f"(centre/volume), {after:.2f} with frontal in both")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
