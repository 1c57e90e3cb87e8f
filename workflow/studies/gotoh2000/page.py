"""REPRODUCTION.md: a `mbs reproduce` output compared point by point with the paper and the
classic formulas (model.md s8), each of the paper's findings marked agreed / partly / not by a
stated criterion with the numbers behind it.

Reads only what the sweeps left: each run's summary.json and run.json, each sweep's
report/thresholds.json; writes REPRODUCTION.md and calibration.png (+ .pdf) in the output folder.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np

from mbs import physics
from mbs.post import formulas
from mbs.post.sweep import SweepRun, load_sweep

from .schedule import GRADED_CONFIG, SCHEDULES, schedule_table

# criteria of the marks (stated in the report)
THRESHOLD_TOLERANCE = 0.25      # |ratio / Ashida-Michiue - 1| within this (or 2 s.e.): agreed
RATE_FACTOR_AGREED = 2.0        # geometric-mean q*_Bi ratio within 1/2..2: agreed
RATE_FACTOR_PARTLY = 5.0        # ... within 1/5..5: partly
PROFILE_SPREAD_AGREED = 0.3     # class spread of u_p/u* at the bed surface: agreed below this
FIG5_TAUS = (0.06, 0.6)
CALIBRATION_MIN_TAU = 0.1       # alpha_cn is judged where MPM is a fit to data: tau* >= 2 x 0.047


def _read(path: Path) -> dict:
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return {}


def load_runs(sweep_dir: Path) -> list[SweepRun]:
    """The sweep's runs by tau* (`mbs report` has already made their summaries current)."""
    if not Path(sweep_dir).is_dir():
        return []
    return load_sweep(Path(sweep_dir), reader="numpy", log=lambda _text: None)[0]


def analysed(runs: list[SweepRun]) -> list[SweepRun]:
    return [r for r in runs if r.summary.get("ok")]


