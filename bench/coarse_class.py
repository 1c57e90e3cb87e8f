"""Why the coarsest class of the Table-1 bed stays: the 4.47 mm grains grain by grain, on the
50 mm bed of packing seed 1 (16 % of the top surface and 36 % of the surface band are 4.47 mm
grains as packed), at tau*_m 0.2 and 0.4, under both flow modes, with the model before the mend
and as it is now, two turbulence seeds each.

Per run (mbs.post.exposure, every frame of the window): how high the class's grains stand above
the bed at rest around them and above the grains upstream of them, the fluid velocity each sees,
its drag over its submerged weight, its contacts and the distance it travels; beside them each
class's rate against Ashida-Michiue. Under fluid rans the solved flow's profile
(run.profile_time) gives U and phi at the heights the coarse grains span, and the grains' drag
binned by height, split into grains at rest and grains moving, says which grains take the
momentum there.

    .venv/bin/python bench/coarse_class.py --estimate
    .venv/bin/python bench/coarse_class.py --np 2              # runs/coarse, then results/coarse
    .venv/bin/python bench/coarse_class.py --page-only          # the page from the runs

The runs go to --workdir (default runs/coarse) and resume like every sweep. Exit codes: 0 done,
1 a run failed, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent

from mbs.io.avetime import read_vector_blocks  # noqa: E402
from mbs.io.rundir import RunDir, SweepDir  # noqa: E402
from mbs.post import formulas  # noqa: E402
from mbs.post.exposure import REST_SPEED, ClassExposure  # noqa: E402
from mbs.post.reader import DumpSource  # noqa: E402
from mbs.post.runinfo import load_run_info  # noqa: E402
from mbs.workflow.render import INPUTS_DIR  # noqa: E402

CONFIG = INPUTS_DIR / "paper_table1.toml"
PACK_SEED = 1
SHEARS = (0.2, 0.4)
MODES = ("rans", "loglaw")
FLOW_SEEDS = (1, 2)
RUN = ("run.spinup_time=0.5", "run.run_time=2.0", "run.dump_time=0.01", "run.profile_time=0.01")
# the model as the committed reproduction of 25bab0e had it, key by key; "now" is the defaults
BEFORE = ("contacts.limit_damping=false", "flow.lift=0.0", 'flow.cd_law="constant"',
          "flow.profile_bottom=false", 'flow.surface="packed"')
VARIANTS = {"before": BEFORE, "now": ()}
COARSE = 5                 # the class diagnosed
HIGHEST_SHARE = 1.0 / 6.0  # the most exposed sixth of a class's grains, frame by frame
# wall seconds of one run on one core (870 grains, 2.5 s at 4e-6 s: 625 000 steps of about
# 1e-4 s, studies/gotoh2000/schedule.py's cost model) and of packing and post-processing
RUN_SECONDS, PACK_SECONDS, POST_SECONDS = 70.0, 15.0, 10.0


@dataclass(frozen=True)
class Case:
    mode: str
    variant: str
    flow_seed: int

    @property
    def name(self) -> str:
        return f"{self.mode}/{self.variant}/seed_{self.flow_seed}"


CASES = tuple(Case(m, v, s) for m in MODES for v in VARIANTS for s in FLOW_SEEDS)


def say(text: str) -> None:
    print(text, flush=True)


def estimate(ranks: int) -> float:
    runs = len(CASES) * len(SHEARS)
    return PACK_SECONDS + -(-runs // ranks) * RUN_SECONDS + runs * POST_SECONDS


def mbs(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(Path(sys.executable).with_name("mbs")), *args])


def run_all(workdir: Path, ranks: int) -> None:
    pack = workdir / "pack"
    if not (pack / "pack.json").exists():
        if mbs("pack", str(CONFIG), "--set", f"packing.seed={PACK_SEED}", "-o",
               str(pack)).returncode != 0:
            raise RunFailed(f"the bed did not pack in {pack}")
    for case in CASES:
        overrides = [f'flow.fluid="{case.mode}"', f"flow.seed={case.flow_seed}", *RUN,
                     *VARIANTS[case.variant]]
        args = ["sweep", str(CONFIG), "--bed", str(pack), "--np", str(ranks), "--tau-star",
                ",".join(f"{t:g}" for t in SHEARS), "-o", str(workdir / case.name)]
        for o in overrides:
            args += ["--set", o]
        say(f"[coarse] {case.name}")
        if mbs(*args).returncode != 0:
            raise RunFailed(f"the sweep {case.name} failed")


class RunFailed(RuntimeError):
    """A run of the diagnostic did not finish."""


# ------------------------------------------------------------------------------ the analysis

def class_ratios(run_dir: Path) -> list[float | None]:
    """q*_Bi / Ashida-Michiue of each class (mbs post's summary)."""
    if mbs("post", str(run_dir)).returncode != 0:
        raise RunFailed(f"mbs post failed on {run_dir}")
    summary = json.loads((run_dir / RunDir.SUMMARY).read_text())
    tau_m, d_m = summary["tau_star"], summary["d_m"]
    out = []
    for c in summary["classes"]:
        am = formulas.ashida_michiue_class_rate(tau_m * d_m / c["d"], c["d"] / d_m)
        out.append(c["q_star"] / am if c["q_star"] is not None and am > 0 else None)
    return out


def exposure(run_dir: Path, class_index: int) -> dict:
    run = load_run_info(run_dir)
    source = DumpSource(run.dump_path, run.dt, dimension=run.dimension)
    r = ClassExposure(run, class_index, source=source).run().results
    n = r.top_above_rest.shape[1]
    k = max(1, int(round(HIGHEST_SHARE * n)))
    # the class's most exposed grains frame by frame: those standing highest above the bed at
    # rest around them
    order = np.argsort(-np.nan_to_num(r.top_above_rest, nan=-1.0), axis=1)[:, :k]
    pick = np.take_along_axis
    d = run.classes[class_index - 1].d
    return {
        "grains": n,
        "highest_top_above_rest_d": float(np.nanmedian(np.nanmax(r.top_above_rest, axis=1)) / d),
        "frames_none_exposed": float(np.mean(np.nanmax(r.top_above_rest, axis=1) <= 0.0)),
        "u_fluid": float(np.nanmean(r.u_fluid)),
        "u_fluid_exposed": float(np.nanmean(pick(r.u_fluid, order, axis=1))),
        "drag_ratio_exposed": float(np.nanmean(pick(r.drag_ratio, order, axis=1))),
        "protrusion_exposed_d": float(np.nanmedian(pick(r.protrusion, order, axis=1)) / d),
        "contacts": float(np.nanmean(r.contacts)),
        "travel_mm": float(np.mean(np.abs(r.travel)) * 1e3),
        "moving_share": float(np.mean(r.speed > REST_SPEED)),
    }


def sink_shares(run_dir: Path, heights: tuple[float, float]) -> dict:
    """Of the grains' streamwise drag whose centres lie between the two heights (m, above the
    box floor), the share on grains at rest (slower than REST_SPEED u*), on moving grains of
    the other classes and on the coarse class itself, over the window's frames."""
    run = load_run_info(run_dir)
    source = DumpSource(run.dump_path, run.dt, dimension=run.dimension)
    coarse_d = run.classes[COARSE - 1].d
    totals = {"resting": 0.0, "moving": 0.0, "coarse": 0.0}
    for _, frame in source.frames():
        inside = (frame.height >= heights[0]) & (frame.height < heights[1])
        coarse = np.isclose(frame.diameter, coarse_d)
        speed = np.hypot(frame.vx, frame.v_height) / run.ustar
        drag = np.where(inside, frame.drag_u, 0.0)
        totals["coarse"] += drag[coarse].sum()
        totals["resting"] += drag[~coarse & (speed < REST_SPEED)].sum()
        totals["moving"] += drag[~coarse & (speed >= REST_SPEED)].sum()
    total = sum(totals.values())
    return {k: v / total if total > 0 else float("nan") for k, v in totals.items()}


def mean_profile(run_dir: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The window's mean solved profile (height, U, phi), or None (loglaw: no column)."""
    path = run_dir / RunDir.PROFILE
    if not path.exists():
        return None
    blocks = list(read_vector_blocks(path).values())
    rows = np.mean(np.array(blocks), axis=0)
    return rows[:, 0], rows[:, 1], rows[:, 2]


def analyse(workdir: Path) -> list[dict]:
    rows = []
    for case in CASES:
        for tau in SHEARS:
            run_dir = workdir / case.name / SweepDir.run_name(tau)
            row = {"mode": case.mode, "variant": case.variant, "flow_seed": case.flow_seed,
                   "tau_star_m": tau, "run_dir": str(run_dir),
                   "ratios": class_ratios(run_dir),
                   "classes": {c: exposure(run_dir, c) for c in (2, 3, 4, COARSE)}}
            profile = mean_profile(run_dir)
            if profile is not None:
                row["profile"] = profile_summary(run_dir, *profile)
            rows.append(row)
    return rows


def profile_summary(run_dir: Path, z, u, phi) -> dict:
    """U/u* and phi at the heights of the static bed's top and above it, and who takes the
    momentum where the coarse grains' tops stand."""
    run = load_run_info(run_dir)
    # the static bed's top: the highest cell whose solid fraction is at least half the packed
    # plateau's (the densest tenth of the cells)
    plateau = np.quantile(phi, 0.9)
    top = float(z[np.flatnonzero(phi >= 0.5 * plateau).max()])
    d_c = run.classes[COARSE - 1].d
    at = {f"{k:g}": float(np.interp(top + k * d_c, z, u) / run.ustar) for k in (-0.5, 0, 0.5, 1)}
    return {"static_top_mm": top * 1e3, "u_over_ustar_at_d5": at,
            "sink_at_coarse_tops": sink_shares(run_dir, (top - 0.5 * d_c, top + 0.5 * d_c))}


# ------------------------------------------------------------------------------ the page

def table(rows: list[dict], mode: str, tau: float) -> list[str]:
    out = [f"**{mode}, tau*_m {tau:g}** (two turbulence seeds per line: seed 1 / seed 2)", "",
           "| model | q*_Bi / A-M, classes 1-5 | class-5 highest top above the bed at rest (d_5) "
           "| frames with no class-5 grain above it | class-5 u_fluid/u* (all / most exposed) "
           "| F_d/W' most exposed sixth, classes 2 / 3 / 4 / 5 | class-5 contacts | class-5 "
           "travel (mm) |", "|---|---|---|---|---|---|---|---|"]
    for variant in VARIANTS:
        sel = [r for r in rows if r["mode"] == mode and r["tau_star_m"] == tau
               and r["variant"] == variant]
        if not sel:
            continue

        def both(fn, fmt="{:.2f}", sel=sel):
            return " / ".join(fmt.format(fn(r)) for r in sel)

        ratios = " / ".join(", ".join("—" if v is None else f"{v:.2g}" for v in r["ratios"])
                            for r in sel)
        c5 = [r["classes"][COARSE] for r in sel]
        u_seen = " / ".join(f"{c['u_fluid']:.2f}, {c['u_fluid_exposed']:.2f}" for c in c5)
        drag = " / ".join(", ".join(f"{r['classes'][k]['drag_ratio_exposed']:.2f}"
                                    for k in (2, 3, 4, COARSE)) for r in sel)
        top = both(lambda r: r["classes"][COARSE]["highest_top_above_rest_d"])
        none = both(lambda r: r["classes"][COARSE]["frames_none_exposed"])
        contacts = both(lambda r: r["classes"][COARSE]["contacts"], "{:.1f}")
        travel = both(lambda r: r["classes"][COARSE]["travel_mm"], "{:.0f}")
        out.append(f"| {variant} | {ratios} | {top} | {none} | {u_seen} | {drag} | {contacts} "
                   f"| {travel} |")
    return out + [""]


def figure(rows: list[dict], out_dir: Path) -> str:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    ax = axes[0]
    for i, variant in enumerate(VARIANTS):
        for mode, marker in zip(MODES, "os"):
            sel = [r for r in rows if r["mode"] == mode and r["variant"] == variant]
            x = [r["tau_star_m"] * (1 + 0.04 * (i - 0.5)) for r in sel]
            y = [r["ratios"][COARSE - 1] or np.nan for r in sel]
            ax.plot(x, y, marker, label=f"{mode}, {variant}", mfc="none" if i == 0 else None)
    ax.set_xscale("log"), ax.set_yscale("log")
    ax.axhspan(0.5, 2.0, color="0.9", zorder=0)
    ax.set_xlabel("tau*_m"), ax.set_ylabel("q*_B5 / Ashida-Michiue (4.47 mm class)")
    ax.legend(fontsize=8)
    ax = axes[1]
    for variant, style in zip(VARIANTS, ("--", "-")):
        run = next((r for r in rows if r["mode"] == "rans" and r["variant"] == variant
                    and r["tau_star_m"] == max(SHEARS) and r["flow_seed"] == 1), None)
        if run is None:
            continue
        prof = mean_profile(Path(run["run_dir"]))
        info = load_run_info(Path(run["run_dir"]))
        z, u, phi = prof
        top = run["profile"]["static_top_mm"] * 1e-3
        sel = (z > top - 0.006) & (z < top + 0.012)
        ax.plot(u[sel] / info.ustar, (z[sel] - top) * 1e3, style, label=f"U/u*, {variant}")
        ax.plot(10 * phi[sel], (z[sel] - top) * 1e3, style, color="0.5", lw=0.8,
                label=f"10 phi, {variant}")
    d5 = 4.47
    ax.axhspan(-0.5 * d5, 0.5 * d5, color="y", alpha=0.2, label="the 4.47 mm grains' tops")
    ax.set_xlabel("U/u* (and 10 phi)"), ax.set_ylabel("height above the static bed's top (mm)")
    ax.set_title(f"fluid rans, tau*_m {max(SHEARS):g}, seed 1", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    name = "fig_coarse.png"
    fig.savefig(out_dir / name, dpi=110)
    plt.close(fig)
    return name


def write_page(rows: list[dict], out_dir: Path, meta: dict) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "coarse.json").write_text(json.dumps({"meta": meta, "rows": rows}, indent=1))
    picture = figure(rows, out_dir)
    lines = [
        "# Why the 4.47 mm class stayed: the coarse grains of the Table-1 bed, grain by grain",
        "",
        f"Made by `bench/coarse_class.py` from revision {meta['revision']}; "
        f"{meta['wall_min']:.1f} min on {meta['np']} cores (estimate {meta['estimate_min']:.1f}).",
        "",
        f"The 50 mm bed of `inputs/paper_table1.toml` packed with seed {PACK_SEED} (its "
        "4.47 mm grains are 16 % of the top surface and 36 % of the surface band as packed), "
        "0.5 s + 2 s at tau*_m 0.2 and 0.4, both flow modes, turbulence seeds 1 and 2, "
        "`before` = the model of the committed reproduction (" + ", ".join(f"`{o}`" for o in BEFORE)
        + "), `now` = the defaults. Per frame, for each class: the highest top of its grains "
        "above the highest top of the grains at rest (slower than "
        f"{REST_SPEED:g} u*) within one of its diameters (in d_5 for class 5), the fluid velocity "
        "the fix reports for each grain, F_d/W' of the class's most exposed sixth "
        "(`mbs.post.exposure`).",
        "",
        f"![the coarse class's rate and the solved flow at its height]({picture})",
        "",
    ]
    for mode in MODES:
        for tau in SHEARS:
            lines += table(rows, mode, tau)
    lines += ["## Where the momentum goes at the coarse grains' tops (fluid rans)", "",
              "| model | tau*_m | seed | static bed top (mm) | U/u* at -0.5, 0, 0.5, 1 d_5 | "
              "drag share: grains at rest / moving / class 5 |", "|---|---|---|---|---|---|"]
    for r in rows:
        if "profile" not in r:
            continue
        p = r["profile"]
        u = ", ".join(f"{v:.2f}" for v in p["u_over_ustar_at_d5"].values())
        s = p["sink_at_coarse_tops"]
        lines.append(f"| {r['variant']} | {r['tau_star_m']:g} | {r['flow_seed']} | "
                     f"{p['static_top_mm']:.1f} | {u} | {s['resting']:.2f} / {s['moving']:.2f} "
                     f"/ {s['coarse']:.2f} |")
    lines += [""]
    page = out_dir / "README.md"
    page.write_text("\n".join(lines) + "\n")
    return page


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--np", type=int, default=2)
    parser.add_argument("--estimate", action="store_true")
    parser.add_argument("--page-only", action="store_true")
    parser.add_argument("--workdir", type=Path, default=REPO / "runs" / "coarse")
    parser.add_argument("-o", "--output", type=Path, default=REPO / "results" / "coarse")
    args = parser.parse_args(argv)
    if args.np < 1:
        print("coarse_class.py: --np must be >= 1", file=sys.stderr)
        return 2
    est = estimate(args.np)
    say(f"[coarse] estimate: {len(CASES) * len(SHEARS)} runs of the 870-grain bed on {args.np} "
        f"cores, {est / 60:.1f} min")
    if args.estimate:
        return 0
    started = time.perf_counter()
    try:
        if not args.page_only:
            run_all(args.workdir, args.np)
        rows = analyse(args.workdir)
    except RunFailed as exc:
        print(f"coarse_class.py: {exc}", file=sys.stderr)
        return 1
    revision = json.loads((args.workdir / CASES[0].name / SweepDir.run_name(SHEARS[0]) /
                           RunDir.RECORD).read_text()).get("git_revision")
    page = write_page(rows, args.output, {"revision": revision, "np": args.np,
                                          "estimate_min": est / 60,
                                          "wall_min": (time.perf_counter() - started) / 60})
    say(f"[coarse] wrote {page}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
