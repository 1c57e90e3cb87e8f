"""Peer ablation: the project's `fluid rans` against YADE's HydroForceEngine in its own two-way
coupled 1-D mode (fluidResolution, Maurin et al. 2015, Phys. Fluids 27, 113302), both codes on
the same grains, one model difference at a time. The uniform 6 mm 3-D bed of
bench/configs/uniform_6mm_3d.toml at Shields 0.1, 0.15, 0.2, 0.4 and 0.8.

Two beds, each run by both codes: the project's (`mbs pack`), exported to YADE's bed file, and
YADE's own deposition, imported as a project pack directory (bench/peer/beds.py). YADE runs on
each as it is; the project runs on both as today and with every switch set as YADE has it, and
on its own bed with each switch alone (the variants of bench/peer/variants.py). Every run spins
the flow up and measures q = sum V v_x / (L W) of the mobile grains over a window; q* =
q / sqrt((s - 1) g d^3) with a Flyvbjerg-Petersen block standard error (mbs.post.steady) for
both codes. The settings both codes share, and where they cannot be shared, are in settings.py
and in the README this writes.

    .venv/bin/python bench/peer/compare.py --estimate       # the cost, nothing run
    .venv/bin/python bench/peer/compare.py                  # run it all, write results/peer
    .venv/bin/python bench/peer/compare.py --smoke          # the pipeline in a few minutes
    .venv/bin/python bench/peer/compare.py --variants today,limit_damping   # some variants

The runs go to --workdir (default runs/peer; runs/peer-smoke with --smoke) and are resumed: a
finished run of either code is kept, an unfinished project run resumes itself. --np runs (one
core each) go at a time, the longest first. YADE 2023.02a comes from Debian (`apt-get install
yade`; installed when missing and this process is root, as bench/yade_compare.py does). Every
variant's config is loaded before anything runs: a key the schema does not know yet stops the
comparison with the config's error. Exit codes: 0 done, 1 a run failed, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))

import numpy as np  # noqa: E402

from mbs.io.datafile import read_data_atoms  # noqa: E402
from mbs.io.records import read_pack, read_run  # noqa: E402
from mbs.io.rundir import PackDir, RunDir, Status, SweepDir  # noqa: E402
from mbs.post.steady import block_average, find_steady_window  # noqa: E402
from mbs.post.tables import read_csv  # noqa: E402
from mbs.workflow import config as cfg  # noqa: E402

import bed_rule  # noqa: E402
import beds  # noqa: E402
import publish  # noqa: E402
import settings  # noqa: E402
import variants as ablation  # noqa: E402
from settings import Schedule  # noqa: E402
from yade_compare import ensure_yade  # noqa: E402

SHIELDS = (0.1, 0.15, 0.2, 0.4, 0.8)
FULL = Schedule(spinup=1.0, window=3.0, sample=0.02)
WINDOWS_WHY = ("1 s of spin-up, within which the committed 1 s + 4 s runs of both codes level "
               "off, and a 3 s window, whose block errors are about 1.15 times the 4 s window's "
               "2-3 % once the bed moves, so that the 55 runs fit the 45 min budget on 2 cores "
               "(YADE's runs take 3/4 of it)")
SMOKE = Schedule(spinup=0.05, window=0.15, sample=0.005)
SMOKE_SHIELDS = (0.4,)
SMOKE_VARIANTS = ("today", "limit_damping")
BUDGET_MIN = 45.0
PROGRESS_EVERY_S = 30.0

# wall seconds on one core of the 2-core VM with the other core busy: per simulated second
# (project: rans, frontal, a sample every 0.02 s, 5.4-7.6 s in the committed 1 s + 4 s runs with
# their start included, 3.9 s in --smoke's first 0.2 s; YADE at its 0.7 dt: 50-71 s there, 28 s
# in --smoke: a moving bed costs it more) and fixed per run (start, packing check, the fluid's
# spin-up, mbs post), YADE's deposition (16-49 s for 0.76 s simulated) and the project's packing
COST = {"project": 7.5, "project_start": 6.0, "yade": 65.0, "yade_start": 12.0,
        "yade_deposit": 60.0, "project_pack": 10.0}
# a shorter step costs in proportion
STEP_COST = {"dt": 1.0 / settings.YADE_DT_FACTOR, "yade_all": 1.0 / settings.YADE_DT_FACTOR}


def say(text: str) -> None:
    print(text, flush=True)


class RunFailed(RuntimeError):
    """One of the comparison's runs did not finish."""


