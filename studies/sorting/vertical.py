"""Vertical sorting of the Table-1 bed: the 150 mm graded bed of the reproduction
(inputs/paper_table1_long.toml, as studies/gotoh2000/schedule.py runs it) for 20 s at
two mixture Shields numbers, a frame every 0.1 s, and its page from the runs: what sorted, how
fast and how deep, against the exchange-layer thickness of the same runs.

The box is periodic along the flow: no supply deficit, no degradation, so this is vertical
sorting under equilibrium transport, not armouring below a dam.

Shields numbers, from the reproduction under the default `fluid rans` (results/paper): the
4.47 mm class's threshold is tau*_ci = 0.055 in its own Shields number, tau*_m = 0.098 in the
mixture's (tau*_m = tau*_i d_i/d_m); TAU_STARS holds one run near it (0.1) and one well above
(0.4, four times it). Under loglaw the fines move by tau*_m 0.02 and the 4.47 mm class between
0.04 and 0.08 (studies/gotoh2000/schedule.py): `--fluid loglaw --tau-star 0.06,0.2` runs that.

Cost: 20 s at dt 4e-6 s is 5e6 steps of 2610 grains, 22.1 min each by the reproduction's cost
model (rans; 18.4 in loglaw), the two side by side on 2 ranks.
"""

from __future__ import annotations

from pathlib import Path

from mbs.io.files import copy_into, write_atomic
from mbs.io.records import Settings, read_summary
from mbs.post import composition_figures as figures
from mbs.post.composition import change_depth, half_time, read_series
from mbs.post.runinfo import load_run_info

from ..gotoh2000.provenance import from_one_clean_commit, provenance_text, revisions
from .cases import Case, case_config, read_case_set

CONFIG = "paper_table1_long.toml"
TAU_STARS = (0.1, 0.4)
RUN = ("run.spinup_time=0.0", "run.run_time=20.0", "run.dump_time=0.1", "run.restart_time=2.0")
README = "README.md"
PAGE_FIGURES = ("composition_surface.png", "composition_centre.png", "exchange_flux.png")


def cases(tau_stars: tuple[float, ...] = TAU_STARS) -> list[Case]:
    return [Case(f"tau_{tau:g}", CONFIG, tau, RUN, "Table-1 bed, 150 mm, 20 s", "table1")
            for tau in tau_stars]


def _shares(values) -> str:
    return ", ".join(f"{v:.3f}" for v in values)


def case_section(case: Case, run_dir: Path, dest: Path) -> list[str]:
    """The page's section of one run: its figures under dest/<case>, what sorted, how fast
    and how deep."""

    run = load_run_info(run_dir)
    summary = read_summary(run_dir)
    block = summary.composition
    if not block:
        return [f"## tau*_m = {case.tau_star:g}", "", f"No composition in {run_dir} "
                "(shorter than 20 frames over 1 s?).", ""]
    series = read_series(run_dir, run)
    layer = summary.exchange_layer or {}
    thickness = layer.get("thickness_over_dm")
    flux = block.get("exchange_flux") or {}
    out = dest / case.name
    out.mkdir(parents=True, exist_ok=True)
    figures.depth_profiles(out, series, [series.time[0], series.time[-1]],
                           flux.get("level_over_dm"), f"{case.name}: start and end")
    for name in PAGE_FIGURES:
        if (run_dir / name).is_file():
            copy_into(run_dir / name, out / name, out)
    ratio = series.d_surface_band / series.d_bulk
    t_half = half_time(series.time, ratio)
    depth = change_depth(series)
    crossed = flux.get("crossed_down_final") or []
    lines = [
        f"## tau*_m = {case.tau_star:g}",
        "",
        f"- **What sorted**: surface band shares (classes 1-{len(series.diameters)}, "
        f"{_shares(d * 1e3 for d in series.diameters)} mm) from {_shares(block['surface_band_initial'])} "
        f"to {_shares(block['surface_band_final'])} (the last 10 % of the run); seen from "
        f"above from {_shares(block['surface_top_initial'])} to "
        f"{_shares(block['surface_top_final'])}. The surface's mean diameter over the bulk's "
        f"d_m: {block['d_surface_band_over_bulk_initial']:.3f} to "
        f"{block['d_surface_band_over_bulk_final']:.3f}.",
        "- **How fast**: " + ("d_surface/d_m did not change" if t_half is None else
                              f"d_surface/d_m went half of its way by t = {t_half:.3g} s")
        + f" (its running mean over 10 frames) of the {block['duration']:.3g} s.",
        "- **How deep**: the shares changed by more than 0.05 down to "
        + ("no depth (nothing changed that much)" if depth is None else f"z = {depth:+.2f} d_m")
        + "; the exchange layer of the same run (Fig. 6's definition) is "
        + ("undefined" if thickness is None else f"{thickness:.2f} d_m thick ({layer.get('status')})")
        + ".",
        "- **Across the exchange layer's base** (z = "
        + (f"{flux['level_over_dm']:+.2f} d_m" if flux else "—") + "): solid crossed down by "
        "the end, per class: " + (", ".join(f"{c * 1e3:+.3g} mm" for c in crossed) or "—")
        + " (solid per unit of bed area: a thickness of solid). A Hirano-type active layer of that thickness "
        "predicts 0 for each, and a constant surface composition.",
        "",
        f"![surface]({case.name}/composition_surface.png)",
        f"![depth]({case.name}/composition_depth.png)",
        f"![centre]({case.name}/composition_centre.png)",
        f"![flux]({case.name}/exchange_flux.png)",
        "",
    ]
    return lines


