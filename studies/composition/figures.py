"""The composition page's figures: W*_i against phi_i per bed with Wilcock & Crowe's transport
function, tau*_rm against F_s with their relation, the gravel's W* at the fixed shear against
F_s, and one frame of a run coloured by class. matplotlib is loaded by the function that draws."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from mbs import drawing
from mbs.io.records import CompositionRow
from mbs.post import formulas
from mbs.post.plotting import class_colour, subplots
from mbs.post.reader import DumpSource
from mbs.post.runinfo import assign_classes, load_run_info

from .analysis import TAU_RATIO_TOLERANCE, BedResult

W_STAR_FIG = "w_star_phi.png"
TAU_RM_FIG = "tau_rm.png"
GRAVEL_FIG = "gravel_w_star.png"


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    return path


def _colours(beds: list[BedResult]) -> dict[float, object]:
    diameters = sorted({d for b in beds for d in b.diameters})
    return {d: class_colour(i, len(diameters)) for i, d in enumerate(diameters)}


def w_star_phi(path: Path, beds: list[BedResult]) -> Path:
    """One panel a bed: each class's W*_i against phi_i (the replicates' mean, bars +-1
    standard error between them; open where the class does not move in every replicate), with
    Wilcock & Crowe's transport function."""
    cols = min(3, len(beds))
    rows = math.ceil(len(beds) / cols)
    fig, axes = subplots(rows, cols, figsize=(4.0 * cols, 3.4 * rows), squeeze=False)
    colours = _colours(beds)
    phi = np.logspace(-1, 1.3, 200)
    for ax, bed in zip(axes.flat, beds):
        ax.loglog(phi, formulas.wilcock_crowe_transport(phi), "k-", lw=1,
                  label="Wilcock & Crowe")
        for s in bed.classes:
            x = np.array([np.nan if v is None else v for v in s.phi], dtype=float)
            y = np.array([np.nan if v is None else v for v in s.w_star], dtype=float)
            e = np.array([0.0 if v is None else v for v in s.w_star_se], dtype=float)
            keep = np.isfinite(x) & np.isfinite(y) & (y > 0)
            moving = np.array(s.moving) & keep
            colour = colours[s.d]
            label = f"{s.d * 1e3:.3g} mm"
            if (keep & ~moving).any():
                ax.plot(x[keep & ~moving], y[keep & ~moving], "o", mfc="white", color=colour)
            if moving.any():
                ax.errorbar(x[moving], y[moving], yerr=np.minimum(e[moving], 0.99 * y[moving]),
                            fmt="o", color=colour, capsize=2, label=label)
            else:
                ax.plot([], [], "o", color=colour, label=label)
        ax.axhline(formulas.physics.WC_W_STAR_REFERENCE, color="0.6", ls=":", lw=0.8)
        ax.set_title(f"F_s {bed.f_s:.3f} as packed (target {bed.f_s_target:g})", fontsize=9)
        ax.set_xlabel(r"$\phi_i = \tau / \tau_{ri}$ (Wilcock & Crowe's $\tau_{ri}$)")
        ax.set_ylabel(r"$W^*_i$")
        ax.set_ylim(1e-6, 30)
        ax.legend(fontsize=7, loc="lower right")
    for ax in list(axes.flat)[len(beds):]:
        ax.set_visible(False)
    fig.suptitle("W*_i against phi_i per bed (open: not moving in every replicate)", fontsize=10)
    return _save(fig, path)