class BadInput(ValueError):
    """A command-line value or a work folder the comparison cannot use."""


# ---------------------------------------------------------------- the plan

@dataclass(frozen=True)
class Plan:
    """What one invocation runs: the variants and Shields numbers, the schedule, the folders."""
    variants: tuple
    shields: tuple
    schedule: Schedule
    workdir: Path
    hindrance: float

    def project_points(self) -> list[tuple[str, str, float]]:
        """(bed, variant, shields) of every project run."""
        return [(bed, v.name, t) for v in self.variants for bed in v.beds for t in self.shields]

    def yade_points(self) -> list[tuple[str, float]]:
        """(bed, shields) of every YADE run: each bed a project variant runs on."""
        used = [b for b in ablation.BEDS if any(b in v.beds for v in self.variants)]
        return [(bed, t) for bed in used for t in self.shields]

    def pack_dir(self, bed: str) -> Path:
        return self.workdir / "beds" / bed

    def bed_file(self, bed: str) -> Path:
        """The bed file YADE reads: its deposition's, or the project's bed exported."""
        return self.workdir / "yade" / "bed.json" if bed == ablation.YADE_BED else \
            self.workdir / "beds" / f"{bed}.json"

    def project_run(self, bed: str, variant: str, tau: float) -> Path:
        return self.workdir / "project" / bed / variant / SweepDir.run_name(tau)

    def yade_run(self, bed: str, tau: float) -> Path:
        return self.workdir / "yade" / f"on_{bed}" / SweepDir.run_name(tau)


def estimate(plan: Plan, ranks: int) -> dict:
    """Wall seconds on `ranks` cores, from COST: the beds, then every run on the first free core."""
    total = plan.schedule.total
    project = [COST["project_start"] + total * COST["project"] * STEP_COST.get(v, 1.0)
               for _, v, _ in plan.project_points()]
    yade = [COST["yade_start"] + total * COST["yade"] for _ in plan.yade_points()]
    beds_s = max(COST["yade_deposit"], COST["project_pack"]) if ranks > 1 else \
        COST["yade_deposit"] + COST["project_pack"]
    runs_s = _makespan(project + yade, ranks)
    return {"beds_s": beds_s, "runs_s": runs_s, "total_s": beds_s + runs_s,
            "project_core_s": sum(project), "yade_core_s": sum(yade),
            "project_runs": len(project), "yade_runs": len(yade),
            "simulated_s": total * (len(project) + len(yade))}


def _makespan(costs: list[float], slots: int) -> float:
    """The longest-first schedule's end on `slots` cores."""
    ends = [0.0] * slots
    for c in sorted(costs, reverse=True):
        ends[ends.index(min(ends))] += c
    return max(ends) if costs else 0.0


def print_estimate(est: dict, plan: Plan, ranks: int) -> None:
    s = plan.schedule
    say(f"[peer] estimate on {ranks} cores: {est['project_runs']} project runs and "
        f"{est['yade_runs']} YADE runs ({len(plan.variants)} variants, Shields "
        f"{', '.join(f'{t:g}' for t in plan.shields)}) of {s.total:g} s simulated each "
        f"({s.spinup:g} s spin-up + {s.window:g} s window): the beds {est['beds_s'] / 60:.1f} min, "
        f"the runs {est['runs_s'] / 60:.1f} min (project {est['project_core_s'] / 60:.1f}, YADE "
        f"{est['yade_core_s'] / 60:.1f} core-min); total {est['total_s'] / 60:.1f} min")


