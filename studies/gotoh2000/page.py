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
from mbs.post.defaults import REFERENCE_W_STAR
from mbs.post.sweep import SweepRun, load_sweep
from mbs.provenance import git_revision

from .provenance import provenance_text, revisions
from .schedule import FLUID_MODES, GRADED_CONFIG, SCHEDULES, PlanCost, schedule_table

# criteria of the marks (stated in the report)
THRESHOLD_TOLERANCE = 0.25      # |ratio / Ashida-Michiue - 1| within this (or 2 s.e.): agreed
RATE_FACTOR_AGREED = 2.0        # geometric-mean q*_Bi ratio within 1/2..2: agreed
RATE_FACTOR_PARTLY = 5.0        # ... within 1/5..5: partly
PROFILE_SPREAD_AGREED = 0.3     # class spread of u_p/u* at the bed surface: agreed below this
FIG5_TAUS = (0.06, 0.6)
CALIBRATION_MIN_TAU = 0.1       # alpha_cn is judged where MPM is a fit to data: tau* >= 2 x 0.047
CALIBRATION_SLOPE_RANGE = (0.2, 1.0)    # tau* of the log-log slope of q* (well above threshold)

# what a flow mode is known to get wrong, measured outside this study (docs/model.md)
MODE_LIMITS = {
    "rans": "- **A known limit of the solved flow in 2-D** (docs/model.md §9, \"Open point: the "
            "top row in 2-D\"). Over a frozen bed of touching 5 mm discs the closure counts the "
            "top row as packed almost up to its crests, and a grain's drag uses the fluid velocity "
            "averaged over its volume: at 0.25, 0.5, 1 and 2 d above y_b the solved profile gives "
            "0.005, 0.21, 20.9 and 27.8 u*, where the rough-wall log law (k_s = d) gives 5.0, 6.8, "
            "8.5 and 10.2 u*. The grains of the top row see little of the flow: the likeliest "
            "cause of this mode's low rates (and, on the quick 1.5-3 mm bed, of a threshold 4-6 "
            "times the formula's); it is the flow model's, not the contacts' (the damping "
            "study, docs/model.md §4).",
}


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


# ----------------------------------------------------------------------------- modes

def sweep_modes(record: dict, part: str) -> list[str]:
    """The flow modes of the sweeps named part/<mode>/..., in FLUID_MODES order."""
    found = {n.split("/")[1] for n in record.get("sweeps", {})
             if n.startswith(part + "/") and n.count("/") >= 1}
    return [m for m in FLUID_MODES if m in found]


def variant_mode(name: str) -> str | None:
    """The flow mode in a sweep name part/<mode>/variant (None if it names none)."""
    parts = name.split("/")
    return parts[1] if len(parts) > 2 and parts[1] in FLUID_MODES else None


# ----------------------------------------------------------------------------- calibration

def loglog_slope(points, low: float = CALIBRATION_SLOPE_RANGE[0],
                 high: float = CALIBRATION_SLOPE_RANGE[1]) -> tuple[float | None, int]:
    """Least-squares slope of log q* against log tau* over the (tau*, q*) with low <= tau* <=
    high and q* > 0, and how many points it used (None below 2)."""
    pts = [(t, q) for t, q in points if q is not None and q > 0 and low <= t <= high + 1e-12]
    if len(pts) < 2:
        return None, len(pts)
    return float(np.polyfit(np.log([p[0] for p in pts]), np.log([p[1] for p in pts]), 1)[0]), len(pts)


