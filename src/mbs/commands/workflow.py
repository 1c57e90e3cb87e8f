"""Subcommands pack, run, sweep, status, keys and demo of the `mbs` command (registered by
mbs/cli.py). The post-processing's report and movie (matplotlib) are imported when the demo runs,
not when `mbs` starts."""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from pathlib import Path

from mbs import engines, installation
from mbs.engines import ENGINES
from mbs.errors import reported
from mbs.io.files import write_atomic
from mbs.io.records import Settings
from mbs.io.rundir import LOG_FILES, PackDir, RunDir, State, SweepDir, check_folder
from mbs.post.movie import make_movie
from mbs.workflow import arguments, config, render, slurm, sorting
from mbs.workflow.bed.box import resolve
from mbs.workflow.config import ConfigError, keys_markdown
from mbs.workflow.render import INPUTS_DIR
from mbs.workflow.runner import check_dump_volume
from mbs.workflow.slurm import run_states
from mbs.workflow.sweep import (check_open_files, check_preparation, check_sweep,
                                directory_lock, ensure_pack, preparation, prepare_sweep,
                                single_run, sweep)

DEFAULT_RUNS_DIR = Path("runs")


def _quick_config() -> Path:
    return INPUTS_DIR / "quick.toml"


def _load(args, overrides: tuple[str, ...] = (), unused: tuple[str, ...] = ()):
    """The command's config with its --set overrides (then `overrides`), checked; `unused`: the
    config sections the command does not use (their required keys may be missing)."""
    sets = (*(args.set or ()), *overrides)
    cfg = config.load(args.config, sets, unused)
    # strings that would reach a deck are refused before anything is written
    try:
        render.deck_text(str(args.config), "config path")
        render.check_deck_strings(cfg, "")
    except render.DeckTextError as exc:
        raise ConfigError(repr(str(args.config)), exc.where, exc.reason) from None
    # an unstable dt and quantities derived from several keys (steps, bins, memory) are
    # refused before anything runs
    resolve(cfg, config.source_text(args.config, sets))
    return cfg


def _engine(args) -> str:
    """The --engine of a command; a LIGGGHTS that is not built stops it before any work."""
    if args.engine == "liggghts" and installation.liggghts_path() is None:
        raise FileNotFoundError("--engine liggghts: LIGGGHTS is not built; run `make liggghts`")
    return args.engine


@reported
def cmd_pack(args) -> int:
    cfg = _load(args, unused=PACK_UNUSED)
    out = Path(args.output or DEFAULT_RUNS_DIR / Settings(cfg).bed.name / SweepDir.pack_name())
    seeds = arguments.seeds(args.seeds) if args.seeds is not None else []
    # each seed's config passes the config's checks (packing.seed's range) before any bed packs
    beds = [(_load(args, (f"packing.seed={s}",), PACK_UNUSED), out / f"seed_{s}")
            for s in seeds] or [(cfg, out)]
    shares = {}
    # a folder of another kind (a run, a sweep, a study) is refused before anything is made
    check_folder(out, "" if seeds else PackDir.RECORD, "-o" if args.output else "")
    for _, bed_dir in beds:
        check_folder(bed_dir, PackDir.RECORD)
    with contextlib.ExitStack() as held:
        if seeds:           # OUTPUT itself gets seed_N/ and seeds.md: no other command in it
            held.enter_context(directory_lock(out))
        for bed_cfg, bed_dir in beds:
            with directory_lock(bed_dir, record=PackDir.RECORD):
                record = ensure_pack(bed_cfg, bed_dir, str(args.config),
                                     engine_name=_engine(args))
            seed = Settings(bed_cfg).packing.seed
            shares[seed] = record.get("surface_shares")
            # a run checks its bed before it starts; a bed packed on its own is checked here,
            # since a packing worker's warning goes to its log (an engine subprocess packs in
            # this process)
            if engines.get(_engine(args)).in_process:
                sorting.check_sorting(bed_cfg, shares[seed], str(bed_dir))
        if args.seeds:
            table = sorting.seeds_table(shares)
            write_atomic(out / SEEDS_TABLE, table + "\n")
            print(table)
            print(f"[mbs] {len(seeds)} beds in {out}/seed_*; this table: {out / SEEDS_TABLE}")
    return 0