def tau_rm(path: Path, table: list[CompositionRow]) -> Path:
    """(a) tau*_rm against F_s as packed, each with its interval and method, and Wilcock &
    Crowe's 0.021 + 0.015 exp(-20 F_s); (b) each over the bed without sand's, with theirs and
    the band of the target."""
    fig, (a, b) = subplots(1, 2, figsize=(10.0, 3.8))
    grid = np.linspace(0.0, max(0.5, max(r.f_s for r in table) + 0.05), 200)
    wc = formulas.wilcock_crowe_reference_shields(grid)
    a.plot(grid, wc, "k-", lw=1, label="Wilcock & Crowe")
    b.plot(grid, wc / wc[0], "k-", lw=1, label="Wilcock & Crowe")
    b.fill_between(grid, wc / wc[0] - TAU_RATIO_TOLERANCE, wc / wc[0] + TAU_RATIO_TOLERANCE,
                   color="0.85", label=f"target: theirs +- {TAU_RATIO_TOLERANCE:g}")
    markers = {"reference": "s", "fit": "o", "onset": "^"}
    for method, marker in markers.items():
        picked = [r for r in table if r.tau_star_rm.get("method") == method]
        if not picked:
            continue
        x = np.array([r.f_s for r in picked])
        y = np.array([r.tau_star_rm["value"] for r in picked])
        low = np.array([r.tau_star_rm.get("low") or v for r, v in zip(picked, y)])
        high = np.array([r.tau_star_rm.get("high") or v for r, v in zip(picked, y)])
        a.errorbar(x, y, yerr=[np.clip(y - low, 0, None), np.clip(high - y, 0, None)],
                   fmt=marker, color="C3", capsize=3, label=f"this model ({method})")
        ratio = np.array([np.nan if r.tau_star_rm_ratio is None else r.tau_star_rm_ratio
                          for r in picked])
        b.plot(x, ratio, marker, color="C3", label=f"this model ({method})")
    a.set_xlabel("F_s (surface sand fraction, as packed)")
    a.set_ylabel(r"$\tau^*_{rm}$ (on $D_{sm}$)")
    a.set_ylim(bottom=0)
    a.legend(fontsize=8)
    b.set_xlabel("F_s (surface sand fraction, as packed)")
    b.set_ylabel(r"$\tau^*_{rm}(F_s) / \tau^*_{rm}(0)$")
    b.legend(fontsize=8)
    fig.suptitle("the mixture's reference shear against the surface's sand", fontsize=10)
    return _save(fig, path)


def gravel_w_star(path: Path, table: list[CompositionRow], tau_fixed: float) -> Path:
    """The gravel's W* at the fixed shear against F_s: measured (+-1 standard error between
    the replicates) and Wilcock & Crowe's for the same beds."""
    fig, ax = subplots(1, 1, figsize=(5.0, 3.8))
    f_s = np.array([r.f_s for r in table])
    w = np.array([np.nan if r.gravel_w_star is None else r.gravel_w_star for r in table])
    se = np.array([0.0 if r.gravel_w_star_se is None else r.gravel_w_star_se for r in table])
    wc = np.array([np.nan if r.gravel_w_star_wc is None else r.gravel_w_star_wc for r in table])
    ax.plot(f_s, wc, "k-o", mfc="white", label="Wilcock & Crowe (these beds' surfaces)")
    keep = np.isfinite(w) & (w > 0)
    ax.errorbar(f_s[keep], w[keep], yerr=np.minimum(se[keep], 0.99 * w[keep]), fmt="o",
                color="C3", capsize=3, label="this model")
    ax.set_yscale("log")
    ax.set_xlabel("F_s (surface sand fraction, as packed)")
    ax.set_ylabel(r"the gravel's $W^*$")
    ax.set_title(f"the gravel's W* at tau*_g = {tau_fixed:g}", fontsize=10)
    ax.legend(fontsize=8)
    return _save(fig, path)


def run_frame(path: Path, run_dir: Path, title: str) -> Path:
    """The last dump frame of a run, each grain drawn to scale and coloured by class."""
    run = load_run_info(run_dir)
    source = DumpSource(run.dump_path, run.dt, dimension=run.dimension)
    frame = source.frame(-1)
    class_of = assign_classes(frame.diameter, run.classes)
    n = len(run.classes)
    colours = np.array([class_colour(i, n) for i in range(n)])
    length = frame.length * 1e3
    top = float(np.max(frame.height + 0.5 * frame.diameter)) * 1e3 + 1.0
    bottom = float(np.min(frame.height - 0.5 * frame.diameter)) * 1e3 - 0.5
    fig, ax = subplots(1, 1, figsize=(9.0, max(2.5, 9.0 * (top - bottom) / length + 0.8)))
    for i, c in enumerate(run.classes):
        sel = class_of == i
        xs, ys, ds = drawing.periodic_copies(frame.x[sel] - frame.box_lo[0], frame.height[sel],
                                             frame.diameter[sel], frame.length)
        drawing.discs(ax, xs * 1e3, ys * 1e3, ds * 1e3, facecolors=colours[i], edgecolors="none")
        ax.plot([], [], "o", color=colours[i], label=f"{c.d * 1e3:.3g} mm")
    ax.set_xlim(0, length)
    ax.set_ylim(bottom, top)
    ax.set_aspect("equal")
    ax.set_xlabel("x (streamwise, periodic) [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(f"{title}, t = {frame.time:.3g} s", fontsize=9)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return _save(fig, path)

