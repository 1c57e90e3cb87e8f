"""The peer ablation's results folder, all written from one run of bench/peer/compare.py:
ablation.json (one row per bed, variant and Shields number; the settings, the beds, the
provenance, the cost), fig_ablation.png/.pdf (q* of both codes, and the ratio of every variant)
and README.md (the tables, which differences carry the gap, every model difference read in
YADE's source, the cost)."""

from __future__ import annotations

import datetime
import math
import os
import platform
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from mbs.post import formulas
from mbs.post.onset import moves
from mbs.post.tables import write_json

import settings
import variants as ablation

TARGET_FACTOR = 1.3            # the target: every switch as YADE's within this factor ...
TARGET_FROM_SHIELDS = 0.15     # ... at Shields numbers from this one up, and below it both
                               # codes moving or both at rest
JSON_FILE = "ablation.json"
FIGURE = "fig_ablation"
# YADE 2023.02a's sources as read: pkg/common/HydroForceEngine.cpp and pkg/dem/ViscoelasticPM.cpp,
# line numbers of the 2025.2.0 tree (github c61292558/yade4deepin), whose ChangeLog records no
# change to HydroForceEngine after 2022.01a; the installed 2023.02a library exports the same
# member functions (computeZbedIndex, computePoreLength, computePhiPartAverageOverTime)
HFE = "HydroForceEngine.cpp"
VEPM = "ViscoelasticPM.cpp"


def ratio(p: dict, y: dict) -> tuple[float, float]:
    """q*_project / q*_YADE and its standard error (first-order propagation); nan when either
    rate is at or below zero."""
    if not (y["q_star"] > 0 and p["q_star"] > 0):
        return math.nan, math.nan
    r = p["q_star"] / y["q_star"]
    return r, r * math.hypot(p["q_star_se"] / p["q_star"], y["q_star_se"] / y["q_star"])


def rows_of(plan, project: dict, other: dict) -> list[dict]:
    """One row per (bed, variant, shields): the project's q*, YADE's on the same bed, the ratio."""
    rows = []
    for bed, variant, tau in plan.project_points():
        p, y = project[(bed, variant, tau)], other[(bed, tau)]
        r, r_se = ratio(p, y)
        rows.append({
            "bed": bed, "variant": variant, "shields": tau,
            "q_star_project": p["q_star"], "q_star_project_se": p["q_star_se"],
            "q_star_yade": y["q_star"], "q_star_yade_se": y["q_star_se"],
            "q_ratio": r, "q_ratio_se": r_se,
            "moves_project": bool(moves(p["q_star"], p["q_star_se"])),
            "moves_yade": bool(moves(y["q_star"], y["q_star_se"])),
            "steady_project": p["steady"], "steady_yade": y["steady"],
            "n_blocks_project": p["n_blocks"], "n_blocks_yade": y["n_blocks"],
            "validity_project": p.get("validity"),
            "wall_s_project": p["wall_s"], "wall_s_yade": y["wall_s"]})
    return rows


def _row(rows: list[dict], bed: str, variant: str, tau: float) -> dict | None:
    return next((r for r in rows if (r["bed"], r["variant"], r["shields"]) == (bed, variant, tau)),
                None)


def effects(rows: list[dict]) -> list[dict]:
    """Each switch alone against the project as today on the project's bed: q*_switch / q*_today
    with its error, per Shields number."""
    out = []
    for r in rows:
        if r["bed"] != ablation.PROJECT_BED or r["variant"] == ablation.TODAY.name:
            continue
        base = _row(rows, r["bed"], ablation.TODAY.name, r["shields"])
        if base is None:
            continue
        f, f_se = ratio({"q_star": r["q_star_project"], "q_star_se": r["q_star_project_se"]},
                        {"q_star": base["q_star_project"], "q_star_se": base["q_star_project_se"]})
        out.append({"variant": r["variant"], "shields": r["shields"], "factor": f,
                    "factor_se": f_se})
    return out


