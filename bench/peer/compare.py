"""Peer comparison: the project's `fluid rans` against YADE's HydroForceEngine in its own two-way
coupled 1-D mode (fluidResolution, Maurin et al. 2015, Phys. Fluids 27, 113302), on the uniform
6 mm 3-D bed of bench/configs/uniform_6mm_3d.toml at Shields 0.1, 0.2, 0.4 and 0.8.

Each code packs its own bed by its own deposition, spins the flow up for 1 s and measures the
transport rate q = sum V v_x / (L W) of the mobile grains over the next 4 s;
q* = q / sqrt((s - 1) g d^3) with a Flyvbjerg-Petersen block standard error (mbs.post.steady)
for both. The settings both codes share, and where they cannot be shared, are in settings.py
and in the README this writes.

    .venv/bin/python bench/peer/compare.py --estimate       # the cost, nothing run
    .venv/bin/python bench/peer/compare.py                  # run both codes, write results/peer
    .venv/bin/python bench/peer/compare.py --smoke          # 0.2 s per code at Shields 0.4

The runs go to --workdir (default runs/peer; runs/peer-smoke with --smoke) and are resumed: the
project's sweep resumes itself, a finished YADE point is kept. The project's runs take --np
ranks as an ensemble (one rank per run); YADE's points run --np at a time (`yade -j 1` each).
YADE 2023.02a comes from Debian (`apt-get install yade`; installed when missing and this process
is root, as bench/yade_compare.py does). Exit codes: 0 done, 1 a run failed, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))

import numpy as np  # noqa: E402

from mbs.io.datafile import read_data_atoms  # noqa: E402
from mbs.post.steady import block_average, find_steady_window  # noqa: E402
from mbs.post.summary import post_run  # noqa: E402
from mbs.post.tables import read_csv  # noqa: E402
from mbs.workflow import config as cfg  # noqa: E402
from mbs.io.files import read_json  # noqa: E402
from mbs.io.rundir import PackDir, SweepDir  # noqa: E402

import bed_rule  # noqa: E402
import publish  # noqa: E402
import settings  # noqa: E402
from settings import Schedule  # noqa: E402
from yade_compare import ensure_yade  # noqa: E402

SHIELDS = (0.1, 0.2, 0.4, 0.8)
FULL = Schedule(spinup=1.0, window=4.0, sample=0.02)
SMOKE = Schedule(spinup=0.05, window=0.15, sample=0.005)
SMOKE_SHIELDS = (0.4,)
BUDGET_MIN = 30.0

# wall seconds per simulated second on one core of the 2-core VM, measured by --smoke (0.2 s per
# code at Shields 0.4) and rounded up for the heavier beds of Shields 0.8 and a shared machine:
# the project 2.2-2.3 s for its 0.2 s (rans, a dump every 0.005 s), YADE 6.7 s at its 0.7 dt;
# the fixed costs in wall seconds (YADE's deposition: 45-49 s for 0.76 s simulated, the project's
# packing 3-5 s, YADE's start and fluid spin-up per point 4-10 s, mbs post of one run)
COST = {"project": 12.0, "yade": 40.0, "project_pack": 6.0, "yade_deposit": 60.0,
        "yade_point": 10.0, "post_per_run": 3.0}    # yade_point: start and fluid spin-up


def say(text: str) -> None:
    print(text, flush=True)


def estimate(shields: tuple[float, ...], schedule: Schedule, ranks: int) -> dict:
    """Wall seconds of each phase on `ranks` cores, from COST."""
    waves = -(-len(shields) // ranks)        # the runs go `ranks` at a time
    project = COST["project_pack"] + waves * schedule.total * COST["project"]
    yade = COST["yade_deposit"] + waves * (COST["yade_point"] + schedule.total * COST["yade"])
    post = len(shields) * COST["post_per_run"]
    return {"project_s": project, "yade_s": yade, "post_s": post,
            "total_s": project + yade + post, "simulated_s": 2 * len(shields) * schedule.total}


def print_estimate(est: dict, shields, schedule: Schedule, ranks: int) -> None:
    say(f"[peer] estimate on {ranks} cores: {len(shields)} Shields numbers x 2 codes x "
        f"{schedule.total:g} s simulated ({schedule.spinup:g} s spin-up + {schedule.window:g} s "
        f"window): project {est['project_s'] / 60:.1f} min, YADE {est['yade_s'] / 60:.1f} min, "
        f"post {est['post_s'] / 60:.1f} min; total {est['total_s'] / 60:.1f} min")


# ---------------------------------------------------------------- the project's runs

def run_project(shields, schedule: Schedule, hindrance: float, ranks: int, workdir: Path) -> list[Path]:
    """`mbs sweep` of the bed config with the comparison's overrides (it packs its own bed)."""
    sweep_dir = workdir / "project"
    command = [str(Path(sys.executable).with_name("mbs")), "sweep", str(settings.CONFIG),
               "--tau-star", ",".join(f"{t:g}" for t in shields), "--np", str(ranks),
               "-o", str(sweep_dir)]
    for text in settings.overrides(hindrance, schedule):
        command += ["--set", text]
    say(f"[peer] project: {' '.join(command[1:])}")
    if subprocess.run(command).returncode != 0:
        raise RunFailed(f"the project's sweep failed in {sweep_dir}")
    return [sweep_dir / SweepDir.run_name(t) for t in shields]


