"""The tables and paragraphs of REPRODUCTION.md, each written from the sweeps' numbers and the
verdicts of criteria.py (Markdown lines; the page module puts them in order)."""

from __future__ import annotations

import math
import re

import numpy as np

from mbs.io.records import MixtureRate, ReproductionRecord
from mbs.post import formulas
from mbs.post.defaults import DETECTION_SIGMAS, REFERENCE_W_STAR
from mbs.post.onset import reference_bracket
from mbs.post.sweep import SweepRun
from mbs.post.trend import formula_slope

from . import criteria as cr


def num(value, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    return f"{value:.{digits}g}"


def pm(value, err, digits: int = 3) -> str:
    if value is None:
        return "—"
    return num(value, digits) + (f" ± {num(err, 2)}" if err is not None else "")


def sci(x: float) -> str:
    """2 significant digits, exponent without padding (1.5e-8)."""
    return re.sub(r"e([+-])0*(\d)", r"e\1\2", f"{x:.2g}")


def _bracket_text(lo, hi) -> str:
    if lo is None and hi is None:
        return "—"
    if lo is None:
        return f"< {hi:.3g}"
    if hi is None:
        return f"> {lo:.3g}"
    return f"{lo:.3g}–{hi:.3g}"


def _interval_text(iv: dict | None) -> str:
    if not iv or iv.get("low") is None or iv.get("high") is None:
        return "no interval" + (f" ({iv['reason']})" if iv and iv.get("reason") else "")
    return f"[{iv['low']:.3g}, {iv['high']:.3g}]"


def _mode_table(first: str, modes: list[str], cells) -> list[str]:
    return [f"| {first} | " + " | ".join(f"flow {m}" for m in modes) + " |",
            "|---|" + "---|" * len(modes)] + cells


# ----------------------------------------------------------------------------- calibration

def calibration(curves: dict, fits: list[cr.CalibrationFit], chosen: dict[str, float | None],
                graded_alpha: dict[str, float | None]) -> list[str]:
    """q* of the uniform bed against Meyer-Peter-Mueller and Wong-Parker, every flow mode and
    alpha_cn side by side; per curve the geometric-mean ratio to MPM and the log-log slope.
    curves: (mode, alpha) -> [(tau*, q*, s.e.)], in the page's order."""
    keys = list(curves)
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
            cells.append(f"{pm(point[1], point[2])} ({num(ratio)})")
        lines.append(f"| {tau:g} | {num(mpm)} | {num(float(formulas.wong_parker(tau)))} | "
                     + " | ".join(cells) + " |")
    lines.append("")
    lo, hi = cr.CALIBRATION_SLOPE_RANGE
    for f in fits:
        lines.append(f"- flow {f.mode}, alpha_cn = {f.alpha:g}: geometric mean of q*/q*_MPM over "
                     f"the {f.n_points} points with tau* >= {cr.CALIBRATION_MIN_TAU:g} and q* > 0: "
                     f"**{num(f.ratio_to_mpm)}**; log-log slope of q* over tau* {lo:g}-{hi:g}: "
                     f"**{num(f.slope)}** ({f.n_slope} points; MPM "
                     f"{num(formula_slope(formulas.meyer_peter_mueller, lo, hi))}, Wong–Parker "
                     f"{num(formula_slope(formulas.wong_parker, lo, hi))} over the same range)")
    for mode, alpha in chosen.items():
        if alpha is not None:
            g = graded_alpha.get(mode)
            lines.append(f"- flow {mode}: chosen **alpha_cn = {alpha:g}** (geometric-mean ratio "
                         "closest to 1); " + (f"the graded sweep uses the config's alpha_cn = "
                                              f"{g:g}." if g is not None
                                              else "no graded sweep in this flow mode has run."))
    return lines


# ----------------------------------------------------------------------------- thresholds

def onset_table(found: cr.Onsets | None) -> list[str]:
    """Motion-onset brackets per class (in tau*_i) and of the mixture (in tau*_m), and the
    bracket of tau*_ci/tau*_cm they imply, against Ashida-Michiue."""
    if found is None:
        return []
    lines = ["Onset of motion (a model-free bracket: the class moves at a run if q*_Bi exceeds "
             f"{DETECTION_SIGMAS:g} standard errors), mixture onset in tau*_m: "
             f"**{_bracket_text(*found.mixture)}**.", "",
             "| class | d_i/d_m | onset in tau*_i | tau*_ci/tau*_cm bracket | Ashida–Michiue | "
             "A–M inside? |", "|---|---|---|---|---|---|"]
    for o in found.classes:
        lines.append(f"| {o.number} | {o.d_over_dm:.3f} | {_bracket_text(*o.onset)} | "
                     f"{_bracket_text(*o.ratio)} | {o.ashida_michiue:.3g} | {o.verdict} |")
    return lines


def thresholds(data: dict, verdict: cr.ThresholdMark | None) -> list[str]:
    """Fig. 3's numbers of one flow mode: tau*_ci/tau*_cm per class by both methods against
    Egiazaroff and Ashida-Michiue, tau*_cm, the ordering of the extreme classes, the onsets."""
    if verdict is None:
        return ["No thresholds: the graded sweep has no report."]
    lines = ["| class | d_i/d_m | ratio, reference W* = 0.002 | ratio, fitted law | Egiazaroff | "
             "Ashida–Michiue | reference / A–M |", "|---|---|---|---|---|---|---|"]
    ref_rows = {r["class"]: r for r in data["methods"].get("reference", {}).get("classes", [])}
    fit_rows = {r["class"]: r for r in data["methods"].get("fit", {}).get("classes", [])}
    for c in sorted(data.get("classes", []), key=lambda c: c["class"]):
        k, am = c["class"], c.get("ashida_michiue")
        ref, fit = ref_rows.get(k, {}), fit_rows.get(k, {})
        r = cr.class_threshold(data, k).row.get("ratio")
        rel = r / am if (r is not None and am) else None
        lines.append(f"| {k} | {c['d_over_dm']:.3f} | {pm(ref.get('ratio'), ref.get('ratio_uncertainty'))} "
                     f"| {pm(fit.get('ratio'), fit.get('ratio_uncertainty'))} | {num(c.get('egiazaroff'))} "
                     f"| {num(am)} | {num(rel)} |")
        for row, method in ((ref, "reference"), (fit, "fit")):
            why = row.get("ratio_missing_reason")
            if row.get("ratio") is None and why:
                lines.append(f"|  | | {method}: {why} | | | | |")
    cm = {m: data["methods"][m]["tau_star_cm"] for m in data["methods"]}
    lines += ["", "tau*_cm: " + "; ".join(f"{m}: {pm(v.get('value'), v.get('uncertainty'))}"
                                          + (f" ({v['reason']})" if v.get("reason") else "")
                                          for m, v in cm.items())]
    return lines + ["", ordering_statement(data), ""] + onset_table(verdict.onsets)


def threshold_why(verdict: cr.ThresholdMark | None) -> str:
    if verdict is None:
        return "no data"
    why = (f"{verdict.agreeing} of {verdict.judged} classes within {cr.THRESHOLD_TOLERANCE:.0%} "
           f"(or 2 s.e., where the s.e. is under {cr.THRESHOLD_TOLERANCE:.0%}) of Ashida–Michiue; "
           f"ratio {'decreases' if verdict.decreasing else 'does not decrease'} monotonically "
           f"with d_i/d_m over the {verdict.judged} classes with a number")
    if verdict.onsets and verdict.onsets.classes:
        found = verdict.onsets.classes
        inside = [o for o in found if o.verdict == cr.INSIDE]
        why += (f"; onset brackets hold Ashida–Michiue's ratio for {len(inside)} of {len(found)} "
                "classes (" + ", ".join(f"class {o.number}: {o.verdict}" for o in found) + ")")
    return why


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


def thresholds_per_class(data: dict[str, dict], graded: dict[str, list[SweepRun]]) -> list[str]:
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
            method, row, _ = cr.class_threshold(data[m], c["class"])
            th = row.get("tau_star_ci", {})
            cells.append(f"{pm(th.get('value'), th.get('uncertainty'))} "
                         f"{_interval_text(row.get('tau_star_ci_interval'))}"
                         + (f" ({method})" if method else ""))
            cells.append(pm(row.get("ratio"), row.get("ratio_uncertainty")))
            b = reference_bracket(graded[m], i) if graded.get(m) else None
            if b is None:
                cells.append("—")
            elif b.taus is None:
                cells.append(f"none: {b.reason} (lowest detection {num(b.lowest_w_detection)})")
            else:
                (t0, t1), (d0, d1) = b.taus, b.w_detection
                cells.append(f"{t0:g}–{t1:g}: {num(d0)}, {num(d1)} "
                             f"({'resolved' if b.resolved else 'NOT resolved'})")
        lines.append(f"| {c['class']} | {c['d_over_dm']:.3f} | {num(c['ashida_michiue'])} | "
                     + " | ".join(cells) + " |")
    cm_cells = []
    for m in modes:
        for method in ("reference", "fit"):
            v = data[m]["methods"].get(method, {})
            cm = v.get("tau_star_cm", {})
            if cm.get("value") is not None:
                cm_cells.append(f"{m}: {pm(cm['value'], cm.get('uncertainty'))} "
                                f"{_interval_text(v.get('tau_star_cm_interval'))} ({method})")
                break
        else:
            cm_cells.append(f"{m}: none")
    return lines + ["", "tau*_cm of the mixture: " + "; ".join(cm_cells) + "."]


# ----------------------------------------------------------------------------- against Ashida-Michiue

def _class_values(values) -> str:
    return ", ".join(f"class {k} {num(v)}" + (f" ({m})" if m else "") for k, v, m in values)


def ashida_michiue_rows(checks: cr.AshidaMichiueChecks,
                        default_mode: str = "") -> list[tuple[str, str, str]]:
    """(criterion, status, the numbers behind it) of each check, in order; default_mode: the
    flow mode the rate target is set for."""
    iv, coarse, fine, cm, top = (checks.intervals, checks.coarse, checks.fine, checks.tau_cm,
                                 checks.coarsest)
    above = f"tau*_m >= {cr.ABOVE_THRESHOLD:g}"
    lo, hi = cr.FINE_DIMENSIONAL
    cm_lo, cm_hi = cr.TAU_CM_RANGE
    return [
        ("per-class thresholds with intervals", iv.status,
         f"{len(iv.with_interval)} of {iv.n_classes} classes have tau*_ci with a bootstrap "
         "interval" + (f" (classes {', '.join(map(str, iv.with_interval))})" if iv.with_interval
                       else "")),
        (f"d_i/d_m >= {cr.COARSE_D_RATIO:g}: tau*_ci/tau*_cm within "
         f"{cr.COARSE_RATIO_TOLERANCE:.0%} of Ashida–Michiue", coarse.status,
         "tau*_ci/tau*_cm vs A–M " + ", ".join(num(t) for t in coarse.targets) + ": "
         + _class_values(coarse.values)),
        (f"finer classes: tau_ci/tau_cm within {lo:g}-{hi:g}", fine.status,
         f"tau_ci/tau_cm = (tau*_ci/tau*_cm) d_i/d_m (A–M {formulas.ASHIDA_MICHIUE_FINE_COEFF:g}): "
         + _class_values(fine.values)),
        (f"tau*_cm between {cm_lo:g} and {cm_hi:g}", cm.status,
         "tau*_cm " + "; ".join(f"{m} {num(v)}" for m, v in cm.values)),
        (f"the coarsest class moves at tau*_m >= {cr.COARSEST_SHEAR:g} within a factor "
         f"{cr.COARSEST_RATE_FACTOR:g} of Ashida–Michiue", top.status,
         f"d_i/d_m {num(top.d_over_dm)}: above its detection limit in {top.moving} of {top.runs} "
         f"runs at tau*_m >= {cr.COARSEST_SHEAR:g}; geometric-mean q*_Bi / A–M {num(top.ratio)}"),
        (f"rates above the threshold ({above}): every class's geometric-mean q*_Bi / A–M within "
         f"1/{cr.RATE_TARGET:g}-{cr.RATE_TARGET:g} (the target of the default mode"
         + (f", {default_mode}" if default_mode else "") + ")", checks.rates.status,
         ", ".join(f"class {k} {num(g)}" + _missed(g, m) for k, g, m, _ in checks.rates.values)),
        (f"between-replicate s.e. at most {cr.SPREAD_TARGET:.0%} of the rate at every shear with "
         f"{above}", checks.spread.status, _spread_text(checks.spread)),
    ]


def _missed(ratio: float | None, factor: float | None) -> str:
    """How far a ratio misses 1/RATE_TARGET..RATE_TARGET, in words."""
    if ratio is None or factor is None:
        return " (no rate)"
    if factor <= 1.0:
        return ""
    bound = f"1/{cr.RATE_TARGET:g}" if ratio < 1 else f"{cr.RATE_TARGET:g}"
    return f" (missed: {factor:.3g} times {'below' if ratio < 1 else 'above'} {bound})"


def _spread_text(spread: cr.SpreadCheck) -> str:
    if not spread.values:
        return "no shear above the threshold"
    cells = []
    for k, worst, tau, _, unjudged in spread.values:
        text = f"class {k} " + ("—" if worst is None else f"{worst:.0%} (tau*_m {tau:g})")
        if unjudged:
            text += f", {unjudged} shear{'s' if unjudged > 1 else ''} without a spread"
        cells.append(text)
    low, high = spread.beds or (0, 0)
    beds = f"{low}" if low == high else f"{low}–{high}"
    return f"the largest s.e./mean over the shears ({beds} beds a shear): " + ", ".join(cells)


def ashida_michiue_table(checks: dict[str, cr.AshidaMichiueChecks],
                         default_mode: str = "") -> list[str]:
    modes = list(checks)
    if not modes:
        return ["No graded sweep in this output."]
    rows = {m: ashida_michiue_rows(checks[m], default_mode) for m in modes}
    return _mode_table("criterion", modes, [
        f"| {criterion} | " + " | ".join(f"**{rows[m][k][1]}**: {rows[m][k][2]}" for m in modes)
        + " |" for k, (criterion, _, _) in enumerate(rows[modes[0]])])


# ----------------------------------------------------------------------------- transport

def seconds(value) -> str:
    return "—" if value is None else f"{value:.3g} s"


def run_note(state: cr.RunState) -> str:
    """How a run's bed moved: from when it moved steadily, or why it has no rate."""
    if state.not_started:
        return f"not moving within {seconds(state.observed)}"
    if state.unsteady:
        return f"moving, not steadily within {seconds(state.observed)}"
    if not state.rated:
        return "no steady window"
    if state.late:
        return f"steady from {seconds(state.incubation)} (started late)"
    if state.incubation is not None:
        return f"steady from {seconds(state.incubation)}"
    if state.observed is not None:
        return f"steady, no motion beyond its detection limit within {seconds(state.observed)}"
    return "steady"


def _rate_cell(p: cr.RatePoint, state: cr.RunState) -> str:
    if state.not_started:
        return f"0 (not within {seconds(state.observed)}) / {num(p.ashida_michiue)}"
    return f"{pm(p.q_star, p.q_star_se)} / {num(p.ashida_michiue)} = {num(p.ratio)}"


def _split(rates: cr.ClassRates) -> str:
    text = (f"**{num(rates.ratio)}** ({rates.shears} of {rates.of_shears} shears, "
            f"{rates.runs} runs")
    return text + (f", {rates.not_started} not started" if rates.not_started else "") + ")"


def _beds(row: cr.Shear) -> str:
    """The runs at a shear, and how many of them had not started or have no rate."""
    at_rest = row.classes[0].not_started if row.classes else 0
    rated = row.classes[0].beds if row.classes else 0
    text = f"{row.runs}" + (f", {at_rest} not started" if at_rest else "")
    return text + (f", {row.runs - rated} without a rate" if rated < row.runs else "")


def transport(runs: list[SweepRun], points: list[list[cr.RatePoint]],
              verdict: cr.RateMark) -> list[str]:
    if not runs:
        return ["No analysed graded runs."]
    n = len(points[0])
    lo = f"tau*_m >= {cr.ABOVE_THRESHOLD:g}"
    lines = [f"Geometric mean over the shears of the replicate beds' mean q*_Bi over Ashida–Michiue's "
             f"rate, per class, above the threshold ({lo}, judged) and near it (below, reported); a "
             "bed that has not started moving within its run counts as 0 in its shear's mean "
             "(docs/post.md), a shear with a mean or an A–M rate at or below 0 has no ratio.", "",
             "| class | d_i/d_m | above the threshold | near the threshold |", "|---|---|---|---|"]
    for i in range(n):
        lines.append(f"| {i + 1} | {runs[0].summary.classes[i].d_over_dm:.3f} | "
                     f"{_split(verdict.above[i])} | {_split(verdict.near[i])} |")
    lines += ["", "Per shear: the beds' mean q*_Bi ± its between-replicate standard error (std / "
              "sqrt N) / Ashida–Michiue = ratio, and the s.e. as a fraction of the mean (target "
              f"at most {cr.SPREAD_TARGET:.0%} at {lo}).", "",
              "| tau* (d_m) | beds | " + " | ".join(
                  f"class {i + 1}: mean / A–M = ratio (s.e./mean)" for i in range(n)) + " |",
              "|---|---|" + "---|" * n]
    for row in cr.shears(runs):
        cells = [f"{pm(c.mean, c.se_between)} / {num(c.ashida_michiue)} = {num(c.ratio)} "
                 f"({'—' if c.relative_se is None else f'{c.relative_se:.0%}'})"
                 for c in row.classes]
        lines.append(f"| {row.tau_star:g} | {_beds(row)} | " + " | ".join(cells) + " |")
    lines += ["", "Per run: q*_Bi (sim) ± its block error / A–M = ratio, and how its bed moved: "
              "the time it moved steadily from (its incubation; a bed that started late is "
              "measured over its first steady block), or why it has no rate.", "",
              "| run | tau* (d_m) | bed | " + " | ".join(
                  f"class {i + 1}: q*_Bi (sim) / A–M" for i in range(n)) + " |",
              "|---|---|---|" + "---|" * n]
    for r, row in zip(runs, points):
        state = cr.run_state(r)
        lines.append(f"| {r.run_dir.name} | {r.tau_star:g} | {run_note(state)} | "
                     + " | ".join(_rate_cell(p, state) for p in row) + " |")
    return lines


def transport_why(runs: list[SweepRun], verdict: cr.RateMark) -> str:
    if not runs:
        return "no data"
    above = ", ".join(num(c.ratio) for c in verdict.above)
    near = ", ".join(num(c.ratio) for c in verdict.near)
    return (f"per-class geometric-mean ratios above the threshold (tau*_m >= "
            f"{cr.ABOVE_THRESHOLD:g}) {above}; near it {near}, not judged (agreed: all within "
            f"1/{cr.RATE_FACTOR_AGREED:g}..{cr.RATE_FACTOR_AGREED:g} above the threshold, partly: "
            f"1/{cr.RATE_FACTOR_PARTLY:g}..{cr.RATE_FACTOR_PARTLY:g})")


# ----------------------------------------------------------------------------- profiles

def profiles(verdict: cr.ProfileMark | None) -> list[str]:
    if verdict is None:
        return ["No profiles."]
    lines = []
    for s in verdict.shears:
        lines += [f"tau* = {s.tau_star:g} (nearest run to {s.target:g}): u_p/u* per class at "
                  "z = (y - y_b0)/d_m", "",
                  "| class | " + " | ".join(f"z = {lv:+g}" for lv in cr.PROFILE_LEVELS) + " |",
                  "|---|" + "---|" * len(cr.PROFILE_LEVELS)]
        lines += [f"| {i + 1} | " + " | ".join(num(u) for u in row) + " |"
                  for i, row in enumerate(s.u_over_ustar)]
        lines += ["", f"class spread of u_p/u* at z = 0: {num(s.spread)} "
                  "((max - min)/mean over the classes)", ""]
    return lines


def profiles_why(verdict: cr.ProfileMark | None) -> str:
    if verdict is None:
        return "no data"
    return (f"class spread at the bed surface at the highest tau*: {num(verdict.spread_at_highest)} "
            f"(agreed below {cr.PROFILE_SPREAD_AGREED:g}); mixture profile concave above / convex "
            f"below the bed: {'yes' if verdict.inflected else 'no'} ({verdict.inflected_runs} of "
            f"{verdict.judged_runs} runs)")


# ----------------------------------------------------------------------------- exchange layer

def exchange_layer(runs: list[SweepRun], verdict: cr.ExchangeMark) -> list[str]:
    lines = ["| tau* | exchange layer / d_m | note |", "|---|---|---|"]
    for r in runs:
        ex = r.summary.exchange_layer or {}
        lines.append(f"| {r.tau_star:g} | {num(ex.get('thickness_over_dm'))} | {ex.get('note') or ''} |")
    if verdict.exponent is None:
        return lines + ["", f"Fewer than {cr.EXCHANGE_MIN_RUNS} runs with a positive thickness: "
                        "no trend fitted."]
    return lines + ["", f"Fitted trend over the {verdict.n_runs} runs with a positive thickness: "
                    f"**delta/d_m = {verdict.prefactor:.3g} tau*^{verdict.exponent:.2f}**; Spearman "
                    f"rank correlation {verdict.rank_correlation:.2f}."]


def exchange_why(verdict: cr.ExchangeMark) -> str:
    if verdict.exponent is None:
        return f"{verdict.n_runs} runs with a positive thickness"
    return f"exponent {verdict.exponent:.2f}, rank correlation {verdict.rank_correlation:.2f}"


# ----------------------------------------------------------------------------- open choices

def open_choices(choices: dict[str, list[SweepRun]], graded: dict[str, list[SweepRun]],
                 mode_of) -> list[str]:
    """Each variant (sweep name -> its runs) against the graded sweep of its own flow mode at the
    same tau* (its first replicate there)."""
    if not choices:
        return ["No open-choice sweeps in this output."]
    lines = ["| variant | flow | tau* | q*_m variant | q*_m baseline | variant / baseline | "
             "exchange layer / d_m (variant, baseline) |", "|---|---|---|---|---|---|---|"]
    for name, runs in choices.items():
        mode = mode_of(name)
        base = {}
        for r in graded.get(mode, []):
            base.setdefault(round(r.tau_star, 6), r)
        for r in runs:
            b = base.get(round(r.tau_star, 6))
            if not r.summary.ok:
                lines.append(f"| {name.split('/')[-1]} | {mode} | {r.tau_star:g} | not analysed "
                             "| | | |")
                continue
            tv, tb = r.summary.total or {}, ((b.summary.total or {}) if b else {})
            q, qb = tv.get("q_star"), tb.get("q_star")
            ratio, err = None, None
            if q and qb:
                ratio = q / qb
                err = ratio * math.hypot((tv.get("q_star_se") or 0) / q, (tb.get("q_star_se") or 0) / qb)
            if q is None:
                state = cr.run_state(r)
                why = run_note(state) if state.not_started or state.unsteady else next(
                    (m["reason"] for m in (r.summary.missing or [])
                     if "mixture" in m.get("quantity", "")), "no mixture rate")
                q_text = f"— ({why[:90]})"
            else:
                q_text = pm(q, tv.get("q_star_se"))
            ev = (r.summary.exchange_layer or {}).get("thickness_over_dm")
            eb = (b.summary.exchange_layer or {}).get("thickness_over_dm") if b else None
            lines.append(f"| {name.split('/')[-1]} | {mode} | {r.tau_star:g} | {q_text} | "
                         f"{pm(qb, tb.get('q_star_se'))} | {pm(ratio, err)} | {num(ev)}, {num(eb)} |")
    return lines


def contact_modes(runs: dict[str, dict[float, SweepRun]], dts: dict) -> list[str]:
    """The contact modes side by side on one bed, each against hooke_history (mode -> runs by
    rounded tau*; dts: (mode, rounded tau*) -> dt)."""
    if not runs:
        return ["No contact-mode sweeps in this output."]
    base = runs.get("hooke_history", {})
    lines = ["| mode | dt [s] | tau* | q*_m | / hooke_history | per class q*_Bi |",
             "|---|---|---|---|---|---|"]
    for mode, by_tau in runs.items():
        for tau, r in sorted(by_tau.items()):
            t = r.summary.total or MixtureRate()
            q, e = t.get("q_star"), t.get("q_star_se")
            b = (base.get(tau).summary.total or MixtureRate()) if base.get(tau) else MixtureRate()
            ratio = err = None
            if q and b.get("q_star"):
                ratio = q / b.q_star
                err = ratio * math.hypot((e or 0) / q, (b.get("q_star_se") or 0) / b.q_star)
            classes = run_note(cr.run_state(r)) if q is None else ", ".join(
                pm(c.get("q_star"), c.get("q_star_se")) for c in r.summary.classes)
            lines.append(f"| {mode} | {num(dts.get((mode, tau)), 2)} | {tau:g} | {pm(q, e)} | "
                         f"{pm(ratio, err)} | {classes} |")
    return lines


# ----------------------------------------------------------------------------- cost

def cost(record: ReproductionRecord, graded: dict[str, list[SweepRun]]) -> list[str]:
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
        totals = [(r, r.summary.total or MixtureRate()) for r in runs]
        rel = [t.q_star_se / t.q_star for r, t in totals
               if t.get("q_star") and t.get("q_star_se") is not None and r.tau_star >= 0.1]
        if rel:
            lines.append(f"- flow {mode}: relative standard error of the mixture rate q*_m at "
                         f"tau* >= 0.1: median {np.median(rel):.1%}, largest {max(rel):.1%} (block "
                         "averaging over the steady window of each run).")
        spread = cr.beds_against_windows(runs)
        if spread.n:
            lines.append(f"- flow {mode}: at tau*_m >= {cr.ABOVE_THRESHOLD:g} the replicate beds' "
                         f"spread (between-replicate s.e.) is {spread.median:.2g} times (median; "
                         f"{spread.low:.2g}-{spread.high:.2g} over the {spread.n} classes and shears "
                         "that move) what their runs' block errors give: "
                         + ("the beds differ more than a window's noise, so more beds, not longer "
                            "windows, shrink it." if spread.median > 2 else
                            "the beds agree within a window's noise, so longer windows would "
                            "shrink it as well as more beds."))
    return lines


# ----------------------------------------------------------------------------- why

def departures(graded: list[SweepRun]) -> list[str]:
    """Computed observations that explain where the simulation departs from the formulas."""
    lines = []
    if graded:
        first = graded[0].summary
        surface = (first.get("surface") or {}).get("composition_initial")
        if surface:
            cells = ", ".join(f"class {c.index} {frac:.3f} (bed {c.f0:.3f})"
                              for c, frac in zip(first.classes, surface))
            lines.append(f"- **Surface of the bed.** Area fraction of each class in the surface "
                         f"band at the first frame of the lowest-shear run (tau* = "
                         f"{graded[0].tau_star:g}, after its spin-up; bed fraction in brackets): "
                         f"{cells}. A class "
                         "that is missing from the surface can only move once the bed above it "
                         "has been reworked.")
        for h in cr.hardly_moving(graded):
            lines.append(f"- **Class {h.number} hardly moves**: significant transport in "
                         f"{h.moving} of {h.runs} runs, up to tau*_i = {h.max_tau_star_i:.3g}.")
        gms = cr.high_shear_ratios(graded)
        if gms:
            lines.append(f"- **At high shear (tau* >= {cr.HIGH_SHEAR:g})**, geometric-mean ratio to "
                         "Ashida–Michiue per class: " + ", ".join(
                             f"class {k} {num(g)}" for k, g in gms.items()) + "; " + "; ".join(
                             f"{what} of the formula: class{'es' if len(ks) > 1 else ''} "
                             + ", ".join(map(str, ks)) for what, ks in cr.rate_groups(gms).items()
                             if ks) + ".")
    return lines or ["No analysed runs."]


# ----------------------------------------------------------------------------- criteria

def criteria_of_the_marks() -> list[str]:
    return [
        f"- thresholds: agreed if every class with a number is within {cr.THRESHOLD_TOLERANCE:.0%} "
        f"(or 2 standard errors, where the standard error is under {cr.THRESHOLD_TOLERANCE:.0%} of "
        "the ratio) of Ashida–Michiue; partly if the ratio at least decreases monotonically "
        "with d_i/d_m; else not. The reference-rate method is used where it gives a ratio "
        "tau*_ci/tau*_cm, else the fitted law; a threshold at or below zero counts as none.",
        f"- transport rates: agreed if each class's geometric-mean ratio to Ashida–Michiue above "
        f"the threshold (tau*_m >= {cr.ABOVE_THRESHOLD:g}, over the shears: the replicate beds' "
        f"mean at each) is within a factor {cr.RATE_FACTOR_AGREED:g}, partly within "
        f"{cr.RATE_FACTOR_PARTLY:g}; near the threshold (below) the ratios are reported, not "
        "judged: there Ashida–Michiue's rate falls to zero and any shift of the simulated "
        "threshold gives ratios of orders of magnitude.",
        "- a run whose bed has not started moving within its run (no steady block of motion to "
        "its last frame) counts as a rate of 0 at its shear (its rate is at or below its "
        "detection limit), in the means, spreads, thresholds and onset brackets; a run whose "
        "bed started late is measured over its first steady block (docs/post.md).",
        f"- profiles: agreed if the classes' u_p/u* at the bed surface differ by less than "
        f"{cr.PROFILE_SPREAD_AGREED:.0%} of their mean at the highest tau* and the mixture profile "
        "is concave above and convex below the bed; partly if one of the two holds.",
        "- exchange layer: agreed if a power law in tau* has a positive exponent and the rank "
        f"correlation exceeds {cr.EXCHANGE_RANK_AGREED:g}; partly if the exponent is positive.",
        "- thresholds and rates against Ashida–Michiue: met as stated in each row; a class's "
        "threshold and ratio are the reference method's where it gives a ratio, else the fitted "
        "law's (the same rule as the thresholds' mark); the coarsest class moves at a run if its "
        "q*_Bi exceeds the run's detection limit."]