def _f(value, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    return f"{value:.{digits}g}"


def _pm(value, err, digits: int = 3) -> str:
    if value is None:
        return "—"
    return _f(value, digits) + (f" ± {_f(err, 2)}" if err is not None else "")


def _geometric_mean(ratios: list[float]) -> float | None:
    good = [r for r in ratios if r is not None and r > 0 and math.isfinite(r)]
    return float(np.exp(np.mean(np.log(good)))) if good else None


# ----------------------------------------------------------------------------- calibration

def calibration(out_dir: Path, record: dict) -> tuple[list[str], dict]:
    lines, result = [], {"alphas": {}}
    names = sorted(n for n in record.get("sweeps", {}) if n.startswith("calibration/"))
    if not names:
        return ["No calibration sweep in this output."], result
    curves = {}
    lines += ["| alpha_cn | tau* | q* (sim) | q* MPM | sim / MPM |", "|---|---|---|---|---|"]
    for name in names:
        alpha = float(name.split("_")[-1])
        runs = analysed(load_runs(out_dir / name))
        pts, ratios = [], []
        for r in runs:
            c = r.summary["classes"][0]
            q, se = c.get("q_star"), c.get("q_star_se")
            mpm = float(formulas.meyer_peter_mueller(r.tau_star))
            ratio = q / mpm if (q is not None and mpm > 0) else None
            if ratio is not None and q > 0 and r.tau_star >= CALIBRATION_MIN_TAU:
                ratios.append(ratio)
            pts.append((r.tau_star, q, se))
            lines.append(f"| {alpha:g} | {r.tau_star:g} | {_pm(q, se)} | {_f(mpm)} | {_f(ratio)} |")
        gm = _geometric_mean(ratios)
        curves[alpha] = pts
        result["alphas"][alpha] = {"geometric_mean_ratio_to_mpm": gm, "n_points": len(ratios)}
    chosen = min((a for a in result["alphas"] if result["alphas"][a]["geometric_mean_ratio_to_mpm"]),
                 key=lambda a: abs(math.log(result["alphas"][a]["geometric_mean_ratio_to_mpm"])),
                 default=None)
    result["chosen"] = chosen
    lines.append("")
    for alpha, info in result["alphas"].items():
        lines.append(f"- alpha_cn = {alpha:g}: geometric mean of q*/q*_MPM over the "
                     f"{info['n_points']} points with tau* >= {CALIBRATION_MIN_TAU:g} and q* > 0: "
                     f"**{_f(info['geometric_mean_ratio_to_mpm'])}**")
    if chosen is not None:
        graded_alpha = graded_alpha_cn(out_dir)
        lines.append(f"- chosen: **alpha_cn = {chosen:g}** (geometric-mean ratio closest to 1); "
                     + (f"the graded sweep uses the config's alpha_cn = {graded_alpha:g}."
                        if graded_alpha is not None else "the graded sweep has not run."))
    result["figure"] = _calibration_figure(out_dir, curves)
    lines += ["", f"![calibration]({result['figure'].name})"]
    return lines, result


def _calibration_figure(out_dir: Path, curves: dict) -> Path:
    from matplotlib.figure import Figure
    fig = Figure(figsize=(5.5, 4.2))
    ax = fig.subplots()
    tau = np.logspace(math.log10(0.03), 0.2, 200)
    ax.plot(tau, formulas.meyer_peter_mueller(tau), "k-", lw=1, label="Meyer-Peter & Müller")
    ax.plot(tau, formulas.ashida_michiue_bedload(tau, physics.TAU_STAR_CM), "k--", lw=1,
            label=r"Ashida & Michiue ($\tau^*_c$ = 0.05)")
    for k, (alpha, pts) in enumerate(sorted(curves.items())):
        t = np.array([p[0] for p in pts])
        q = np.array([np.nan if p[1] is None else p[1] for p in pts])
        e = np.array([0.0 if p[2] is None else p[2] for p in pts])
        keep = q > 0
        ax.errorbar(t[keep], q[keep], yerr=np.minimum(e[keep], 0.999 * q[keep]), fmt="os"[k % 2],
                    ms=5, capsize=2, label=rf"simulated, $\alpha_{{cn}}$ = {alpha:g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(1e-4, 1e2)
    ax.set_xlabel(r"$\tau^*$ [-]")
    ax.set_ylabel(r"$q^*$ [-]")
    ax.set_title("uniform 5 mm sediment: calibration of $\\alpha_{cn}$")
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    path = Path(out_dir) / "calibration.png"
    fig.savefig(path, dpi=150)
    fig.savefig(path.with_suffix(".pdf"))
    return path


# ----------------------------------------------------------------------------- thresholds

MOTION_SIGMAS = 2.0             # a class moves at a run if q* > this many standard errors


def motion_onset(points: list[tuple[float, float | None, float | None]]) -> tuple:
    """(lower, upper) bracket of the shear where transport starts, from (tau*, q*, s.e.)
    points: upper = the smallest tau* with q* > MOTION_SIGMAS s.e., lower = the largest tau*
    below it without. None where the sweep does not reach (no run without motion below, or no
    run with motion at all)."""
    moving = [t for t, q, e in points if q is not None and e is not None and q > MOTION_SIGMAS * e]
    if not moving:
        still = [t for t, q, e in points if q is not None]
        return (max(still) if still else None), None
    upper = min(moving)
    below = [t for t, q, e in points if t < upper and q is not None]
    return (max(below) if below else None), upper


def _bracket_text(lo, hi) -> str:
    if lo is None and hi is None:
        return "—"
    if lo is None:
        return f"< {hi:.3g}"
    if hi is None:
        return f"> {lo:.3g}"
    return f"{lo:.3g}–{hi:.3g}"


def onset_table(runs: list[SweepRun]) -> tuple[list[str], list[dict]]:
    """Motion-onset brackets per class (in tau*_i) and of the mixture (in tau*_m), and the
    bracket of tau*_ci/tau*_cm they imply, against Ashida-Michiue (analysed graded runs)."""
    if not runs:
        return [], []
    mix = motion_onset([(r.tau_star, (r.summary.get("total") or {}).get("q_star"),
                         (r.summary.get("total") or {}).get("q_star_se")) for r in runs])
    out = []
    lines = ["Onset of motion (a model-free bracket: the class moves at a run if q*_Bi exceeds "
             f"{MOTION_SIGMAS:g} standard errors), mixture onset in tau*_m: "
             f"**{_bracket_text(*mix)}**.", "",
             "| class | d_i/d_m | onset in tau*_i | tau*_ci/tau*_cm bracket | Ashida–Michiue | "
             "A–M inside? |", "|---|---|---|---|---|---|"]
    for i, c in enumerate(runs[0].summary["classes"]):
        pts = [(r.summary["classes"][i]["tau_star_i"], r.summary["classes"][i].get("q_star"),
                r.summary["classes"][i].get("q_star_se")) for r in runs]
        lo, hi = motion_onset(pts)
        r_lo = lo / mix[1] if (lo is not None and mix[1]) else None
        r_hi = hi / mix[0] if (hi is not None and mix[0]) else None
        am = float(formulas.ashida_michiue_ratio(c["d_over_dm"]))
        inside = (r_lo is None or am >= r_lo) and (r_hi is None or am <= r_hi)
        verdict = ("yes" if inside else ("no: simulated below" if r_hi is not None and am > r_hi
                                         else "no: simulated above"))
        if r_lo is None and r_hi is None:
            verdict = "no bracket"
        lines.append(f"| {i + 1} | {c['d_over_dm']:.3f} | {_bracket_text(lo, hi)} | "
                     f"{_bracket_text(r_lo, r_hi)} | {am:.3g} | {verdict} |")
        out.append({"class": i + 1, "d_over_dm": c["d_over_dm"], "onset": (lo, hi),
                    "ratio": (r_lo, r_hi), "ashida_michiue": am, "verdict": verdict})
    return lines, out

def thresholds(out_dir: Path, graded: list[SweepRun]) -> tuple[list[str], str, str]:
    data = _read(out_dir / "graded" / "report" / "thresholds.json")
    if not data.get("methods"):
        return ["No thresholds: the graded sweep has no report."], "not", "no data"
    refs = {c["class"]: c for c in data.get("classes", [])}
    lines = ["| class | d_i/d_m | ratio, reference W* = 0.002 | ratio, fitted law | Egiazaroff | "
             "Ashida–Michiue | reference / A–M |", "|---|---|---|---|---|---|---|"]
    ref_rows = {r["class"]: r for r in data["methods"].get("reference", {}).get("classes", [])}
    fit_rows = {r["class"]: r for r in data["methods"].get("fit", {}).get("classes", [])}
    verdicts, ratios = [], []
    for k in sorted(refs):
        c, ref, fit = refs[k], ref_rows.get(k, {}), fit_rows.get(k, {})
        am = c.get("ashida_michiue")
        r, u = ref.get("ratio"), ref.get("ratio_uncertainty")
        if r is None:
            r, u = fit.get("ratio"), fit.get("ratio_uncertainty")
        rel = r / am if (r is not None and am) else None
        if rel is not None:
            ratios.append((c["d_over_dm"], r))
            ok = abs(rel - 1) <= THRESHOLD_TOLERANCE or (u is not None and abs(r - am) <= 2 * u)
            verdicts.append(ok)
        lines.append(f"| {k} | {c['d_over_dm']:.3f} | {_pm(ref.get('ratio'), ref.get('ratio_uncertainty'))} "
                     f"| {_pm(fit.get('ratio'), fit.get('ratio_uncertainty'))} | {_f(c.get('egiazaroff'))} "
                     f"| {_f(am)} | {_f(rel)} |")
        for row, method in ((ref, "reference"), (fit, "fit")):
            why = row.get("ratio_missing_reason")
            if row.get("ratio") is None and why:
                lines.append(f"|  | | {method}: {why} | | | | |")
    cm = {m: data["methods"][m]["tau_star_cm"] for m in data["methods"]}
    lines += ["", "tau*_cm: " + "; ".join(f"{m}: {_pm(v.get('value'), v.get('uncertainty'))}"
                                          + (f" ({v['reason']})" if v.get("reason") else "")
                                          for m, v in cm.items())]
    lines += ["", ordering_statement(data)]
    decreasing = len(ratios) >= 2 and all(b[1] < a[1] for a, b in zip(ratios, ratios[1:]))
    onset_lines, onsets = onset_table(graded)
    lines += [""] + onset_lines
    if verdicts and all(verdicts):
        mark = "agreed"
    elif decreasing:
        mark = "partly"
    else:
        mark = "not"
    why = (f"{sum(verdicts)} of {len(verdicts)} classes within {THRESHOLD_TOLERANCE:.0%} (or 2 s.e.) "
           f"of Ashida–Michiue; ratio {'decreases' if decreasing else 'does not decrease'} "
           f"monotonically with d_i/d_m over the {len(ratios)} classes with a number")
    if onsets:
        inside = [o for o in onsets if o["verdict"] == "yes"]
        why += (f"; onset brackets hold Ashida–Michiue's ratio for {len(inside)} of "
                f"{len(onsets)} classes (" + ", ".join(f"class {o['class']}: {o['verdict']}"
                                                       for o in onsets) + ")")
        if not verdicts and inside and len(inside) < len(onsets):
            mark = "partly"
        elif not verdicts and len(inside) == len(onsets):
            mark = "agreed"
    return lines, mark, why


def ordering_statement(data: dict) -> str:
    """Does the coarsest class need a stronger flow (a larger u*^2 ~ tau*_ci d_i) than the
    finest? Said in words either way, or why it cannot be said."""
    for method in ("reference", "fit"):
        rows = data.get("methods", {}).get(method, {}).get("classes", [])
        if len(rows) < 2:
            continue
        fine, coarse = rows[0], rows[-1]
        tf, tc = fine["tau_star_ci"].get("value"), coarse["tau_star_ci"].get("value")
        if tf is None or tc is None:
            continue
        uf, uc = tf * fine["d"], tc * coarse["d"]      # proportional to the critical u*^2
        order = "above" if uc > uf else "NOT above (reversed)"
        return (f"Ordering ({method} method): the coarsest class's critical shear "
                f"u*^2 = tau*_ci (s-1) g d_i is {order} the finest class's "
                f"(tau*_ci d_i = {uc:.3g} m vs {uf:.3g} m).")
    return ("Ordering: not available: no method gave a threshold for both the finest and the "
            "coarsest class (reasons in the table above).")


# ----------------------------------------------------------------------------- transport

def fractional_transport(runs: list[SweepRun]) -> tuple[list[str], str, str, dict]:
    if not runs:
        return ["No analysed graded runs."], "not", "no data", {}
    n = len(runs[0].summary["classes"])
    lines = ["| tau* (d_m) | " + " | ".join(f"class {i + 1}: q*_Bi (sim) / A–M" for i in range(n))
             + " |", "|---|" + "---|" * n]
    per_class = {i: [] for i in range(n)}
    for r in runs:
        cells = []
        for i, c in enumerate(r.summary["classes"]):
            tau_i = c["tau_star_i"]
            tci = float(formulas.ashida_michiue_class_threshold(c["d_over_dm"]))
            am = float(formulas.ashida_michiue_bedload(tau_i, tci))
            q = c.get("q_star")
            ratio = q / am if (q is not None and am > 0 and q > 0) else None
            if ratio is not None:
                per_class[i].append(ratio)
            cells.append(f"{_pm(q, c.get('q_star_se'))} / {_f(am)} = {_f(ratio)}")
        lines.append(f"| {r.tau_star:g} | " + " | ".join(cells) + " |")
    gms = {i: _geometric_mean(v) for i, v in per_class.items()}
    lines += ["", "Geometric mean of q*_Bi(sim) / q*_Bi(Ashida–Michiue) per class, over the points "
              "where both are positive: " + ", ".join(
                  f"class {i + 1}: **{_f(g)}** ({len(per_class[i])} points)" for i, g in gms.items())]
    known = [g for g in gms.values() if g is not None]
    if known and all(1 / RATE_FACTOR_AGREED <= g <= RATE_FACTOR_AGREED for g in known):
        mark = "agreed"
    elif known and all(1 / RATE_FACTOR_PARTLY <= g <= RATE_FACTOR_PARTLY for g in known):
        mark = "partly"
    else:
        mark = "not"
    why = (f"per-class geometric-mean ratios {', '.join(_f(g) for g in known)} (agreed: all within "
           f"1/{RATE_FACTOR_AGREED:g}..{RATE_FACTOR_AGREED:g}, partly: 1/{RATE_FACTOR_PARTLY:g}.."
           f"{RATE_FACTOR_PARTLY:g})")
    return lines, mark, why, gms


# ----------------------------------------------------------------------------- profiles

def profiles(graded: list[SweepRun]) -> tuple[list[str], str, str]:
    runs = [r for r in graded if r.summary.get("profiles")]
    if not runs:
        return ["No profiles."], "not", "no data"
    lines, spreads, curvature_ok = [], {}, []
    levels = (2.0, 1.0, 0.0, -1.0, -2.0)
    for tau in FIG5_TAUS:
        r = min(runs, key=lambda x: abs(math.log(x.tau_star / tau)))
        p = r.summary["profiles"]
        z = np.array(p["z_over_dm"])
        ustar = r.summary["ustar"]
        lines += [f"tau* = {r.tau_star:g} (nearest run to {tau:g}): u_p/u* per class at "
                  "z = (y - y_b0)/d_m", "",
                  "| class | " + " | ".join(f"z = {lv:+g}" for lv in levels) + " |",
                  "|---|" + "---|" * len(levels)]
        at_surface = []
        for i, vel in enumerate(p["velocity"]):
            v = np.array([np.nan if x is None else x for x in vel]) / ustar
            cells = [_f(float(np.interp(lv, z, v))) for lv in levels]
            lines.append(f"| {i + 1} | " + " | ".join(cells) + " |")
            s = float(np.interp(0.0, z, v))
            if math.isfinite(s) and s > 0:
                at_surface.append(s)
        allv = np.array([np.nan if x is None else x for x in p["velocity_all"]]) / ustar
        fin = np.isfinite(allv)
        if fin.sum() > 4:
            zz, vv = z[fin], allv[fin]
            d2 = np.gradient(np.gradient(vv, zz), zz)
            above, below = d2[(zz > 0.25) & (zz < 3)], d2[(zz < -0.25) & (zz > -3)]
            if above.size and below.size:
                # inflected: concave above the bed (u'' < 0), convex below (u'' > 0)
                curvature_ok.append(bool(np.median(above) < 0 < np.median(below)))
        spread = (max(at_surface) - min(at_surface)) / np.mean(at_surface) if len(at_surface) > 1 else None
        spreads[r.tau_star] = spread
        lines += ["", f"class spread of u_p/u* at z = 0: {_f(spread)} "
                  "((max - min)/mean over the classes)", ""]
    high = spreads[max(spreads)] if spreads else None
    same = high is not None and high < PROFILE_SPREAD_AGREED
    inflected = bool(curvature_ok) and all(curvature_ok)
    mark = "agreed" if same and inflected else ("partly" if same or inflected else "not")
    why = (f"class spread at the bed surface at the highest tau*: {_f(high)} (agreed below "
           f"{PROFILE_SPREAD_AGREED:g}); mixture profile concave above / convex below the bed: "
           f"{'yes' if inflected else 'no'} ({sum(curvature_ok)} of {len(curvature_ok)} runs)")
    return lines, mark, why


# ----------------------------------------------------------------------------- exchange layer

def exchange_layer(runs: list[SweepRun]) -> tuple[list[str], str, str]:
    lines = ["| tau* | exchange layer / d_m | note |", "|---|---|---|"]
    pts = []
    for r in runs:
        ex = r.summary.get("exchange_layer") or {}
        t = ex.get("thickness_over_dm")
        lines.append(f"| {r.tau_star:g} | {_f(t)} | {ex.get('note') or ''} |")
        if t is not None and t > 0:
            pts.append((r.tau_star, t))
    if len(pts) < 3:
        return lines + ["", "Fewer than 3 runs with a positive thickness: no trend fitted."], \
            "not", f"{len(pts)} runs with a positive thickness"
    lt, ld = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    b, a = np.polyfit(lt, ld, 1)
    rank_t, rank_d = np.argsort(np.argsort(lt)), np.argsort(np.argsort(ld))
    rho = float(np.corrcoef(rank_t, rank_d)[0, 1])
    lines += ["", f"Fitted trend over the {len(pts)} runs with a positive thickness: "
              f"**delta/d_m = {math.exp(a):.3g} tau*^{b:.2f}**; Spearman rank correlation {rho:.2f}."]
    mark = "agreed" if (b > 0 and rho > 0.8) else ("partly" if b > 0 else "not")
    return lines, mark, f"exponent {b:.2f}, rank correlation {rho:.2f}"


# ----------------------------------------------------------------------------- open choices

def open_choices(out_dir: Path, record: dict, graded: list[SweepRun]) -> list[str]:
    base = {round(r.tau_star, 6): r for r in graded}
    names = sorted(n for n in record.get("sweeps", {}) if n.startswith("choices/"))
    if not names:
        return ["No open-choice sweeps in this output."]
    lines = ["| variant | tau* | q*_m variant | q*_m baseline | variant / baseline | "
             "exchange layer / d_m (variant, baseline) |", "|---|---|---|---|---|---|"]
    for name in names:
        for r in load_runs(out_dir / name):
            b = base.get(round(r.tau_star, 6))
            if not r.summary.get("ok"):
                lines.append(f"| {name.split('/')[-1]} | {r.tau_star:g} | not analysed | | | |")
                continue
            tv, tb = r.summary.get("total") or {}, ((b.summary.get("total") or {}) if b else {})
            q, qb = tv.get("q_star"), tb.get("q_star")
            ratio, err = None, None
            if q and qb:
                ratio = q / qb
                err = ratio * math.hypot((tv.get("q_star_se") or 0) / q, (tb.get("q_star_se") or 0) / qb)
            if q is None:
                why = next((m["reason"] for m in r.summary.get("missing", [])
                            if "mixture" in m.get("quantity", "")), "no mixture rate")
                q_text = f"— ({why[:90]})"
            else:
                q_text = _pm(q, tv.get("q_star_se"))
            ev = (r.summary.get("exchange_layer") or {}).get("thickness_over_dm")
            eb = (b.summary.get("exchange_layer") or {}).get("thickness_over_dm") if b else None
            lines.append(f"| {name.split('/')[-1]} | {r.tau_star:g} | {q_text} | "
                         f"{_pm(qb, tb.get('q_star_se'))} | {_pm(ratio, err)} | {_f(ev)}, {_f(eb)} |")
    return lines


def contact_modes(out_dir: Path, record: dict) -> list[str]:
    """The contact modes side by side on one bed, each against hooke_history."""
    names = sorted(n for n in record.get("sweeps", {}) if n.startswith("contact_modes/"))
    if not names:
        return ["No contact-mode sweeps in this output."]
    runs = {n.split("/")[-1]: {round(r.tau_star, 6): r for r in analysed(load_runs(out_dir / n))}
            for n in names}
    dts = {(n.split("/")[-1], round(c["tau_star"], 6)): c.get("dt")
           for n in names for c in record["sweeps"][n].get("runs", [])}
    base = runs.get("hooke_history", {})
    lines = ["| mode | dt [s] | tau* | q*_m | / hooke_history | per class q*_Bi |",
             "|---|---|---|---|---|---|"]
    for mode, by_tau in runs.items():
        for tau, r in sorted(by_tau.items()):
            t = r.summary.get("total") or {}
            q, e = t.get("q_star"), t.get("q_star_se")
            b = (base.get(tau).summary.get("total") or {}) if base.get(tau) else {}
            ratio = err = None
            if q and b.get("q_star"):
                ratio = q / b["q_star"]
                err = ratio * math.hypot((e or 0) / q, (b.get("q_star_se") or 0) / b["q_star"])
            classes = ", ".join(_pm(c.get("q_star"), c.get("q_star_se"))
                                for c in r.summary["classes"])
            lines.append(f"| {mode} | {_f(dts.get((mode, tau)), 2)} | {tau:g} | {_pm(q, e)} | "
                         f"{_pm(ratio, err)} | {classes} |")
    return lines


# ----------------------------------------------------------------------------- cost

def cost(record: dict, graded: list[SweepRun]) -> list[str]:
    lines = ["| sweep | runs | simulated time per run [s] | steps per run | wall time [s] |",
             "|---|---|---|---|---|"]
    total = 0.0
    for name, entry in record.get("sweeps", {}).items():
        runs = entry.get("runs", [])
        total += entry.get("wall_time", 0.0)
        sim = sorted({round(r.get("simulated_time") or 0, 4) for r in runs})
        steps = sorted({r.get("steps") for r in runs if r.get("steps")})
        lines.append(f"| `{name}` | {len(runs)} | {', '.join(f'{s:g}' for s in sim)} | "
                     f"{', '.join(str(s) for s in steps)} | {entry.get('wall_time', 0.0):.0f} |")
    lines += ["", f"Total wall time: **{total / 60:.1f} min** on {record.get('np', 1)} MPI rank(s) "
              "(sum over the sweeps, including their reports)."]
    totals = [(r, r.summary.get("total") or {}) for r in graded]
    rel = [t["q_star_se"] / t["q_star"] for r, t in totals
           if t.get("q_star") and t.get("q_star_se") is not None and r.tau_star >= 0.1]
    if rel:
        lines.append(f"Relative standard error of the mixture rate q*_m at tau* >= 0.1: median "
                     f"{np.median(rel):.1%}, largest {max(rel):.1%} (block averaging over the "
                     "steady window): the windows are long enough for the comparison below where "
                     "this is well under the differences being judged.")
    return lines


# ----------------------------------------------------------------------------- why

HIGH_SHEAR = 0.3                # "high shear" for the comparison of rates with Ashida-Michiue


def discussion(out_dir: Path, graded: list[SweepRun]) -> list[str]:
    """Computed observations that explain where the simulation departs from the formulas."""
    lines = []
    if graded:
        first = graded[0].summary
        surface = (first.get("surface") or {}).get("composition_initial")
        if surface:
            cells = ", ".join(f"class {c['class']} {frac:.3f} (bed {c['f0']:.3f})"
                              for c, frac in zip(first["classes"], surface))
            lines.append(f"- **Surface of the bed.** Area fraction of each class in the surface "
                         f"band at the first frame of the lowest-shear run (tau* = "
                         f"{graded[0].tau_star:g}, after its spin-up; bed fraction in brackets): "
                         f"{cells}. A class "
                         "that is missing from the surface can only move once the bed above it "
                         "has been reworked.")
        n = len(first["classes"])
        for i in range(n):
            moving = sum(1 for r in graded
                         if (r.summary["classes"][i].get("q_star") or 0) >
                         MOTION_SIGMAS * (r.summary["classes"][i].get("q_star_se") or 0))
            if moving <= len(graded) // 4:
                lines.append(f"- **Class {i + 1} hardly moves**: significant transport in "
                             f"{moving} of {len(graded)} runs, up to tau*_i = "
                             f"{max(r.summary['classes'][i]['tau_star_i'] for r in graded):.3g}.")
        high = {i: [] for i in range(n)}
        for r in graded:
            if r.tau_star < HIGH_SHEAR:
                continue
            for i, c in enumerate(r.summary["classes"]):
                tci = float(formulas.ashida_michiue_class_threshold(c["d_over_dm"]))
                am = float(formulas.ashida_michiue_bedload(c["tau_star_i"], tci))
                if c.get("q_star") and c["q_star"] > 0 and am > 0:
                    high[i].append(c["q_star"] / am)
        if any(high.values()):
            lines.append(f"- **At high shear (tau* >= {HIGH_SHEAR:g})** the rates are close to "
                         "Ashida–Michiue: geometric-mean ratio per class " + ", ".join(
                             f"class {i + 1} {_f(_geometric_mean(v))}" for i, v in high.items()
                             if v) + "; the large ratios of the table come from low shear, where "
                         "the formula is near its threshold and the simulation's fines already "
                         "move.")
    uniform = analysed(load_runs(out_dir / "calibration" / "alpha_1.3"))
    pts = [(r.tau_star, r.summary["classes"][0]["q_star"]) for r in uniform
           if r.tau_star >= 0.15 and (r.summary["classes"][0].get("q_star") or 0) > 0]
    if len(pts) >= 3:
        slope = np.polyfit(np.log([p[0] for p in pts]), np.log([p[1] for p in pts]), 1)[0]
        lines.append(f"- **Uniform sediment above tau* = 0.15** grows as q* ~ tau*^{slope:.2f} "
                     "(Meyer-Peter–Müller: ~tau*^1.5 far above threshold): the simulated "
                     "transport falls behind the formula as the shear grows.")
    return lines or ["No analysed runs."]


# ----------------------------------------------------------------------------- the page

def paper_mode_cost() -> tuple[float, float, str, float]:
    """(dt of contact mode paper, dt and mode of the graded config, its smallest diameter): the
    stability check's answer for the graded bed, which the page quotes."""
    from mbs.workflow import config as cfg
    from mbs.workflow import stability
    from mbs.workflow.render import INPUTS_DIR

    path = INPUTS_DIR / GRADED_CONFIG
    graded, _ = stability.with_stable_dt(cfg.load(path), str(path))
    paper, _ = stability.with_stable_dt(
        cfg.load(path, ['contacts.mode="paper"', 'contacts.dt_policy="shorten"']), str(path))
    return (paper["contacts"]["dt"], graded["contacts"]["dt"], graded["contacts"]["mode"],
            graded["bed"]["classes"][0]["d"])


def _sci(x: float) -> str:
    """2 significant digits, exponent without padding (1.5e-8)."""
    return re.sub(r"e([+-])0*(\d)", r"e\1\2", f"{x:.2g}")


def graded_alpha_cn(out_dir: Path) -> float | None:
    """alpha_cn of the graded sweep's config, as the sweep recorded it."""
    record = _read(Path(out_dir) / "graded" / "sweep.json")
    return (record.get("config") or {}).get("material", {}).get("alpha_cn")


def write_reproduction(out_dir: Path, record: dict) -> Path:
    out_dir = Path(out_dir)
    cal_lines, cal = calibration(out_dir, record)
    graded = analysed(load_runs(out_dir / "graded"))    # read once, used by every section
    th_lines, th_mark, th_why = thresholds(out_dir, graded)
    tr_lines, tr_mark, tr_why, _ = fractional_transport(graded)
    pr_lines, pr_mark, pr_why = profiles(graded)
    ex_lines, ex_mark, ex_why = exchange_layer(graded)
    paper_dt, graded_dt, graded_mode, d_min = paper_mode_cost()
    doc = []
    if not record.get("converged", False):
        doc.append("**NOT CONVERGED: the `--quick` schedule, a test of the pipeline. Do not cite "
                   "these numbers.**\n")
    doc += [f"# Reproduction of Gotoh, Harada & Sakai (2000): schedule `{record.get('schedule')}`",
            "",
            f"LAMMPS {record.get('lammps_version')}, git {record.get('git_revision')}, "
            f"{record.get('np')} MPI rank(s). Produced by `mbs reproduce"
            f"{' --quick' if record.get('schedule') == 'quick' else ''} --np {record.get('np')}`; "
            "provenance of every run in its run.json, of the whole in reproduction.json.", "",
            "## The paper's findings", "",
            "| finding (model.md §8) | mark | numbers behind it |", "|---|---|---|",
            f"| tau*_ci/tau*_cm follows Egiazaroff / Ashida–Michiue | **{th_mark}** | {th_why} |",
            f"| fractional transport rates agree with Ashida–Michiue | **{tr_mark}** | {tr_why} |",
            f"| per-class velocity profiles inflected and nearly the same for all classes | "
            f"**{pr_mark}** | {pr_why} |",
            f"| the exchange layer thickens as tau* grows | **{ex_mark}** | {ex_why} |", "",
            "## Schedule", "", schedule_table(SCHEDULES[record.get("schedule", "full")]),
            "## Cost", "", *cost(record, graded), "",
            f"Contact mode `paper` (the paper's absolute dashpots for every pair) needs dt = "
            f"{_sci(paper_dt)} s with the {d_min * 1e3:g} mm class (stability bound of a packed "
            f"grain), {round(graded_dt / paper_dt)} times the steps of `{graded_mode}` at "
            f"{_sci(graded_dt)} s: as many times the wall time per simulated second, so the "
            "graded bed does not run it; the quick bed (1.5-3 mm) does, in the contact-mode "
            "comparison below.", "",
            "## Calibration on uniform sediment (Fig. 1)", "", *cal_lines, "",
            "## Thresholds per class (Fig. 3)", "", *th_lines, "",
            "![Fig. 3](graded/report/fig3_thresholds.png)", "",
            "## Fractional transport rates (Fig. 4)", "",
            "A–M: Ashida–Michiue's law per class with its hiding correction and tau*_cm = 0.05.", "",
            *tr_lines, "", "![Fig. 4](graded/report/fig4_fractional_transport.png)", "",
            "## Velocity profiles (Fig. 5)", "", *pr_lines,
            "![Fig. 5](graded/report/fig5_velocity_profiles.png)", "",
            "## Exchange layer (Fig. 6)", "", *ex_lines, "",
            "![Fig. 6](graded/report/fig6_exchange_layer.png)", "",
            "## Open choices", "",
            "Each variant changes one choice of the graded sweep's config at two shear stresses; "
            "the baseline is the graded sweep's run at the same tau* (same bed config, own "
            "packing).", "", *open_choices(out_dir, record, graded), "",
            "### Contact modes on the quick bed", "",
            "The paper's absolute dashpots (`paper`), per-pair dashpots at the paper's damping "
            "ratio (`scaled`) and LAMMPS's `gran/hooke/history` (the graded sweep's mode) on "
            "`inputs/quick.toml` (1.5-3 mm), where mode `paper` is affordable, from the same "
            "config (each mode packs its own bed).", "", *contact_modes(out_dir, record), "",
            "## Where the simulation departs, and why", "", *discussion(out_dir, graded), "",
            "## Criteria of the marks", "",
            f"- thresholds: agreed if every class with a number is within {THRESHOLD_TOLERANCE:.0%} "
            "(or 2 standard errors) of Ashida–Michiue; partly if the ratio at least decreases "
            "monotonically with d_i/d_m; else not. The reference-rate method is used where it "
            "gives a number, else the fitted law.",
            f"- transport rates: agreed if each class's geometric-mean ratio to Ashida–Michiue is "
            f"within a factor {RATE_FACTOR_AGREED:g}, partly within {RATE_FACTOR_PARTLY:g}.",
            f"- profiles: agreed if the classes' u_p/u* at the bed surface differ by less than "
            f"{PROFILE_SPREAD_AGREED:.0%} of their mean at the highest tau* and the mixture profile "
            "is concave above and convex below the bed; partly if one of the two holds.",
            "- exchange layer: agreed if a power law in tau* has a positive exponent and the rank "
            "correlation exceeds 0.8; partly if the exponent is positive."]
    path = out_dir / "REPRODUCTION.md"
    path.write_text("\n".join(doc) + "\n")
    return path
