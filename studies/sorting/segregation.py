"""The segregation benchmark after Chassagne, Maurin, Chauchat, Gray & Frey (2020), J. Fluid
Mech. 895 A30: a layer of fines on a bed of coarse grains (packing.layout = layered), 3-D,
size ratio 1.5 at one and two layers of fines and 2 at one layer; its README from the runs.

Shields number. COARSE_SHIELDS on the coarse grains, tau*_c = u*^2 / ((s-1) g d_coarse), the
same u* in every case (each case's tau*_m = tau*_c d_coarse / d_m). Probes on the 3 mm case
(4 s, loglaw, 2026-12-20): at tau*_c 0.1, 0.2, 0.3 and 0.5 the exchange layer was 0.73, 1.25,
1.67 and 2.50 d_m thick; the fines fell through it within 1.5-2.5 s, then slowly. 0.3 moves the
surface (q*_m 1.0) and leaves 6 coarse diameters of quasi-static bed below the layer.

Run length, estimated. At tau*_c 0.3 the 3 mm fines' centre of mass descended 1.66 d_m (9.7 mm)
in 4 s, the last 1.5 s at 0.085 d_m/s (0.50 mm/s). Three coarse diameters (18 mm) then take
another 8.3 mm / 0.50 mm/s = 17 s, 21 s in all; the 4 mm fines descend more slowly (ratio 1.5:
their finding and ours to test), and the velocity below the exchange layer may fall with depth,
so the runs are 90 s, 4x that: 10 min (estimate) of the 30 min budget on 2 ranks, a frame every
0.5 s (181 frames).
"""

from __future__ import annotations

import json
from pathlib import Path

from mbs.io.files import replaced, write_atomic
from mbs.io.records import RunRecord, Settings, read_run
from mbs.io.rundir import RunDir
from mbs.post.segregation import read_descent, verdicts
from mbs.workflow import config as cfg

from ..gotoh2000.provenance import from_one_clean_commit, provenance_text, revisions
from .cases import Case, case_config, inputs_dir, read_case_set

COARSE_SHIELDS = 0.3
RUN = ("run.spinup_time=0.0", "run.run_time=90.0", "run.dump_time=0.5",
       "run.restart_time=10.0")
CONFIGS = {"r1.5_n1": "sorting/segregation_r1.5_n1.toml",
           "r1.5_n2": "sorting/segregation_r1.5_n2.toml",
           "r2_n1": "sorting/segregation_r2_n1.toml"}
DESCENT_FIG = "descent.png"
README = "README.md"


def cases() -> list[Case]:
    """The three cases, each at the tau*_m that puts COARSE_SHIELDS on its coarse grains."""
    out = []
    for name, path in CONFIGS.items():
        config = cfg.load(inputs_dir() / path)
        d_coarse = Settings(config).bed.classes[-1]["d"]
        tau = round(COARSE_SHIELDS * d_coarse / cfg.mean_diameter(config), 6)
        out.append(Case(name, path, tau, RUN, f"fines over coarse, {name}"))
    return out


def descents(out_dir: Path, the_cases: list[Case]):
    """Each case's Descent (post/segregation.py) from its post-processed run."""
    return [read_descent(c.run_dir(out_dir)) for c in the_cases]


