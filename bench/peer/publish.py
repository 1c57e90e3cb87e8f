"""The peer comparison's results folder: peer.json (one row per Shields number, the settings,
the provenance, the cost), fig_q_star.png/.pdf (q* against Shields for both codes with the
uniform-sediment formulas) and README.md, all written from one run of bench/peer/compare.py."""

from __future__ import annotations

import datetime
import math
import os
import platform
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from mbs.post import formulas
from mbs.post.tables import write_json

import settings

TARGET_FACTOR = 1.5          # the issue's target: q* within this factor of YADE's ...
TARGET_FROM_SHIELDS = 0.2    # ... at Shields numbers from this one up
JSON_FILE = "peer.json"
FIGURE = "fig_q_star"


def ratio(p: dict, y: dict) -> tuple[float, float]:
    """q*_project / q*_YADE and its standard error (first-order propagation)."""
    if not (y["q_star"] > 0 and p["q_star"] > 0):
        return math.nan, math.nan
    r = p["q_star"] / y["q_star"]
    return r, r * math.hypot(p["q_star_se"] / p["q_star"], y["q_star_se"] / y["q_star"])


def verdict(r: float) -> str:
    """Met, or missed by the factor beyond TARGET_FACTOR."""
    if not math.isfinite(r):
        return "missed: no ratio (a rate at or below zero)"
    off = max(r, 1.0 / r)
    if off <= TARGET_FACTOR:
        return "met"
    return f"missed: a factor {off:.2f} apart, {off / TARGET_FACTOR:.2f}x beyond {TARGET_FACTOR:g}"


def rows_of(shields, project: list[dict], other: list[dict]) -> list[dict]:
    rows = []
    for tau, p, y in zip(shields, project, other):
        r, r_se = ratio(p, y)
        rows.append({
            "shields": tau, "q_star_project": p["q_star"], "q_star_project_se": p["q_star_se"],
            "q_star_yade": y["q_star"], "q_star_yade_se": y["q_star_se"], "q_ratio": r,
            "q_ratio_se": r_se, "target": verdict(r) if tau >= TARGET_FROM_SHIELDS else "not a target",
            "steady_project": p["steady"], "steady_yade": y["steady"],
            "n_blocks_project": p["n_blocks"], "n_blocks_yade": y["n_blocks"],
            "wall_s_project": p["wall_s"], "wall_s_yade": y["wall_s"]})
    return rows


def figure(out_dir: Path, rows: list[dict]) -> Path:
    fig = Figure(figsize=(5.4, 4.2))
    ax = fig.subplots()
    t = np.logspace(np.log10(0.05), np.log10(1.2), 200)
    ax.plot(t, formulas.meyer_peter_mueller(t), "k-", lw=1, label=r"Meyer-Peter & Müller, 8($\tau^*$-0.047)$^{1.5}$")
    ax.plot(t, formulas.wong_parker(t), "k--", lw=1, label=r"Wong & Parker, 3.97($\tau^*$-0.0495)$^{1.5}$")
    tau = np.array([r["shields"] for r in rows])
    for key, colour, label, shift in (("project", "C3", "project, fluid rans", 0.97),
                                      ("yade", "C0", "YADE HydroForceEngine", 1.03)):
        q = np.array([r[f"q_star_{key}"] for r in rows], dtype=float)
        se = np.array([r[f"q_star_{key}_se"] for r in rows], dtype=float)
        shown = q > 0
        ax.errorbar(tau[shown] * shift, q[shown], yerr=np.minimum(se[shown], 0.999 * q[shown]),
                    fmt="o", color=colour, capsize=2, label=label)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"Shields number $\tau^*$")
    ax.set_ylabel(r"$q^* = q/\sqrt{(s-1) g d^3}$")
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title("uniform 6 mm bed, 3-D: q* (+-1 block s.e.)", fontsize=9)
    fig.tight_layout()
    out_dir.mkdir(parents=True, exist_ok=True)
    png = out_dir / f"{FIGURE}.png"
    fig.savefig(png, dpi=150)
    fig.savefig(out_dir / f"{FIGURE}.pdf")
    return png


def _number(v: float, se: float | None = None) -> str:
    if v is None or not math.isfinite(v):
        return "-"
    return f"{v:.4g}" if se is None or not math.isfinite(se) else f"{v:.4g} ± {se:.2g}"


