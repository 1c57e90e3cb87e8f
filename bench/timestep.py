"""The time step against real blow-ups: the largest dt at which a packed bed stays bounded, per
contact mode, against the stability check's prediction (mbs.workflow.stability).

A packed bed (packed once, cached) rests under its submerged weight (the transport deck with
fix mbs_flow swapped for fix gravity, bench/bed_throughput.py) for a fixed simulated time at
dt = f x the check's critical bound; the contact constants do not change with dt (they come
from contacts.constants_dt). Stable: the fastest grain stays at the packing's rest level.
Unstable: round-off grows into a jitter (a dashpot over its bound flips the sign of the
relative velocity and amplifies it each step; Coulomb sliding caps it) or into lost atoms.
The factor is bisected between the largest stable and the smallest unstable one.

    .venv/bin/python bench/timestep.py [--beds quick table1 uniform3d] [--modes ...]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
from pathlib import Path

from mbs.workflow import config as cfg
from mbs.workflow import contacts, render, stability

from bed_cache import cached_pack
from bed_throughput import bare_deck
from large_beds import transport_deck
from lammps_timing import launch

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
BEDS = {"quick": REPO / "inputs" / "quick.toml",
        "table1": REPO / "inputs" / "paper_table1.toml",
        "uniform3d": HERE / "configs" / "uniform_6mm_3d.toml"}
PRE_REST = 0.02           # s at the config's own step before each trial
REST_TIME = 0.02          # s of rest at each trial step
SAMPLES = 20              # thermo lines per trial
JITTER = 2.0              # unstable: mean speed or spin this many times the trial's start


def resting_deck(config: dict, data: Path, dt: float, steps: int) -> str:
    """The config's deck in still water: first PRE_REST at the config's own step (write_data
    keeps no tangential history, so the bed creeps until its tangential springs reload), then
    `steps` at dt, the grains' mean speed and spin printed SAMPLES times."""
    deck = transport_deck(config, 0.0)      # fix mbs_flow in still water: weight and drag
    safe = config["contacts"]["dt"]
    deck = bare_deck(deck, f"read_data {data}", render.steps(PRE_REST, safe))
    every = max(1, steps // SAMPLES)
    probe = ("variable speed atom sqrt(vx*vx+vy*vy+vz*vz)\n"
             "compute omega mobile property/atom omegax omegay omegaz\n"
             "variable spin atom sqrt(c_omega[1]^2+c_omega[2]^2+c_omega[3]^2)*radius\n"
             "compute motion mobile reduce ave v_speed v_spin\n")
    return deck + probe + ("thermo_style custom step c_motion[1] c_motion[2]\n"
                           "thermo_modify norm no lost error\n"
                           f"reset_timestep 0\ntimestep {dt!r}\nthermo {every}\nrun {steps}\n")


def motion(log: str) -> list[tuple[float, float]]:
    """(mean speed, mean spin x radius) of every thermo line of the log's last run."""
    rows, on = [], False
    for line in log.splitlines():
        words = line.split()
        if words[:2] == ["Step", "c_motion[1]"]:
            rows, on = [], True
            continue
        if on:
            try:
                rows.append((float(words[1]), float(words[2])))
            except (IndexError, ValueError):
                on = False
    return rows


def trial(config: dict, data: Path, dt: float, workdir: Path) -> dict:
    """Rest the packed bed at dt; its motion and whether it stayed bounded."""
    steps = max(200, round(REST_TIME / dt))
    try:
        launch(resting_deck(config, data, dt, steps), workdir)
    except RuntimeError as exc:       # lost atoms, NaN: blown up
        return {"dt": dt, "stable": False, "why": str(exc).splitlines()[0][:120]}
    rows = motion((workdir / "log.lammps").read_text())
    growth = [max(r[k] for r in rows[-SAMPLES // 4:]) / rows[0][k] for k in (0, 1)]
    stable = all(math.isfinite(g) and g < JITTER for g in growth)
    return {"dt": dt, "stable": stable, "speed_growth": growth[0], "spin_growth": growth[1]}


def largest_bounded_factor(config: dict, data: Path, workdir: Path, bound: float,
                           low: float = 0.8, high: float = 8.0, rounds: int = 5) -> dict:
    """Bisect f (dt = f x bound) between a stable low and an unstable high, geometrically."""
    trials = []

    def run(f: float) -> bool:
        t = trial(config, data, f * bound, workdir / f"f{f:.4f}")
        t["factor"] = f
        trials.append(t)
        return t["stable"]

    if not run(low):
        return {"stable_factor": None, "unstable_factor": low, "trials": trials}
    while run(high):
        low, high = high, 2 * high
        if high > 64:
            return {"stable_factor": low, "unstable_factor": None, "trials": trials}
    for _ in range(rounds):
        mid = math.sqrt(low * high)
        if run(mid):
            low = mid
        else:
            high = mid
    return {"stable_factor": low, "unstable_factor": high, "trials": trials}


def measure(bed: str, mode: str, workdir: Path, say=print, sets: tuple[str, ...] = ()) -> dict:
    path = BEDS[bed]
    config = cfg.load(path, [f'contacts.mode="{mode}"', 'contacts.dt_policy="shorten"', *sets])
    config = stability.with_stable_dt(config, str(path))[0]
    pack_dir = cached_pack(cfg.load(path), str(path), say=lambda text: None)
    critical = stability.critical_bound(config)
    pair = critical.pair
    two_body = min(b.dt_max for b in stability.pair_bounds(pair))
    say(f"{bed} / {mode}: critical {critical.pair.label}: {critical.mechanism} {critical.dt_max:.3g} s")
    found = largest_bounded_factor(config, (pack_dir / "bed.data").resolve(),
                                   workdir / "_".join((bed, mode, *sets)), critical.dt_max)
    found.update({"bed": bed, "mode": mode, "set": list(sets), "critical_pair": pair.label,
                  "mechanism": critical.mechanism, "bound_s": critical.dt_max,
                  "two_body_bound_s": two_body,
                  "steps_per_contact": steps_per_contact(config)})
    hi, lo = found["unstable_factor"], found["stable_factor"]
    say(f"   bounded up to {lo} x the bound, unstable at {hi} x "
        f"(two-body bound = {two_body / critical.dt_max:.2f} x)")
    return found


def steps_per_contact(config: dict) -> dict:
    """Steps per contact period pi / omega_d of every class pair at the config's dt (the
    normal oscillation's half period; an overdamped pair: its relaxation time m_eff / eta_n)."""
    dt = config["contacts"]["dt"]
    out = {}
    for p in contacts.pair_table(config):
        omega0 = math.sqrt(p.k_n / p.m_eff)
        zeta = p.damping_ratio
        duration = (math.pi / (omega0 * math.sqrt(1 - zeta ** 2)) if zeta < 1 else p.m_eff / p.eta_n)
        out[p.label] = round(duration / dt, 1)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--beds", nargs="+", default=list(BEDS))
    parser.add_argument("--modes", nargs="+", default=list(cfg.CONTACT_MODES))
    parser.add_argument("--set", action="append", default=[], help="config override, e.g. "
                        "contacts.tangential_damping=0.5")
    parser.add_argument("--workdir", type=Path, default=None)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    workdir = args.workdir or Path(tempfile.mkdtemp(prefix="mbs-timestep-"))
    rows = [measure(bed, mode, workdir, sets=tuple(args.set)) for bed in args.beds for mode in args.modes]
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
