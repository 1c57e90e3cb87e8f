"""The report's figures (matplotlib Figure objects, no global backend): each function draws one figure and saves it as PNG
and PDF under out_dir, returning the PNG path. Inputs are plain arrays; NaN points are left out."""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from pathlib import Path

import matplotlib
import matplotlib.ticker
import numpy as np
from matplotlib.lines import Line2D

from mbs import drawing, physics
from mbs.io.files import replaced
from mbs.io.rundir import RunDir

from . import defaults, formulas
from .onset import moves
from .plotting import class_colour, subplots



def _save(fig, out_dir: Path, name: str, rect=(0, 0, 1, 1)) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    fig.tight_layout(rect=rect)
    png = out_dir / f"{name}.png"
    with replaced(png) as tmp:          # whole or not at all, never through a link
        fig.savefig(tmp, dpi=150)
    with replaced(out_dir / f"{name}.pdf") as tmp:
        fig.savefig(tmp)
    return png


def _positive(x, y, err=None):
    x, y = np.asarray(x, float), np.asarray(y, float)
    keep = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    e = None if err is None else np.nan_to_num(np.asarray(err, float))[keep]
    return x[keep], y[keep], e, int((~keep).sum())


def _plain_log_ticks(axis) -> None:
    """Decimal tick labels (0.05, 0.1, 1) on a log axis instead of powers of ten."""
    axis.set_major_locator(matplotlib.ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
    axis.set_minor_formatter(matplotlib.ticker.NullFormatter())


OPEN_LABEL = f"open: q* within {defaults.DETECTION_SIGMAS:g} s.e. of 0"


def _log_points(ax, x, y, se, colour, label, marker="o", **kw):
    """q* points on log axes: filled with +-1 s.e. where the detection rule says the grains move
    (onset.moves), open with only the upper bar where q* is within DETECTION_SIGMAS s.e. of 0 (a
    lower bar would run off the log axis); q* <= 0 left out and counted in the label. Returns
    the (x, y) drawn."""
    xs, ys, es, hidden = _positive(x, y, se)
    es = np.zeros_like(ys) if es is None else es
    sure = moves(ys, es)
    label = label + (f" ({hidden} with q* ≤ 0 omitted)" if hidden else "")
    for mask, lower, face in ((sure, es, colour), (~sure, np.zeros_like(es), "white")):
        if np.any(mask):
            ax.errorbar(xs[mask], ys[mask], yerr=[lower[mask], es[mask]], fmt=marker, color=colour,
                        mfc=face, capsize=2, label=label, **kw)
            label = None
    if label is not None:                    # nothing to draw: keep the legend entry
        ax.plot([], [], marker, color=colour, label=label)
    return xs, ys, bool(np.any(~sure))


@dataclass(frozen=True)
class TransportCurve:
    """One simulated q*(tau*) series of a uniform-sediment figure (arrays; NaN left out)."""
    tau_star: object
    q_star: object
    q_star_se: object
    label: str
    colour: str = "C3"
    marker: str = "o"


def fig1_uniform(out_dir: Path, tau, q_star, q_se, label: str,
                 title: str = "Fig. 1  uniform-sediment calibration") -> Path:
    return uniform_transport(out_dir, [TransportCurve(tau, q_star, q_se, label)], title)


def uniform_transport(out_dir: Path, curves: list[TransportCurve], title: str,
                      name: str = "fig1_uniform_transport", wong_parker: bool = False) -> Path:
    """Fig. 1: q* of uniform sediment against Meyer-Peter & Müller and Ashida & Michiue (and
    Wong & Parker), one series per curve."""
    fig, ax = subplots(figsize=(5.2, 4.2))
    t = np.logspace(np.log10(0.03), np.log10(2.0), 200)
    ax.plot(t, formulas.meyer_peter_mueller(t), "k-", label=r"Meyer-Peter & Müller, 8($\tau^*$-0.047)$^{1.5}$")
    if wong_parker:
        ax.plot(t, formulas.wong_parker(t), "k:", label=r"Wong & Parker, 3.97($\tau^*$-0.0495)$^{1.5}$")
    ax.plot(t, formulas.ashida_michiue_bedload(t, physics.TAU_STAR_CM), "k--",
            label=rf"Ashida & Michiue ($\tau^*_c$ = {physics.TAU_STAR_CM:g})")
    ys, unsure = [], False
    for c in curves:
        _, drawn, u = _log_points(ax, c.tau_star, c.q_star, c.q_star_se, c.colour, c.label, c.marker)
        ys += list(drawn)
        unsure |= u
    if unsure:
        ax.plot([], [], "o", color=curves[0].colour if len(curves) == 1 else "0.4", mfc="white",
                label=OPEN_LABEL)
    ax.set_xscale("log")
    ax.set_yscale("log")
    _plain_log_ticks(ax.xaxis)
    ax.set_xlabel(r"$\tau^*$ [-]")
    ax.set_ylabel(r"$q^*_B = q_B/\sqrt{(s-1) g d^3}$ [-]")
    ax.set_ylim(1e-5, max([20.0] + [3.0 * float(v) for v in ys]))
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title(title, fontsize=9.5)
    return _save(fig, out_dir, name)


def fig2_bed(out_dir: Path, frames: list[tuple[str, object]], class_of: np.ndarray, n_classes: int,
             diameters, y_b0: float | None) -> Path:
    """frames: (title, GrainFrame); discs drawn to scale in mm, coloured by class. Panels side by
    side for a bed about as deep as long, stacked for a long bed."""
    y_lo = min(float(np.min(f.height - f.diameter / 2)) for _, f in frames) * 1e3 - 0.5
    y_hi = max(float(np.max(f.height + f.diameter / 2)) for _, f in frames) * 1e3 + 2.0
    length = frames[0][1].length * 1e3
    aspect = length / (y_hi - y_lo)
    side = aspect < 2.5
    width = 3.4 if side else 9.0
    shape = (1, len(frames)) if side else (len(frames), 1)
    fig, axes = subplots(*shape, figsize=(width * shape[1], (width / aspect + 0.5) * shape[0]
                                              + 0.7), squeeze=False)
    colours = np.array([class_colour(i, n_classes) for i in range(n_classes)])
    for ax, (title, frame) in zip(axes.flat, frames):
        drawing.discs(ax, (frame.x - frame.box_lo[0]) * 1e3, frame.height * 1e3,
                      frame.diameter * 1e3, facecolors=colours[class_of], edgecolors="none")
        if y_b0 is not None:
            ax.axhline(y_b0 * 1e3, color="C3", lw=0.9, ls="--")
        ax.set_xlim(0, length)
        ax.set_ylim(y_lo, y_hi)
        ax.set_aspect("equal")
        ax.set_title(title, fontsize=8)
        ax.set_xlabel("x (streamwise, periodic) [mm]", fontsize=8)
        ax.set_ylabel(f"{'yz'[frame.dimension - 2]} (vertical) [mm]", fontsize=8)
        ax.tick_params(labelsize=7)
    handles = [Line2D([], [], ls="", marker="o", color=colours[i],
                          label=f"class {i + 1}: d = {diameters[i] * 1e3:.2f} mm")
               for i in range(n_classes)]
    if y_b0 is not None:
        handles.append(Line2D([], [], color="C3", lw=0.9, ls="--",
                                  label="initial mean bed level $y_{b0}$"))
    fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 4), fontsize=7)
    fig.suptitle("Fig. 2  the bed by class (frozen bottom layer not drawn)", fontsize=9)
    return _save(fig, out_dir, "fig2_bed_by_class", rect=(0, 0.06, 1, 1))