def targets(rows: list[dict]) -> list[dict]:
    """Per bed, the every-switch variant against the target: within TARGET_FACTOR of YADE from
    TARGET_FROM_SHIELDS up; below it both codes moving (the detection rule) or both at rest."""
    out = []
    for bed in ablation.BEDS:
        mine = [r for r in rows if r["bed"] == bed and r["variant"] == ablation.ALL.name]
        if not mine:
            continue
        points = []
        for r in mine:
            if r["shields"] >= TARGET_FROM_SHIELDS:
                met = math.isfinite(r["q_ratio"]) and \
                    max(r["q_ratio"], 1.0 / r["q_ratio"]) <= TARGET_FACTOR
            else:
                met = r["moves_project"] == r["moves_yade"]
            points.append({"shields": r["shields"], "met": met})
        out.append({"bed": bed, "points": points, "met": all(p["met"] for p in points)})
    return out


def carriers(effect_rows: list[dict]) -> list[tuple[str, float, int]]:
    """(switch, geometric-mean factor on the project's q* from TARGET_FROM_SHIELDS up, points)
    of each switch alone, the largest change first."""
    by = {}
    for e in effect_rows:
        if e["variant"] == ablation.ALL.name:
            continue
        if e["shields"] >= TARGET_FROM_SHIELDS and math.isfinite(e["factor"]):
            by.setdefault(e["variant"], []).append(math.log(e["factor"]))
    means = [(name, math.exp(sum(v) / len(v)), len(v)) for name, v in by.items()]
    return sorted(means, key=lambda m: -abs(math.log(m[1])))


# ---------------------------------------------------------------- figure

def figure(out_dir: Path, rows: list[dict], yade_rows: dict) -> Path:
    fig = Figure(figsize=(10.0, 4.2))
    ax_q, ax_r = fig.subplots(1, 2)
    t = np.logspace(np.log10(0.07), np.log10(1.0), 200)
    ax_q.plot(t, formulas.meyer_peter_mueller(t), "k-", lw=1, label="Meyer-Peter & Müller")
    ax_q.plot(t, formulas.wong_parker(t), "k--", lw=1, label="Wong & Parker")
    names = list(dict.fromkeys(r["variant"] for r in rows))
    colours = {n: f"C{i}" for i, n in enumerate(names)}
    markers = {ablation.PROJECT_BED: "o", ablation.YADE_BED: "s"}
    for bed, points in yade_rows.items():
        tau = np.array(sorted(points))
        q = np.array([points[x][0] for x in tau])
        se = np.array([points[x][1] for x in tau])
        shown = q > 0
        ax_q.errorbar(tau[shown], q[shown], yerr=np.minimum(se[shown], 0.999 * q[shown]),
                      fmt=markers[bed], mfc="none", color="k", capsize=2, ms=7,
                      label=f"YADE, {bed} bed")
    series = list(dict.fromkeys((r["bed"], r["variant"]) for r in rows))
    for k, (bed, name) in enumerate(series):
        mine = sorted((r for r in rows if (r["bed"], r["variant"]) == (bed, name)),
                      key=lambda r: r["shields"])
        # each series a little left or right of its Shields number, so that none hides another
        tau = np.array([r["shields"] for r in mine]) * (1.0 + 0.02 * (k - 0.5 * (len(series) - 1)))
        q = np.array([r["q_star_project"] for r in mine], dtype=float)
        se = np.array([r["q_star_project_se"] for r in mine], dtype=float)
        shown = q > 0
        label = f"{name}, {bed} bed"
        if name in (ablation.TODAY.name, ablation.ALL.name):
            ax_q.errorbar(tau[shown], q[shown], yerr=np.minimum(se[shown], 0.999 * q[shown]),
                          fmt=markers[bed] + "-", color=colours[name], capsize=2, ms=4, lw=0.8,
                          label=label)
        ratio_ = np.array([r["q_ratio"] for r in mine], dtype=float)
        ratio_se = np.array([r["q_ratio_se"] for r in mine], dtype=float)
        ok = np.isfinite(ratio_)
        ax_r.errorbar(tau[ok], ratio_[ok], yerr=np.minimum(ratio_se[ok], 0.999 * ratio_[ok]),
                      fmt=markers[bed] + "-", color=colours[name], capsize=2, ms=4, lw=0.8,
                      label=label)
    for ax in (ax_q, ax_r):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(r"Shields number $\tau^*$")
    ax_r.axhspan(1.0 / TARGET_FACTOR, TARGET_FACTOR, color="0.9", zorder=0)
    ax_r.axhline(1.0, color="0.5", lw=0.8)
    ax_q.set_ylabel(r"$q^* = q/\sqrt{(s-1) g d^3}$")
    ax_r.set_ylabel(r"$q^*_{project} / q^*_{YADE}$ (same bed)")
    ax_q.legend(fontsize=6, loc="lower right")
    ax_r.legend(fontsize=6, loc="lower right", ncol=2)
    ax_q.set_title("q* (+-1 block s.e.)", fontsize=9)
    ax_r.set_title(f"ratio per variant; band: within a factor {TARGET_FACTOR:g}", fontsize=9)
    fig.tight_layout()
    out_dir.mkdir(parents=True, exist_ok=True)
    png = out_dir / f"{FIGURE}.png"
    fig.savefig(png, dpi=150)
    fig.savefig(out_dir / f"{FIGURE}.pdf")
    return png