SEEDS_TABLE = "seeds.md"
PACK_UNUSED = ("run",)          # packing needs no run.* keys


@reported
def cmd_run(args) -> int:
    args.tau_star = arguments.tau_star(args.tau_star)
    args.np = arguments.ranks(args.np)
    arguments.check_ranks(args.np, args.np)
    cfg = _load(args)
    out = Path(args.output or DEFAULT_RUNS_DIR / Settings(cfg).bed.name
               / SweepDir.run_name(args.tau_star))
    check_folder(out, RunDir.RECORD, "-o" if args.output else "")
    _say_dump_volume(cfg, out, 1)
    code = single_run(cfg, out, args.tau_star, str(args.config), ranks=args.np,
                      bed_dir=args.bed, retry_failed=args.retry_failed, engine_name=_engine(args))
    print(f"[mbs] run directory: {out}")
    return code


@reported
def cmd_sweep(args) -> int:
    taus = arguments.tau_stars(args.tau_star)
    # with --slurm --np is not used (each task runs on --ranks-per-run ranks), so not capped
    args.np = arguments.ranks(args.np, local=not args.slurm)
    args.ranks_per_run = arguments.ranks(args.ranks_per_run, "--ranks-per-run",
                                         local=not args.slurm)
    arguments.check_ranks(args.np, args.ranks_per_run, local=not args.slurm)
    replicates = arguments.replicates(args.replicates)
    cfg = _load(args, () if replicates is None else (f"run.replicates={replicates}",))
    settings = Settings(cfg)
    out = Path(args.output or DEFAULT_RUNS_DIR / f"{settings.bed.name}-sweep")
    check_folder(out, SweepDir.RECORD, "-o" if args.output else "")
    if args.slurm:
        return _sweep_on_slurm(args, cfg, taus, out)
    if args.submit or args.partition is not None or args.time is not None or \
            args.nodes is not None:
        raise ValueError("--submit, --partition, --time and --nodes go with --slurm")
    # the estimate of a --slurm sweep's preparation, and its cap, here too (sweep checks them
    # again): before the dumps' estimate, which would only say the same later
    check_preparation(preparation(cfg, out, taus, args.bed))
    check_open_files(cfg, taus)
    _say_dump_volume(cfg, out, len(taus) * settings.run.replicates)
    code = sweep(cfg, out, taus, str(args.config), ranks=args.np, ranks_per_run=args.ranks_per_run,
                 retry_failed=args.retry_failed, engine_name=_engine(args), bed_dir=args.bed)
    print(f"[mbs] sweep directory: {out}")
    return code


def _say_dump_volume(cfg: dict, out: Path, n_runs: int) -> None:
    """Refuse runs whose dumps would fill the disk; say it when they are large."""
    warning = check_dump_volume(resolve(cfg, "<config>"), out, n_runs)
    if warning:
        print(f"[mbs] warning: {warning}", file=sys.stderr)