# ---------------------------------------------------------------- jobs on a pool of cores

@dataclass
class Job:
    """Commands run one after another on one core; `accept(step, returncode)` says whether a
    step finished (a run marked suspect exits 1 and is kept)."""
    name: str
    steps: list
    cwd: Path
    log: Path
    cost_s: float
    accept: object = None
    env: dict | None = None
    started: float = 0.0
    step: int = 0
    proc: subprocess.Popen | None = field(default=None, repr=False)

    def start_step(self) -> None:
        self.log.parent.mkdir(parents=True, exist_ok=True)
        with open(self.log, "a") as log:
            self.proc = subprocess.Popen(self.steps[self.step], cwd=self.cwd, env=self.env,
                                         stdout=log, stderr=subprocess.STDOUT)

    def finished_step(self) -> bool:
        code = self.proc.returncode
        return self.accept(self.step, code) if self.accept else code == 0


def run_pool(jobs: list[Job], slots: int, label: str, walls: dict | None = None) -> list[str]:
    """Run the jobs `slots` at a time, the longest (by cost_s) first, with a progress line;
    the failures, each as 'NAME: the log's last lines'. `walls` gets each job's wall seconds."""
    todo = sorted(jobs, key=lambda j: -j.cost_s)
    running: list[Job] = []
    failed, done_cost, total_cost = [], 0.0, sum(j.cost_s for j in jobs)
    started = last = time.perf_counter()
    done = 0
    while todo or running:
        while todo and len(running) < slots:
            job = todo.pop(0)
            job.started = time.perf_counter()
            job.start_step()
            running.append(job)
        time.sleep(1.0)
        for job in list(running):
            if job.proc.poll() is None:
                continue
            if not job.finished_step():
                failed.append(f"{job.name}: {_tail(job.log)}")
            elif job.step + 1 < len(job.steps):
                job.step += 1
                job.start_step()
                continue
            running.remove(job)
            done, done_cost = done + 1, done_cost + job.cost_s
            if walls is not None:
                walls[job.name] = {"wall_s": time.perf_counter() - job.started,
                                   "estimate_s": job.cost_s}
        now = time.perf_counter()
        if now - last >= PROGRESS_EVERY_S or not (todo or running):
            last = now
            elapsed = now - started
            # the estimate's remaining core-seconds at the pace measured so far
            pace = elapsed / (done_cost / slots) if done_cost > 0 else 1.0
            eta = pace * (total_cost - done_cost) / slots
            say(f"[{label}] {done}/{len(jobs)} done, {len(running)} running "
                f"({', '.join(j.name for j in running) or '-'}) | elapsed {elapsed / 60:.1f} min "
                f"| ETA {eta / 60:.1f} min")
    return failed


def _tail(path: Path, lines: int = 6) -> str:
    text = path.read_text(errors="replace").strip().splitlines() if path.exists() else []
    return " | ".join(text[-lines:]) or f"no output in {path}"


def _mbs() -> str:
    return str(Path(sys.executable).with_name("mbs"))


def _one_thread() -> dict:
    return {**os.environ, "OMP_NUM_THREADS": "1"}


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


# ---------------------------------------------------------------- the beds

def bed_jobs(plan: Plan, yade: str, spec: dict, base: list[str]) -> list[Job]:
    """The project's packing and YADE's deposition, unless already there."""
    jobs = []
    pack = plan.pack_dir(ablation.PROJECT_BED)
    if getattr(read_pack(pack), "status", None) != Status.FINISHED:
        command = [_mbs(), "pack", str(settings.CONFIG), "-o", str(pack)]
        for text in base:
            command += ["--set", text]
        jobs.append(Job("pack", [command], REPO, plan.workdir / "beds" / "pack.log",
                        COST["project_pack"]))
    bed = plan.bed_file(ablation.YADE_BED)
    if not bed.exists():
        run_dir = plan.workdir / "yade" / "deposit"
        spec_file = _write_spec(run_dir, {**spec, "mode": "deposit", "bed": str(bed.resolve())})
        jobs.append(Job("yade deposit", [_yade_command(yade, spec_file)], run_dir,
                        run_dir / "screen.txt", COST["yade_deposit"], env=_one_thread()))
    return jobs