# ---------------------------------------------------------------- what differs

def _number(v, se=None) -> str:
    if v is None or not math.isfinite(v):
        return "-"
    return f"{v:.3g}" if se is None or not math.isfinite(se) else f"{v:.3g} ± {se:.2g}"


def differences(config: dict, spec: dict, shared: dict, first_yade: dict) -> list[str]:
    """Every difference of the two models read in YADE's source, the switch that sets it where
    there is one (bench/peer/variants.py), with file and line."""
    re_lo, re_hi = 1000.0, 5000.0
    cd = config["material"]["c_d"]
    cd_ratio = [(0.44 + 24.4 / re) / cd for re in (re_hi, re_lo)]
    grid, spun = first_yade["grid"], first_yade["fluid_spinup"]
    packings = shared["packings"]
    s, c_m = spec["material"]["s"], spec["material"]["c_m"]
    g_factor = (s - 1.0) / (s + c_m - 1.0)          # the comparison's gravity in YADE, over g
    dry_over_submerged = (s + c_m) / (s + c_m - 1.0)
    return [
        "**Normal contact force** (switch `limit_damping`). YADE's Law2_ScGeom_ViscElPhys_Basic "
        f"sets a negative spring-dashpot force to zero ({VEPM}:130-139); LAMMPS's "
        "gran/hooke/history and granular let the dashpot pull a separating pair together "
        "unless `limit_damping` (contacts.limit_damping). With the pair damping ratio 1.84 "
        "(alpha_cn 1.3) a pulled pair never leaves contact on its own (tests/head_on.py).",
        f"**Tangential force at slip** (no switch). YADE compares the elastic shear force alone "
        f"with mu F_n: when it slips, the elastic part is scaled to mu F_n and the tangential "
        f"dashpot dropped; when it sticks, the dashpot is added on top, so the tangential force "
        f"may exceed mu F_n ({VEPM}:154-165). LAMMPS caps spring plus dashpot at mu |F_n| "
        "(pair_gran_hooke_history.cpp, the shear history rescaled), and without "
        "limit_damping the cap is mu |F_n| also while F_n pulls.",
        f"**Drag coefficient** (switch `cd_law`). HydroForceEngine applies "
        f"0.5 rho pi r^2 (0.44 |w| + 24.4 nu / d) w, i.e. C_D = 0.44 + 24.4/Re_p at the grain's "
        f"relative speed |w| ({HFE}:100-103 in action(), 211-212 in averageProfile()); no "
        "attribute sets another law. Its comment calls it Dallavalle's, which is "
        "(0.63 + 4.8 Re_p^-1/2)^2 (0.61 at Re_p 1000, against 0.46): the key's value names "
        f"what the source computes. The project uses the constant C_D = {cd:g}; at Re_p "
        f"{re_lo:g}-{re_hi:g} (|w| 0.17-0.83 m/s for 6 mm) YADE's drag is "
        f"{cd_ratio[0]:.2f}-{cd_ratio[1]:.2f} times the project's.",
        f"**Fluid velocity a grain sees** (switch `drag_centre`). YADE takes vxFluid[p + 1], the "
        f"velocity of the cell p holding the centre ({HFE}:91-98); the project's default "
        f"`{settings.drag_rule(config)}` rule integrates the drag over the frontal area, each "
        "slice at its own cell's velocity; `centre` is YADE's rule (Column::velocity_at).",
        f"**Where a grain's momentum goes in the fluid** (no switch). YADE's averageProfile() "
        f"evaluates each sphere's drag at its centre cell and spreads it over every cell the "
        f"sphere overlaps by the slice volume in that cell ({HFE}:192-265): the sink of cell i "
        "is sum_k (V_ki / V_k) f_k / V_cell. The project's `drag centre` puts a grain's whole "
        "sink into the cell of its centre (fix_mbs_flow.cpp, profile_fluid, "
        "`drag[k_centre]`, l. 860-863 at c407ee1); `frontal` and `volume` spread it, each part "
        "at its own cell's velocity. So the switch `drag_centre` gives YADE's drag on the "
        "grains but not YADE's profile of their sink (cells of 0.25 d: a grain spans 4-5).",
        f"**The sink's linearisation** (no switch). YADE turns the spread drag into "
        f"taufsi = max(0, min(n <f> / (rho |u_f - <v_p>|), 1/(10 dt_f))), |u_f - <v_p>| >= "
        f"1e-5 m/s, and solves rho taufsi (u_f - <v_p>) implicitly with taufsi held through the "
        f"coupling period ({HFE}:567-597, 869-875): a cell whose grains outrun its fluid on "
        "average (a negative mean drag) gives the fluid no momentum at all, and the lowest "
        "cell never has a sink (taufsi[0] = 0). The project feeds each grain's drag and its "
        "derivative in U (Column::advance: the drag at the new profile, either sign).",
        f"**Frozen bottom in the solid fraction** (switch `profile_bottom`). averageProfile() "
        f"loops over every body ({HFE}:192), so the frozen spheres' caps above zRef count in "
        f"phiPart (with no drag: their centres lie below zRef, {HFE}:207): eps and the hindrance "
        "of the lowest cells. The project profiles the fix's group, the mobile grains.",
        f"**Where the mixing length starts** (the same rule; a detail). Both integrate "
        f"kappa (phi_max - phi)/phi_max dz upwards with phi taken as phi_max below the highest "
        f"cell that reaches phi_max ({HFE}:645-660; mbs_flow_column.cpp, update_closure, "
        "l. 88-96). YADE lets that highest cell itself in with its phi above phi_max, a "
        "negative increment; the project counts it as phi_max. YADE's search for the cell "
        f"starts one past the last cell ({HFE}:651-653): with an even nCell that slot is stale "
        "heap memory, and a stale value >= phiMax takes the whole column for packed bed, no "
        "eddy viscosity anywhere, the fluid accelerating freely (found on the project's bed, "
        "176 cells; yade_rans.py keeps the slot 0 and stops a run whose column stays laminar, "
        "or that has no packed cell). With phi_max {spec['flow']['phi_max']:g} near the beds' bulk fraction "
        "the highest packed cell depends on the bed grain by grain: "
        + "; ".join(f"{name} bed {b['packed_top_below_y_b_d']:.2f} d below y_b (bulk "
                    f"{b['phi_bulk']:.3f})" for name, b in packings.items()) + ".",
        f"**Viscous stress** (no switch). YADE: eps d/dz[nu d(eps u_f + phi <v_p>)/dz], the "
        f"mixture's shear rate, plus d/dz[eps nu_t du_f/dz] ({HFE}:839-866); the project: "
        "d/dz[eps (nu + nu_t) dU/dz] (Column::update_closure, tau_face). They differ where "
        "nu_t vanishes (the packed bed, where the drag dominates) and where the grains shear.",
        f"**Fluid time integration** (no switch). YADE: fluidResolution over each coupling period "
        f"in {spec['flow']['fluid_dt']:g} s steps, the eddy viscosity from the last step "
        f"({HFE}:755-773); the project: one backward-Euler step of {spec['flow']['coupling_every']} "
        "DEM steps with Newton's linearised eddy flux. Fluid spin-up, grains held: YADE until the "
        "profile changes by less than 1e-5 of its maximum in a second of fluid time (at the "
        f"first point {spun['fluid_time']:g} s, last change {spun['relative_change_last_s']:.2g}), "
        "the project until its steady residual is below 1e-6.",
        f"**Forces outside the grid** (no switch; not reached). YADE applies drag and buoyancy "
        f"only to a grain whose centre lies in a cell, 0 <= p < nCell ({HFE}:92): above the "
        "grid's last cell or below zRef a grain has its weight alone (with the comparison's "
        f"gravity {g_factor:.3f} g and inertial density, {dry_over_submerged:.2f} times its "
        "submerged weight). The project applies the submerged weight at any height. The "
        f"highest centre in YADE's samples was {first_yade['z_max'] * 1e3:.1f} mm, the surface "
        f"at {grid['surface'] * 1e3:.1f} mm.",
        f"**Lift** (switch `lift`, the same here). HydroForceEngine's lift 0.5 rho C_L pi r^2 "
        f"(w_top^2 - w_bottom^2) from the cells floor(r/dz) above and below the centre "
        f"({HFE}:106-113, C_L 0.2) is off in this comparison (lift = False); the project has "
        "none.",
        "**Fluctuations and hindrance** (the same). YADE velFluct = False, the project "
        f"flow.turbulence = false; expoRZ = flow.hindrance = {spec['flow']['hindrance']:g} "
        f"(YADE would read phi at the centre's cell, {HFE}:102).",
        f"**Time step** (switch `dt`). YADE runs at {settings.YADE_DT_FACTOR:g} of the project's "
        "step: at the project's, a grain in a pocket of the frozen bottom kept jiggling and "
        "YADE's deposition never settled.",
        f"**Grid.** The same rule on each bed: YADE's first point {grid['cells']} cells of "
        f"{grid['dz'] * 1e3:.3f} mm from {grid['z_ref'] * 1e3:.2f} mm to "
        f"{grid['surface'] * 1e3:.1f} mm (y_b {grid['y_b'] * 1e3:.2f} mm by the project's "
        "packed-bed rule).",
    ]


