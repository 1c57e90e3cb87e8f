"""Scaling of one run over 1-2 MPI ranks here, and what it projects for a cluster.

Measured (the 3-D graded benchmark bed of bench/configs/graded_3d.toml, tau* = 0.3, fix mbs_flow,
ranks splitting the bed's area: `processors * * 1`):

  * strong scaling: the same bed (tile x 4 x 2, 16 000 grains) on 1 and on 2 ranks;
  * weak scaling: tile x 2 x 2 (8 000 grains) on 1 rank against tile x 4 x 2 on 2 ranks, the
    same grains and subdomain shape per rank;
  * repeats interleaved (1 rank, 2 ranks, weak 1 rank, 1 rank, ...), so slow spells of a shared
    machine fall on every case alike; the median and the spread (min-max) of each are kept;
  * cost per grain-step (core-seconds: loop time x ranks / grain-steps) and, from LAMMPS's
    per-rank ghost counts, the MPI volume per step (model below).

Communication model: with the bed split along x into 2 ranks, a rank's ghosts on its x faces
come from the other rank (MPI messages) and those on its y faces are its own periodic images
(copies). Ghosts per face scale with the face length, so from the 1-rank count G1 = Gx + Gy and
the 2-rank count per rank G2 = Gx + Gy/2 (same Ly, half Lx): remote ghosts per rank
Gx = 2 G2 - G1. Each remote ghost costs, every step, a forward message of x, v, omega (9 doubles:
`comm_modify vel yes`, atom_style sphere) and a reverse message of f, torque (6 doubles):
BYTES_PER_GHOST = 120 B per step.

The projection (projection(), written into bench/PERFORMANCE.md) then models a 10^6-grain bed
of the same grading and depth on 1-64 nodes, and the paper's reproduction as a job array; its
assumptions are the constants below, each named where it is used.

    .venv/bin/python bench/scaling.py [--repeats 5] [--steps 1000] [--out FILE]
"""

from __future__ import annotations

import argparse
import json
import math
import re
import statistics
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != REPO]
sys.path.insert(0, str(HERE))

from mbs.workflow import config as cfg  # noqa: E402

import large_beds  # noqa: E402

GRADED_3D = HERE / "configs" / "graded_3d.toml"
TILES_PER_RANK = (2, 2)          # weak scaling: this many tiles per rank
TILES_STRONG = (4, 2)            # strong scaling: this bed on 1 and on 2 ranks
BYTES_PER_GHOST = (9 + 6) * 8    # forward x, v, omega + reverse f, torque, doubles, per step
SWAPS_PER_STEP = 8               # forward + reverse with 4 face neighbours (processors * * 1)

# --- projection assumptions (not measured here; typical of a current HPC cluster)
CORES_PER_NODE = 64              # ranks per node
NET_LATENCY_S = 2e-6             # per MPI message between nodes (InfiniBand HDR class)
NET_BANDWIDTH_BPS = 10e9         # usable injection bandwidth per node, bytes/s
TARGET_GRAINS = 1_000_000
NODES = (1, 2, 4, 8, 16, 32, 64)

NGHOST = re.compile(r"^Nghost:\s+([0-9.eE+-]+) ave\s+([0-9.eE+-]+) max\s+([0-9.eE+-]+) min", re.M)


def ghosts_per_rank(log_text: str) -> float:
    """Average ghost atoms per rank at the end of the last run (LAMMPS's Nghost histogram)."""
    found = NGHOST.findall(log_text)
    if not found:
        raise RuntimeError("no Nghost line in the LAMMPS log")
    return float(found[-1][0])


def _sample(bed, workdir: Path, steps: int, ranks: int) -> dict:
    t = large_beds.run_large(bed, workdir, steps, np=ranks, horizontal_split=True)
    return {"loop_time_s": t.loop_time, "grains": t.atoms, "steps": t.steps, "ranks": t.procs,
            "comm_percent": t.sections.get("Comm", 0.0), "cpu_use_percent": t.cpu_use,
            "ghosts_per_rank": ghosts_per_rank((workdir / "log.lammps").read_text())}