def draw_descent(path: Path, found) -> Path:
    """The fines' centre of mass below its start, in coarse diameters, against time, with each
    run's fit (dashed) and exchange-layer base (dotted)."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(7.5, 4.5))
    ax = fig.subplots()
    for k, d in enumerate(found):
        colour = f"C{k}"
        ax.plot(d.time, (d.z_fine - d.z_fine[0]) / d.d_coarse, color=colour,
                label=f"ratio {d.size_ratio:g}, {d.n_fine} fines")
        if d.exchange_base is not None:
            ax.axhline((d.exchange_base - d.z_fine[0]) / d.d_coarse, color=colour, ls=":",
                       lw=0.8)
        if d.velocity is not None:
            window = d.time >= d.fit_start
            t = d.time[window]
            z0 = d.z_fine[window].mean() + d.velocity * t.mean()
            ax.plot(t, (z0 - d.velocity * t - d.z_fine[0]) / d.d_coarse, color=colour, ls="--",
                    lw=0.8)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("fines' centre of mass below its start / d_coarse")
    ax.set_title("fines descending into the coarse bed (dashed: fit below the exchange "
                 "layer, dotted: its base)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    with replaced(path) as tmp:         # whole or not at all, never through a link
        fig.savefig(tmp, dpi=150)
    return path


def write_readme(out_dir: Path, dest: Path, the_cases: list[Case]) -> Path:
    """dest/README.md from the runs in out_dir: how it was made, revision, cost, the runs and
    each target met or missed by how much; the descent figure beside it."""

    out_dir, dest = Path(out_dir), Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    found = descents(out_dir, the_cases)
    targets = verdicts(found)
    draw_descent(dest / DESCENT_FIG, found)
    record = read_case_set(out_dir)
    made_by = revisions(out_dir)
    config = case_config(the_cases[0], tuple(record.get("extra_overrides") or ()))
    rows = []
    for case, d in zip(the_cases, found):
        run = read_run(d.run_dir) or RunRecord()
        v = "—" if d.velocity is None else f"{d.velocity * 1e3:.3g}"
        r2 = "—" if d.r_squared is None else f"{d.r_squared:.3f}"
        rows.append(f"| {case.name} | {d.size_ratio:g} | {d.n_fine} | {case.tau_star:g} | "
                    f"{run.get('run_time', 0):g} | {d.descended / d.d_coarse:.2f} | "
                    f"{'—' if d.fit_start is None else f'{d.fit_start:.3g}'} | {v} | {r2} | "
                    f"{(run.get('wall_time') or 0) / 60:.1f} |")
    met = sum(t.met for t in targets)
    lines = [
        "# Segregation benchmark after Chassagne et al. (2020)",
        "",
        f"**{met} of {len(targets)} targets met.** Made by `mbs sorting segregation --np "
        f"{record.get('np', 1)}` (studies/sorting) from "
        f"{provenance_text(made_by) or 'no runs'}"
        + ("" if from_one_clean_commit(made_by) else
           " — **not one clean commit: rerun from a clean checkout before citing**")
        + f", LAMMPS {record.get('lammps_version')}, flow `{Settings(config).flow.fluid}`. Cost: "
        f"estimated {record.get('estimated_seconds', 0) / 60:.1f} min, took "
        f"{record.get('wall_time', 0) / 60:.1f} min of wall time on {record.get('np', 1)} "
        "rank(s).",
        "",
        "A layer of fine grains on a bed of 6 mm grains (`packing.layout = \"layered\"`), 3-D, "
        "60 x 30 mm periodic, 8 coarse diameters deep, horizontal, under the imposed u* that "
        f"gives the coarse grains tau*_c = {COARSE_SHIELDS:g}. Chassagne, Maurin, Chauchat, Gray "
        "& Frey (2020, J. Fluid Mech. 895 A30) drove theirs by gravity on a steep slope, so "
        "this tests their qualitative findings: the fines descend into the quasi-static bed as "
        "a layer at a velocity nearly constant in time, independent of the number of fines, "
        "and faster for a larger size ratio. The descent velocity is the least-squares slope "
        "of the fines' centre of mass from the first frame below the base of the run's "
        "exchange layer (mbs/post/segregation.py).",
        "",
        "| case | d_c/d_f | fines | tau*_m | run (s) | descent / d_c | fit from (s) | "
        "v (mm/s) | R^2 | wall (min) |",
        "|---|---|---|---|---|---|---|---|---|---|",
        *rows,
        "",
        "## Targets",
        "",
        *[f"- {t.line()}" for t in targets],
        "",
        f"![descent]({DESCENT_FIG})",
        "",
        f"Each run's directory holds its {RunDir.SUMMARY} (with the `composition` block), "
        f"{RunDir.COMPOSITION_CSV} and the composition figures (docs/post.md).",
        "",
    ]
    write_atomic(dest / README, "\n".join(lines))
    write_atomic(dest / "targets.json", json.dumps(
        {"targets": [t.as_dict() for t in targets], "runs": [d.as_dict() for d in found]},
        indent=2) + "\n")
    return dest / README
