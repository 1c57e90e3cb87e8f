"""`mbs report SWEEP_DIR`: post-process the sweep's runs, estimate the thresholds, draw
Figs. 1-6 and write SWEEP_DIR/report/{report.md, thresholds.json, fig*.png, fig*.pdf}."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from mbs import physics

from . import defaults, figures, formulas
from mbs.io.dump import DumpError
from mbs.io.files import write_atomic
from mbs.io.rundir import RunDir, SweepDir
from .incubation import class_rate, mixture_rate, not_started
from .reader import DumpSource
from .steady import FIRST_BLOCK
from .runinfo import RunInfoError, assign_classes, load_run_info
from .sweep import (SweepRun, between_replicate_errors, class_points, load_sweep,
                    mixture_points)
from .tables import write_json
from .thresholds import METHODS, bootstrap_interval, estimate_threshold, threshold_ratio

FIG5_TAU_STARS = (0.06, 0.6)      # the paper's Fig. 5 panels


def sweep_thresholds(runs: list[SweepRun]) -> dict:
    """Per-class tau*_ci by each method, tau*_cm of the mixture, and the ratios."""
    graded = [r for r in runs if r.n_classes > 1 and r.summary.ok]
    out = {"methods": {}, "n_runs": len(graded), "classes": []}
    if not graded:
        out["reason"] = "no analysed graded runs in the sweep"
        return out
    first = graded[0].summary.classes
    mix = mixture_points(graded)
    group = np.array([r.tau_star for r in graded], dtype=float)
    out["replicates"] = int(np.unique(np.round(group, 10), return_counts=True)[1].max())

    def per_run(i=None):
        """tau* and q* of every run (not combined): class i, or the mixture (i None); a bed
        that has not started within its run counts as 0 (post/incubation.py)."""
        if i is None:
            rates = [mixture_rate(r.summary) for r in graded]
            return group, np.array([np.nan if x.q_star is None else x.q_star for x in rates])
        rates = [class_rate(r.summary, i) for r in graded]
        return (np.array([r.summary.classes[i].number("tau_star_i") for r in graded]),
                np.array([np.nan if x.q_star is None else x.q_star for x in rates]))

    for method in METHODS:
        cm = estimate_threshold(method, mix["tau_star"], mix["q_star"], mix["q_star_se"])
        rows = []
        for i, c in enumerate(first):
            p = class_points(graded, i)
            ci = estimate_threshold(method, p["tau_star"], p["q_star"], p["q_star_se"])
            ratio, unc, why = threshold_ratio(ci, cm)
            rows.append({"class": c.index, "d": c.d, "d_over_dm": c.d_over_dm,
                         "tau_star_ci": ci.as_dict(),
                         "tau_star_ci_interval": bootstrap_interval(method, *per_run(i), group),
                         "ratio": ratio, "ratio_uncertainty": unc,
                         "ratio_missing_reason": why})
        out["methods"][method] = {"tau_star_cm": cm.as_dict(),
                                  "tau_star_cm_interval": bootstrap_interval(method, *per_run(),
                                                                             group),
                                  "classes": rows}
    out["classes"] = [{"class": c.index, "d_over_dm": c.d_over_dm,
                       "egiazaroff": float(formulas.egiazaroff_ratio(c.d_over_dm))
                       if c.d_over_dm > 1 / 19 else None,
                       "ashida_michiue": float(formulas.ashida_michiue_ratio(c.d_over_dm))}
                      for c in first]
    return out


def _nearest(runs: list[SweepRun], tau: float) -> SweepRun | None:
    ok = [r for r in runs if r.summary.profiles]
    return min(ok, key=lambda r: abs(np.log(r.tau_star / tau))) if ok else None


def _fmt(v, unc=None, digits=3):
    if v is None:
        return "—"
    return f"{v:.{digits}g}" + (f" ± {unc:.2g}" if unc is not None else "")


def _refused(sweep_dir: Path) -> tuple[int, str] | None:
    """(exit status, why) if no report can be made in sweep_dir: not a folder, or a link or a
    file where the report's folder goes (nothing is written through one); else None."""
    out = SweepDir(sweep_dir).report
    if not sweep_dir.is_dir():
        return 1, f"{sweep_dir} is not a directory"
    if out.is_symlink() or (out.exists() and not out.is_dir()):
        return 2, (f"error: {out}: a symbolic link or a file where the report's folder goes; "
                   "nothing written (remove it)")
    return None