def fig3_thresholds(out_dir: Path, d_ratio, estimates: dict[str, tuple],
                    reasons: dict[str, str] | None = None) -> Path:
    """estimates: method -> (ratio array, uncertainty array); reasons: method -> why it gave no
    ratio at all (written into the panel)."""
    fig, ax = subplots(figsize=(5.2, 4.2))
    x = np.logspace(np.log10(0.1), np.log10(3.0), 200)
    ax.plot(x, formulas.egiazaroff_ratio(x), "k-", label="Egiazaroff")
    ax.plot(x, formulas.ashida_michiue_ratio(x), "k--", label="Ashida & Michiue")
    for k, dr in enumerate(np.asarray(d_ratio, float)):
        ax.axvline(dr, color="0.75", lw=0.7, ls=":", label="classes of the bed" if k == 0 else None)
    markers = {"reference": ("o", "C0", r"simulated, reference $W^*_i$ = 0.002"),
               "fit": ("s", "C1", r"simulated, $q^* \propto (\tau^*-\tau^*_c)^{1.5}$ fit to 0")}
    empty = []
    for method, (ratio, unc) in estimates.items():
        m, c, label = markers.get(method, ("^", "C2", method))
        xr, yr, er, hidden = _positive(d_ratio, ratio, unc)
        ax.errorbar(xr, yr, yerr=er, fmt=m, color=c, capsize=2, mfc="none",
                    label=label + (f" ({hidden} classes missing)" if hidden else ""))
        if len(xr) == 0:
            empty.append(f"{method}: " + (reasons or {}).get(method, "no class threshold"))
    if empty:
        text = "\n".join(textwrap.fill(e, 48, subsequent_indent="  ") for e in empty)
        ax.text(0.03, 0.03, "no simulated ratio:\n" + text, transform=ax.transAxes,
                fontsize=6, va="bottom", ha="left",
                bbox={"fc": "white", "ec": "0.7", "lw": 0.5})
    ax.set_xscale("log")
    ax.set_yscale("log")
    _plain_log_ticks(ax.xaxis)
    _plain_log_ticks(ax.yaxis)
    ax.set_xlabel(r"$d_i/d_m$ [-]")
    ax.set_ylabel(r"$\tau^*_{ci}/\tau^*_{cm}$ [-]")
    ax.legend(fontsize=6.5, loc="upper right")
    ax.set_title("Fig. 3  critical shear stress per class", fontsize=10)
    return _save(fig, out_dir, "fig3_thresholds")