def _summary(samples: list[dict]) -> dict:
    loops = [s["loop_time_s"] for s in samples]
    first = samples[0]
    med = statistics.median(loops)
    return {"grains": first["grains"], "ranks": first["ranks"], "steps": first["steps"],
            "repeats": len(samples), "loop_time_median_s": round(med, 4),
            "loop_time_min_s": round(min(loops), 4), "loop_time_max_s": round(max(loops), 4),
            "spread_percent": round(100 * (max(loops) - min(loops)) / med, 1),
            "grain_steps_per_s": round(first["grains"] * first["steps"] / med),
            "core_s_per_grain_step": first["ranks"] * med / (first["grains"] * first["steps"]),
            "comm_percent_median": statistics.median(s["comm_percent"] for s in samples),
            "cpu_use_percent_median": statistics.median(s["cpu_use_percent"] for s in samples),
            "ghosts_per_rank": statistics.median(s["ghosts_per_rank"] for s in samples)}


def measure(workdir: Path, steps: int = 1000, repeats: int = 5, say=print) -> dict:
    """Strong and weak scaling over 1-2 ranks, interleaved repeats; figures in a dict."""
    full = cfg.load(GRADED_3D)
    tile = large_beds.tile_of(full, (4, 4))          # the benchmark's cached 2 000-grain tile
    say(f"scaling: building the 3-D beds (tile x {TILES_PER_RANK} and x {TILES_STRONG}) ...")
    small = large_beds.build(tile, TILES_PER_RANK, workdir / "weak_1", config_file=str(GRADED_3D),
                             say=say)
    big = large_beds.build(tile, TILES_STRONG, workdir / "strong", config_file=str(GRADED_3D),
                           say=say)
    cases = {"strong_1": (big, 1), "strong_2": (big, 2), "weak_1": (small, 1)}
    samples: dict[str, list[dict]] = {k: [] for k in cases}
    for k in range(repeats):
        say(f"scaling: repeat {k + 1}/{repeats} (1 rank, 2 ranks, half bed on 1 rank) ...")
        for name, (bed, ranks) in cases.items():
            samples[name].append(_sample(bed, workdir / name, steps, ranks))
    s = {name: _summary(v) for name, v in samples.items()}
    strong_eff = s["strong_1"]["loop_time_median_s"] / (2 * s["strong_2"]["loop_time_median_s"])
    # weak: the same work per rank; ideal is the same loop time
    weak_eff = s["weak_1"]["loop_time_median_s"] / s["strong_2"]["loop_time_median_s"]
    g1, g2 = s["strong_1"]["ghosts_per_rank"], s["strong_2"]["ghosts_per_rank"]
    remote = max(0.0, 2 * g2 - g1)
    length_y = big.config["domain"]["width"]
    area = big.config["domain"]["length"] * length_y
    return {
        "bed": "3-D graded bed (1/2/3 mm), tau* 0.3, fix mbs_flow, processors * * 1",
        "cases": s, "strong_efficiency": round(strong_eff, 3), "weak_efficiency": round(weak_eff, 3),
        "remote_ghosts_per_rank": round(remote, 1),
        "mpi_bytes_per_step": round(2 * remote * BYTES_PER_GHOST),
        "grains_per_m2": s["strong_1"]["grains"] / area,     # with the frozen bottom, as c
        "remote_ghosts_per_m_of_boundary": remote / length_y,
        "bed_area_m2": area,
    }


def quiet_inputs(latest: Path) -> dict | None:
    """Cost per grain-step and 2-rank efficiency of the same 3-D bed (32 000 grains) from the
    last full `make bench` on a quiet machine (bench/results/latest.json), if there is one."""
    try:
        rows = json.loads(latest.read_text())["rows"]
    except (OSError, ValueError, KeyError):
        return None
    bed = [r for r in rows if r["case"].startswith("3-D graded bed") and "fix mbs_flow" in r["case"]]
    one = next((r for r in bed if r["parallel"] == "1"), None)
    two = next((r for r in bed if r["parallel"] == "2 horiz."), None)
    if not one or not two:
        return None
    return {"core_s_per_grain_step": 1.0 / one["grain_steps_per_s"],
            "strong_efficiency": two["efficiency"], "source": str(latest.relative_to(REPO))}