def make_report(sweep_dir: Path, reader: str = "numpy", redo: bool = False) -> int:
    refused = _refused(sweep_dir)
    if refused:
        print(f"mbs report: {refused[1]}", file=sys.stderr)
        return refused[0]
    runs, notes, skipped = load_sweep(sweep_dir, reader=reader, redo=redo)
    if not runs:
        for text in notes:              # why each run was left out
            print(f"mbs report: note: {text}", file=sys.stderr)
        found = (f"no finished, readable run (left out: {', '.join(skipped)})" if skipped else
                 f"no run directories (subdirectories with {RunDir.RECORD})")
        print(f"mbs report: {sweep_dir} holds {found}", file=sys.stderr)
        return 1
    out = SweepDir(sweep_dir).report
    out.mkdir(exist_ok=True)
    made: dict[str, Path] = {}
    graded = [r for r in runs if r.n_classes > 1 and r.summary.ok]
    uniform = [r for r in runs if r.n_classes == 1 and r.summary.ok]

    # Fig. 1: uniform runs if the sweep has them, else the mixture as one sediment (said so)
    if uniform:
        pts = {"tau_star": np.array([r.tau_star for r in uniform]),
               "q_star": np.array([r.summary.classes[0].number("q_star") for r in uniform]),
               "q_star_se": np.array([r.summary.classes[0].q_star_se or 0 for r in uniform])}
        label = "simulated, uniform grains"
        title = "Fig. 1  uniform-sediment calibration"
    else:
        pts = mixture_points(graded)
        label = r"simulated mixture as one sediment ($d_m$)"
        title = "Fig. 1  the mixture as one sediment (no uniform runs)"
        notes.append("Fig. 1: the sweep has no uniform-sediment runs; it shows the mixture's total "
                     "q*_m against tau*_m instead")
    made["fig1"] = figures.fig1_uniform(out, pts["tau_star"], pts["q_star"], pts["q_star_se"], label,
                                        title)

    # Fig. 2: the bed of the highest-shear run, at its first and last frame
    fig2_run = graded[-1] if graded else (uniform[-1] if uniform else None)
    if fig2_run is not None:
        try:
            info = load_run_info(fig2_run.run_dir)
            source = DumpSource(info.dump_path, info.dt, reader=reader, dimension=info.dimension)
            first, last = source.frame(0), source.frame(-1)
            class_of = assign_classes(first.diameter, info.classes)
            made["fig2"] = figures.fig2_bed(
                out, [(rf"$\tau^*$ = {info.tau_star:g}: first dump frame, t = {first.time:.3g} s",
                       first),
                      (rf"$\tau^*$ = {info.tau_star:g}: last frame, t = {last.time:.3g} s", last)],
                class_of, len(info.classes), info.diameters,
                (fig2_run.summary.bed or {}).get("y_b0"))
        except (DumpError, RunInfoError) as exc:
            notes.append(f"Fig. 2 not drawn: {exc}")

    thresholds = sweep_thresholds(runs)
    write_json(SweepDir(sweep_dir).thresholds, thresholds)
    if graded:
        d_ratio = np.array([c.d_over_dm for c in graded[0].summary.classes])
        est = {}
        for method, m in thresholds["methods"].items():
            est[method] = (np.array([np.nan if r["ratio"] is None else r["ratio"] for r in m["classes"]]),
                           np.array([np.nan if r["ratio_uncertainty"] is None else r["ratio_uncertainty"]
                                     for r in m["classes"]]))
        made["fig3"] = figures.fig3_thresholds(out, d_ratio, est, _threshold_reasons(thresholds))
        pts = [between_replicate_errors(class_points(graded, i)) for i in range(len(d_ratio))]
        beds = int(max(max(p["n"]) for p in pts)) if pts else 1
        made["fig4"] = figures.fig4_fractional(
            out, pts, d_ratio, [c.d for c in graded[0].summary.classes],
            bars=(f"bars: ±1 s.e. between the replicate beds (up to {beds} a shear; a bed that "
                  "has not started counts as 0)" if beds > 1 else
                  "bars: ±1 block standard error of the run (one bed a shear)"))
    else:
        notes.append("Figs. 3 and 4 not drawn: no analysed graded runs")

    panels = []
    for tau in FIG5_TAU_STARS:
        r = _nearest(graded or uniform, tau)
        if r is None or any(p["tau_star"] == r.tau_star for p in panels):
            continue
        prof = r.summary.profiles
        panels.append({"tau_star": r.tau_star, "ustar": r.summary.ustar,
                       "z": prof["z_over_dm"], "concentration": prof["concentration"],
                       "cutoff": (r.summary.exchange_layer or {}).get("cutoff_velocity"),
                       "velocity": [[np.nan if v is None else v for v in row]
                                    for row in prof["velocity"]],
                       "labels": [f"class {c.index} ($d_i/d_m$ = {c.d_over_dm:.2f})"
                                  for c in r.summary.classes]})
    if panels:
        made["fig5"] = figures.fig5_profiles(out, panels)
    layer_runs = [r for r in runs if r.summary.exchange_layer]
    if layer_runs:
        layers = [r.summary.exchange_layer for r in layer_runs]
        made["fig6"] = figures.fig6_exchange_layer(
            out, [r.tau_star for r in layer_runs],
            [np.nan if e["thickness_over_dm"] is None else e["thickness_over_dm"] for e in layers],
            [e["lower_bound"] for e in layers],
            [e.get("z_motion_stops_over_dm") for e in layers],
            "cut-off: " + layers[0]["cutoff_definition"] + "; profile bins "
            f"{defaults.PROFILE_BIN_WIDTH_DM:g} d_m (linear interpolation between bin centres)")

    _write_markdown(SweepDir(sweep_dir).report_md, sweep_dir, runs, thresholds, made, notes)
    for text in notes:
        print(f"mbs report: note: {text}", file=sys.stderr)
    print(f"wrote {SweepDir(sweep_dir).report_md} and {len(made)} figures (PNG + PDF) in {out}")
    left_out = [r.run_dir.name for r in runs if not r.summary.ok] + skipped
    if left_out:
        print(f"mbs report: built from {len(runs) - len(left_out) + len(skipped)} of "
              f"{len(runs) + len(skipped)} runs; not used: {', '.join(left_out)}", file=sys.stderr)
        return 1
    return 0