def _sweep_on_slurm(args, cfg, taus, out: Path) -> int:
    """--slurm: prepare the sweep here, write the job-array scripts, submit with --submit."""
    # every value and path of the scripts is checked before anything is packed or written
    options = slurm.SlurmOptions(partition=args.partition, time=args.time,
                                 ranks_per_run=args.ranks_per_run, nodes=args.nodes,
                                 job_name=f"mbs-{Settings(cfg).bed.name}")
    slurm.check_paths(out)
    check_sweep(cfg, out, taus, _engine(args), args.bed)   # before the lock makes -o
    cost = preparation(cfg, out, taus, args.bed)
    print(f"[mbs] {cost.line()}", flush=True)
    check_preparation(cost, "--slurm")
    n_runs = len(taus) * Settings(cfg).run.replicates
    _say_dump_volume(cfg, out, n_runs)
    if args.submit:             # a refusal of sbatch's comes before any bed is packed
        slurm.check_submission(options, n_runs)
    with directory_lock(out):
        run_dirs, _ = prepare_sweep(cfg, out, taus, str(args.config), args.retry_failed,
                                    engine_name=_engine(args), bed_dir=args.bed)
    paths = slurm.write_scripts(out, run_dirs, options)
    print(f"[mbs] {len(run_dirs)} runs prepared; job array {paths['array']}, "
          f"report job {paths['report']}")
    if not args.submit:
        print(f"[mbs] submit with: sbatch {paths['array']}   then   "
              f"sbatch --dependency=afterany:<array job id> {paths['report']}   "
              "(or run again with --submit)")
        return 0
    jobs = slurm.submit(paths)
    print(f"[mbs] submitted: job array {jobs['array']} ({len(run_dirs)} tasks), "
          f"report job {jobs['report']}")
    return 0


def cmd_status(args) -> int:
    if not Path(args.sweep_dir).is_dir():
        raise FileNotFoundError(f"{args.sweep_dir} is not a directory")
    rows = run_states(Path(args.sweep_dir))
    counts = {s: sum(r["state"] == s for r in rows) for s in State.ALL}
    for r in rows:
        share = f"{100 * r['steps'] / r['total_steps']:.0f} %" if r["total_steps"] else ""
        detail = f"  {r['error']}" if r["state"] != State.RUNNING and r["error"] else ""
        print(f"{r['run']:<24} {r['state']:<8} {share:>6}{detail}")
    print(", ".join(f"{n} {s}" for s, n in counts.items() if n or s in State.ALWAYS_SHOWN))
    return 1 if any(counts[s] for s in State.BAD) else 0


# The demo: a five-point shear sweep of the quick bed (170 grains), run as an MPI ensemble on
# up to two ranks, then the report with its figures; ~30 s on two cores.
DEMO_TAU_STARS = (0.05, 0.1, 0.2, 0.3, 0.5)
DEMO_OVERRIDES = ("run.spinup_time=0.3", "run.run_time=3.0")
DEMO_MOVIE_TAU_STAR = 0.3       # the run the demo animates, in a few seconds
DEMO_MOVIE_FRAMES = 40


@reported
def cmd_demo(args) -> int:
    cfg = config.load(_quick_config(), DEMO_OVERRIDES)
    out = Path(args.output)
    check_folder(out, SweepDir.RECORD, "-o")
    ranks = max(1, min(2, os.cpu_count() or 1, len(DEMO_TAU_STARS)))
    taus = ", ".join(f"{t:g}" for t in DEMO_TAU_STARS)
    print(f"[mbs] demo: pack the quick bed (170 grains, 3 classes) and run it at tau* = {taus} "
          f"({' '.join(DEMO_OVERRIDES)}) on {ranks} rank(s) in {out}")
    code = sweep(cfg, out, list(DEMO_TAU_STARS), str(_quick_config()), ranks=ranks)
    if code == 0:
        from mbs.post.report import make_report
        code = make_report(out)
    sweep_dir = SweepDir(out)
    movie = out / RunDir.MOVIE
    if code == 0:
        make_movie(sweep_dir.run(DEMO_MOVIE_TAU_STAR).path, movie, max_frames=DEMO_MOVIE_FRAMES)
    files = ", ".join((RunDir.DECK, LOG_FILES["lammps"], RunDir.DUMP, RunDir.RECORD,
                       RunDir.SUMMARY))
    print(f"[mbs] demo output: {out.resolve()}\n"
          f"        packed bed picture   {sweep_dir.pack().picture}\n"
          f"        each run             {out}/tau_*/ ({files})\n"
          f"        report and figures   {sweep_dir.report_md}, {sweep_dir.report}/fig*.png\n"
          f"        movie                {movie} (tau* = {DEMO_MOVIE_TAU_STAR:g})")
    return code


