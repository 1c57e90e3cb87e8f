"""The report's figures (matplotlib, Agg): each function draws one figure and saves it as PNG
and PDF under out_dir, returning the PNG path. Inputs are plain arrays; NaN points are left out."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt                      # noqa: E402
import numpy as np                                   # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402

from mbs import physics                              # noqa: E402

from . import formulas                               # noqa: E402

CLASS_COLOURS = plt.get_cmap("viridis")


def class_colour(i: int, n: int):
    return CLASS_COLOURS(0.9 * i / max(n - 1, 1))


def _save(fig, out_dir: Path, name: str, rect=(0, 0, 1, 1)) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    fig.tight_layout(rect=rect)
    png = out_dir / f"{name}.png"
    fig.savefig(png, dpi=150)
    fig.savefig(out_dir / f"{name}.pdf")
    plt.close(fig)
    return png


def _positive(x, y, err=None):
    x, y = np.asarray(x, float), np.asarray(y, float)
    keep = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    e = None if err is None else np.nan_to_num(np.asarray(err, float))[keep]
    return x[keep], y[keep], e, int((~keep).sum())


def fig1_uniform(out_dir: Path, tau, q_star, q_se, label: str) -> Path:
    fig, ax = plt.subplots(figsize=(5.0, 4.0))
    t = np.logspace(np.log10(0.03), np.log10(2.0), 200)
    ax.plot(t, formulas.meyer_peter_mueller(t), "k-", label="Meyer-Peter & Müller")
    ax.plot(t, formulas.ashida_michiue_bedload(t, physics.TAU_STAR_CM), "k--",
            label=rf"Ashida & Michiue ($\tau^*_c$ = {physics.TAU_STAR_CM:g})")
    x, y, e, hidden = _positive(tau, q_star, q_se)
    ax.errorbar(x, y, yerr=e, fmt="o", color="C3", capsize=2,
                label=label + (f" ({hidden} with q* <= 0 not shown)" if hidden else ""))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\tau^*$ [-]")
    ax.set_ylabel(r"$q^*_B$ [-]")
    ax.set_ylim(1e-5, 20)
    ax.legend(fontsize=7)
    ax.set_title("Fig. 1  uniform-sediment calibration")
    return _save(fig, out_dir, "fig1_uniform_transport")


def fig2_bed(out_dir: Path, frames: list[tuple[str, object]], class_of: np.ndarray, n_classes: int,
             diameters, y_b0: float | None) -> Path:
    """frames: (title, GrainFrame); discs drawn to scale in mm, coloured by class."""
    fig, axes = plt.subplots(len(frames), 1, figsize=(9.0, 1.0 + 2.0 * len(frames)), squeeze=False)
    colours = np.array([class_colour(i, n_classes) for i in range(n_classes)])
    for ax, (title, frame) in zip(axes[:, 0], frames):
        x = (frame.x - frame.box_lo[0]) * 1e3
        y = frame.y * 1e3
        d = frame.diameter * 1e3
        ax.add_collection(EllipseCollection(d, d, np.zeros_like(d), units="xy",
                                            offsets=np.column_stack([x, y]),
                                            transOffset=ax.transData,
                                            facecolors=colours[class_of], edgecolors="none"))
        if y_b0 is not None:
            ax.axhline(y_b0 * 1e3, color="C3", lw=0.8, ls="--", label="initial mean bed level")
            ax.legend(fontsize=7, loc="upper right")
        ax.set_xlim(0, frame.length * 1e3)
        ax.set_ylim(min(y - d / 2) - 0.5, max(y + d / 2) + 2.0)
        ax.set_aspect("equal")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
    handles = [plt.Line2D([], [], ls="", marker="o", color=colours[i],
                          label=f"class {i + 1}: d = {diameters[i] * 1e3:.2f} mm")
               for i in range(n_classes)]
    fig.legend(handles=handles, loc="lower center", ncol=min(n_classes, 5), fontsize=7)
    return _save(fig, out_dir, "fig2_bed_by_class", rect=(0, 0.07, 1, 1))


def fig3_thresholds(out_dir: Path, d_ratio, estimates: dict[str, tuple]) -> Path:
    """estimates: method -> (ratio array, uncertainty array)."""
    fig, ax = plt.subplots(figsize=(5.0, 4.0))
    x = np.logspace(np.log10(0.1), np.log10(3.0), 200)
    ax.plot(x, formulas.egiazaroff_ratio(x), "k-", label="Egiazaroff")
    ax.plot(x, formulas.ashida_michiue_ratio(x), "k--", label="Ashida & Michiue")
    markers = {"reference": ("o", "C0", r"simulated, reference $W^*_i$ = 0.002"),
               "fit": ("s", "C1", r"simulated, $q^* \propto (\tau^*-\tau^*_c)^{1.5}$ fit to 0")}
    for method, (ratio, unc) in estimates.items():
        m, c, label = markers.get(method, ("^", "C2", method))
        xr, yr, er, hidden = _positive(d_ratio, ratio, unc)
        ax.errorbar(xr, yr, yerr=er, fmt=m, color=c, capsize=2, mfc="none",
                    label=label + (f" ({hidden} classes missing)" if hidden else ""))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$d_i/d_m$ [-]")
    ax.set_ylabel(r"$\tau^*_{ci}/\tau^*_{cm}$ [-]")
    ax.legend(fontsize=7)
    ax.set_title("Fig. 3  critical shear stress per class")
    return _save(fig, out_dir, "fig3_thresholds")


def fig4_fractional(out_dir: Path, points: list[dict], d_ratio, diameters) -> Path:
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    n = len(points)
    for i, p in enumerate(points):
        c = class_colour(i, n)
        x, y, e, _ = _positive(p["tau_star"], p["q_star"], p["q_star_se"])
        ax.errorbar(x, y, yerr=e, fmt="o", color=c, capsize=2, ms=4,
                    label=f"class {i + 1} ($d_i/d_m$ = {d_ratio[i]:.2f})")
        tc = float(formulas.ashida_michiue_class_threshold(d_ratio[i]))
        t = np.logspace(np.log10(tc * 1.001), np.log10(max(20 * tc, 10.0)), 200)
        ax.plot(t, formulas.ashida_michiue_bedload(t, tc), "-", color=c, lw=0.9)
    ax.plot([], [], "k-", lw=0.9, label="Ashida & Michiue (per class)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(1e-5, 100)
    ax.set_xlim(0.01, 20)
    ax.set_xlabel(r"$\tau^*_i$ [-]")
    ax.set_ylabel(r"$q^*_{Bi}$ [-]")
    ax.legend(fontsize=6.5)
    ax.set_title("Fig. 4  fractional transport rates")
    return _save(fig, out_dir, "fig4_fractional_transport")


def fig5_profiles(out_dir: Path, panels: list[dict]) -> Path:
    """panels: {"tau_star", "ustar", "z", "velocity" (n_classes, n_bins), "labels"}."""
    fig, axes = plt.subplots(1, len(panels), figsize=(4.0 * len(panels), 4.2), squeeze=False,
                             sharey=True)
    for ax, p in zip(axes[0], panels):
        n = len(p["velocity"])
        for i, u in enumerate(p["velocity"]):
            u = np.asarray(u, dtype=float)
            keep = np.isfinite(u)
            ax.plot(u[keep] / p["ustar"], np.asarray(p["z"])[keep], "-o", ms=2.5,
                    color=class_colour(i, n), label=p["labels"][i])
        ax.axhline(0.0, color="0.5", lw=0.8, ls="--")
        ax.axvline(0.0, color="0.8", lw=0.6)
        ax.set_xlabel(r"$u_p/u_*$ [-]")
        ax.set_title(rf"$\tau^*$ = {p['tau_star']:.3g}", fontsize=9)
    axes[0, 0].set_ylabel(r"$(y - y_{b0})/d_m$ [-]")
    axes[0, 0].legend(fontsize=6.5)
    fig.suptitle("Fig. 5  per-class streamwise grain velocity profiles", fontsize=10)
    return _save(fig, out_dir, "fig5_velocity_profiles")


def fig6_exchange_layer(out_dir: Path, tau, thickness, lower_bound, z_stop, cutoff_text: str) -> Path:
    """thickness: delta/d_m (NaN = undefined); z_stop: signed level where the motion dies out
    (None/NaN unknown); its negative is drawn too, so a measured 0 shows how far above the initial
    bed the motion stopped."""
    fig, ax = plt.subplots(figsize=(5.2, 4.2))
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
    has_depth = np.isfinite(tau) & np.isfinite(depth)
    if np.any(has_depth):
        ax.plot(tau[has_depth], depth[has_depth], "x--", color="C1", lw=0.8,
                label="depth where the motion stops (< 0: above the initial bed)")
    if not np.any(ok):
        ax.text(0.5, 0.5, "no exchange-layer thickness in any run\n(see summary.json: missing)",
                transform=ax.transAxes, ha="center", va="center", fontsize=8)
    ax.set_xscale("log")
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    ax.set_xticks(tau[np.isfinite(tau)])
    ax.set_xlabel(r"$\tau^*$ (based on $d_m$) [-]")
    ax.set_ylabel(r"depth below the initial bed level $/d_m$ [-]")
    values = np.concatenate([thickness[ok], depth[has_depth]])
    top = np.nanmax(values) if len(values) else 1.0
    bottom = min(0.0, np.nanmin(values)) if len(values) else 0.0
    span = max(top - bottom, 0.5)
    ax.set_ylim(bottom - 0.1 * span, top + 0.6 * span)
    ax.legend(fontsize=6.5, loc="upper left")
    ax.set_title("Fig. 6  exchange-layer thickness", fontsize=10)
    fig.text(0.5, 0.01, cutoff_text, fontsize=6.5, ha="center", va="bottom", wrap=True)
    return _save(fig, out_dir, "fig6_exchange_layer", rect=(0, 0.05, 1, 1))