def _threshold_reasons(thresholds: dict) -> dict[str, str]:
    """method -> why no class ratio came out (tau*_cm's reason, else the first class's)."""
    out = {}
    for method, m in thresholds.get("methods", {}).items():
        if any(row["ratio"] is not None for row in m["classes"]):
            continue
        cm = m["tau_star_cm"]
        out[method] = (f"tau*_cm: {cm['reason']}" if cm["value"] is None or cm["reason"] else
                       m["classes"][0]["ratio_missing_reason"]) if m["classes"] else "no classes"
    return out


def _layer_qualifier(ex: dict) -> str:
    """What an exchange-layer number in the table means beyond its value."""
    status = ex.get("status")
    if ex.get("lower_bound"):
        return " (lower bound)"
    if status == "zero":
        return f" (motion stops at z = {ex['z_motion_stops_over_dm']:+.2f} d_m, above the initial bed)"
    if status == "no motion":
        return " (no grain moves faster than the cut-off)"
    return ""


def _interval(iv: dict | None) -> str:
    if not iv or iv.get("low") is None:
        return ""
    return f" [{_fmt(iv['low'])}, {_fmt(iv['high'])}]"


def _write_markdown(path: Path, sweep_dir: Path, runs, thresholds, made, notes) -> None:
    lines = [f"# Sweep report: {sweep_dir.name}", "",
             f"{len(runs)} runs. q* per class: q*_Bi = q_Bi / (f0_i sqrt((s-1) g d_i^3)), "
             "q_Bi = (1/L) sum A2 d^2 u_p over the steady window (block-averaged standard error).",
             "", "## Runs", "",
             "| run | tau* | status | steady | window [s] | q*_m (mixture) | q*_m detection limit "
             "| exchange layer / d_m |",
             "|---|---|---|---|---|---|---|---|"]
    for r in runs:
        s = r.summary
        w = s.get("window") or {}
        tot = s.get("total") or {}
        ex = s.get("exchange_layer") or {}
        win = f"{w['t_start']:.3g}–{w['t_end']:.3g}" if w.get("t_start") is not None else "—"
        if w.get("method") == FIRST_BLOCK:
            win += " (first steady block: the bed started late)"
        elif not_started(s):
            win += f" (the bed not moving within {w['observed']:.3g} s: counted as q* 0)"
        thick = _fmt(ex.get("thickness_over_dm")) + _layer_qualifier(ex)
        lines.append(f"| {r.run_dir.name} | {r.tau_star:.4g} | {s.get('status')} | "
                     f"{w.get('steady')} | {win} | {_fmt(tot.get('q_star'), tot.get('q_star_se'))} "
                     f"| {_fmt(tot.get('q_star_detection'))} | {thick} |")
    lines += ["", "## Critical Shields numbers per class", "",
              f"reference: W*_i = q*_Bi / tau*_i^1.5 reaches {defaults.REFERENCE_W_STAR:g} "
              "(log-log interpolation between the bracketing runs); fit: q* = A (tau* - tau*_c)^1.5 "
              "fitted to the runs with q* > 0 and extrapolated to zero. tau*_cm: the same method "
              "on the mixture's total transport against tau*_m. "
              f"Reference curves use tau*_cm = {physics.TAU_STAR_CM:g}. "
              f"Replicates at one tau* are combined (mean q*; error the larger of their spread and "
              f"the block errors); [a, b]: the {defaults.BOOTSTRAP_LEVEL:.0%} interval of the "
              f"threshold over {defaults.BOOTSTRAP_DRAWS} resamples of the replicates "
              f"({thresholds.get('replicates', 1)} per tau* at most).", ""]
    methods = thresholds.get("methods", {})
    if methods:
        head = "| class | d_i/d_m | " + " | ".join(
            f"tau*_ci ({m}) | ratio ({m})" for m in methods) + " | Egiazaroff | Ashida–Michiue |"
        lines += [head, "|" + "---|" * (4 + 2 * len(methods))]
        for k, ref in enumerate(thresholds["classes"]):
            cells = []
            for m in methods.values():
                row = m["classes"][k]
                ci = row["tau_star_ci"]
                cells += [_fmt(ci["value"], ci["uncertainty"])
                          + _interval(row.get("tau_star_ci_interval")),
                          _fmt(row["ratio"], row["ratio_uncertainty"])]
            lines.append(f"| {ref['class']} | {ref['d_over_dm']:.3f} | " + " | ".join(cells)
                         + f" | {_fmt(ref['egiazaroff'])} | {_fmt(ref['ashida_michiue'])} |")
        lines += [""]
        for name, m in methods.items():
            cm = m["tau_star_cm"]
            lines.append(f"- tau*_cm ({name}): {_fmt(cm['value'], cm['uncertainty'])}"
                         + _interval(m.get("tau_star_cm_interval"))
                         + (f" — {cm['reason']}" if cm["reason"] else ""))
            for row in m["classes"]:
                if row["ratio"] is None:
                    lines.append(f"- class {row['class']} ({name}): missing — {row['ratio_missing_reason']}")
    else:
        lines.append(f"Thresholds not estimated: {thresholds.get('reason', 'no graded runs')}.")
    lines += ["", "## Figures", ""]
    for key, png in sorted(made.items()):
        lines.append(f"![{key}]({png.name})  ")
    if notes or any(r.summary.missing or r.summary.messages for r in runs):
        lines += ["", "## Missing numbers and notes", ""]
        lines += [f"- {n}" for n in notes]
        for r in runs:
            for m in (r.summary.missing or []):
                lines.append(f"- {r.run_dir.name}: {m['quantity']}: {m['reason']}")
            for text in (r.summary.messages or []):
                lines.append(f"- {r.run_dir.name}: note: {text}")
    write_atomic(path, "\n".join(lines) + "\n")