def projection(m: dict, reproduction: dict | None = None, cost: dict | None = None) -> dict:
    """The model: a bed of TARGET_GRAINS of the measured grading and depth, cut into square
    columns, one per rank (CORES_PER_NODE ranks per node).

      compute per step  = c * N / P / e2        c: core-s per grain-step on 1 rank (measured);
                                                 e2: 2-rank strong efficiency here (measured:
                                                 load imbalance and on-node copies)
      remote ghosts     = 4 s g                  s = sqrt(A / P) column side, A = N / n_A;
                                                 n_A grains per m^2, g remote ghosts per metre of
                                                 boundary (both measured on the 2-rank run)
      network per step  = SWAPS_PER_STEP * NET_LATENCY_S
                          + 4 S g * BYTES_PER_GHOST / NET_BANDWIDTH_BPS
                          (only with more than one node; S = sqrt(A / nodes): a node holds a
                          square block of columns and only the ghosts on the block's edge
                          cross its link; on-node exchanges are in e2)
    """
    cost = cost or {"core_s_per_grain_step": m["cases"]["strong_1"]["core_s_per_grain_step"],
                    "strong_efficiency": m["strong_efficiency"], "source": "this run"}
    c = cost["core_s_per_grain_step"]
    e2 = min(1.0, cost["strong_efficiency"])
    n_a, g = m["grains_per_m2"], m["remote_ghosts_per_m_of_boundary"]
    area = TARGET_GRAINS / n_a
    rows = []
    serial = c * TARGET_GRAINS
    for nodes in NODES:
        ranks = nodes * CORES_PER_NODE
        side = math.sqrt(area / ranks)
        ghosts = 4 * side * g
        compute = c * TARGET_GRAINS / ranks / e2
        network = 0.0
        if nodes > 1:
            node_side = math.sqrt(area / nodes)
            network = (SWAPS_PER_STEP * NET_LATENCY_S
                       + 4 * node_side * g * BYTES_PER_GHOST / NET_BANDWIDTH_BPS)
        step = compute + network
        rows.append({"nodes": nodes, "ranks": ranks, "grains_per_rank": round(TARGET_GRAINS / ranks),
                     "column_side_mm": round(1e3 * side, 1), "remote_ghosts_per_rank": round(ghosts),
                     "ghost_ratio": round(ghosts / (TARGET_GRAINS / ranks), 2),
                     "compute_s_per_step": compute, "network_s_per_step": network,
                     "s_per_step": step, "efficiency": round(serial / (ranks * step), 3),
                     "steps_per_s": round(1 / step, 1)})
    out = {"target_grains": TARGET_GRAINS, "bed_area_m2": round(area, 4),
           "assumptions": {"cores_per_node": CORES_PER_NODE, "net_latency_s": NET_LATENCY_S,
                           "net_bandwidth_bytes_per_s": NET_BANDWIDTH_BPS,
                           "bytes_per_ghost_per_step": BYTES_PER_GHOST,
                           "swaps_per_step": SWAPS_PER_STEP},
           "inputs": {"cost_source": cost["source"],
                      "core_s_per_grain_step": c, "strong_efficiency_2_ranks": e2,
                      "grains_per_m2": n_a, "remote_ghosts_per_m": g},
           "nodes": rows}
    if reproduction:
        out["reproduction"] = project_reproduction(reproduction)
    return out


def reproduction_runs(results: Path) -> dict:
    """Grain-steps and wall times of every run of a finished reproduction (run.json files)."""
    runs = []
    for path in sorted(results.glob("**/run.json")):
        r = json.loads(path.read_text())
        if r.get("status") != "finished":
            continue
        grains = sum(c["n"] for c in r.get("classes", []))
        runs.append({"run": str(path.parent.relative_to(results)), "grains": grains,
                     "steps": r["total_steps"], "wall_time_s": r.get("wall_time")})
    return {"source": str(results.relative_to(REPO)) if results.is_relative_to(REPO) else str(results),
            "runs": runs}


def project_reproduction(rep: dict, replicates=(1, 5, 10)) -> dict:
    """The reproduction as one Slurm job array (one task per tau* x replicate, 1 rank each:
    the beds are 200-870 grains, below a rank's useful share): core-hours from the runs'
    measured wall times (run.json, one rank each), and the wall time if every task gets a core
    at once (then the longest run sets it)."""
    runs = rep["runs"]
    measured = [r["wall_time_s"] for r in runs if r["wall_time_s"]]
    rows = []
    for k in replicates:
        rows.append({"replicates": k, "array_tasks": k * len(runs),
                     "core_hours": round(k * sum(measured) / 3600, 2),
                     "wall_h_all_at_once": round(max(measured) / 3600, 3),
                     "nodes_for_all_at_once": math.ceil(k * len(runs) / CORES_PER_NODE)})
    return {"source": rep["source"], "runs": len(runs),
            "grain_steps": sum(r["grains"] * r["steps"] for r in runs),
            "core_s_measured": round(sum(measured), 1),
            "longest_run_s": round(max(measured), 1), "rows": rows}


