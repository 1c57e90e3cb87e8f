"""REPRODUCTION.md: a `mbs reproduce` output compared point by point with the paper and the
classic formulas (model.md s8), each of the paper's findings marked agreed / partly / not by a
stated criterion with the numbers behind it (outputs.py reads the sweeps, criteria.py judges,
sections.py writes the tables).

Reads only what the sweeps left: each run's summary.json and run.json, each sweep's
report/thresholds.json; writes REPRODUCTION.md and calibration.png (+ .pdf) in the output folder.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from mbs.io.files import RecordError, shown, write_atomic
from mbs.io.records import ReproductionRecord
from mbs.io.rundir import RunDir, SweepDir
from mbs.post import figures
from mbs.post.sweep import SweepRun
from mbs.provenance import git_revision

from . import criteria as cr
from . import sections
from .outputs import (analysed, default_fluid, graded_alpha_cn, json_or_empty, load_runs,
                      paper_mode_cost, sweep_modes, sweeps_of, variant_mode)
from .provenance import provenance_text, revisions
from .schedule import (FLUID_MODES, REPLICATES_CHOICE, REPRODUCTION_JSON, SCHEDULES, PlanCost,
                       schedule_table)

# what a flow mode is known to get wrong, measured outside this study (docs/model.md)
MODE_LIMITS = {
    "rans": "- **A known limit of the solved flow** (docs/model.md §9, \"Open point: the top row in "
            "2-D\"). Above the crests the clear-water profile of the project's packed beds is a "
            "rough wall's: U/u* 6.9, 9.6 and 12.4 in 2-D and 8.5, 11.0 and 13.7 in 3-D at 1, 3 "
            "and 10 d above the crest envelope, inside the rough-wall band (the smooth wall "
            "measured before was a property of a test bed of hexagonal rows of touching discs). "
            "What holds this mode back is the drag a grain of the top row feels: the closure "
            "counts the top row as packed almost up to its crests and a grain's drag uses the "
            "fluid velocity averaged over its volume, so its exposed cap adds little. The "
            "likeliest cause of this mode's low rates (and, on the quick 1.5-3 mm bed, of a "
            "threshold 4-6 times the formula's); it is the flow model's, not the contacts' (the "
            "damping study, docs/model.md §4).",
}

FINDINGS = (("thresholds", "tau*_ci/tau*_cm follows Egiazaroff / Ashida–Michiue"),
            ("transport", "fractional transport rates agree with Ashida–Michiue"),
            ("profiles", "per-class velocity profiles inflected and nearly the same for all "
                         "classes"),
            ("exchange", "the exchange layer thickens as tau* grows"))
FIGURES = (("Thresholds per class (Fig. 3)", "thresholds", "fig3_thresholds.png"),
           ("Fractional transport rates (Fig. 4)", "transport", "fig4_fractional_transport.png"),
           ("Velocity profiles (Fig. 5)", "profiles", "fig5_velocity_profiles.png"),
           ("Exchange layer (Fig. 6)", "exchange", "fig6_exchange_layer.png"))


# ----------------------------------------------------------------------------- the parts

def calibration(out_dir: Path, record: ReproductionRecord) -> list[str]:
    """The uniform calibration's section, and its figure (calibration.png)."""
    names = [n for n in record.get("sweeps", {}) if n.startswith("calibration/")]
    if not names:
        return ["No calibration sweep in this output."]
    curves = {}
    for name in names:
        c = analysed(load_runs(out_dir / name))
        curves[(variant_mode(name) or "—", float(name.split("_")[-1]))] = [
            (r.tau_star, r.summary.classes[0].get("q_star"),
             r.summary.classes[0].get("q_star_se")) for r in c]
    order = {m: k for k, m in enumerate(FLUID_MODES)}
    curves = dict(sorted(curves.items(), key=lambda kv: (order.get(kv[0][0], len(order)), kv[0][1])))
    fits = [cr.calibration_fit(mode, alpha, pts) for (mode, alpha), pts in curves.items()]
    modes = list(dict.fromkeys(f.mode for f in fits))
    chosen = {m: cr.chosen_alpha([f for f in fits if f.mode == m]) for m in modes}
    lines = sections.calibration(curves, fits, chosen,
                                 {m: graded_alpha_cn(out_dir, m) for m in modes
                                  if chosen[m] is not None})
    figure = _calibration_figure(out_dir, curves)
    return lines + ["", f"![calibration]({figure.name})"]