def calibration(out_dir: Path, record: dict) -> tuple[list[str], dict]:
    """q* of the uniform bed against Meyer-Peter-Mueller and Wong-Parker, every flow mode and
    alpha_cn side by side; per curve the geometric-mean ratio to MPM and the log-log slope."""
    result = {"modes": {}}
    names = [n for n in record.get("sweeps", {}) if n.startswith("calibration/")]
    if not names:
        return ["No calibration sweep in this output."], result
    curves = {}
    for name in names:
        mode = variant_mode(name) or "—"
        alpha = float(name.split("_")[-1])
        curves[(mode, alpha)] = [(r.tau_star, r.summary["classes"][0].get("q_star"),
                                  r.summary["classes"][0].get("q_star_se"))
                                 for r in analysed(load_runs(out_dir / name))]
    order = {m: k for k, m in enumerate(FLUID_MODES)}
    keys = sorted(curves, key=lambda k: (order.get(k[0], len(order)), k[1]))
    taus = sorted({p[0] for pts in curves.values() for p in pts})
    lines = ["q* per flow mode and alpha_cn, (q*/q*_MPM) in brackets.", "",
             "| tau* | q* MPM | q* Wong–Parker | "
             + " | ".join(f"{m}, alpha_cn {a:g}" for m, a in keys) + " |",
             "|---|---|---|" + "---|" * len(keys)]
    for tau in taus:
        mpm = float(formulas.meyer_peter_mueller(tau))
        cells = []
        for key in keys:
            point = next((p for p in curves[key] if abs(p[0] - tau) < 1e-9), None)
            if point is None:
                cells.append("")
                continue
            ratio = point[1] / mpm if (point[1] is not None and mpm > 0) else None
            cells.append(f"{_pm(point[1], point[2])} ({_f(ratio)})")
        lines.append(f"| {tau:g} | {_f(mpm)} | {_f(float(formulas.wong_parker(tau)))} | "
                     + " | ".join(cells) + " |")
    lines.append("")
    for mode, alpha in keys:
        pts = curves[(mode, alpha)]
        ratios = [q / float(formulas.meyer_peter_mueller(t)) for t, q, _ in pts
                  if q is not None and q > 0 and t >= CALIBRATION_MIN_TAU]
        slope, n_slope = loglog_slope([(t, q) for t, q, _ in pts])
        info = result["modes"].setdefault(mode, {"alphas": {}})
        info["alphas"][alpha] = {"geometric_mean_ratio_to_mpm": _geometric_mean(ratios),
                                 "n_points": len(ratios), "slope": slope, "n_slope": n_slope}
        lo, hi = CALIBRATION_SLOPE_RANGE
        lines.append(f"- flow {mode}, alpha_cn = {alpha:g}: geometric mean of q*/q*_MPM over the "
                     f"{len(ratios)} points with tau* >= {CALIBRATION_MIN_TAU:g} and q* > 0: "
                     f"**{_f(info['alphas'][alpha]['geometric_mean_ratio_to_mpm'])}**; log-log "
                     f"slope of q* over tau* {lo:g}-{hi:g}: **{_f(slope)}** ({n_slope} points; "
                     f"MPM {_f(_reference_slope(formulas.meyer_peter_mueller))}, Wong–Parker "
                     f"{_f(_reference_slope(formulas.wong_parker))} over the same range)")
    for mode, info in result["modes"].items():
        good = [a for a, v in info["alphas"].items() if v["geometric_mean_ratio_to_mpm"]]
        chosen = min(good, key=lambda a: abs(math.log(info["alphas"][a]["geometric_mean_ratio_to_mpm"])),
                     default=None)
        info["chosen"] = chosen
        if chosen is not None:
            graded_alpha = graded_alpha_cn(out_dir, mode)
            lines.append(f"- flow {mode}: chosen **alpha_cn = {chosen:g}** (geometric-mean ratio "
                         "closest to 1); " + (f"the graded sweep uses the config's alpha_cn = "
                                              f"{graded_alpha:g}." if graded_alpha is not None
                                              else "no graded sweep in this flow mode has run."))
    result["figure"] = _calibration_figure(out_dir, {k: curves[k] for k in keys})
    lines += ["", f"![calibration]({result['figure'].name})"]
    return lines, result


def _reference_slope(law) -> float:
    """The log-log slope of a formula over CALIBRATION_SLOPE_RANGE (as the sweep's)."""
    tau = np.array(CALIBRATION_SLOPE_RANGE)
    return float(np.diff(np.log(law(tau)))[0] / np.diff(np.log(tau))[0])