def share_beds(plan: Plan, config: dict) -> None:
    """The project's bed as YADE's bed file; YADE's bed as a project pack directory."""
    project, exported = plan.pack_dir(ablation.PROJECT_BED), plan.bed_file(ablation.PROJECT_BED)
    if not exported.exists():
        beds.export_bed(project, exported, config)
        say(f"[peer] the project's bed exported for YADE: {exported}")
    imported = plan.pack_dir(ablation.YADE_BED)
    if not PackDir(imported).record.exists():
        beds.import_bed(plan.bed_file(ablation.YADE_BED), config, imported, str(settings.CONFIG))
        say(f"[peer] YADE's bed imported for the project: {imported}")


def same_grains(plan: Plan) -> dict:
    """Per bed, whether YADE's bed file and the project's bed.data hold the same grains
    (centres and diameters, mobile and frozen, to 1e-12 m)."""
    out = {}
    for bed in ablation.BEDS:
        grains = beds.read_bed(plan.bed_file(bed))
        atoms = read_data_atoms(PackDir(plan.pack_dir(bed)).bed)
        bottom = atoms["type"].max()
        same = True
        for kind, sel in (("mobile", atoms["type"] < bottom), ("frozen", atoms["type"] == bottom)):
            ours = np.column_stack([atoms["x"][sel], atoms["y"][sel], atoms["z"][sel]])
            theirs = grains[kind]
            period = np.array([grains["length"], grains["width"], np.inf])
            theirs = np.where(np.isfinite(period), np.mod(theirs, period), theirs)
            same &= (ours.shape == theirs.shape and np.allclose(ours, theirs, rtol=0, atol=1e-12)
                     and np.allclose(atoms["diameter"][sel], grains[f"{kind}_d"], rtol=1e-12))
        out[bed] = bool(same)
    return out


def bed_packings(plan: Plan, spec: dict) -> dict:
    """Both beds by the same measure (bed_rule.packing), mobile grains only."""
    g = spec["grain"]
    area, r = g["length"] * g["width"], 0.5 * g["d"]
    out = {}
    for bed in ablation.BEDS:
        atoms = read_data_atoms(PackDir(plan.pack_dir(bed)).bed)
        out[bed] = bed_rule.packing(atoms["z"][atoms["type"] == 1], r, area, spec["flow"])
    return out


# ---------------------------------------------------------------- the runs

def project_job(plan: Plan, base: list[str], variant, bed: str, tau: float, config: dict,
                retry_failed: bool = False) -> Job | None:
    run_dir = plan.project_run(bed, variant.name, tau)
    run = RunDir(run_dir)
    if run.file(RunDir.TRANSPORT_CSV).exists() and _finished(run_dir):
        return None
    command = [_mbs(), "run", str(settings.CONFIG), "--tau-star", f"{tau:g}", "--np", "1",
               "--bed", str(plan.pack_dir(bed)), "-o", str(run_dir)]
    command += ["--retry-failed"] if retry_failed else []
    for text in [*base, *variant.sets(config)]:
        command += ["--set", text]
    s = plan.schedule
    post = [_mbs(), "post", str(run_dir), "--window", f"{s.spinup!r}", f"{s.total!r}"]

    def accept(step: int, code: int) -> bool:
        # a run outside the model's validity (suspect) exits 1 and is kept, marked in the row;
        # mbs post writes transport.csv whether or not its summary is ok
        return _finished(run_dir) if step == 0 else run.file(RunDir.TRANSPORT_CSV).exists()

    cost = COST["project_start"] + s.total * COST["project"] * STEP_COST.get(variant.name, 1.0)
    return Job(f"{variant.name}@{bed} {tau:g}", [command, post], REPO,
               plan.workdir / "logs" / f"project_{bed}_{variant.name}_{tau:g}.log", cost,
               accept=accept)