def fig4_fractional(out_dir: Path, points: list[dict], d_ratio, diameters, bars: str = "") -> Path:
    """q*_Bi of each class against tau*_i with Ashida-Michiue's law; `bars` says what the
    error bars are (written under the title)."""
    fig, ax = subplots(figsize=(6.4, 5.4))
    n = len(points)
    taus, qs, unsure = [], [], False
    t_c = [float(formulas.ashida_michiue_class_threshold(r)) for r in d_ratio]
    for i, p in enumerate(points):
        xs, ys, u = _log_points(ax, p["tau_star"], p["q_star"], p["q_star_se"],
                                class_colour(i, n), f"class {i + 1}: $d_i/d_m$ = {d_ratio[i]:.2f} "
                                f"({diameters[i] * 1e3:.2g} mm)", ms=4)
        taus += list(xs)
        qs += list(ys)
        unsure |= u
    t_lo = 0.6 * min(taus + t_c)
    t_hi = 1.6 * max(taus) if taus else 10 * max(t_c)
    for i, tc in enumerate(t_c):
        t = np.logspace(np.log10(tc * 1.001), np.log10(t_hi), 200)
        ax.plot(t, formulas.ashida_michiue_bedload(t, tc), "-", color=class_colour(i, n), lw=0.9)
    ax.plot([], [], "k-", lw=0.9,
            label=rf"Ashida & Michiue per class ($\tau^*_{{cm}}$ = {physics.TAU_STAR_CM:g})")
    if unsure:
        ax.plot([], [], "o", color="0.4", mfc="white", label=OPEN_LABEL)
    top = max(qs + [float(formulas.ashida_michiue_bedload(t_hi, min(t_c)))])
    bottom = max(min(qs) / 5, 1e-6) if qs else 1e-5
    ax.set_xscale("log")
    ax.set_yscale("log")
    _plain_log_ticks(ax.xaxis)
    ax.set_xlim(t_lo, t_hi)
    ax.set_ylim(bottom, 3 * top)
    ax.set_xlabel(r"$\tau^*_i = u_*^2/((s-1) g d_i)$ [-]")
    ax.set_ylabel(r"$q^*_{Bi} = q_{Bi}/(f_{0i}\sqrt{(s-1) g d_i^3})$ [-]")
    ax.legend(fontsize=6.5, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2,
              frameon=False)
    ax.set_title("Fig. 4  fractional transport rates" + (f"\n{bars}" if bars else ""),
                 fontsize=10 if not bars else 8)
    return _save(fig, out_dir, "fig4_fractional_transport")


SPARSE_BIN = 0.002      # Fig. 5 leaves out bins where the class covers less than this area fraction


