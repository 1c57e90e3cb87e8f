"""`make bench`: the benchmark suite, measured in one run on this machine, printed as
one table and written as JSON (bench/results/latest.json). Machines are noisy: compare the
ratios, which are measured in the same run.

    .venv/bin/python bench/run.py [--quick | --smoke] [--out FILE] [--workdir DIR] [--no-profile | --profile]

Figures: single-core throughput in grain-steps/s as a ratio to LAMMPS's in.chute (chute, the
870-grain Table-1 bed at tau* = 0.3 with and without fix mbs_flow, a 50 460-grain 2-D bed and a
32 000-grain 3-D bed with and without the fix; LIGGGHTS rows when `make liggghts` built it;
YADE side by side on the uniform 6 mm 3-D beds, bench/yade_compare.py, YADE installed by apt);
strong scaling of the large beds on 1 and 2 MPI ranks and on 1 rank x 2 OpenMP threads; the
fix's share of the step and a `fluid rans` step over a `fluid loglaw` step on the Table-1 bed;
the crest grains' drag velocity per drag rule and flow mode on the frozen clear-water beds
(bench/drag_velocity.py); peak resident memory per grain; a 4-run sweep of inputs/quick.toml on
2 ranks against 1; post-processing frames/s; random placement per grain and, in a full run, a
10^6-grain 3-D bed placed, written and started in LAMMPS (bench/placement.py). Each target is reported met or missed; a full run
also profiles the beds with `perf` (if installed; --no-profile skips it, --profile adds it to
--quick). --quick runs the same machinery at tiny sizes (under a minute once the beds are
cached). Figures and method: bench/PERFORMANCE.md.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(HERE))

from mbs import installation  # noqa: E402
from mbs.workflow import config as cfg  # noqa: E402

import bed_throughput  # noqa: E402
import drag_velocity  # noqa: E402
import ensemble  # noqa: E402
import large_beds  # noqa: E402
import liggghts_bench  # noqa: E402
import placement  # noqa: E402
import post_read  # noqa: E402
import profile as perf_profile  # noqa: E402
import scaling as cluster_scaling  # noqa: E402
import yade_compare  # noqa: E402
from chute import run_chute  # noqa: E402

# fix mbs_flow's share of the step, per flow mode: the imposed log law, and the 1-D fluid solved
# every coupling_every steps
FIX_SHARE_TARGET = {"loglaw": 0.08, "rans": 0.15}
RANS_STEP_TARGET = 1.2         # a `fluid rans` step at most 1.2 x a `fluid loglaw` step (Table-1 bed)
YADE_TARGET = {1265: 5.0, 5060: 10.0}    # simulated time per wall second over YADE's, per bed
BED_VS_CHUTE_TARGET = 0.5      # the 870-grain bed at least half of chute's grain-steps/s
EFFICIENCY_TARGET = 0.85       # 2-rank parallel efficiency of the large beds
ENSEMBLE_TARGET = 1.8          # 4-run sweep on 2 ranks at least 1.8x faster than on 1

TABLE1 = REPO / "inputs" / "paper_table1.toml"
GRADED_3D = HERE / "configs" / "graded_3d.toml"
QUICK = REPO / "inputs" / "quick.toml"

# sizes of a full and a --quick run
FULL = {"chute_steps": 1000, "spinup": 0.1, "window": 0.04, "held_steps": 10000, "repeats": 3,
        "tiles_2d": (58, 1), "steps_2d": 2000, "tiles_3d": (4, 4), "steps_3d": 1000,
        "scaling_repeats": 2, "sweep_repeats": 2, "frames": 300,
        # the shipped quick runs (0.2 s of flow), 1 s, and the demo's 3 s
        "sweep_sets": [[], ["run.run_time=1.0"], ["run.run_time=3.0"]],
        "yade_tiles": (1, 2), "yade_repeats": 3, "yade_steps": yade_compare.STEPS,
        "placement": (5000, 20000, 80000), "million": True}
QUICK_SIZES = {"chute_steps": 100, "spinup": 0.02, "window": 0.004, "held_steps": 500,
               "repeats": 1, "tiles_2d": (4, 1), "steps_2d": 200, "tiles_3d": (1, 1),
               "steps_3d": 100, "scaling_repeats": 1,
               "sweep_sets": [["run.spinup_time=0.01", "run.run_time=0.02"]], "sweep_repeats": 1,
               "frames": 20, "yade_tiles": (1,), "yade_repeats": 1,
               "yade_steps": {"project": {1: 500}, "yade": {1: 50}}, "placement": (2000,)}
# --smoke (bench/smoke.py, make bench-smoke): every part on its smallest bed for a few steps
SMOKE_SIZES = dict(QUICK_SIZES, chute_steps=20, spinup=0.004, window=0.002, held_steps=50,
                   tiles_2d=(2, 1), steps_2d=20, steps_3d=20, frames=4,
                   sweep_sets=[["run.spinup_time=0.004", "run.run_time=0.004", "run.dump_time=0.002"]],
                   yade_steps={"project": {1: 50}, "yade": {1: 10}}, placement=(500,))


def machine() -> dict:
    return {"host": platform.node(), "cpu": _cpu_model(), "cores": os.cpu_count(),
            "memory_gib": _memory_gib(), "python": platform.python_version(),
            "lammps": installation.lammps_version(), "load_average": list(os.getloadavg())}


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def _memory_gib() -> float | None:
    try:
        kib = int(Path("/proc/meminfo").read_text().split("MemTotal:")[1].split()[0])
        return round(kib / 2 ** 20, 1)
    except (OSError, IndexError, ValueError):
        return None


def row(name: str, timing, chute_rate: float, parallel: str = "1", group: str = "throughput") -> dict:
    rate = timing.atom_steps_per_second
    return {"group": group, "case": name, "grains": timing.atoms, "parallel": parallel,
            "ranks": timing.procs, "steps": timing.steps,
            "loop_time_s": round(timing.loop_time, 4), "grain_steps_per_s": round(rate),
            "ratio_to_chute": round(rate / chute_rate, 3), "efficiency": None,
            "max_rss_mib": round(timing.max_rss_kb / 1024, 1), "neighbor_builds": timing.neighbor_builds,
            "cpu_use_percent": timing.cpu_use,
            "sections_percent": timing.sections}


def best(timings):
    """The fastest of repeated runs (the machine is shared: slow runs are other people's load)."""
    return min(timings, key=lambda t: t.loop_time)


def verdict(value: float, target: float, higher_is_better: bool = True) -> str:
    met = value >= target if higher_is_better else value <= target
    if met:
        return "met"
    return f"MISSED by {abs(value - target) / target * 100:.0f} %"


def scaling(bed, workdir: Path, steps: int, repeats: int, chute_rate: float, label: str,
            horizontal: bool = False) -> list[dict]:
    """1 rank, 2 MPI ranks (and with `horizontal`, 2 ranks splitting the bed's area, "2 horiz."),
    1 rank x 2 OpenMP threads (OMP_WAIT_POLICY default and passive), alternated `repeats` times,
    fastest kept; rows carry their Timing under "timing"."""
    runs = {"1": [], "2": [], "2 horiz.": [], "1x2 omp": [], "omp pas.": []}
    if not horizontal:
        del runs["2 horiz."]
    for _ in range(repeats):
        runs["1"].append(large_beds.run_large(bed, workdir / "np1", steps))
        runs["2"].append(large_beds.run_large(bed, workdir / "np2", steps, np=2))
        if horizontal:
            runs["2 horiz."].append(large_beds.run_large(bed, workdir / "np2_horizontal", steps, np=2,
                                                         horizontal_split=True))
        # a quarter of the steps: spinning OpenMP threads on a busy machine can be 10-100x slower
        omp_steps = max(50, steps // 4)
        runs["1x2 omp"].append(large_beds.run_large(bed, workdir / "omp2", omp_steps, omp=True))
        runs["omp pas."].append(large_beds.run_large(bed, workdir / "omp2_passive", omp_steps,
                                                     omp="passive"))
    serial = best(runs["1"])
    rows = []
    for parallel, timings in runs.items():
        r = row(label, best(timings), chute_rate, parallel, group="scaling")
        r["timing"] = best(timings)
        if parallel != "1":
            r["efficiency"] = round(best(timings).atom_steps_per_second
                                    / (2 * serial.atom_steps_per_second), 3)
        rows.append(r)
    return rows


def print_table(rows: list[dict], extra: list[tuple[str, str]]) -> None:
    header = (f"{'case':<50} {'grains':>7} {'par.':>8} {'steps':>6} {'loop s':>7} "
              f"{'Mgrain-st/s':>11} {'x chute':>7} {'eff.':>6} {'CPU %':>6} {'RSS MiB':>8}")
    print(header)
    print("-" * len(header))
    group = None
    for r in rows:
        if r["group"] != group and group is not None:
            print()
        group = r["group"]
        if r.get("note"):
            print(f"{r['case']:<50} {r['note']}")
            continue
        eff = f"{r['efficiency']:.2f}" if r["efficiency"] is not None else ""
        cpu = f"{r['cpu_use_percent']:.0f}" if r["cpu_use_percent"] else ""     # LIGGGHTS: none
        print(f"{r['case']:<50} {r['grains']:>7} {r['parallel']:>8} {r['steps']:>6} "
              f"{r['loop_time_s']:>7.2f} {r['grain_steps_per_s'] / 1e6:>11.3f} "
              f"{r['ratio_to_chute']:>7.3f} {eff:>6} {cpu:>6} {r['max_rss_mib']:>8.1f}")
    print("-" * len(header))
    width = max(len(name) for name, _ in extra)
    for name, value in extra:
        print(f"{name:<{width}}  {value}")


def liggghts_rows(results: dict, chute_rate: float) -> list[dict]:
    """LIGGGHTS rows: figures, or why there are none ('not built', 'failed: ...')."""
    rows = []
    for name, result in results.items():
        if isinstance(result, str):
            rows.append({"group": "liggghts", "case": name, "note": result, "efficiency": None})
        else:
            rows.append(row(name, result, chute_rate, group="liggghts"))
    return rows


def fix_share_modify(with_fix, without) -> float:
    """Modify time per step with fix mbs_flow minus with fix gravity, over the with-fix step."""
    per_step = (bed_throughput.modify_time(with_fix) / with_fix.steps
                - bed_throughput.modify_time(without) / without.steps)
    return per_step / (with_fix.loop_time / with_fix.steps)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="tiny sizes: checks the machinery only")
    parser.add_argument("--smoke", action="store_true",
                        help="the smallest sizes, a few steps each (bench/smoke.py): runs every part")
    parser.add_argument("--out", type=Path, default=None,
                        help="JSON file (default bench/results/latest.json, quick.json with --quick)")
    parser.add_argument("--workdir", type=Path, default=None, help="keep run folders here")
    parser.add_argument("--no-profile", action="store_true", help="no perf profiles")
    parser.add_argument("--profile", action="store_true", help="perf profiles with --quick too")
    args = parser.parse_args(argv)
    sizes = SMOKE_SIZES if args.smoke else QUICK_SIZES if args.quick else FULL
    reduced = args.quick or args.smoke
    out = args.out or HERE / "results" / ("smoke.json" if args.smoke else "quick.json" if args.quick
                                          else "latest.json")
    profiling = (args.profile or not reduced) and not args.no_profile and perf_profile.have_perf()

    start = time.perf_counter()
    load_before = os.getloadavg()
    workdir = args.workdir or Path(tempfile.mkdtemp(prefix="mbs-bench-"))

    def say(text: str) -> None:
        print(f"[bench {time.perf_counter() - start:6.1f} s] {text}", flush=True)

    say(f"chute ({sizes['chute_steps']} steps, 1 and 2 ranks) ...")
    chute = run_chute(workdir / "chute", steps=sizes["chute_steps"])
    chute2 = run_chute(workdir / "chute_np2", steps=sizes["chute_steps"], np=2)
    rate = chute.atom_steps_per_second

    say("Table-1 bed at tau* = 0.3: pack (cached), spin-up, with/without fix mbs_flow, held and moving bed, "
        "fluid loglaw and rans ...")
    bed = bed_throughput.run_bed(TABLE1, workdir / "table1", spinup_time=sizes["spinup"],
                                 window_time=sizes["window"], held_steps=sizes["held_steps"],
                                 repeats=sizes["repeats"])
    # (row name, flow mode, share)
    shares = []
    for fluid in bed_throughput.FLUIDS:
        shares.append((f"Table-1 bed, held (force evaluations only), fluid {fluid}", fluid,
                       bed_throughput.fix_share(bed, "held", fluid)))
        shares.append((f"Table-1 bed, moving, fluid {fluid}", fluid,
                       bed_throughput.fix_share(bed, "moving", fluid)))
    shares.append(("Table-1 bed, moving, fluid loglaw, fix option surface highest", "loglaw",
                   bed_throughput.fix_share(bed, "moving", "loglaw_highest")))
    rans_step = bed_throughput.rans_over_loglaw(bed)
    table1_fluid = cfg.load(TABLE1)["flow"]["fluid"]

    say("drag velocity of the crest grains per rule and mode, frozen clear-water beds (bench/drag_velocity.py) ...")
    top_row = drag_velocity.measure(workdir / "drag_velocity", say=lambda text: None)

    tiles_2d = sizes["tiles_2d"]
    say(f"2-D bed: the moving Table-1 bed replicated {tiles_2d[0]} x, {sizes['steps_2d']} steps "
        "on 1 rank, 2 ranks, 2 threads ...")
    bed_2d = large_beds.build(cfg.load(TABLE1), tiles_2d, workdir / "large_2d", config_file=str(TABLE1),
                              name=f"paper_table1_x{tiles_2d[0]}",
                              tile_moving=bed_throughput.moving_restart(workdir / "table1"), say=say)
    fluid_2d = cfg.load(TABLE1)["flow"]["fluid"]
    label_2d = f"2-D bed (Table-1 x {tiles_2d[0]}), fluid {fluid_2d}"
    rows_2d = scaling(bed_2d, workdir / "large_2d", sizes["steps_2d"], sizes["scaling_repeats"], rate,
                      f"{label_2d}, tau* 0.3, fix mbs_flow")
    gravity_2d = min((large_beds.run_large(bed_2d, workdir / "large_2d" / "gravity", sizes["steps_2d"],
                                           with_fix=False) for _ in range(sizes["scaling_repeats"])),
                    key=bed_throughput.modify_time)

    tiles_3d = sizes["tiles_3d"]
    say(f"3-D graded bed: tile packed (cached) and spun up, replicated {tiles_3d[0]} x {tiles_3d[1]}, "
        f"{sizes['steps_3d']} steps ...")
    full_3d = cfg.load(GRADED_3D)
    tile_3d = large_beds.tile_of(full_3d, FULL["tiles_3d"])
    bed_3d = large_beds.build(tile_3d, tiles_3d, workdir / "large_3d", config_file=str(GRADED_3D),
                              name=full_3d["bed"]["name"] if tiles_3d == FULL["tiles_3d"] else None,
                              say=say)
    fluid_3d = full_3d["flow"]["fluid"]
    label_3d = f"3-D graded bed (1/2/3 mm), fluid {fluid_3d}"
    rows_3d = scaling(bed_3d, workdir / "large_3d", sizes["steps_3d"], sizes["scaling_repeats"], rate,
                      f"{label_3d}, tau* 0.3, fix mbs_flow", horizontal=True)
    gravity_3d = min((large_beds.run_large(bed_3d, workdir / "large_3d" / "gravity", sizes["steps_3d"],
                                           with_fix=False) for _ in range(sizes["scaling_repeats"])),
                    key=bed_throughput.modify_time)
    serial_2d, serial_3d = rows_2d[0]["timing"], rows_3d[0]["timing"]
    shares.append((f"{label_2d}, moving", fluid_2d, fix_share_modify(serial_2d, gravity_2d)))
    shares.append((f"{label_3d}, moving", fluid_3d, fix_share_modify(serial_3d, gravity_3d)))

    say("ensemble: 4-run sweeps of inputs/quick.toml on 1 and 2 ranks ...")
    sweeps = []
    for k, sets in enumerate(sizes["sweep_sets"]):
        try:
            sweeps.append(ensemble.compare(QUICK, workdir / f"sweep{k}", sets, repeats=sizes["sweep_repeats"]))
        except RuntimeError as exc:       # a broken sweep must not lose the rest of the table
            say(f"ensemble sweep failed: {exc}")
            sweeps.append({"set": sets, "error": str(exc).splitlines()[0]})

    say("scaling: 3-D bed, strong and weak over 1-2 ranks, interleaved (bench/scaling.py) ...")
    scale = cluster_scaling.measure(workdir / "scaling", sizes["steps_3d"],
                                    sizes["scaling_repeats"] + 1, say=say)

    say(f"post-processing: {sizes['frames']} frames of the 870-grain dump ...")
    post = post_read.measure(sizes["frames"])

    say(f"random placement of {', '.join(map(str, sizes['placement']))} grains (3-D) ...")
    placed = placement.placement_rows(sizes["placement"])
    million = None
    if sizes.get("million"):      # about 2 min and 1 GB: the full run only
        say("a 10^6-grain 3-D bed: placed, written and started in LAMMPS ...")
        million = placement.large_bed(placement.MILLION_3D, workdir / "million")

    say("LIGGGHTS rows (if `make liggghts` built it) ...")
    liggghts = liggghts_bench.measure(workdir / "liggghts", sizes["chute_steps"], TABLE1, 0.3,
                                      sizes["spinup"], sizes["window"])

    yade = yade_compare.compare(workdir / "yade", sizes["yade_tiles"], sizes["yade_repeats"], say=say,
                                steps=sizes["yade_steps"])

    profiles = {}
    if profiling:
        say("perf profiles: Table-1 bed moving, large beds on 1 and 2 ranks ...")
        for name, deck_dir, np in (("Table-1 bed, fluid loglaw", workdir / "table1" / "moving_loglaw", 1),
                                   ("Table-1 bed, fluid rans", workdir / "table1" / "moving_rans", 1),
                                   (label_2d, workdir / "large_2d" / "np1", 1),
                                   (label_2d, workdir / "large_2d" / "np2", 2),
                                   (label_3d, workdir / "large_3d" / "np1", 1),
                                   (label_3d, workdir / "large_3d" / "np2", 2),
                                   (f"{label_3d} side by side", workdir / "large_3d" / "np2_horizontal", 2)):
            try:
                profiles[f"{name}, {np} rank{'s' if np > 1 else ''}"] = perf_profile.profile_deck(deck_dir, np=np)
            except RuntimeError as exc:
                say(f"perf failed: {exc}")

    chute_np2 = row("in.chute", chute2, rate, "2", group="scaling")
    chute_np2["efficiency"] = round(chute2.atom_steps_per_second / (2 * rate), 3)
    rows = [row("in.chute (LAMMPS bench, 3-D, gran/hooke/history)", chute, rate),
            row(f"Table-1 bed (870 grains), tau* 0.3, fix mbs_flow fluid {table1_fluid}", bed["with_fix"], rate),
            row("Table-1 bed, gravity only (same contacts)", bed["gravity_only"], rate),
            dict(rows_2d[0], group="throughput"),
            row(f"{label_2d}, gravity only", gravity_2d, rate),
            dict(rows_3d[0], group="throughput"),
            row(f"{label_3d}, gravity only", gravity_3d, rate),
            chute_np2, *rows_2d[1:], *rows_3d[1:], *liggghts_rows(liggghts, rate)]
    for r in rows:
        r.pop("timing", None)

    # memory: peak RSS of the 1-rank lmp process (a Python launcher + LAMMPS); per grain as is,
    # and the marginal cost between the 870-grain bed and each large bed
    small = bed["with_fix"]
    memory = {}
    for label, timing in ((label_2d, serial_2d), (label_3d, serial_3d)):
        rss, grains = timing.max_rss_kb * 1024, timing.atoms
        memory[label] = {
            "grains": grains, "max_rss_mib": round(rss / 2 ** 20, 1),
            "bytes_per_grain": round(rss / grains),
            "marginal_bytes_per_grain": round((rss - small.max_rss_kb * 1024) / (grains - small.atoms))}

    bed_ratio = bed["with_fix"].atom_steps_per_second / rate
    effs = {r["case"].split(",")[0]: r["efficiency"] for r in rows_2d + rows_3d if r["parallel"] == "2"}
    omp = {r["case"].split(",")[0]: r["efficiency"] for r in rows_2d + rows_3d if r["parallel"] == "1x2 omp"}
    omp_passive = {r["case"].split(",")[0]: r["efficiency"] for r in rows_2d + rows_3d
                   if r["parallel"] == "omp pas."}
    horizontal = {r["case"].split(",")[0]: r["efficiency"] for r in rows_3d if r["parallel"] == "2 horiz."}
    extra = []
    for name, fluid, share in shares:
        target = FIX_SHARE_TARGET[fluid]
        extra.append((f"fix mbs_flow share of the step, {name}",
                      f"{100 * share:.1f} %  (target <= {100 * target:.0f} %: "
                      f"{verdict(share, target, higher_is_better=False)})"))
    for name, prof in profiles.items():
        if prof["np"] == 1:
            share = prof["fix_mbs_flow_of_engine"] / 100
            target = FIX_SHARE_TARGET["rans" if "fluid rans" in name else "loglaw"]
            extra.append((f"fix mbs_flow share of the engine's CPU samples (perf), {name.rsplit(',', 1)[0]}",
                          f"{100 * share:.1f} %  (target <= {100 * target:.0f} %: "
                          f"{verdict(share, target, higher_is_better=False)}); of all samples "
                          f"{prof['fix_mbs_flow']:.1f} %, the packed-bed strip profile {prof['fix_mbs_flow_packed_top']:.1f} %"))
    extra.append(("Table-1 bed, moving: a fluid rans step / a fluid loglaw step",
                  f"{rans_step:.2f}  (target <= {RANS_STEP_TARGET}: "
                  f"{verdict(rans_step, RANS_STEP_TARGET, higher_is_better=False)})"))
    for dimension in drag_velocity.BEDS:
        means = {(r["fluid"], r["drag"]): r["mean"] for r in top_row if r["dimension"] == dimension}
        extra.append((f"crest grains' drag velocity / u*, {dimension}-D packed bed, tau* {drag_velocity.TAU_STAR} "
                      "(loglaw | rans)", "; ".join(f"{rule} {means[('loglaw', rule)]:.2f} | "
                                                   f"{means[('rans', rule)]:.2f}" for rule in drag_velocity.RULES)))
    extra.append(("Table-1 bed with fix / chute, 1 core",
                  f"{bed_ratio:.2f}  (target >= {BED_VS_CHUTE_TARGET}: {verdict(bed_ratio, BED_VS_CHUTE_TARGET)})"))
    for case, eff in effs.items():
        extra.append((f"2-rank MPI efficiency, {case}",
                      f"{eff:.2f}  (target >= {EFFICIENCY_TARGET}: {verdict(eff, EFFICIENCY_TARGET)}); "
                      f"2 OpenMP threads {omp[case]:.2f}, passive wait {omp_passive[case]:.2f}"
                      + (f"; 2 ranks side by side (processors * * 1) {horizontal[case]:.2f}"
                         if case in horizontal else "")))
    extra.append(("2-rank MPI efficiency, in.chute (reference, no target)", f"{chute_np2['efficiency']:.2f}"))
    for s in sweeps:
        if "error" in s:
            extra.append(("ensemble: 4-run sweep of quick.toml", f"failed: {s['error']}"))
            continue
        extra.append((f"ensemble: 4-run sweep of quick.toml{' ' + ' '.join(s['set']) if s['set'] else ''}",
                      f"{s['wall_np1_s']:.1f} s on 1 rank, {s['wall_np2_s']:.1f} s on 2: "
                      f"{s['speedup']:.2f}x (target >= {ENSEMBLE_TARGET}x: {verdict(s['speedup'], ENSEMBLE_TARGET)})"))
    extra.append(("scaling, 3-D bed x 4 x 2 (bench/scaling.py): strong / weak efficiency, 2 ranks",
                  f"{scale['strong_efficiency']:.2f} / {scale['weak_efficiency']:.2f}; "
                  f"{1e9 * scale['cases']['strong_1']['core_s_per_grain_step']:.0f} ns per "
                  f"grain-step; MPI {scale['mpi_bytes_per_step'] / 1024:.0f} KiB per step"))
    for case, m in memory.items():
        extra.append((f"peak RSS per grain, {case}",
                      f"{m['bytes_per_grain'] / 1024:.2f} KiB ({m['max_rss_mib']:.0f} MiB / {m['grains']}); "
                      f"marginal over the 870-grain bed {m['marginal_bytes_per_grain'] / 1024:.2f} KiB"))
    for reader, fps in post["frames_per_s"].items():
        extra.append((f"post-processing, {reader} reader ({post['grains']} grains)",
                      f"first read {fps['first_read']:.0f} frames/s, read {fps['read']:.0f}, "
                      f"read + analyse {fps['analyse']:.0f}"))
    for p in placed:
        extra.append((f"random placement, {p['n_grains']} grains (3-D, cell lists)",
                      f"{p['us_per_grain']:.0f} us/grain ({p['seconds']:.1f} s)"))
    if million:
        extra.append((f"{million['n_grains']}-grain 3-D bed (bench/configs/million_3d.toml)",
                      f"placed and written in {million['prepare_seconds']:.0f} s, "
                      f"{million['steps_per_second'] or 0:.1f} steps/s on 1 rank, peak RSS "
                      f"{million['peak_rss_mb']:.0f} MB"))
    lig_chute, lig_bed = liggghts.values()
    if not isinstance(lig_chute, str) and not isinstance(lig_bed, str):
        extra.append(("LIGGGHTS / LAMMPS, grain-steps/s, 1 core",
                      f"chute {lig_chute.atom_steps_per_second / rate:.2f}, Table-1 bed with fix "
                      f"{lig_bed.atom_steps_per_second / bed['with_fix'].atom_steps_per_second:.2f}"))
    if isinstance(yade, list):
        yade_fluid = cfg.load(yade_compare.CONFIG)["flow"]["fluid"]
        for r in yade:
            target = YADE_TARGET.get(r["n"])
            extra.append((f"YADE side by side, {r['n']} spheres, fluid {yade_fluid} (YADE: its log law): "
                          "simulated s per wall s over YADE's",
                          f"{r['sim_time_ratio']:.2f}x" + (f"  (target >= {target:g}x: "
                                                           f"{verdict(r['sim_time_ratio'], target)})"
                                                           if target else "")))
    load_after = os.getloadavg()
    extra.append(("machine load (1-min load average, before / after)",
                  f"{load_before[0]:.2f} / {load_after[0]:.2f} on {os.cpu_count()} cores"))

    print()
    print_table(rows, extra)
    print("\nside by side with YADE (uniform 6 mm 3-D beds, tau* 0.3, 1 core each, alternating):")
    print("\n".join("  " + line for line in yade_compare.table(yade)))
    if profiles:
        print("\nperf profiles (share of all samples):")
        for name, prof in profiles.items():
            print("  " + perf_profile.summary(name, prof))
    result = {"machine": machine(), "quick": reduced, "load_average_before": list(load_before),
              "rows": rows, "fix_share": {name: round(share, 4) for name, _, share in shares},
              "rans_step_over_loglaw": round(rans_step, 3), "drag_velocity": top_row,
              "targets": {"fix_share_max": FIX_SHARE_TARGET, "rans_step_max": RANS_STEP_TARGET,
                          "yade_sim_time_ratio_min": {str(n): t for n, t in YADE_TARGET.items()},
                          "bed_vs_chute_min": BED_VS_CHUTE_TARGET,
                          "efficiency_min": EFFICIENCY_TARGET, "ensemble_min": ENSEMBLE_TARGET},
              "bed_vs_chute": round(bed_ratio, 3), "efficiency_2_ranks": effs,
              "efficiency_2_threads": omp, "efficiency_2_threads_passive": omp_passive,
              "efficiency_2_ranks_horizontal_split": horizontal,
              "ensemble": sweeps, "scaling": scale, "memory": memory, "post": post,
              "placement": placed, "million_grain_bed": million, "profiles": profiles,
              "yade": yade if isinstance(yade, list) else [], "yade_skipped": None if isinstance(yade, list) else yade,
              "summary": [[name, value] for name, value in extra],
              "wall_time_s": round(time.perf_counter() - start, 1), "workdir": str(workdir)}
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"\n[bench] {result['wall_time_s']} s; figures in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