# ---------------------------------------------------------------- the page

def _series_cells(rows: list[dict], shields, value: str) -> list[tuple[str, str, list[str]]]:
    """(bed, variant, one cell per Shields number of `value` +- its error) of every series."""
    out = []
    for bed, name in dict.fromkeys((r["bed"], r["variant"]) for r in rows):
        cells = [(_number(r[value], r[value + "_se"]) if (r := _row(rows, bed, name, t)) else "")
                 for t in shields]
        out.append((bed, name, cells))
    return out


def ratio_table(rows: list[dict], shields) -> list[str]:
    lines = ["| bed | variant | " + " | ".join(f"{t:g}" for t in shields) + " |",
             "|---|---|" + "---|" * len(shields)]
    lines += [f"| {bed} | {name} | " + " | ".join(cells) + " |"
              for bed, name, cells in _series_cells(rows, shields, "q_ratio")]
    return lines


def rate_table(rows: list[dict], shields) -> list[str]:
    lines = ["| code | bed | variant | " + " | ".join(f"{t:g}" for t in shields) + " |",
             "|---|---|---|" + "---|" * len(shields)]
    for bed in ablation.BEDS:
        cells = [(_number(r["q_star_yade"], r["q_star_yade_se"]) if (r := next(
            (r for r in rows if r["bed"] == bed and r["shields"] == t), None)) else "")
            for t in shields]
        if any(cells):
            lines.append(f"| YADE | {bed} | - | " + " | ".join(cells) + " |")
    lines += [f"| project | {bed} | {name} | " + " | ".join(cells) + " |"
              for bed, name, cells in _series_cells(rows, shields, "q_star_project")]
    return lines