def _finished(run_dir: Path) -> bool:
    record = read_run(run_dir)
    return record is not None and record.status == Status.FINISHED


def yade_job(plan: Plan, yade: str, spec: dict, bed: str, tau: float) -> Job | None:
    run_dir = plan.yade_run(bed, tau)
    point = {**spec, "mode": "transport", "bed": str(plan.bed_file(bed).resolve()),
             "out": str((run_dir / "yade.json").resolve())}
    point["flow"] = {**spec["flow"], "tau_star": tau}
    point["run"] = {**spec["run"], "progress": str((run_dir / "progress.json").resolve())}
    spec_file = _write_spec(run_dir, point)
    if (run_dir / "yade.json").exists():
        return None
    cost = COST["yade_start"] + plan.schedule.total * COST["yade"]
    return Job(f"yade@{bed} {tau:g}", [_yade_command(yade, spec_file)], run_dir,
               run_dir / "screen.txt", cost, env=_one_thread(),
               accept=lambda step, code: code == 0 and (run_dir / "yade.json").exists())


def window_estimate(time_s, q, schedule: Schedule, scale: float) -> dict:
    """q* over the comparison's window (spin-up to end) with its block standard error, and
    whether a linear trend says the window is not steady (mbs.post.steady, for both codes)."""
    window = find_steady_window(time_s, q, given=(schedule.spinup, schedule.total))
    est = block_average(list(q)[window.i_start:window.i_end])
    return {"q_star": est.mean / scale, "q_star_se": est.standard_error / scale,
            "n_samples": est.n_samples, "n_blocks": est.n_blocks, "steady": window.steady,
            "steady_reason": window.reason}


def project_point(run_dir: Path, schedule: Schedule, scale: float) -> dict:
    """q* of one project run from its own post-processing's transport.csv (mbs post)."""
    series = read_csv(RunDir(run_dir).file(RunDir.TRANSPORT_CSV))
    record = read_run(run_dir)
    point = window_estimate(series["time"], series["q_total"], schedule, scale)
    point.update(wall_s=record.wall_time, dt=record.dt, validity=record.validity,
                 validity_reasons=record.validity_reasons or [],
                 git_revision=record.git_revision, lammps_version=record.lammps_version,
                 plugin_version=record.plugin_version, run_dir=str(run_dir))
    return point


def yade_point(out: Path, schedule: Schedule, scale: float) -> dict:
    result = json.loads(out.read_text())
    series = result["series"]
    point = window_estimate(series["time"], series["q"], schedule, scale)
    point.update(wall_s=result["wall_s"], dt=result["dt"], yade_version=result["yade_version"],
                 sim_s_per_wall_s=result["sim_s_per_wall_s"], grid=result["grid"],
                 fluid_spinup=result["fluid_spinup"], z_max=max(series["z_max"]),
                 run_dir=str(out.parent))
    return point


# ---------------------------------------------------------------- the command

def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--estimate", action="store_true", help="print the cost and stop")
    parser.add_argument("--smoke", action="store_true",
                        help=f"{SMOKE.spinup:g} s spin-up + {SMOKE.window:g} s window at Shields "
                             f"{', '.join(map(str, SMOKE_SHIELDS))}, variants "
                             f"{', '.join(SMOKE_VARIANTS)}: the pipeline and its cost (results "
                             "in WORKDIR/results)")
    parser.add_argument("--variants", default=None,
                        help="comma-separated variants (default: all; known: "
                             f"{', '.join(v.name for v in ablation.all_variants())})")
    parser.add_argument("--np", type=int, default=2, help="cores (default 2)")
    parser.add_argument("--retry-failed", action="store_true",
                        help="run again a project run that failed (mbs run --retry-failed)")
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
    names = args.variants.split(",") if args.variants else list(SMOKE_VARIANTS) if args.smoke else None
    try:
        args.selected = ablation.select(names)
    except ValueError as exc:
        raise BadInput(f"--variants: {exc}") from None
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
    plan = Plan(args.selected, shields, schedule, workdir, hindrance)
    est = estimate(plan, args.np)
    print_estimate(est, plan, args.np)
    try:
        base = settings.overrides(hindrance, schedule)
        config = settings.project_config(hindrance, schedule)
        ablation.check(plan.variants, base, config)
    except cfg.ConfigError as exc:
        print(f"compare.py: {exc}", file=sys.stderr)
        return 2
    if args.estimate:
        return 0
    if est["total_s"] > 60 * BUDGET_MIN and not args.smoke:
        say(f"[peer] note: the estimate is over the {BUDGET_MIN:g} min budget")
    try:
        return _run(args, plan, base, config, out_dir, est)
    except (BadInput, beds.BedError) as exc:
        print(f"compare.py: {exc}", file=sys.stderr)
        return 2
    except (RunFailed, cfg.ConfigError) as exc:
        print(f"compare.py: {exc}", file=sys.stderr)
        return 1