def project_point(run_dir: Path, schedule: Schedule, scale: float) -> dict:
    """q* of one project run through the project's own post-processing (mbs post)."""
    summary = post_run(run_dir, window=(schedule.spinup, schedule.total))
    series = read_csv(run_dir / "transport.csv")
    record = read_json(run_dir / "run.json")
    point = window_estimate(series["time"], series["q_total"], schedule, scale)
    point.update(wall_s=record["wall_time"], dt=record["dt"], post_ok=summary["ok"],
                 git_revision=record.get("git_revision"),
                 lammps_version=record.get("lammps_version"),
                 plugin_version=record.get("plugin_version"), run_dir=str(run_dir))
    return point


# ---------------------------------------------------------------- YADE's runs

class RunFailed(RuntimeError):
    """One of the comparison's runs did not finish."""


def _yade_command(yade: str, spec_file: Path) -> list[str]:
    return [yade, "-j", "1", "-n", "-x", str(settings.YADE_SCRIPT), str(spec_file)]


def _write_spec(run_dir: Path, spec: dict) -> Path:
    """The point's spec.json; a folder holding another spec's run is refused (like a project
    run directory holding another config)."""
    run_dir.mkdir(parents=True, exist_ok=True)
    spec_file = run_dir / "spec.json"
    text = json.dumps(spec, indent=1, sort_keys=True)
    if spec_file.exists() and spec_file.read_text() != text:
        raise BadInput(f"{run_dir} holds a YADE run of other settings; choose a fresh --workdir")
    spec_file.write_text(text)
    return spec_file


class BadInput(ValueError):
    """A command-line value or a work folder the comparison cannot use."""


def yade_deposit(yade: str, spec: dict, workdir: Path) -> Path:
    bed = workdir / "yade" / "bed.json"
    run_dir = workdir / "yade" / "deposit"
    spec_file = _write_spec(run_dir, {**spec, "mode": "deposit", "bed": str(bed.resolve())})
    if bed.exists():
        say(f"[peer] YADE bed reused: {bed}")
        return bed
    say(f"[peer] YADE: depositing {spec['grain']['n']} grains ...")
    started = time.perf_counter()
    with open(run_dir / "screen.txt", "w") as screen:
        proc = subprocess.run(_yade_command(yade, spec_file), cwd=run_dir, env=_one_thread(),
                              stdout=screen, stderr=subprocess.STDOUT)
    if proc.returncode != 0 or not bed.exists():
        raise RunFailed(f"YADE's deposition failed: {_tail(run_dir / 'screen.txt')}")
    record = json.loads(bed.read_text())
    say(f"[peer] YADE bed settled in {record['settle_time']:.3g} s simulated "
        f"({time.perf_counter() - started:.0f} s wall)")
    return bed


def _one_thread() -> dict:
    return {**os.environ, "OMP_NUM_THREADS": "1"}


def _tail(path: Path, lines: int = 8) -> str:
    text = path.read_text(errors="replace").strip().splitlines() if path.exists() else []
    return " | ".join(text[-lines:]) or f"no output in {path}"