def print_report(m: dict, p: dict) -> None:
    print(f"\n{m['bed']}")
    print(f"{'case':<22} {'grains':>7} {'ranks':>5} {'loop s (med)':>12} {'spread':>7} "
          f"{'Mgrain-st/s':>11} {'ns/grain-step':>13} {'Comm %':>6} {'ghosts/rank':>11}")
    for name, s in m["cases"].items():
        print(f"{name:<22} {s['grains']:>7} {s['ranks']:>5} {s['loop_time_median_s']:>12.3f} "
              f"{s['spread_percent']:>6.1f}% {s['grain_steps_per_s'] / 1e6:>11.2f} "
              f"{1e9 * s['core_s_per_grain_step']:>13.1f} {s['comm_percent_median']:>6.1f} "
              f"{s['ghosts_per_rank']:>11.0f}")
    print(f"strong efficiency (2 ranks) {m['strong_efficiency']:.2f}, weak efficiency "
          f"{m['weak_efficiency']:.2f}; remote ghosts per rank {m['remote_ghosts_per_rank']:.0f}, "
          f"MPI volume {m['mpi_bytes_per_step'] / 1024:.1f} KiB per step")
    print(f"\nprojection: {p['target_grains']} grains, {p['bed_area_m2']} m^2, "
          f"{CORES_PER_NODE} ranks per node; cost per grain-step and 2-rank efficiency from "
          f"{p['inputs']['cost_source']}")
    print(f"{'nodes':>5} {'ranks':>6} {'grains/rank':>11} {'ghost/own':>9} {'ms/step':>8} "
          f"{'net %':>6} {'eff.':>5} {'steps/s':>8}")
    for r in p["nodes"]:
        print(f"{r['nodes']:>5} {r['ranks']:>6} {r['grains_per_rank']:>11} {r['ghost_ratio']:>9.2f} "
              f"{1e3 * r['s_per_step']:>8.3f} {100 * r['network_s_per_step'] / r['s_per_step']:>6.1f} "
              f"{r['efficiency']:>5.2f} {r['steps_per_s']:>8.1f}")
    rep = p.get("reproduction")
    if rep:
        print(f"\nreproduction as a job array ({rep['runs']} runs in {rep['source']}, longest "
              f"{rep['longest_run_s']:.0f} s):")
        for r in rep["rows"]:
            print(f"  {r['replicates']:>2} replicates: {r['array_tasks']} tasks, "
                  f"{r['core_hours']} core-h, {r['wall_h_all_at_once']} h on "
                  f"{r['nodes_for_all_at_once']} node(s)")


def reproject(path: Path) -> None:
    """Print (and rewrite) the projections of a saved measurement (--from FILE)."""
    data = json.loads(path.read_text())
    rep = reproduction_runs(REPO / "results" / "paper")
    data["projection"] = projection(data["measured"], rep)
    quiet = quiet_inputs(HERE / "results" / "latest.json")
    data["projection_quiet_cost"] = projection(data["measured"], rep, quiet) if quiet else None
    for p in (data["projection"], data["projection_quiet_cost"]):
        if p:
            print_report(data["measured"], p)
    path.write_text(json.dumps(data, indent=2) + "\n")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--out", type=Path, default=HERE / "results" / "scaling.json")
    ap.add_argument("--workdir", type=Path, default=None)
    ap.add_argument("--from", dest="saved", type=Path, help="re-project a saved measurement")
    args = ap.parse_args(argv)
    if args.saved:
        reproject(args.saved)
        return 0
    start = time.perf_counter()
    workdir = args.workdir or Path(tempfile.mkdtemp(prefix="mbs-scaling-"))
    m = measure(workdir, args.steps, args.repeats,
                say=lambda t: print(f"[scaling {time.perf_counter() - start:6.1f} s] {t}", flush=True))
    rep = reproduction_runs(REPO / "results" / "paper")
    p = projection(m, rep)
    print_report(m, p)
    quiet = quiet_inputs(HERE / "results" / "latest.json")
    pq = None
    if quiet:
        pq = projection(m, rep, quiet)
        print_report(m, pq)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"measured": m, "projection": p, "projection_quiet_cost": pq},
                                   indent=2) + "\n")
    print(f"\n[scaling] {time.perf_counter() - start:.0f} s; figures in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