def fig5_profiles(out_dir: Path, panels: list[dict]) -> Path:
    """panels: {"tau_star", "ustar", "z", "velocity" (n_classes, n_bins), "labels", optional
    "concentration" (n_classes, n_bins) and "cutoff" (m/s)}. Top row linear in u_p/u* (the
    shape above the bed), bottom row logarithmic (the decay into the bed, with the
    exchange-layer cut-off)."""
    n_p = len(panels)
    fig, axes = subplots(2, n_p, figsize=(4.0 * n_p, 7.8), squeeze=False, sharey="row")
    for col, p in enumerate(panels):
        n = len(p["velocity"])
        z = np.asarray(p["z"], dtype=float)
        conc = p.get("concentration")
        filled = np.zeros(len(z), bool)
        for i, u in enumerate(p["velocity"]):
            u = np.asarray(u, dtype=float) / p["ustar"]
            keep = np.isfinite(u)
            if conc is not None:
                keep &= np.asarray(conc[i], dtype=float) >= SPARSE_BIN
            filled |= keep
            for row, shown in ((0, keep), (1, keep & (u > 0))):
                # NaN where a bin is left out: the line breaks there instead of bridging the gap
                axes[row, col].plot(np.where(shown, u, np.nan), z, "-o", ms=2.5, lw=1.0,
                                    color=class_colour(i, n), label=p["labels"][i])
        for row in (0, 1):
            ax = axes[row, col]
            ax.axhline(0.0, color="0.5", lw=0.8, ls="--", label="initial mean bed level")
            ax.set_title(rf"$\tau^*$ = {p['tau_star']:.3g}" + ("" if row == 0 else "  (log scale)"),
                         fontsize=9)
        axes[0, col].axvline(0.0, color="0.8", lw=0.6)
        axes[0, col].set_xlabel(r"$u_p/u_*$ [-]")
        axes[1, col].set_xscale("log")
        axes[1, col].set_xlabel(r"$u_p/u_*$ [-] (bins with $u_p \leq 0$ not drawn)")
        if p.get("cutoff"):
            cut = p["cutoff"] / p["ustar"]
            axes[1, col].axvline(cut, color="C3", lw=0.8, ls=":", label="exchange-layer cut-off")
            axes[1, col].set_xlim(left=1e-2 * cut)
        if np.any(filled):
            axes[0, col].set_ylim(max(z[filled].min(), -4.0) - 0.5, z[filled].max() + 0.5)
            axes[1, col].set_ylim(z[filled].min() - 0.5, z[filled].max() + 0.5)
    for row in (0, 1):
        axes[row, 0].set_ylabel(r"$(y - y_{b0})/d_m$ [-]")
    axes[0, 0].legend(fontsize=6.5, loc="upper right")
    axes[1, 0].legend(fontsize=6.5, loc="upper left")
    fig.suptitle("Fig. 5  per-class streamwise grain velocity profiles\n(area-weighted bin means; "
                 f"bins where a class covers < {SPARSE_BIN:.1%} of the area left out)", fontsize=9)
    return _save(fig, out_dir, "fig5_velocity_profiles")


def fig6_exchange_layer(out_dir: Path, tau, thickness, lower_bound, z_stop, cutoff_text: str) -> Path:
    """thickness: delta/d_m (NaN = undefined); z_stop: signed level where the motion dies out
    (None/NaN unknown); its negative is drawn too, so a measured 0 shows how far above the initial
    bed the motion stopped."""
    fig, ax = subplots(figsize=(5.2, 4.2))
    tau, thickness = np.asarray(tau, float), np.asarray(thickness, float)
    depth = -np.array([np.nan if v is None else v for v in z_stop], dtype=float)
    lb = np.asarray(lower_bound, bool)
    ok = np.isfinite(tau) & np.isfinite(thickness)
    zero = ok & ~lb & (thickness == 0)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.plot(tau[ok & ~lb], thickness[ok & ~lb], "o-", color="C0",
            label=r"exchange layer $\delta/d_m$")
    if np.any(zero):
        ax.plot(tau[zero], thickness[zero], "o", color="C0", mfc="white",
                label=r"$\delta$ = 0: no motion below the initial bed")
    if np.any(ok & lb):
        ax.plot(tau[ok & lb], thickness[ok & lb], "^", color="C0", mfc="none",
                label="lower bound (motion reaches the bed bottom)")
    # the stop level is drawn where it is not the thickness itself: the zeros
    has_depth = np.isfinite(tau) & np.isfinite(depth) & (depth < 0)
    if np.any(has_depth):
        ax.plot(tau[has_depth], depth[has_depth], "x", color="C1",
                label=r"$\delta$ = 0: level where the motion stops (above the initial bed)")
    if not np.any(ok):
        ax.text(0.5, 0.5, f"no exchange-layer thickness in any run\n(see {RunDir.SUMMARY}: missing)",
                transform=ax.transAxes, ha="center", va="center", fontsize=8)
    ax.set_xscale("log")
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    ax.set_xticks(tau[np.isfinite(tau)])
    ax.set_xlabel(r"$\tau^*$ (based on $d_m$) [-]")
    ax.set_ylabel(r"depth below $y_{b0}$ (initial bed level) / $d_m$ [-]")
    values = np.concatenate([thickness[ok], depth[has_depth]])
    top = np.nanmax(values) if len(values) else 1.0
    bottom = min(0.0, np.nanmin(values)) if len(values) else 0.0
    span = max(top - bottom, 0.5)
    ax.set_ylim(bottom - 0.1 * span, top + 0.6 * span)
    ax.legend(fontsize=6.5, loc="upper left")
    ax.set_title("Fig. 6  exchange-layer thickness", fontsize=10)
    fig.text(0.5, 0.01, textwrap.fill(cutoff_text, 100), fontsize=6.5, ha="center", va="bottom")
    return _save(fig, out_dir, "fig6_exchange_layer", rect=(0, 0.07, 1, 1))