def differences(config: dict, spec: dict, project: list[dict], other: list[dict],
                beds: dict) -> list[str]:
    """What could not be set alike, each with what it does."""
    re_lo, re_hi = 1000.0, 5000.0
    cd_ratio = [(0.44 + 24.4 / re) / config["material"]["c_d"] for re in (re_hi, re_lo)]
    grid, spun = other[0]["grid"], other[0]["fluid_spinup"]
    z_top = max(y["z_max"] for y in other)
    return [
        f"**Drag coefficient.** YADE's HydroForceEngine 2023.02a computes "
        f"C_D = 0.44 + 24.4/Re_p (Dallavalle) in `action()` and `averageProfile()`; no attribute "
        f"sets a constant or another law (read in pkg/common/HydroForceEngine.cpp). The project "
        f"uses C_D = {config['material']['c_d']:g}. At Re_p = |w| d/nu of "
        f"{re_lo:g}-{re_hi:g} (|w| 0.17-0.83 m/s for 6 mm) YADE's drag is "
        f"{cd_ratio[0]:.2f}-{cd_ratio[1]:.2f} times the project's for the same relative velocity.",
        f"**Fluid velocity a grain sees.** YADE takes the velocity of the cell holding the "
        f"grain's centre; the project applies its drag rule `{settings.drag_rule(config)}`.",
        "**Frozen bottom in the fluid.** YADE's averageProfile() sums every sphere, so the caps of "
        "the frozen bottom above the grid bottom count in its phi and drag profile (the momentum "
        "sink of grains at rest, deep in the bed where U is near zero); the project profiles the "
        "mobile grains only.",
        f"**Fluid time integration.** YADE: fluidResolution over each coupling period in "
        f"{spec['flow']['fluid_dt']:g} s steps with the eddy viscosity lagged and the drag "
        "linearised per cell (taufsi from the cell's mean drag and relative velocity); the "
        "project: one implicit step per coupling period with Newton's linearised eddy flux and the "
        "drag linearised grain by grain. Fluid spin-up, grains held: YADE until the profile "
        f"changes by less than 1e-5 of its maximum in a second of fluid time (at the first "
        f"point {spun['fluid_time']:g} s, last change {spun['relative_change_last_s']:.2g}, "
        f"{'converged' if spun['converged'] else 'NOT converged'}), the project until its "
        "steady residual is below 1e-6.",
        f"**Grid.** Same rule, each on its own bed: YADE {grid['cells']} cells of "
        f"{grid['dz'] * 1e3:.3f} mm from {grid['z_ref'] * 1e3:.2f} mm to {grid['surface'] * 1e3:.1f} mm "
        f"(y_b {grid['y_b'] * 1e3:.2f} mm by the project's packed-bed rule) at the first point.",
        "**Normal contact force.** YADE clips the spring-dashpot normal force at zero "
        "(Law2_ScGeom_ViscElPhys_Basic); LAMMPS's gran/hooke/history as the project uses it "
        "(without limit_damping) lets the dashpot pull a separating pair together: the contacts "
        "are over-damped (damping ratio above 1), so rebounds differ.",
        "**Beds.** Each code's deposition packs its own bed of the same grains, so the beds "
        "differ grain by grain and in packing: " + "; ".join(
            f"{name} bed {b['thickness_d']:.2f} d from the grid bottom to y_b, solid fraction "
            f"{b['phi_bulk']:.3f} inside it, the highest cell at phi_max {spec['flow']['phi_max']:g} "
            f"(where the mixing length starts) {b['packed_top_below_y_b_d']:.2f} d below y_b"
            for name, b in beds.items()).replace("yade bed", "YADE bed")
        + " (mobile grains, the same slab measure for both).",
        "**Grains above the water.** YADE applies no buoyancy or drag to a grain whose centre is "
        "above the free surface; the project's submerged weight applies at any height. The "
        f"highest centre in YADE's samples was {z_top * 1e3:.1f} mm, the surface at "
        f"{grid['surface'] * 1e3:.1f} mm.",
    ]


def write(out_dir: Path, config: dict, spec: dict, shields, schedule, project: list[dict],
          other: list[dict], cost: dict, bed: dict) -> dict:
    rows = rows_of(shields, project, other)
    revisions = sorted({p.get("git_revision") or "unknown" for p in project})
    provenance = {
        "git_revision": revisions[0] if len(revisions) == 1 else revisions,
        "lammps_version": project[0].get("lammps_version"),
        "plugin_version": project[0].get("plugin_version"),
        "yade_version": other[0].get("yade_version"), "drag_rule": settings.drag_rule(config),
        "date": datetime.date.today().isoformat(), "machine": platform.node(),
        "cpu_count": os.cpu_count(), "command": cost["command"]}
    data = {"rows": rows, "provenance": provenance,
            "schedule": {"spinup_s": schedule.spinup, "window_s": schedule.window,
                         "sample_s": schedule.sample},
            "settings": {"project_overrides": settings.overrides(config["flow"]["hindrance"], schedule),
                         "yade_spec": spec},
            "project_points": project, "yade_points": other,
            "yade_bed": {k: bed.get(k) for k in ("settle_time", "settle_wall_s", "ke_ratio_max")},
            "beds": bed["packings"],
            "cost": cost}
    out_dir.mkdir(parents=True, exist_ok=True)
    write_json(out_dir / JSON_FILE, data)
    figure(out_dir, rows)
    (out_dir / "README.md").write_text(readme(config, spec, rows, data))
    return data


def summary_lines(rows: list[dict]) -> list[str]:
    lines = [f"{'Shields':>8} {'q* project':>18} {'q* YADE':>18} {'ratio':>14}  target"]
    for r in rows:
        lines.append(f"{r['shields']:>8g} {_number(r['q_star_project'], r['q_star_project_se']):>18} "
                     f"{_number(r['q_star_yade'], r['q_star_yade_se']):>18} "
                     f"{_number(r['q_ratio'], r['q_ratio_se']):>14}  {r['target']}")
    return lines