def _calibration_figure(out_dir: Path, curves: dict) -> Path:
    """Fig. 1 of every flow mode (colour) and alpha_cn (marker) on the uniform bed."""
    colours = {m: f"C{k}" for k, m in enumerate(FLUID_MODES)}
    series = [figures.TransportCurve(
        np.array([p[0] for p in pts]), np.array([np.nan if p[1] is None else p[1] for p in pts]),
        np.array([0.0 if p[2] is None else p[2] for p in pts]),
        rf"{mode}, $\alpha_{{cn}}$ = {alpha:g}", colours.get(mode, "C3"), "os^v"[k % 4])
        for k, ((mode, alpha), pts) in enumerate(curves.items())]
    return figures.uniform_transport(Path(out_dir), series, "Fig. 1  uniform 5 mm sediment: "
                                     r"calibration of $\alpha_{cn}$", name="calibration",
                                     wong_parker=True)


def findings(data: dict, runs: list[SweepRun]) -> dict[str, tuple[list[str], str, str]]:
    """Per finding of one flow mode: (its section's lines, its mark, the numbers behind it)."""
    threshold = cr.threshold_mark(data, runs)
    points = cr.rate_points(runs)
    rates = cr.rate_mark(runs)
    profile = cr.profile_mark(runs)
    exchange = cr.exchange_mark(runs)
    return {"thresholds": (sections.thresholds(data, threshold),
                           threshold.mark if threshold else cr.NOT, sections.threshold_why(threshold)),
            "transport": (sections.transport(runs, points, rates),
                          rates.mark if runs else cr.NOT, sections.transport_why(runs, rates)),
            "profiles": (sections.profiles(profile), profile.mark if profile else cr.NOT,
                         sections.profiles_why(profile)),
            "exchange": (sections.exchange_layer(runs, exchange), exchange.mark,
                         sections.exchange_why(exchange))}


def _header(out_dir: Path, record: ReproductionRecord) -> list[str]:
    runs_by = revisions(out_dir)
    made_by = provenance_text(runs_by) or record.get("git_revision")
    page_revision = git_revision()
    written_by = (f", this page written by git {page_revision}"
                  if page_revision and page_revision not in runs_by else "")
    ranks = record.get("np", 1)
    doc = []
    if not record.get("converged", False):
        doc.append("**NOT CONVERGED: the `--quick` schedule, a test of the pipeline. Do not cite "
                   "these numbers.**\n")
    return doc + [
        f"# Reproduction of Gotoh, Harada & Sakai (2000): schedule `{record.get('schedule')}`", "",
        f"LAMMPS {record.get('lammps_version')}, runs made by git {made_by}{written_by}, "
        f"{ranks} MPI rank(s). Produced by `mbs reproduce"
        f"{' --quick' if record.get('schedule') == 'quick' else ''} --np {ranks}`; "
        f"provenance of every run in its {RunDir.RECORD}, of the whole in {REPRODUCTION_JSON}. "
        "Two flow modes side by side: `rans` (the 1-D fluid solved from the grains) and "
        "`loglaw` (the paper's imposed log law).", ""]


def _schedule_of(out_dir: Path, record: ReproductionRecord) -> tuple:
    """The schedule the record names and its sweeps' estimated costs (PlanCost); RecordError
    naming the file and the field if they are not a schedule and costs this study wrote."""
    where = Path(out_dir) / REPRODUCTION_JSON
    name = record.get("schedule", "full")
    if name not in SCHEDULES:
        raise RecordError(f"{where}: schedule: {shown(name)} is not a schedule "
                          f"({', '.join(SCHEDULES)})")
    keys = [f.name for f in dataclasses.fields(PlanCost)]
    costs = {}
    for sweep, cost in record.get("estimated_cost", {}).items():
        numbers = [cost.get(k) for k in keys if k != "fluid"]
        if (sorted(cost) != sorted(keys) or not isinstance(cost["fluid"], str)
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                           and math.isfinite(v) and v >= 0 for v in numbers)):
            raise RecordError(f"{where}: estimated_cost.{sweep}: {shown(cost)} is not a sweep's "
                              f"cost ({', '.join(keys)}: numbers >= 0, the fluid text)")
        costs[sweep] = PlanCost(**cost)
    return SCHEDULES[name], costs


