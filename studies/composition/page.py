"""The composition study's page (README.md), its record (composition.json) and its figures,
written from the runs in the study's output directory."""

from __future__ import annotations

import shutil
from pathlib import Path

from mbs.io.records import CompositionRecord, CompositionRow, read_sweep, write_record
from mbs.io.rundir import PackDir, RunDir, SweepDir
from mbs.workflow.config import ConfigError

from ..gotoh2000.provenance import from_one_clean_commit, provenance_text, revisions
from . import analysis, figures
from .analysis import MAX_RELATIVE_SE, BedResult
from .schedule import (CONFIG, SAND_LIMIT, SCHEDULES, SURFACE_MEASURE, gravel,
                       gravel_diameter, sand_diameter)
from .study import read_study

README = "README.md"
COMPOSITION_JSON = "composition.json"
FRAME_FIG = "frame_highest_fs.png"


def bed_picture(bed: str) -> str:
    return f"bed_{bed}.png"


def _fmt(v, digits: int = 3) -> str:
    return "—" if v is None else f"{v:.{digits}g}"


def _interval(rm: dict) -> str:
    if rm.get("value") is None:
        return "—"
    low, high = rm.get("low"), rm.get("high")
    span = f" [{_fmt(low)}, {_fmt(high)}]" if low is not None and high is not None else ""
    return f"{rm['value']:.3g}{span}"


def beds_table(beds: list[BedResult], record) -> list[str]:
    rows = ["| F_s target | sand grains | bulk sand (survey) | F_s as packed, each bed | sand's "
            "share from above / of the bed | D_sm (mm) | d_m (mm) | gravel's protrusion "
            "(d_g), each bed |", "|---|---|---|---|---|---|---|---|"]
    planned = {b["name"]: b for b in record.beds}
    for bed in beds:
        sand = [i for i, d in enumerate(bed.diameters) if d < SAND_LIMIT]
        ratio = (f"{bed.surface[sand[0]]:.3f} / {bed.bulk[sand[0]]:.3f}" if sand else "—")
        bulk = planned[bed.name].get("sand_bulk")
        rows.append(
            f"| {bed.f_s_target:g} | {bed.n_sand} | {_fmt(bulk)} | "
            f"{bed.f_s:.3f} ({', '.join(f'{f:.3f}' for f in bed.f_s_beds)}) | {ratio} | "
            f"{bed.d_sm * 1e3:.3g} | {bed.d_m * 1e3:.3g} | "
            f"{', '.join(_fmt(p, 2) for p in bed.protrusion_beds)} |")
    return rows


def under_flow_table(beds: list[BedResult], taus) -> list[str]:
    """Each bed's F_s from above at the end of its runs (the last 10 % of the frames), the mean
    over its beds, at each shear."""
    rows = ["| F_s target | as packed | " + " | ".join(f"tau*_g {t:g}" for t in taus) + " |",
            "|---|---|" + "---|" * len(taus)]
    for bed in beds:
        rows.append(f"| {bed.f_s_target:g} | {bed.f_s:.3f} | "
                    + " | ".join(_fmt(v) for v in bed.f_s_final) + " |")
    return rows


def survey_table(record) -> list[str]:
    rows = ["| bulk sand (by area) | sand grains | F_s (seen from above) | sand in the surface "
            "band |", "|---|---|---|---|"]
    for s in record.survey:
        sand = [i for i, d in enumerate(s["diameters"]) if d < SAND_LIMIT]
        band = s["band"][sand[0]] if sand else 0.0
        rows.append(f"| {s['sand_bulk']:g} | {s['n_sand']} | {s['f_s']:.3f} | {band:.3f} |")
    return rows