def readme(config: dict, spec: dict, rows: list[dict], data: dict) -> str:
    prov, cost, sched = data["provenance"], data["cost"], data["schedule"]
    est = cost["estimate"]
    table = ["| Shields | q* project | q* YADE | project / YADE | target (factor 1.5 from 0.2) |",
             "|---|---|---|---|---|"]
    for r in rows:
        table.append(f"| {r['shields']:g} | {_number(r['q_star_project'], r['q_star_project_se'])} | "
                     f"{_number(r['q_star_yade'], r['q_star_yade_se'])} | "
                     f"{_number(r['q_ratio'], r['q_ratio_se'])} | {r['target']} |")
    unsteady = [f"{r['shields']:g} ({', '.join(k for k in ('project', 'yade') if not r['steady_' + k])})"
                for r in rows if not (r["steady_project"] and r["steady_yade"])]
    settings_table = ["| setting | project (`fluid rans`) | YADE 2023.02a HydroForceEngine |",
                      "|---|---|---|"]
    settings_table += [f"| {a} | {b} | {c} |" for a, b, c in settings.settings_rows(config, spec)]
    targets = [r for r in rows if r["shields"] >= TARGET_FROM_SHIELDS]
    met = sum(r["target"] == "met" for r in targets)
    project_walls = ", ".join(f"{r['wall_s_project']:.0f}" for r in rows)
    yade_walls = ", ".join(f"{r['wall_s_yade']:.0f}" for r in rows)
    lines = [
        "# Peer comparison: `fluid rans` against YADE's HydroForceEngine",
        "",
        *(["**A smoke run (`--smoke`): the pipeline and its cost, not a result.**", ""]
          if "--smoke" in prov["command"] else []),
        "Written by `bench/peer/compare.py` (settings in `bench/peer/settings.py`, YADE's side in "
        "`bench/peer/yade_rans.py`): the uniform 6 mm 3-D bed of "
        "`bench/configs/uniform_6mm_3d.toml`, the project's `fluid rans` and YADE's "
        "HydroForceEngine with its own two-way coupled 1-D fluid (`fluidResolution`, the "
        "volume-averaged momentum balance with the Li & Sawamoto mixing length of Maurin et al. "
        "2015, Phys. Fluids 27, 113302), each code on a bed packed by its own deposition, "
        f"{sched['spinup_s']:g} s of spin-up and a {sched['window_s']:g} s window per point, "
        f"sampled every {sched['sample_s']:g} s.",
        "",
        f"Command: `.venv/bin/python {prov['command']}`; revision {prov['git_revision']}, "
        f"LAMMPS {prov['lammps_version']}, plugin {prov['plugin_version']}, YADE "
        f"{prov['yade_version']}; {prov['date']} on {prov['machine']} ({prov['cpu_count']} cores).",
        "",
        "## Result",
        "",
        "q* = q / sqrt((s - 1) g d^3), q = sum V v_x / (L W) over the mobile grains, mean over "
        "the window ± its Flyvbjerg-Petersen block standard error (`mbs.post.steady`, the same "
        "function for both codes; the project's series from its own `mbs post`). The ratio's "
        "error is propagated to first order.",
        "",
        *table,
        "",
        f"Target, q* within a factor {TARGET_FACTOR:g} of YADE's at Shields >= "
        f"{TARGET_FROM_SHIELDS:g}: **{'met' if met == len(targets) else 'missed'}** at "
        f"{met} of {len(targets)} points.",
        "",
        ("Windows a linear trend marks as not steady (mbs.post.steady): " + "; ".join(unsteady) + "."
         if unsteady else "Every window is steady by the project's trend test (mbs.post.steady)."),
        "",
        f"![q* against Shields]({FIGURE}.png)",
        "",
        "*q* against the Shields number, ±1 block standard error (the two codes' points drawn 3 % "
        "left and right of their Shields number), with Meyer-Peter & Müller and Wong & Parker "
        "(mbs.post.formulas); a rate at or below zero is not drawn.*",
        "",
        "## Settings, side by side",
        "",
        *settings_table,
        "",
        "## What differs",
        "",
        *[f"- {d}" for d in differences(config, spec, data["project_points"], data["yade_points"],
                                        data["beds"])],
        "",
        "## Cost",
        "",
        f"{cost['total_wall_s'] / 60:.1f} min of wall time on {cost['cores']} cores for the "
        "invocation that wrote this page (a resumed one counts only what it ran; estimate "
        f"{est['total_s'] / 60:.1f} min): the project's sweep {cost['project_wall_s'] / 60:.1f} min "
        f"(runs of {project_walls} s), YADE "
        f"{cost['yade_wall_s'] / 60:.1f} min (deposition {data['yade_bed']['settle_wall_s'] or 0:.0f} s "
        f"for {data['yade_bed']['settle_time'] or 0:.2g} s simulated; runs of "
        f"{yade_walls} s).",
        "",
    ]
    return "\n".join(lines)