def write_reproduction(out_dir: Path, record: ReproductionRecord) -> Path:
    out_dir = Path(out_dir)
    schedule, costs = _schedule_of(out_dir, record)     # checked before anything is drawn
    cal_lines = calibration(out_dir, record)
    modes = sweep_modes(record, "graded")
    # read once, used by every section
    graded = {m: analysed(load_runs(out_dir / "graded" / m)) for m in modes}
    data = {m: json_or_empty(SweepDir(out_dir / "graded" / m).thresholds) for m in modes}
    parts = {m: findings(data[m], graded[m]) for m in modes}
    paper_dt, graded_dt, graded_mode, d_min = paper_mode_cost()
    ranks = record.get("np", 1)
    choices = {n: load_runs(out_dir / n) for n in sweeps_of(record, "choices")}
    contact = {n.split("/")[-1]: {round(r.tau_star, 6): r for r in analysed(load_runs(out_dir / n))}
               for n in sweeps_of(record, "contact_modes")}
    dts = {(n.split("/")[-1], round(c["tau_star"], 6)): c.get("dt")
           for n in sweeps_of(record, "contact_modes") for c in record.sweeps[n].get("runs", [])}
    doc = _header(out_dir, record) + [
        "## The paper's findings", "",
        "| finding (model.md §8) | " + " | ".join(f"flow {m}" for m in modes)
        + " | numbers behind it |", "|---|" + "---|" * len(modes) + "---|"]
    for key, text in FINDINGS:
        doc.append(f"| {text} | " + " | ".join(f"**{parts[m][key][1]}**" for m in modes) + " | "
                   + "; ".join(f"{m}: {parts[m][key][2]}" for m in modes) + " |")
    doc += ["", "## Thresholds and rates against Ashida–Michiue", "",
            *sections.ashida_michiue_table({m: cr.ashida_michiue_checks(data[m], graded[m])
                                            for m in modes}, default_fluid()), "",
            "## Thresholds per class in both flow modes", "",
            *sections.thresholds_per_class(data, graded), "",
            "## Schedule", "", schedule_table(schedule, costs, ranks),
            "Estimated from the measured cost per step of each flow mode "
            "(studies/gotoh2000/schedule.py, bench/fluid_cost.py).", "",
            *([REPLICATES_CHOICE, ""] if schedule.converged else []),
            "## Cost", "", *sections.cost(record, graded), "",
            f"Contact mode `paper` (the paper's absolute dashpots for every pair) needs dt = "
            f"{sections.sci(paper_dt)} s with the {d_min * 1e3:g} mm class (stability bound of a "
            f"packed grain), {round(graded_dt / paper_dt)} times the steps of `{graded_mode}` at "
            f"{sections.sci(graded_dt)} s: as many times the wall time per simulated second, so the "
            "graded bed does not run it; the quick bed (1.5-3 mm) does, in the contact-mode "
            "comparison below.", "",
            "## Calibration on uniform sediment (Fig. 1)", "", *cal_lines, ""]
    for title, key, figure in FIGURES:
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
            "law only, so they run in `loglaw`.", "",
            *sections.open_choices(choices, graded, variant_mode), "",
            "### Contact modes on the quick bed", "",
            "The paper's absolute dashpots (`paper`), per-pair dashpots at the paper's damping "
            "ratio (`scaled`) and LAMMPS's `gran/hooke/history` (the graded sweep's mode) on "
            "`inputs/quick.toml` (1.5-3 mm), where mode `paper` is affordable, from the same "
            "config (each mode packs its own bed).", "", *sections.contact_modes(contact, dts), "",
            "## Where the simulation departs, and why", ""]
    for m in modes:
        doc += [f"### flow {m}", "", *sections.departures(graded[m]),
                *([MODE_LIMITS[m]] if m in MODE_LIMITS else []), ""]
    doc += ["## Criteria of the marks", "", *sections.criteria_of_the_marks()]
    path = out_dir / "REPRODUCTION.md"
    write_atomic(path, "\n".join(doc) + "\n")
    return path