def rm_table(table: list[CompositionRow]) -> list[str]:
    rows = ["| F_s as packed | tau*_rm [interval] | method | onset bracket (tau*_sm) | "
            "Wilcock & Crowe | ratio to F_s = 0 | theirs | why not a method before it |",
            "|---|---|---|---|---|---|---|---|"]
    for r in table:
        rm = r.tau_star_rm
        onset = rm.get("onset") or [None, None]
        rows.append(f"| {r.f_s:.3f} | {_interval(rm)} | {rm.get('method') or '—'} | "
                    f"{_fmt(onset[0])}–{_fmt(onset[1])} | {r.tau_star_rm_wc:.4f} | "
                    f"{_fmt(r.tau_star_rm_ratio)} | {r.tau_star_rm_ratio_wc:.3f} | "
                    f"{rm.get('reason') or '—'} |")
    return rows


def gravel_table(table: list[CompositionRow]) -> list[str]:
    rows = ["| F_s as packed | gravel's W* (s.e. between beds) | Wilcock & Crowe | ratio to "
            "F_s = 0 | theirs |", "|---|---|---|---|---|"]
    for r in table:
        se = f" ± {_fmt(r.gravel_w_star_se, 2)}" if r.gravel_w_star_se is not None else ""
        rows.append(f"| {r.f_s:.3f} | {_fmt(r.gravel_w_star)}{se} | {_fmt(r.gravel_w_star_wc)} | "
                    f"{_fmt(r.gravel_w_star_ratio)} | {_fmt(r.gravel_w_star_ratio_wc)} |")
    return rows


def replicates_table(beds: list[BedResult]) -> tuple[list[str], bool]:
    """Per bed and class: the largest between-replicate standard error over the mean q* from
    the class's first shear with motion in every replicate; and whether all are within
    MAX_RELATIVE_SE."""
    diameters = sorted({d for b in beds for d in b.diameters})
    rows = ["| F_s target | runs analysed | without a steady rate | "
            + " | ".join(f"{d * 1e3:.3g} mm" for d in diameters) + " |",
            "|---|---|---|" + "---|" * len(diameters)]
    ok = True
    for bed in beds:
        cells = []
        for d in diameters:
            s = next((c for c in bed.classes if c.d == d), None)
            value = None if s is None else s.relative_se_above_onset()
            if s is not None and value is not None and value > MAX_RELATIVE_SE:
                ok = False
            cells.append("no sand" if s is None else
                         ("never moves in every bed" if value is None else f"{value:.2f}"))
        rows.append(f"| {bed.f_s_target:g} | {bed.runs} of {bed.planned} | {bed.without_rate} | "
                    + " | ".join(cells) + " |")
    return rows, ok


def _figures(out_dir: Path, dest: Path, beds: list[BedResult], table, tau_fixed, record):
    figures.w_star_phi(dest / figures.W_STAR_FIG, beds)
    figures.tau_rm(dest / figures.TAU_RM_FIG, table)
    if tau_fixed is not None:
        figures.gravel_w_star(dest / figures.GRAVEL_FIG, table, tau_fixed)
    for bed in record.beds:
        picture = PackDir(out_dir / bed["packs"][0]["pack"]).picture
        if picture.is_file():
            shutil.copy2(picture, dest / bed_picture(bed["name"]))
    last = record.beds[-1]
    n = len(last["packs"])
    run_dir = SweepDir(out_dir / last["name"]).run(last["tau_star_m"][-1], 1, n).path
    if RunDir(run_dir).dump.is_file():
        figures.run_frame(dest / FRAME_FIG, run_dir,
                          f"F_s {beds[-1].f_s:.3f}, tau*_g {record.tau_star_g[-1]:g} "
                          f"({run_dir.name}), last frame")