def run_yade(yade: str, spec: dict, bed: Path, shields, ranks: int, workdir: Path) -> list[Path]:
    """One YADE process per Shields number, `ranks` at a time, with a progress line."""
    todo, outs = [], []
    for tau in shields:
        run_dir = workdir / "yade" / SweepDir.run_name(tau)
        point = {**spec, "mode": "transport", "bed": str(bed.resolve()),
                 "out": str((run_dir / "yade.json").resolve())}
        point["flow"] = {**spec["flow"], "tau_star": tau}
        point["run"] = {**spec["run"], "progress": str((run_dir / "progress.json").resolve())}
        spec_file = _write_spec(run_dir, point)
        outs.append(run_dir / "yade.json")
        if not outs[-1].exists():
            todo.append((run_dir, spec_file))
    running: list[tuple[Path, subprocess.Popen]] = []
    started, failed = time.perf_counter(), []
    while todo or running:
        while todo and len(running) < ranks:
            run_dir, spec_file = todo.pop(0)
            screen = open(run_dir / "screen.txt", "w")
            running.append((run_dir, subprocess.Popen(
                _yade_command(yade, spec_file), cwd=run_dir, env=_one_thread(), stdout=screen,
                stderr=subprocess.STDOUT)))
        time.sleep(5.0)
        for run_dir, proc in list(running):
            if proc.poll() is not None:
                running.remove((run_dir, proc))
                if proc.returncode != 0 or not (run_dir / "yade.json").exists():
                    failed.append(f"{run_dir.name}: {_tail(run_dir / 'screen.txt')}")
        _yade_progress(outs, started)
    if failed:
        raise RunFailed("YADE failed: " + "; ".join(failed))
    return outs


def _yade_progress(outs: list[Path], started: float) -> None:
    done, simulated, total = 0, 0.0, 0.0
    for out in outs:
        progress = out.with_name("progress.json")
        spec = json.loads(out.with_name("spec.json").read_text())
        end = spec["run"]["spinup_time"] + spec["run"]["run_time"]
        total += end
        if out.exists():
            done, simulated = done + 1, simulated + end
        elif progress.exists():
            try:
                simulated += json.loads(progress.read_text())["time"]
            except (ValueError, KeyError):
                pass
    elapsed = time.perf_counter() - started
    eta = elapsed * (total - simulated) / simulated if simulated > 0 else float("nan")
    say(f"[yade] runs {done}/{len(outs)} done | simulated {simulated:.2f} of {total:.2f} s | "
        f"elapsed {elapsed / 60:.1f} min | ETA {eta / 60:.1f} min")


def yade_point(out: Path, schedule: Schedule, scale: float) -> dict:
    result = json.loads(out.read_text())
    series = result["series"]
    point = window_estimate(series["time"], series["q"], schedule, scale)
    point.update(wall_s=result["wall_s"], dt=result["dt"], yade_version=result["yade_version"],
                 sim_s_per_wall_s=result["sim_s_per_wall_s"], grid=result["grid"],
                 fluid_spinup=result["fluid_spinup"], z_max=max(series["z_max"]),
                 run_dir=str(out.parent))
    return point


# ---------------------------------------------------------------- both

def bed_packings(workdir: Path, yade_bed: dict, spec: dict) -> dict:
    """Both initial beds by the same measure (bed_rule.packing), mobile grains only."""
    g = spec["grain"]
    area, r = g["length"] * g["width"], 0.5 * g["d"]
    atoms = read_data_atoms(workdir / "project" / SweepDir.pack_name() / PackDir.BED)
    project_z = atoms["z"][atoms["type"] == 1]
    yade_z = np.array(yade_bed["mobile"])[:, 2]
    return {name: bed_rule.packing(z, r, area, spec["flow"])
            for name, z in (("project", project_z), ("yade", yade_z))}



def window_estimate(time_s, q, schedule: Schedule, scale: float) -> dict:
    """q* over the comparison's window (spin-up to end) with its block standard error, and
    whether a linear trend says the window is not steady (mbs.post.steady, for both codes)."""
    window = find_steady_window(time_s, q, given=(schedule.spinup, schedule.total))
    est = block_average(list(q)[window.i_start:window.i_end])
    return {"q_star": est.mean / scale, "q_star_se": est.standard_error / scale,
            "n_samples": est.n_samples, "n_blocks": est.n_blocks, "steady": window.steady,
            "steady_reason": window.reason}


