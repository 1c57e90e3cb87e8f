"""Side by side with YADE: the same uniform 6 mm 3-D beds (10 d x 10 d and 20 d x 20 d, about
10 d deep over a frozen layer; 1 165 + 100 and 4 660 + 400 spheres) in transport at tau*, this
project's deck against YADE's HydroForceEngine with an imposed log-law profile
(bench/yade/bed.py), alternating runs on one core each.

What a user feels is simulated seconds per wall second: particle-steps/s x dt / N. Each engine
keeps its own contact law and step (YADE: its example's rigid-grain stiffness and
GlobalStiffnessTimeStepper; the project: the paper's constants and the stability check's step),
so both are reported, with the contacts per mobile grain that set the work per step.

    .venv/bin/python bench/yade_compare.py [--repeats 3] [--tiles 1 2]

YADE comes from Debian (`apt-get install yade`); when it is missing and this process may use
apt (root), it is installed; otherwise the rows say why they are skipped.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from mbs.workflow import config as cfg

import large_beds
from bed_cache import cache_root
from bed_throughput import bare_deck
from lammps_timing import read_last_timing, launch

HERE = Path(__file__).resolve().parent
CONFIG = HERE / "configs" / "uniform_6mm_3d.toml"
YADE_SCRIPT = HERE / "yade" / "bed.py"
TAU_STAR = 0.3
SPINUP_TIME = 0.02        # s of transport before the timed window, both engines
# timed steps per run: 10-20 wall seconds each on one core of a loaded machine
STEPS = {"project": {1: 8000, 2: 2000}, "yade": {1: 1000, 2: 300}}


def yade_executable() -> str | None:
    return shutil.which("yade") or shutil.which("yadedaily")


def ensure_yade(say=print) -> str | None:
    """The yade command, installed from Debian when missing; None with the reason said."""
    found = yade_executable()
    if found:
        return found
    if os.geteuid() != 0 or not shutil.which("apt-get"):
        say("YADE not installed and apt-get as root unavailable: YADE rows skipped")
        return None
    say("installing YADE from Debian (apt-get install yade) ...")
    apt = ["apt-get", "-o", "DPkg::Lock::Timeout=600"]
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    for cmd in (apt + ["update", "-q"], apt + ["install", "-y", "-q", "yade"]):
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
        if proc.returncode != 0:
            say(f"{' '.join(cmd)} failed: {proc.stderr.strip().splitlines()[-1:]}: YADE rows skipped")
            return None
    return yade_executable()


def project_bed(tiles: int, workdir: Path, say=print) -> large_beds.LargeBed:
    """The moving project bed: the 10 d x 10 d bed packed (cached), spun up, replicated."""
    return large_beds.build(cfg.load(CONFIG), (tiles, tiles), workdir, TAU_STAR, SPINUP_TIME,
                            config_file=str(CONFIG), say=say)


def contact_deck(bed: large_beds.LargeBed, steps: int) -> str:
    """The bed's transport deck for `steps` steps, then the contacts per mobile grain printed."""
    deck = bare_deck(bed.deck, f"read_data {bed.data.resolve()}", steps)
    return deck + ("compute contacts mobile contact/atom\n"
                   "compute contacts_mean mobile reduce ave c_contacts\n"
                   "run 0 post no\n"
                   "variable contacts_per_grain equal c_contacts_mean\n"
                   'print "contacts per grain ${contacts_per_grain}"\n')


def run_project(bed: large_beds.LargeBed, workdir: Path, steps: int) -> dict:
    launch(contact_deck(bed, steps), workdir)
    log = (workdir / "log.lammps").read_text()
    runs = log.split("Loop time of ")
    timing = read_last_timing("Loop time of " + runs[-2])      # the timed run, not the run 0
    dt = bed.config["contacts"]["dt"]
    neighbours = float(runs[-2].split("Ave neighs/atom = ")[1].split()[0])
    contacts = float(log.rsplit("contacts per grain ", 1)[1].split()[0])
    return {"dt": dt, "steps": timing.steps, "grains": timing.atoms, "wall_s": timing.loop_time,
            "cpu_s": timing.loop_time * timing.cpu_use / 100.0,
            "particle_steps_per_s": timing.atom_steps_per_second,
            "sim_s_per_wall_s": dt * timing.steps / timing.loop_time,
            "contacts_per_grain": contacts, "neighbours_per_atom": neighbours}


def run_yade(yade: str, tiles: int, workdir: Path, steps: int) -> dict:
    workdir.mkdir(parents=True, exist_ok=True)
    spec = {"tiles": tiles, "steps": steps, "spinup_time": SPINUP_TIME, "tau_star": TAU_STAR,
            "cache": str(cache_root()), "out": str(workdir / "yade.json")}
    (workdir / "spec.json").write_text(json.dumps(spec))
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    with open(workdir / "screen.txt", "w") as screen:
        proc = subprocess.run([yade, "-j", "1", "-n", "-x", str(YADE_SCRIPT), str(workdir / "spec.json")],
                              cwd=workdir, env=env, stdout=screen, stderr=subprocess.STDOUT)
    if proc.returncode != 0 or not (workdir / "yade.json").exists():
        tail = (workdir / "screen.txt").read_text()[-2000:]
        raise RuntimeError(f"YADE failed in {workdir}:\n{tail}")
    return json.loads((workdir / "yade.json").read_text())