def write_readme(out_dir: Path, dest: Path, the_cases: list[Case]) -> Path:
    """dest/README.md from the runs in out_dir."""

    out_dir, dest = Path(out_dir), Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    record = read_case_set(out_dir)
    made_by = revisions(out_dir)
    settings = Settings(case_config(the_cases[0], tuple(record.get("extra_overrides") or ())))
    bed, classes = settings.bed, settings.bed.classes
    grains = sum(c["n"] for c in classes)
    body = []
    for case in the_cases:
        body += case_section(case, case.run_dir(out_dir), dest)
    lines = [
        "# Vertical sorting of the Table-1 bed",
        "",
        f"Made by `mbs sorting vertical --np {record.get('np', 1)} --fluid "
        f"{settings.flow.fluid} --tau-star {','.join(f'{c.tau_star:g}' for c in the_cases)}` "
        "(studies/sorting) "
        f"from {provenance_text(made_by) or 'no runs'}"
        + ("" if from_one_clean_commit(made_by) else
           " — **not one clean commit: rerun from a clean checkout before citing**")
        + f", LAMMPS {record.get('lammps_version')}. Cost: estimated "
        f"{record.get('estimated_seconds', 0) / 60:.1f} min, took "
        f"{record.get('wall_time', 0) / 60:.1f} min on {record.get('np', 1)} rank(s).",
        "",
        f"{bed.description} (`inputs/{the_cases[0].config}`, {grains} grains of "
        f"{classes[0]['d'] * 1e3:.3g}-{classes[-1]['d'] * 1e3:.3g} mm, "
        f"{settings.domain.length * 1e3:g} mm long), "
        f"{', '.join(f'tau*_m {c.tau_star:g}' for c in the_cases)}, {settings.run.run_time:g}"
        f" s from rest, a frame every {settings.run.dump_time:g} s; shares by "
        f"{'area (2-D)' if settings.dimension == 2 else 'volume (3-D)'}, flow "
        f"`{settings.flow.fluid}`. The box is periodic along the flow: there is no "
        "supply deficit and the bed neither aggrades nor degrades, so what is shown is "
        "vertical sorting under equilibrium transport, not armouring by degradation below a "
        "dam. In such a box a Hirano-type model (one active layer of the measured "
        "exchange-layer thickness over the initial substrate) predicts a constant surface "
        "composition for any transport rates (its exchange with the substrate follows the "
        "bed's aggradation, here none): the dashed lines of each surface figure; what it "
        "misses is the solid each class moves across the layer's base (the flux figures).",
        "",
        *body,
    ]
    write_atomic(dest / README, "\n".join(lines))
    return dest / README