def effect_table(effect_rows: list[dict], shields) -> list[str]:
    if not effect_rows:
        return ["(no switch ran alone)"]
    lines = ["| variant | " + " | ".join(f"{t:g}" for t in shields) + " |",
             "|---|" + "---|" * len(shields)]
    for name in dict.fromkeys(e["variant"] for e in effect_rows):
        cells = []
        for t in shields:
            e = next((e for e in effect_rows if (e["variant"], e["shields"]) == (name, t)), None)
            cells.append(_number(e["factor"], e["factor_se"]) if e else "")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return lines


def gap_lines(rows: list[dict], effect_rows: list[dict], shields) -> list[str]:
    """Which differences carry the gap: the switches by their factor, and the beds' share."""
    lines = []
    ranked = carriers(effect_rows)
    if ranked:
        lines.append(f"Each switch alone on the project's bed, by the geometric mean of its "
                     f"factor on the project's q* at Shields >= {TARGET_FROM_SHIELDS:g}: " +
                     "; ".join(f"`{n}` x{f:.2f} ({k} points)" for n, f, k in ranked) + ".")
    today = [r for r in rows if r["variant"] == ablation.TODAY.name]
    for t in shields:
        own = [_row(today, b, ablation.TODAY.name, t) for b in ablation.BEDS]
        if None in own:
            continue
        proj_bed = ratio({"q_star": own[0]["q_star_project"], "q_star_se": own[0]["q_star_project_se"]},
                         {"q_star": own[1]["q_star_project"], "q_star_se": own[1]["q_star_project_se"]})
        yade_bed = ratio({"q_star": own[0]["q_star_yade"], "q_star_se": own[0]["q_star_yade_se"]},
                         {"q_star": own[1]["q_star_yade"], "q_star_se": own[1]["q_star_yade_se"]})
        lines.append(f"The beds at Shields {t:g}: q* on the project's bed over q* on YADE's, "
                     f"project (as today) {_number(*proj_bed)}, YADE {_number(*yade_bed)}.")
    return lines