def _calibration_figure(out_dir: Path, curves: dict) -> Path:
    from matplotlib.figure import Figure
    fig = Figure(figsize=(5.5, 4.2))
    ax = fig.subplots()
    tau = np.logspace(math.log10(0.03), 0.2, 200)
    ax.plot(tau, formulas.meyer_peter_mueller(tau), "k-", lw=1, label="Meyer-Peter & Müller")
    ax.plot(tau, formulas.wong_parker(tau), "k:", lw=1, label="Wong & Parker")
    ax.plot(tau, formulas.ashida_michiue_bedload(tau, physics.TAU_STAR_CM), "k--", lw=1,
            label=r"Ashida & Michiue ($\tau^*_c$ = 0.05)")
    colours = {m: f"C{k}" for k, m in enumerate(FLUID_MODES)}
    for k, ((mode, alpha), pts) in enumerate(curves.items()):
        t = np.array([p[0] for p in pts])
        q = np.array([np.nan if p[1] is None else p[1] for p in pts])
        e = np.array([0.0 if p[2] is None else p[2] for p in pts])
        keep = q > 0
        ax.errorbar(t[keep], q[keep], yerr=np.minimum(e[keep], 0.999 * q[keep]), fmt="os^v"[k % 4],
                    ms=5, capsize=2, color=colours.get(mode), mfc="none" if alpha < 1.2 else None,
                    label=rf"{mode}, $\alpha_{{cn}}$ = {alpha:g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(1e-4, 1e2)
    ax.set_xlabel(r"$\tau^*$ [-]")
    ax.set_ylabel(r"$q^*$ [-]")
    ax.set_title("uniform 5 mm sediment: calibration of $\\alpha_{cn}$")
    ax.legend(fontsize=7, loc="upper left")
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

def thresholds(data: dict, graded: list[SweepRun]) -> tuple[list[str], str, str]:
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
        row = _class_threshold(data, k)[1]
        r, u = row.get("ratio"), row.get("ratio_uncertainty")
        rel = r / am if (r is not None and am) else None
        if rel is not None:
            ratios.append((c["d_over_dm"], r))
            verdicts.append(_agrees(r, u, am))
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
    why = (f"{sum(verdicts)} of {len(verdicts)} classes within {THRESHOLD_TOLERANCE:.0%} (or 2 s.e., "
           f"where the s.e. is under {THRESHOLD_TOLERANCE:.0%}) "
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
        if tf is None or tc is None or tf <= 0 or tc <= 0:   # none, or no threshold at all
            continue
        uf, uc = tf * fine["d"], tc * coarse["d"]      # proportional to the critical u*^2
        order = "above" if uc > uf else "NOT above (reversed)"
        return (f"Ordering ({method} method): the coarsest class's critical shear "
                f"u*^2 = tau*_ci (s-1) g d_i is {order} the finest class's "
                f"(tau*_ci d_i = {uc:.3g} m vs {uf:.3g} m).")
    return ("Ordering: not available: no method gave a threshold for both the finest and the "
            "coarsest class (reasons in the table above).")


def _class_threshold(data: dict, k: int) -> tuple[str | None, dict, dict]:
    """(method, class row, its method's result) of class k, the rule of the marks: the reference
    method where it gives a ratio tau*_ci/tau*_cm, else the fitted law where that does, else
    whichever gives a tau*_ci alone. A tau*_ci at or below zero is not a threshold (the class
    moved at every shear of the sweep) and counts as none."""
    methods = data.get("methods", {})
    rows = {m: next((r for r in methods.get(m, {}).get("classes", []) if r["class"] == k), {})
            for m in ("reference", "fit")}
    for need_ratio in (True, False):
        for method, row in rows.items():
            value = row.get("tau_star_ci", {}).get("value")
            if value is not None and value > 0 and (row.get("ratio") is not None or not need_ratio):
                return method, row, methods[method]
    return None, {}, {}


def _agrees(ratio: float, uncertainty: float | None, target: float) -> bool:
    """Within THRESHOLD_TOLERANCE of the target, or within 2 s.e. of it where the s.e. is small
    enough to tell (at most THRESHOLD_TOLERANCE of the ratio): a ratio known to +-100 % agrees
    with anything and is not counted as agreeing."""
    if abs(ratio / target - 1) <= THRESHOLD_TOLERANCE:
        return True
    return (uncertainty is not None and uncertainty <= THRESHOLD_TOLERANCE * abs(ratio)
            and abs(ratio - target) <= 2 * uncertainty)


def bracketing_runs(runs: list[SweepRun], i: int, w_ref: float = REFERENCE_W_STAR) -> dict:
    """Class i's reference point in the sweep: the two shears tau*_m between which W*_i (the
    replicates' mean q*_Bi / tau*_i^1.5) first rises through w_ref, as the reference method
    finds it, and the largest detection limit in W* of the runs at each (post/summary.py)."""
    by_tau = {}
    for r in runs:
        by_tau.setdefault(round(r.tau_star, 6), []).append(r.summary["classes"][i])
    taus = sorted(by_tau)
    w, det = [], []
    for t in taus:
        rows = by_tau[t]
        scale = rows[0]["tau_star_i"] ** 1.5
        qs = [c["q_star"] for c in rows if c.get("q_star") is not None]
        ds = [c["q_star_detection"] for c in rows if c.get("q_star_detection") is not None]
        w.append(float(np.mean(qs)) / scale if qs else math.nan)
        det.append(max(ds) / scale if ds else math.nan)
    for j in range(len(taus) - 1):
        if w[j] < w_ref <= w[j + 1]:
            return {"taus": (taus[j], taus[j + 1]), "w_detection": (det[j], det[j + 1]),
                    "resolved": all(d < w_ref for d in (det[j], det[j + 1]))}
    finite = [x for x in w if math.isfinite(x)]
    where = ("above" if finite and min(finite) >= w_ref else "below") if finite else "unknown"
    return {"taus": None, "w_detection": None, "resolved": False,
            "reason": f"W* {where} {w_ref:g} over the sweep" if finite else "no rates",
            "lowest_w_detection": min((d for d in det if math.isfinite(d)), default=None)}


# the river-bed issue's done-when (criteria of the marks)
DONE_COARSE_LIMIT = 0.4              # d_i/d_m at and above which tau*_ci/tau*_cm is judged ...
DONE_RATIO_TOLERANCE = 0.30          # ... within this of Ashida-Michiue
DONE_FINE_DIMENSIONAL = (0.5, 1.5)   # the finer classes: tau_ci/tau_cm (A-M 0.85) within this
DONE_TAU_CM = (0.02, 0.08)           # tau*_cm of the mixture within this
DONE_COARSE_SHEAR = 0.1              # the coarsest class moves at tau*_m >= this ...
DONE_COARSE_FACTOR = 2.0             # ... at a rate within this factor of Ashida-Michiue


def done_when(data: dict, runs: list[SweepRun]) -> list[tuple[str, str, str]]:
    """The river-bed done-when of one graded sweep: (criterion, met / not met / no data, the
    numbers behind it) a row."""
    rows = []
    classes = data.get("classes", [])
    found = [(c, *_class_threshold(data, c["class"])) for c in classes]
    with_interval = [c["class"] for c, m, row, _ in found
                     if m and (row.get("tau_star_ci_interval") or {}).get("low") is not None
                     and (row.get("tau_star_ci_interval") or {}).get("high") is not None]
    rows.append(("per-class thresholds with intervals",
                 "no data" if not classes else ("met" if len(with_interval) == len(classes)
                                                 else "not met"),
                 f"{len(with_interval)} of {len(classes)} classes have tau*_ci with a bootstrap "
                 "interval" + (f" (classes {', '.join(map(str, with_interval))})" if with_interval
                               else "")))

    def judged(select, value, ok, what):
        cells, verdicts = [], []
        for c, m, row, _ in found:
            if not select(c):
                continue
            v = value(c, row) if m and row.get("ratio") is not None else None
            verdicts.append(v is not None and ok(c, v))
            cells.append(f"class {c['class']} {_f(v)}" + (f" ({m})" if m else ""))
        mark = "no data" if not cells else ("met" if all(verdicts) else "not met")
        return mark, f"{what}: " + ", ".join(cells)

    coarse = judged(lambda c: c["d_over_dm"] >= DONE_COARSE_LIMIT, lambda c, row: row["ratio"],
                    lambda c, v: abs(v / c["ashida_michiue"] - 1) <= DONE_RATIO_TOLERANCE,
                    "tau*_ci/tau*_cm vs A–M " + ", ".join(
                        _f(c["ashida_michiue"]) for c in classes
                        if c["d_over_dm"] >= DONE_COARSE_LIMIT))
    rows.append((f"d_i/d_m >= {DONE_COARSE_LIMIT:g}: tau*_ci/tau*_cm within "
                 f"{DONE_RATIO_TOLERANCE:.0%} of Ashida–Michiue", *coarse))
    lo, hi = DONE_FINE_DIMENSIONAL
    fine = judged(lambda c: c["d_over_dm"] < DONE_COARSE_LIMIT,
                  lambda c, row: row["ratio"] * c["d_over_dm"], lambda c, v: lo <= v <= hi,
                  f"tau_ci/tau_cm = (tau*_ci/tau*_cm) d_i/d_m (A–M {formulas.ASHIDA_MICHIUE_FINE_COEFF:g})")
    rows.append((f"finer classes: tau_ci/tau_cm within {lo:g}-{hi:g}", *fine))
    cm = {m: data["methods"][m]["tau_star_cm"].get("value") for m in data.get("methods", {})}
    method = next((m for m in ("reference", "fit") if cm.get(m) is not None), None)
    value = cm.get(method)
    lo, hi = DONE_TAU_CM
    rows.append((f"tau*_cm between {lo:g} and {hi:g}",
                 "no data" if value is None else ("met" if lo <= value <= hi else "not met"),
                 "tau*_cm " + "; ".join(f"{m} {_f(v)}" for m, v in cm.items())))
    high = [r for r in runs if r.tau_star >= DONE_COARSE_SHEAR - 1e-9]
    ratios, moving = [], 0
    for r in high:
        c = r.summary["classes"][-1]
        tci = float(formulas.ashida_michiue_class_threshold(c["d_over_dm"]))
        am = float(formulas.ashida_michiue_bedload(c["tau_star_i"], tci))
        q, det = c.get("q_star"), c.get("q_star_detection")
        if q is not None and det is not None and q > det:
            moving += 1
            if am > 0:
                ratios.append(q / am)
    gm = _geometric_mean(ratios)
    ok = bool(high) and moving == len(high) and gm is not None and \
        1 / DONE_COARSE_FACTOR <= gm <= DONE_COARSE_FACTOR
    d_max = classes[-1]["d_over_dm"] if classes else None
    rows.append((f"the coarsest class moves at tau*_m >= {DONE_COARSE_SHEAR:g} within a factor "
                 f"{DONE_COARSE_FACTOR:g} of Ashida–Michiue",
                 "no data" if not high else ("met" if ok else "not met"),
                 f"d_i/d_m {_f(d_max)}: above its detection limit in {moving} of {len(high)} runs "
                 f"at tau*_m >= {DONE_COARSE_SHEAR:g}; geometric-mean q*_Bi / A–M {_f(gm)}"))
    return rows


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

def open_choices(out_dir: Path, record: dict, graded: dict[str, list[SweepRun]]) -> list[str]:
    """Each variant against the graded sweep of its own flow mode at the same tau* (its first
    replicate there)."""
    names = sorted(n for n in record.get("sweeps", {}) if n.startswith("choices/"))
    if not names:
        return ["No open-choice sweeps in this output."]
    lines = ["| variant | flow | tau* | q*_m variant | q*_m baseline | variant / baseline | "
             "exchange layer / d_m (variant, baseline) |", "|---|---|---|---|---|---|---|"]
    for name in names:
        mode = variant_mode(name)
        base = {}
        for r in graded.get(mode, []):
            base.setdefault(round(r.tau_star, 6), r)
        for r in load_runs(out_dir / name):
            b = base.get(round(r.tau_star, 6))
            if not r.summary.get("ok"):
                lines.append(f"| {name.split('/')[-1]} | {mode} | {r.tau_star:g} | not analysed "
                             "| | | |")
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
            lines.append(f"| {name.split('/')[-1]} | {mode} | {r.tau_star:g} | {q_text} | "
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

def cost(record: dict, graded: dict[str, list[SweepRun]]) -> list[str]:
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
    for mode, runs in graded.items():
        totals = [(r, r.summary.get("total") or {}) for r in runs]
        rel = [t["q_star_se"] / t["q_star"] for r, t in totals
               if t.get("q_star") and t.get("q_star_se") is not None and r.tau_star >= 0.1]
        if rel:
            lines.append(f"- flow {mode}: relative standard error of the mixture rate q*_m at "
                         f"tau* >= 0.1: median {np.median(rel):.1%}, largest {max(rel):.1%} (block "
                         "averaging over the steady window of each run).")
    return lines


# ----------------------------------------------------------------------------- why

HIGH_SHEAR = 0.3                # "high shear" for the comparison of rates with Ashida-Michiue


def discussion(graded: list[SweepRun]) -> list[str]:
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
            gms = {i + 1: _geometric_mean(v) for i, v in high.items() if v}
            groups = {"within a factor 2": [k for k, g in gms.items() if 0.5 <= g <= 2],
                      "below half": [k for k, g in gms.items() if g < 0.5],
                      "above twice": [k for k, g in gms.items() if g > 2]}
            lines.append(f"- **At high shear (tau* >= {HIGH_SHEAR:g})**, geometric-mean ratio to "
                         "Ashida–Michiue per class: " + ", ".join(
                             f"class {k} {_f(g)}" for k, g in gms.items()) + "; " + "; ".join(
                             f"{what} of the formula: class{'es' if len(ks) > 1 else ''} "
                             + ", ".join(map(str, ks)) for what, ks in groups.items() if ks)
                         + ".")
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


def graded_alpha_cn(out_dir: Path, mode: str) -> float | None:
    """alpha_cn of the graded sweep of a flow mode's config, as the sweep recorded it."""
    record = _read(Path(out_dir) / "graded" / mode / "sweep.json")
    return (record.get("config") or {}).get("material", {}).get("alpha_cn")


def _interval_text(iv: dict | None) -> str:
    if not iv or iv.get("low") is None or iv.get("high") is None:
        return "no interval" + (f" ({iv['reason']})" if iv and iv.get("reason") else "")
    return f"[{iv['low']:.3g}, {iv['high']:.3g}]"


def thresholds_side_by_side(data: dict[str, dict], graded: dict[str, list[SweepRun]]) -> list[str]:
    """Per class and flow mode: tau*_ci with its bootstrap interval, tau*_ci/tau*_cm against
    Ashida-Michiue, and the detection limits of the runs that bracket the reference point."""
    modes = [m for m in data if data[m].get("classes")]
    if not modes:
        return ["No thresholds: no graded sweep has a report."]
    classes = data[modes[0]]["classes"]
    lines = ["tau*_ci (in tau*_i; reference method where it gives a number, else the fitted law; "
             "95 % bootstrap interval over the replicates), tau*_ci/tau*_cm, and the two runs "
             f"(tau*_m) between which W*_i rises through {REFERENCE_W_STAR:g} with their "
             "detection limits in W* (the larger of the replicates'): a reference point is "
             f"resolved where {REFERENCE_W_STAR:g} lies above both.", "",
             "| class | d_i/d_m | A–M ratio | " + " | ".join(
                 f"{m}: tau*_ci [interval] | {m}: ratio | {m}: bracketing runs, W* detection"
                 for m in modes) + " |", "|---|---|---|" + "---|---|---|" * len(modes)]
    for i, c in enumerate(classes):
        cells = []
        for m in modes:
            method, row, _ = _class_threshold(data[m], c["class"])
            th = row.get("tau_star_ci", {})
            cells.append(f"{_pm(th.get('value'), th.get('uncertainty'))} "
                         f"{_interval_text(row.get('tau_star_ci_interval'))}"
                         + (f" ({method})" if method else ""))
            cells.append(_pm(row.get("ratio"), row.get("ratio_uncertainty")))
            b = bracketing_runs(graded.get(m, []), i) if graded.get(m) else None
            if b is None:
                cells.append("—")
            elif b["taus"] is None:
                cells.append(f"none: {b['reason']} (lowest detection {_f(b['lowest_w_detection'])})")
            else:
                (t0, t1), (d0, d1) = b["taus"], b["w_detection"]
                cells.append(f"{t0:g}–{t1:g}: {_f(d0)}, {_f(d1)} "
                             f"({'resolved' if b['resolved'] else 'NOT resolved'})")
        lines.append(f"| {c['class']} | {c['d_over_dm']:.3f} | {_f(c['ashida_michiue'])} | "
                     + " | ".join(cells) + " |")
    cm_cells = []
    for m in modes:
        for method in ("reference", "fit"):
            v = data[m]["methods"].get(method, {})
            cm = v.get("tau_star_cm", {})
            if cm.get("value") is not None:
                cm_cells.append(f"{m}: {_pm(cm['value'], cm.get('uncertainty'))} "
                                f"{_interval_text(v.get('tau_star_cm_interval'))} ({method})")
                break
        else:
            cm_cells.append(f"{m}: none")
    return lines + ["", "tau*_cm of the mixture: " + "; ".join(cm_cells) + "."]


def done_when_table(data: dict[str, dict], graded: dict[str, list[SweepRun]]) -> list[str]:
    modes = list(data)
    if not modes:
        return ["No graded sweep in this output."]
    per_mode = {m: done_when(data[m], graded.get(m, [])) for m in modes}
    lines = ["| criterion | " + " | ".join(f"flow {m}" for m in modes) + " |",
             "|---|" + "---|" * len(modes)]
    for k, (criterion, _, _) in enumerate(per_mode[modes[0]]):
        lines.append(f"| {criterion} | " + " | ".join(
            f"**{per_mode[m][k][1]}**: {per_mode[m][k][2]}" for m in modes) + " |")
    return lines


def write_reproduction(out_dir: Path, record: dict) -> Path:
    out_dir = Path(out_dir)
    cal_lines, cal = calibration(out_dir, record)
    modes = sweep_modes(record, "graded")
    # read once, used by every section
    graded = {m: analysed(load_runs(out_dir / "graded" / m)) for m in modes}
    data = {m: _read(out_dir / "graded" / m / "report" / "thresholds.json") for m in modes}
    parts = {m: {"thresholds": thresholds(data[m], graded[m]),
                 "transport": fractional_transport(graded[m])[:3],
                 "profiles": profiles(graded[m]), "exchange": exchange_layer(graded[m])}
             for m in modes}
    paper_dt, graded_dt, graded_mode, d_min = paper_mode_cost()
    schedule = SCHEDULES[record.get("schedule", "full")]
    ranks = record.get("np", 1)
    runs_by = revisions(out_dir)
    made_by = provenance_text(runs_by) or record.get("git_revision")
    page_revision = git_revision()
    written_by = (f", this page written by git {page_revision}"
                  if page_revision and page_revision not in runs_by else "")
    doc = []
    if not record.get("converged", False):
        doc.append("**NOT CONVERGED: the `--quick` schedule, a test of the pipeline. Do not cite "
                   "these numbers.**\n")
    findings = (("thresholds", "tau*_ci/tau*_cm follows Egiazaroff / Ashida–Michiue"),
                ("transport", "fractional transport rates agree with Ashida–Michiue"),
                ("profiles", "per-class velocity profiles inflected and nearly the same for all "
                             "classes"),
                ("exchange", "the exchange layer thickens as tau* grows"))
    doc += [f"# Reproduction of Gotoh, Harada & Sakai (2000): schedule `{record.get('schedule')}`",
            "",
            f"LAMMPS {record.get('lammps_version')}, runs made by git {made_by}{written_by}, "
            f"{ranks} MPI rank(s). Produced by `mbs reproduce"
            f"{' --quick' if record.get('schedule') == 'quick' else ''} --np {ranks}`; "
            "provenance of every run in its run.json, of the whole in reproduction.json. "
            "Two flow modes side by side: `rans` (the 1-D fluid solved from the grains) and "
            "`loglaw` (the paper's imposed log law).", "",
            "## The paper's findings", "",
            "| finding (model.md §8) | " + " | ".join(f"flow {m}" for m in modes)
            + " | numbers behind it |", "|---|" + "---|" * len(modes) + "---|"]
    for key, text in findings:
        doc.append(f"| {text} | " + " | ".join(f"**{parts[m][key][1]}**" for m in modes) + " | "
                   + "; ".join(f"{m}: {parts[m][key][2]}" for m in modes) + " |")
    doc += ["", "## The river-bed done-when", "", *done_when_table(data, graded), "",
            "## Thresholds side by side", "", *thresholds_side_by_side(data, graded), "",
            "## Schedule", "", schedule_table(schedule, {name: PlanCost(**c) for name, c in
                                                         record.get("estimated_cost", {}).items()},
                                              ranks),
            "Estimated from the measured cost per step of each flow mode "
            "(studies/gotoh2000/schedule.py, bench/fluid_cost.py).", "",
            "## Cost", "", *cost(record, graded), "",
            f"Contact mode `paper` (the paper's absolute dashpots for every pair) needs dt = "
            f"{_sci(paper_dt)} s with the {d_min * 1e3:g} mm class (stability bound of a packed "
            f"grain), {round(graded_dt / paper_dt)} times the steps of `{graded_mode}` at "
            f"{_sci(graded_dt)} s: as many times the wall time per simulated second, so the "
            "graded bed does not run it; the quick bed (1.5-3 mm) does, in the contact-mode "
            "comparison below.", "",
            "## Calibration on uniform sediment (Fig. 1)", "", *cal_lines, ""]
    sections = (("Thresholds per class (Fig. 3)", "thresholds", "fig3_thresholds.png"),
                ("Fractional transport rates (Fig. 4)", "transport",
                 "fig4_fractional_transport.png"),
                ("Velocity profiles (Fig. 5)", "profiles", "fig5_velocity_profiles.png"),
                ("Exchange layer (Fig. 6)", "exchange", "fig6_exchange_layer.png"))
    for title, key, figure in sections:
        doc += [f"## {title}", ""]
        if key == "transport":
            doc += ["A–M: Ashida–Michiue's law per class with its hiding correction and "
                    "tau*_cm = 0.05.", ""]
        for m in modes:
            doc += [f"### flow {m}", "", *parts[m][key][0], "",
                    f"![{title.split('(')[-1][:-1]}, {m}](graded/{m}/report/{figure})", ""]
    doc += ["## Open choices", "",
            "Each variant changes one choice of the graded sweep's config; the baseline is the "
            "graded sweep of the same flow mode at the same tau* (its first replicate: same bed "
            "config, own packing). The sheltering and bed-level rules act on the imposed log "
            "law only, so they run in `loglaw`.", "", *open_choices(out_dir, record, graded), "",
            "### Contact modes on the quick bed", "",
            "The paper's absolute dashpots (`paper`), per-pair dashpots at the paper's damping "
            "ratio (`scaled`) and LAMMPS's `gran/hooke/history` (the graded sweep's mode) on "
            "`inputs/quick.toml` (1.5-3 mm), where mode `paper` is affordable, from the same "
            "config (each mode packs its own bed).", "", *contact_modes(out_dir, record), "",
            "## Where the simulation departs, and why", ""]
    for m in modes:
        doc += [f"### flow {m}", "", *discussion(graded[m]),
                *([MODE_LIMITS[m]] if m in MODE_LIMITS else []), ""]
    doc += ["## Criteria of the marks", "",
            f"- thresholds: agreed if every class with a number is within {THRESHOLD_TOLERANCE:.0%} "
            f"(or 2 standard errors, where the standard error is under {THRESHOLD_TOLERANCE:.0%} of "
            "the ratio) of Ashida–Michiue; partly if the ratio at least decreases monotonically "
            "with d_i/d_m; else not. The reference-rate method is used where it gives a ratio "
            "tau*_ci/tau*_cm, else the fitted law; a threshold at or below zero counts as none.",
            f"- transport rates: agreed if each class's geometric-mean ratio to Ashida–Michiue is "
            f"within a factor {RATE_FACTOR_AGREED:g}, partly within {RATE_FACTOR_PARTLY:g}.",
            f"- profiles: agreed if the classes' u_p/u* at the bed surface differ by less than "
            f"{PROFILE_SPREAD_AGREED:.0%} of their mean at the highest tau* and the mixture profile "
            "is concave above and convex below the bed; partly if one of the two holds.",
            "- exchange layer: agreed if a power law in tau* has a positive exponent and the rank "
            "correlation exceeds 0.8; partly if the exponent is positive.",
            "- done-when: met as stated in each row; a class's threshold and ratio are the "
            "reference method's where it gives a ratio, else the fitted law's (the same rule as "
            "the thresholds' mark); the coarsest class "
            "moves at a run if its q*_Bi exceeds the run's detection limit."]
    path = out_dir / "REPRODUCTION.md"
    path.write_text("\n".join(doc) + "\n")
    return path