def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--estimate", action="store_true", help="print the cost and stop")
    parser.add_argument("--smoke", action="store_true",
                        help="0.05 s spin-up + 0.15 s window at Shields 0.4: the pipeline and "
                             "the cost per simulated second (results in WORKDIR/results)")
    parser.add_argument("--np", type=int, default=2, help="cores (default 2)")
    parser.add_argument("--hindrance", type=float, default=None,
                        help="exponent xi of (1 - phi)^-xi for both codes (default: the "
                             "project's flow.hindrance default)")
    parser.add_argument("--workdir", type=Path, default=None)
    parser.add_argument("-o", "--output", type=Path, default=None,
                        help="results folder (default results/peer)")
    args = parser.parse_args(argv)
    if args.np < 1:
        raise BadInput(f"--np: must be >= 1, got {args.np}")
    if args.hindrance is not None and args.hindrance < 0:
        raise BadInput(f"--hindrance: must be >= 0, got {args.hindrance}")
    return args


def main(argv: list[str] | None = None) -> int:
    try:
        args = parse_args(argv)
    except BadInput as exc:
        print(f"compare.py: {exc}", file=sys.stderr)
        return 2
    shields, schedule = (SMOKE_SHIELDS, SMOKE) if args.smoke else (SHIELDS, FULL)
    workdir = args.workdir or REPO / "runs" / ("peer-smoke" if args.smoke else "peer")
    out_dir = args.output or (workdir / "results" if args.smoke else REPO / "results" / "peer")
    hindrance = settings.default_hindrance() if args.hindrance is None else args.hindrance
    est = estimate(shields, schedule, args.np)
    print_estimate(est, shields, schedule, args.np)
    if args.estimate:
        return 0
    if est["total_s"] > 60 * BUDGET_MIN and not args.smoke:
        say(f"[peer] note: the estimate is over the {BUDGET_MIN:g} min budget")
    try:
        return _run(args, shields, schedule, hindrance, workdir, out_dir, est)
    except BadInput as exc:
        print(f"compare.py: {exc}", file=sys.stderr)
        return 2
    except (RunFailed, cfg.ConfigError) as exc:
        print(f"compare.py: {exc}", file=sys.stderr)
        return 1


def _run(args, shields, schedule, hindrance, workdir, out_dir, est) -> int:
    yade = ensure_yade(say)
    if yade is None:
        raise RunFailed("YADE is not installed (apt-get install yade) and cannot be installed here")
    config = settings.project_config(hindrance, schedule)
    spec = settings.yade_spec(config, schedule)
    scale = settings.q_scale(config)
    started = time.perf_counter()
    run_dirs = run_project(shields, schedule, hindrance, args.np, workdir)
    project_wall = time.perf_counter() - started
    bed = yade_deposit(yade, spec, workdir)
    outs = run_yade(yade, spec, bed, shields, args.np, workdir)
    yade_wall = time.perf_counter() - started - project_wall
    say("[peer] post-processing ...")
    project = [project_point(d, schedule, scale) for d in run_dirs]
    other = [yade_point(o, schedule, scale) for o in outs]
    cost = {"estimate": est, "project_wall_s": project_wall, "yade_wall_s": yade_wall,
            "total_wall_s": time.perf_counter() - started, "cores": args.np,
            "command": " ".join(["bench/peer/compare.py"] + (argv_tail(args)))}
    yade_bed = json.loads(bed.read_text())
    yade_bed["packings"] = bed_packings(workdir, yade_bed, spec)
    written = publish.write(out_dir, config, spec, shields, schedule, project, other, cost,
                            yade_bed)
    for line in publish.summary_lines(written["rows"]):
        say(line)
    say(f"[peer] wrote {out_dir} in {cost['total_wall_s'] / 60:.1f} min")
    return 0


def argv_tail(args) -> list[str]:
    tail = ["--smoke"] if args.smoke else []
    tail += [f"--np {args.np}"] + ([f"--hindrance {args.hindrance:g}"] if args.hindrance is not None else [])
    return tail


if __name__ == "__main__":
    sys.exit(main())