def target_lines(target_rows: list[dict]) -> list[str]:
    lines = []
    for t in target_rows:
        missed = [f"{p['shields']:g}" for p in t["points"] if not p["met"]]
        lines.append(f"- {t['bed']} bed, every switch as YADE's: **{'met' if t['met'] else 'missed'}**"
                     + (f" (missed at Shields {', '.join(missed)})" if missed else ""))
    return lines or ["- the every-switch variant did not run"]


def write(out_dir: Path, config: dict, spec: dict, plan, project: dict, other: dict, cost: dict,
          shared: dict) -> dict:
    rows = rows_of(plan, project, other)
    effect_rows = effects(rows)
    revisions = sorted({p.get("git_revision") or "unknown" for p in project.values()})
    first = next(iter(project.values()))
    provenance = {
        "git_revision": revisions[0] if len(revisions) == 1 else revisions,
        "lammps_version": first.get("lammps_version"), "plugin_version": first.get("plugin_version"),
        "yade_version": next(iter(other.values())).get("yade_version"),
        "date": datetime.date.today().isoformat(), "machine": platform.node(),
        "cpu_count": os.cpu_count(), "command": cost["command"]}
    data = {
        "same_bed": all(shared["same_grains"].values()),
        "rows": rows, "effects": effect_rows, "targets": targets(rows),
        "variants": [{"name": v.name, "label": v.label, "beds": list(v.beds),
                      "sets": list(v.sets(config))} for v in plan.variants],
        "switches": [{"name": s.name, "yade": s.yade, "sets": list(s.sets(config)),
                      "alone": s.alone} for s in ablation.SWITCHES],
        "provenance": provenance,
        "schedule": {"spinup_s": plan.schedule.spinup, "window_s": plan.schedule.window,
                     "sample_s": plan.schedule.sample},
        "settings": {"project_overrides": settings.overrides(plan.hindrance, plan.schedule),
                     "yade_spec": spec},
        "beds": shared,
        "project_points": [{"bed": b, "variant": v, "shields": t, **p}
                           for (b, v, t), p in project.items()],
        "yade_points": [{"bed": b, "shields": t, **y} for (b, t), y in other.items()],
        "cost": cost}
    out_dir.mkdir(parents=True, exist_ok=True)
    write_json(out_dir / JSON_FILE, data)
    yade_rows = {}
    for (bed, t), y in other.items():
        yade_rows.setdefault(bed, {})[t] = (y["q_star"], y["q_star_se"])
    figure(out_dir, rows, yade_rows)
    (out_dir / "README.md").write_text(readme(config, spec, plan, data, next(iter(other.values()))))
    return data