def write_page(out_dir: Path, dest: Path | None = None) -> Path:
    """dest/README.md, composition.json and the figures from the study in out_dir."""
    out_dir = Path(out_dir)
    dest = Path(dest or out_dir)
    record = read_study(out_dir)
    if not record.get("beds") or not all(b.get("packs") for b in record.beds):
        raise ConfigError(str(out_dir), "--page-only", f"{out_dir} holds no composition study "
                          "(its study.json with packed beds): run it first")
    schedule = SCHEDULES[record.schedule]
    beds = analysis.results(out_dir, record)
    d_g = gravel_diameter(schedule)
    table, tau_fixed, how = analysis.rows(beds, d_g)
    targets = analysis.verdicts(table, tau_fixed)
    made_by = revisions(out_dir)
    sweep = read_sweep(out_dir / record.beds[0]["name"])
    swept = (sweep.config if sweep else {}) or {}
    fluid = swept.get("flow", {}).get("fluid")
    dest.mkdir(parents=True, exist_ok=True)
    write_record(dest / COMPOSITION_JSON, CompositionRecord(
        schedule=record.schedule, converged=record.converged, fluid=fluid, made_by=made_by,
        sand_limit=SAND_LIMIT, surface_measure=SURFACE_MEASURE,
        tau_star_g=list(record.tau_star_g), tau_star_g_fixed=tau_fixed, rows=tuple(table),
        targets=[t.as_dict() for t in targets]))
    _figures(out_dir, dest, beds, table, tau_fixed, record)
    replicates, replicates_ok = replicates_table(beds)
    met = sum(t.met is True for t in targets)
    grav = gravel(schedule)
    length = swept.get("domain", {}).get("length", 0.0)
    lines = [
        *([] if record.converged else [
            "**NOT CONVERGED: the quick schedule (tiny beds, runs of a fraction of a second), a "
            "check of the pipeline; no number here is a result.**", ""]),
        "# What the sand does to the gravel: the composition study against Wilcock & Crowe "
        "(2003)",
        "",
        f"**{met} of {len(targets)} targets met.** Made by `mbs composition --np "
        f"{record.get('np', 1)}" + ("" if record.converged else " --quick")
        + (f" --tau-star {','.join(f'{t:g}' for t in record.tau_star_g)}"
           if tuple(record.tau_star_g) != schedule.tau_stars_g else "")
        + f"` (studies/composition) from {provenance_text(made_by) or 'no runs'}"
        + ("" if from_one_clean_commit(made_by) else
           " — **not one clean commit: rerun from a clean checkout before citing**")
        + f", LAMMPS {record.get('lammps_version')}, flow `{fluid}` (the workflow's default). "
        f"Cost: estimated {record.get('estimated_seconds', 0) / 60:.1f} min, took "
        f"{record.get('wall_time', 0) / 60:.1f} min of wall time on {record.get('np', 1)} "
        "rank(s).",
        "",
        "## Targets",
        "",
        *[f"- {t.line()}" for t in targets],
        "",
        f"The replicates: each class's rate with a standard error between the beds at most "
        f"{MAX_RELATIVE_SE:.0%} of its mean from its first shear with motion in every bed: "
        + ("**met**" if replicates_ok else "**missed** (the table of the replicates below)"),
        "",
        f"The gravel's W* is compared at tau*_g = {_fmt(tau_fixed)}, {how}.",
        "",
        "## The beds",
        "",
        f"2-D beds {length * 1e3:g} mm long (`inputs/{CONFIG}`): the gravel of the paper's "
        "Table 1, " + ", ".join(f"{c['n']} grains of {c['d'] * 1e3:.3g} mm" for c in grav)
        + f" (its d_m, d_g = {d_g * 1e3:.3g} mm), with sand of {sand_diameter() * 1e3:.3g} mm "
        f"(finer than {SAND_LIMIT * 1e3:g} mm, Wilcock & Crowe's sand) at the count that puts "
        "it at each target share of the surface; the bed without sand has none. F_s is the "
        f"sand's share of the surface seen from above (`{SURFACE_MEASURE}`: the fraction of "
        "the bed's length where the topmost grain is sand, mbs.surface_shares), the areal "
        "share a point count of a photographed surface gives; each bed's value as packed is "
        "below. D_sm is the surface's geometric mean size by the same shares. The gravel's "
        "protrusion: the mean height of the tops of the gravel grains that show from above "
        "over the surface's mean height, in d_g (how far the gravel that shows stands out of "
        f"the surface around it). {len(record.beds[0]['packs'])} beds a target "
        "(packing.seed and flow.seed raised by 0, 1, ...), each run at every shear.",
        "",
        "The packing survey (one bed a bulk fraction, packed as the study's beds are); each "
        "target's bulk fraction is read off it (studies/composition/survey.py):",
        "",
        *survey_table(record),
        "",
        *beds_table(beds, record),
        "",
        *[f"![bed {b['name']}]({bed_picture(b['name'])})" for b in record.beds],
        "",
        "Under flow the surface changes: the sand's share from above at the end of the runs "
        f"(their last 10 %, {RunDir.SUMMARY}'s composition; — where a run is shorter than 20 frames "
        "over 1 s) against the bed as packed. Wilcock & Crowe's F_s is the surface of their "
        "flume under transport; the comparison below takes each bed's as packed.",
        "",
        *under_flow_table(beds, record.tau_star_g),
        "",
        "## The gravel and the sand against Wilcock & Crowe's transport function",
        "",
        "W*_i = (s-1) g q_Bi / (F_i u*^3), from the project's q*_Bi as "
        "(f0_i / F_i) q*_Bi / tau*_i^1.5 (f0_i the class's share of the bed, F_i of its "
        "surface as packed); phi_i = tau / tau_ri with Wilcock & Crowe's tau_ri = "
        "tau*_rm(F_s) (D_i/D_sm)^b (s-1) rho g D_sm, b = 0.67 / (1 + exp(1.5 - D_i/D_sm)), "
        "each bed's F_s and D_sm as packed. q_Bi is the 2-D rate of discs per unit length, as "
        "everywhere in the project (a monolayer of spheres carries 1/1.5 of it, docs/post.md); "
        "no factor is applied. The gravel as one fraction: W*_g = sum F_i W*_i / sum F_i over "
        "its classes. Each point is the replicates' mean, its bar the standard error between "
        "them.",
        "",
        f"![W* against phi]({figures.W_STAR_FIG})",
        "",
        *gravel_table(table),
        "",
        *([f"![the gravel's W*]({figures.GRAVEL_FIG})", ""] if tau_fixed is not None else []),
        "## The mixture's reference shear",
        "",
        "tau*_rm on D_sm from the mixture's q*_m against tau*_m by the project's threshold "
        "methods, the first that gives one: the reference rate W*_m = 0.002 where the "
        "detection limits of the runs around it lie below 0.002, else the fitted law "
        "q*_m = A (tau*_m - tau*_c)^1.5 extrapolated to zero, else the onset bracket's "
        "geometric mean (studies/composition/analysis.py); converted from d_m to D_sm at the "
        "same u*. The interval: the 95 % bootstrap over the replicates (the bracket for the "
        "onset).",
        "",
        *rm_table(table),
        "",
        f"![tau*_rm against F_s]({figures.TAU_RM_FIG})",
        "",
        "## The replicates",
        "",
        "Per class, the largest standard error between the beds over the mean q* from its "
        "first shear with motion in every bed (detection rule: q* beyond 2 block standard "
        f"errors) on; the target is {MAX_RELATIVE_SE:.2f} at most. A run without a steady "
        f"rate (its transport still trending at the window's end, {RunDir.SUMMARY} says why) "
        "gives that class no point and is left out of the mean.",
        "",
        *replicates,
        "",
        "## One frame of the highest F_s",
        "",
        f"![the highest F_s under flow]({FRAME_FIG})",
        "",
        f"Each run's directory holds its {RunDir.RECORD}, {RunDir.SUMMARY} and "
        f"{RunDir.CLASSES_CSV}; "
        f"{COMPOSITION_JSON} holds the table of each F_s and the targets' verdicts.",
        "",
    ]
    (dest / README).write_text("\n".join(lines))
    return dest / README