def _run(args, plan: Plan, base: list[str], config: dict, out_dir: Path, est: dict) -> int:
    yade = ensure_yade(say)
    if yade is None:
        raise RunFailed("YADE is not installed (apt-get install yade) and cannot be installed here")
    spec = settings.yade_spec(config, plan.schedule)
    scale = settings.q_scale(config)
    started = time.perf_counter()
    walls: dict = {}
    failed = run_pool(bed_jobs(plan, yade, spec, base), args.np, "beds", walls)
    if failed:
        raise RunFailed("a bed failed: " + "; ".join(failed))
    share_beds(plan, config)
    beds_wall = time.perf_counter() - started
    jobs = [j for bed, t in plan.yade_points() if (j := yade_job(plan, yade, spec, bed, t))]
    jobs += [j for v in plan.variants for bed in v.beds for t in plan.shields
             if (j := project_job(plan, base, v, bed, t, config, args.retry_failed))]
    say(f"[peer] {len(jobs)} runs to go ({len(plan.project_points()) + len(plan.yade_points())} "
        "in all)")
    failed = run_pool(jobs, args.np, "runs", walls)
    if failed:
        raise RunFailed(f"{len(failed)} run(s) failed: " + "; ".join(failed))
    runs_wall = time.perf_counter() - started - beds_wall
    say("[peer] reading the runs ...")
    project = {(bed, v, t): project_point(plan.project_run(bed, v, t), plan.schedule, scale)
               for bed, v, t in plan.project_points()}
    other = {(bed, t): yade_point(plan.yade_run(bed, t) / "yade.json", plan.schedule, scale)
             for bed, t in plan.yade_points()}
    cost = {"estimate": est, "windows": WINDOWS_WHY if plan.schedule == FULL else "--smoke",
            "beds_wall_s": beds_wall, "runs_wall_s": runs_wall,
            "total_wall_s": time.perf_counter() - started, "cores": args.np, "jobs": walls,
            "command": " ".join(["bench/peer/compare.py"] + argv_tail(args))}
    yade_bed = json.loads(plan.bed_file(ablation.YADE_BED).read_text())
    shared = {"same_grains": same_grains(plan), "packings": bed_packings(plan, spec),
              "yade_deposit": {k: yade_bed.get(k) for k in
                               ("settle_time", "settle_wall_s", "ke_ratio_max")}}
    written = publish.write(out_dir, config, spec, plan, project, other, cost, shared)
    for line in publish.summary_lines(written["rows"]):
        say(line)
    say(f"[peer] wrote {out_dir} in {cost['total_wall_s'] / 60:.1f} min")
    return 0


def argv_tail(args) -> list[str]:
    tail = ["--smoke"] if args.smoke else []
    tail += ["--retry-failed"] if args.retry_failed else []
    if args.variants:
        tail.append(f"--variants {args.variants}")
    tail += [f"--np {args.np}"] + ([f"--hindrance {args.hindrance:g}"] if args.hindrance is not None else [])
    return tail


if __name__ == "__main__":
    sys.exit(main())