def cmd_keys(args) -> int:
    print(keys_markdown(), end="")
    return 0


def _config_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", type=Path, help="bed config (TOML), e.g. inputs/quick.toml")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE",
                   help="override a config value (TOML syntax), e.g. --set contacts.mode=paper")
    p.add_argument("--engine", choices=ENGINES, default="lammps",
                   help="lammps (default, the wheel) or liggghts (`make liggghts`; docs/liggghts.md)")


def register(subparsers) -> None:
    p = subparsers.add_parser("pack", help="pack a bed: random placement + settling in still water")
    _config_arguments(p)
    p.add_argument("-o", "--output", type=Path, help="pack directory (default runs/NAME/pack)")
    p.add_argument("--seeds", metavar="LIST",
                   help="pack one bed per packing seed (e.g. 1-5) into OUTPUT/seed_N and print "
                        "each class's surface shares per seed (OUTPUT/seeds.md)")
    p.set_defaults(func=cmd_pack)

    p = subparsers.add_parser("run", help="one transport run at a Shields number (packs first if needed)")
    _config_arguments(p)
    p.add_argument("--tau-star", required=True, help="tau* on the mean diameter d_m")
    p.add_argument("--np", default="1", help="MPI ranks (domain decomposition)")
    p.add_argument("--bed", type=Path, help=f"reuse this packed bed directory (holds {PackDir.BED})")
    p.add_argument("--retry-failed", action="store_true", help="rerun a failed run")
    p.add_argument("-o", "--output", type=Path, help="run directory (default runs/NAME/tau_X)")
    p.set_defaults(func=cmd_run)

    p = subparsers.add_parser("sweep", help="an ensemble of runs over tau* (MPI), resumable")
    _config_arguments(p)
    p.add_argument("--tau-star", required=True,
                   help="'0.03,0.05,0.1' or 'a:b:n' (n values log-spaced from a to b)")
    p.add_argument("--np", default="1", help="MPI ranks in all (1: runs one after another)")
    p.add_argument("--ranks-per-run", default="1",
                   help="ranks per LAMMPS instance (1 is best for beds of a few thousand grains)")
    p.add_argument("--retry-failed", action="store_true", help="rerun failed runs")
    p.add_argument("--replicates",
                   help="independent beds and turbulence seeds per tau* (run.replicates; "
                        "directories tau_X_r1.. and pack_r1.. when > 1)")
    p.add_argument("--bed", type=Path,
                   help=f"run from this packed bed directory (holds {PackDir.BED}) instead "
                        "of packing")
    p.add_argument("-o", "--output", type=Path, help="sweep directory (default runs/NAME-sweep)")
    g = p.add_argument_group("on a Slurm cluster (one array task per run, then `mbs report`)")
    g.add_argument("--slurm", action="store_true",
                   help="prepare the runs and write SWEEP/slurm/{array,report}.sbatch")
    g.add_argument("--submit", action="store_true", help="with --slurm: submit them (sbatch)")
    g.add_argument("--partition", help="Slurm partition")
    g.add_argument("--time", help="time limit of each array task, e.g. 02:00:00")
    g.add_argument("--nodes", help="nodes per array task: N or MIN-MAX")
    p.set_defaults(func=cmd_sweep)

    p = subparsers.add_parser("status", help="runs of a sweep done / running / failed / pending",
                              description="Read the run directories under SWEEP_DIR "
                                          f"({RunDir.RECORD}, the log) without taking their "
                                          "locks.")
    p.add_argument("sweep_dir", metavar="SWEEP_DIR")
    p.set_defaults(func=reported(cmd_status))

    p = subparsers.add_parser("keys", help="print every config key with its type, default and meaning")
    p.set_defaults(func=cmd_keys)

    p = subparsers.add_parser("demo", help="pack the quick bed and run it briefly (< 1 min)")
    p.add_argument("-o", "--output", type=Path, default=DEFAULT_RUNS_DIR / "demo")
    p.set_defaults(func=cmd_demo)