def spread(values: list[float]) -> list[float]:
    return [round(min(values), 4), round(max(values), 4)]


def compare(workdir: Path, tiles_list=(1, 2), repeats: int = 3, say=print,
            steps: dict | None = None) -> list[dict] | str:
    """Rows {n, sim_time_ratio, particle_steps_ratio, ...} per bed, or why there are none."""
    yade = ensure_yade(say)
    if yade is None:
        return "skipped: YADE not installed and no apt-get as root"
    steps = steps or STEPS
    rows = []
    for tiles in sorted(tiles_list):      # the 1-tile YADE bed first: larger ones copy it
        say(f"YADE side by side: {10 * tiles} d x {10 * tiles} d bed, {repeats} x (project, YADE) ...")
        bed = project_bed(tiles, workdir / f"project_{tiles}", say=say)
        project, other = [], []
        for k in range(repeats):    # alternating: the machine's load hits both alike
            project.append(run_project(bed, workdir / f"project_{tiles}" / f"run{k}", steps["project"][tiles]))
            other.append(run_yade(yade, tiles, workdir / f"yade_{tiles}" / f"run{k}", steps["yade"][tiles]))
        sim_ratios = [p["sim_s_per_wall_s"] / y["sim_s_per_wall_s"] for p, y in zip(project, other)]
        step_ratios = [p["particle_steps_per_s"] / y["particle_steps_per_s"] for p, y in zip(project, other)]
        # the same on CPU seconds: what each process got of a shared machine
        cpu_ratios = [(p["sim_s_per_wall_s"] * p["wall_s"] / p["cpu_s"])
                      / (y["sim_s_per_wall_s"] * y["wall_s"] / y["cpu_s"]) for p, y in zip(project, other)]
        med = lambda runs, key: statistics.median(r[key] for r in runs)   # noqa: E731
        rows.append({
            "n": project[0]["grains"], "n_yade": other[0]["grains"], "repeats": repeats,
            "sim_time_ratio": round(statistics.median(sim_ratios), 3),
            "sim_time_ratio_spread": spread(sim_ratios),
            "particle_steps_ratio": round(statistics.median(step_ratios), 3),
            "particle_steps_ratio_spread": spread(step_ratios),
            "sim_time_ratio_cpu": round(statistics.median(cpu_ratios), 3),
            "sim_time_ratio_cpu_spread": spread(cpu_ratios),
            "project": {"dt": project[0]["dt"],
                        "particle_steps_per_s": round(med(project, "particle_steps_per_s")),
                        "sim_s_per_wall_s": round(med(project, "sim_s_per_wall_s"), 5),
                        "contacts_per_grain": round(med(project, "contacts_per_grain"), 2),
                        "neighbours_per_atom": round(med(project, "neighbours_per_atom"), 1),
                        "steps": project[0]["steps"]},
            "yade": {"dt": round(statistics.median(r["dt"] for r in other), 9),
                     "particle_steps_per_s": round(med(other, "particle_steps_per_s")),
                     "sim_s_per_wall_s": round(med(other, "sim_s_per_wall_s"), 5),
                     "contacts_per_grain": round(med(other, "contacts_per_grain"), 2),
                     "steps": other[0]["steps"], "k_n": other[0]["k_n"]}})
    return rows


def table(rows: list[dict] | str) -> list[str]:
    if isinstance(rows, str):
        return [f"YADE side by side: {rows}"]
    lines = [f"{'N':>6} {'engine':<8} {'dt s':>9} {'Mpart-st/s':>10} {'sim s/wall s':>12} {'contacts/grain':>14}"]
    for r in rows:
        for name in ("project", "yade"):
            e = r[name]
            lines.append(f"{r['n']:>6} {name:<8} {e['dt']:>9.3g} {e['particle_steps_per_s'] / 1e6:>10.3f} "
                         f"{e['sim_s_per_wall_s']:>12.4f} {e['contacts_per_grain']:>14.2f}")
        lines.append(f"{'':>6} {'ratio':<8} particle-steps {r['particle_steps_ratio']:.2f}x "
                     f"{r['particle_steps_ratio_spread']}, sim time {r['sim_time_ratio']:.2f}x "
                     f"{r['sim_time_ratio_spread']}; per CPU second {r['sim_time_ratio_cpu']:.2f}x "
                     f"(median of {r['repeats']}, [min, max])")
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--tiles", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--workdir", type=Path, default=None)
    parser.add_argument("--json", type=Path, default=None, help="write the rows here")
    args = parser.parse_args(argv)
    workdir = args.workdir or Path(tempfile.mkdtemp(prefix="mbs-yade-"))
    rows = compare(workdir, tuple(args.tiles), args.repeats)
    print("\n".join(table(rows)))
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