def summary_lines(rows: list[dict]) -> list[str]:
    lines = [f"{'bed':>8} {'variant':>15} {'Shields':>7} {'q* project':>16} {'q* YADE':>16} "
             f"{'ratio':>14}"]
    for r in rows:
        lines.append(f"{r['bed']:>8} {r['variant']:>15} {r['shields']:>7g} "
                     f"{_number(r['q_star_project'], r['q_star_project_se']):>16} "
                     f"{_number(r['q_star_yade'], r['q_star_yade_se']):>16} "
                     f"{_number(r['q_ratio'], r['q_ratio_se']):>14}")
    return lines


def readme(config: dict, spec: dict, plan, data: dict, first_yade: dict) -> str:
    prov, cost, sched, rows = data["provenance"], data["cost"], data["schedule"], data["rows"]
    shields = list(plan.shields)
    est = cost["estimate"]
    unsteady = [f"{r['bed']}/{r['variant']} {r['shields']:g} "
                f"({', '.join(k for k in ('project', 'yade') if not r['steady_' + k])})"
                for r in rows if not (r["steady_project"] and r["steady_yade"])]
    suspect = [f"{r['bed']}/{r['variant']} {r['shields']:g}" for r in rows
               if r.get("validity_project") == "suspect"]
    settings_table = ["| setting | project (`fluid rans`) | YADE 2023.02a HydroForceEngine |",
                      "|---|---|---|"]
    settings_table += [f"| {a} | {b} | {c} |" for a, b, c in settings.settings_rows(config, spec)]
    switches = ["| switch | what YADE does | project override |", "|---|---|---|"]
    switches += [f"| `{s['name']}` | {s['yade']} | `{' '.join(s['sets'])}`"
                 + ("" if s["alone"] else " (the project's default: not run alone)") + " |"
                 for s in data["switches"]]
    same = data["beds"]["same_grains"]
    yade_dep = data["beds"]["yade_deposit"]
    lines = [
        "# Peer ablation: `fluid rans` against YADE's HydroForceEngine on the same grains",
        "",
        *(["**A smoke run (`--smoke`): the pipeline and its cost, not a result.**", ""]
          if "--smoke" in prov["command"] else []),
        "Written by `bench/peer/compare.py` (settings in `bench/peer/settings.py`, the switches "
        "in `bench/peer/variants.py`, the shared beds by `bench/peer/beds.py`, YADE's side in "
        "`bench/peer/yade_rans.py`): the uniform 6 mm 3-D bed of "
        "`bench/configs/uniform_6mm_3d.toml`, the project's `fluid rans` and YADE's "
        "HydroForceEngine with its own two-way coupled 1-D fluid (`fluidResolution`, Maurin et al. "
        "2015, Phys. Fluids 27, 113302). Two beds, each run by both codes: the project's "
        "(`mbs pack`, exported to YADE) and YADE's deposition (imported as a project pack "
        f"directory); {sched['spinup_s']:g} s of spin-up and a {sched['window_s']:g} s window "
        f"per run, sampled every {sched['sample_s']:g} s"
        + (f": {cost['windows']}." if cost.get("windows", "--smoke") != "--smoke" else "."),
        "",
        f"Command: `.venv/bin/python {prov['command']}`; revision {prov['git_revision']}, "
        f"LAMMPS {prov['lammps_version']}, plugin {prov['plugin_version']}, YADE "
        f"{prov['yade_version']}; {prov['date']} on {prov['machine']} ({prov['cpu_count']} cores).",
        "",
        f"Same grains: {'yes' if data['same_bed'] else 'NO'} (`same_bed` in {JSON_FILE}: YADE's "
        "input bed file and the project's bed.data hold the same centres and diameters, "
        + ", ".join(f"{b} bed {'yes' if v else 'no'}" for b, v in same.items()) + ").",
        "",
        "## The switches",
        "",
        *switches,
        "",
        "## Result",
        "",
        "q* = q / sqrt((s - 1) g d^3), q = sum V v_x / (L W) over the mobile grains, mean over "
        "the window ± its Flyvbjerg-Petersen block standard error (`mbs.post.steady`, the same "
        "function for both codes; the project's series from its own `mbs post`). Ratios: the "
        "project's q* over YADE's on the same bed, the error propagated to first order.",
        "",
        "### project / YADE, per variant and Shields number",
        "",
        *ratio_table(rows, shields),
        "",
        "### q* of every run",
        "",
        *rate_table(rows, shields),
        "",
        "### Each switch alone (and all together): its factor on the project's q* (the "
        "project's bed, over the project as today)",
        "",
        *effect_table(data["effects"], shields),
        "",
        "### Which differences carry the gap",
        "",
        *gap_lines(rows, data["effects"], shields),
        "",
        f"Target (every switch as YADE's within a factor {TARGET_FACTOR:g} of YADE at Shields "
        f">= {TARGET_FROM_SHIELDS:g}; below it both codes moving by the detection rule, or both "
        "at rest):",
        "",
        *target_lines(data["targets"]),
        "",
        ("Windows a linear trend marks as not steady (mbs.post.steady): " + "; ".join(unsteady) + "."
         if unsteady else "Every window is steady by the project's trend test (mbs.post.steady)."),
        *(["", "Runs marked suspect (outside the model's validity, run.json): "
           + ", ".join(suspect) + "."] if suspect else []),
        "",
        f"![q* and the ratios]({FIGURE}.png)",
        "",
        "*Left: q* against the Shields number, ±1 block standard error, YADE (open) and the "
        "project as today and with every switch as YADE's, with Meyer-Peter & Müller and Wong & "
        "Parker (mbs.post.formulas). Right: the ratio project / YADE on the same bed for every "
        f"variant, the band a factor {TARGET_FACTOR:g}. The project's series are drawn up to 2 % "
        "left and right of their Shields number; a rate at or below zero is not drawn.*",
        "",
        "## The beds",
        "",
        *[f"- {name}: {b['thickness_d']:.2f} d from the grid bottom to y_b, solid fraction "
          f"{b['phi_bulk']:.3f} inside it, the highest cell at phi_max "
          f"{spec['flow']['phi_max']:g} {b['packed_top_below_y_b_d']:.2f} d below y_b (mobile "
          "grains, bench/peer/bed_rule.py)" for name, b in data["beds"]["packings"].items()],
        f"- YADE's deposition settled in {yade_dep['settle_time'] or 0:.2g} s simulated "
        f"({yade_dep['settle_wall_s'] or 0:.0f} s wall).",
        "- YADE's fluid spin-up over each bed, grains held (until the profile changes by less "
        "than 1e-5 of its maximum in a second of fluid time, at most 200 s): "
        + "; ".join(f"{p['bed']} bed, Shields {p['shields']:g}: "
                    f"{p['fluid_spinup']['fluid_time']:g} s, last change "
                    f"{p['fluid_spinup']['relative_change_last_s']:.2g}"
                    + ("" if p["fluid_spinup"]["converged"] else " (not converged)")
                    for p in data["yade_points"]) + ".",
        "",
        "## Settings, side by side",
        "",
        *settings_table,
        "",
        "## What differs (read in YADE 2023.02a's source)",
        "",
        "File and line: `pkg/common/HydroForceEngine.cpp` and `pkg/dem/ViscoelasticPM.cpp` of "
        "YADE (line numbers of the 2025.2.0 tree, whose ChangeLog has no HydroForceEngine change "
        "after 2022.01a; the installed 2023.02a exports the same member functions); the "
        "project's fixes/src at revision c407ee1.",
        "",
        *[f"- {d}" for d in differences(config, spec, data["beds"], first_yade)],
        "",
        "## Cost",
        "",
        f"{cost['total_wall_s'] / 60:.1f} min of wall time on {cost['cores']} cores for the "
        "invocation that wrote this page (a resumed one counts only what it ran; estimate "
        f"{est['total_s'] / 60:.1f} min): the beds {cost['beds_wall_s'] / 60:.1f} min, the "
        f"{est['project_runs']} project and {est['yade_runs']} YADE runs "
        f"{cost['runs_wall_s'] / 60:.1f} min (project runs of "
        f"{_walls(rows, 'wall_s_project')} s, YADE runs of {_walls(rows, 'wall_s_yade')} s).",
        "",
    ]
    return "\n".join(lines)


def _walls(rows: list[dict], key: str) -> str:
    values = [r[key] for r in rows if r[key] is not None]
    return f"{min(values):.0f}-{max(values):.0f}" if values else "-"
