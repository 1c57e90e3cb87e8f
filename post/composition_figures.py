"""Figures of the bed's composition over time (post/composition.py), one run each, PNG in the
run directory: (a) the surface's shares against time, stacked, with the surface's mean
diameter over the bulk's; (b) each class's share against depth at chosen times; (c) the depth of
a chosen class's centre of mass against time; (d) the solid crossing the base of the exchange
layer against time, beside the active-layer model's zero."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mbs.io.files import replaced

from .composition import CompositionSeries
from .exchange_flux import ExchangeFlux
from .plotting import class_colour, subplots

SURFACE_FIG = "composition_surface"
DEPTH_FIG = "composition_depth"
CENTRE_FIG = "composition_centre"
FLUX_FIG = "exchange_flux"
NAMES = (SURFACE_FIG, DEPTH_FIG, CENTRE_FIG, FLUX_FIG)


def _save(fig, out_dir: Path, name: str, rect=(0, 0, 1, 1)) -> Path:
    """PNG only: one run's figures (the sweep report's are PNG and PDF)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    fig.tight_layout(rect=rect)
    with replaced(out_dir / f"{name}.png") as tmp:     # whole or not at all, no link followed
        fig.savefig(tmp, dpi=150)
    return out_dir / f"{name}.png"


def _label(i: int, d: float) -> str:
    return f"class {i + 1}: {d * 1e3:.3g} mm"


def surface_shares(out_dir: Path, series: CompositionSeries, title: str = "") -> Path:
    """(a) Stacked band shares against time (top shares as lines), and d_s / d_m below. The
    dashed lines are the active-layer model's constant surface (the initial band shares)."""
    n = len(series.diameters)
    fig, (ax, bx) = subplots(2, 1, figsize=(7.5, 6.0), sharex=True,
                              gridspec_kw={"height_ratios": [2.2, 1.0]})
    t = series.time
    cumulative = np.cumsum(series.band, axis=1)
    lower = np.zeros(len(t))
    for i in range(n):
        ax.fill_between(t, lower, cumulative[:, i], color=class_colour(i, n), alpha=0.75,
                        lw=0, label=_label(i, series.diameters[i]))
        if i < n - 1:
            ax.axhline(cumulative[0, i], color="k", ls="--", lw=0.8)
            ax.plot(t, np.cumsum(series.top, axis=1)[:, i], color="k", lw=0.6, alpha=0.6)
        lower = cumulative[:, i]
    ax.plot([], [], "k--", lw=0.8, label="active-layer model (constant)")
    ax.plot([], [], "k-", lw=0.6, alpha=0.6, label="seen from above (cumulative)")
    ax.set_ylim(0.0, 1.0)
    ax.set_ylabel("surface band share (cumulative)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    ax.set_title(title or "surface composition")
    bx.plot(t, series.d_surface_band / series.d_bulk, "k-", label="surface band")
    bx.plot(t, series.d_surface_top / series.d_bulk, color="0.5", label="seen from above")
    bx.axhline(1.0, color="k", lw=0.5, ls=":")
    bx.set_xlabel("t (s)")
    bx.set_ylabel("d_surface / d_m (bulk)")
    bx.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return _save(fig, out_dir, SURFACE_FIG)


def chosen_frames(time: np.ndarray, times: list[float] | None = None) -> list[int]:
    """Frame indices nearest to `times` (default: first, middle and last frame)."""
    if not times:
        return sorted({0, len(time) // 2, len(time) - 1})
    return sorted({int(np.argmin(np.abs(time - t))) for t in times})


def depth_profiles(out_dir: Path, series: CompositionSeries, times: list[float] | None = None,
                   exchange_level_dm: float | None = None, title: str = "") -> Path:
    """(b) Each class's share of the solid against height above y_b0, one panel per class, one
    line per chosen time; the base of the exchange layer dotted."""
    n = len(series.diameters)
    frames = chosen_frames(series.time, times)
    fig, axes = subplots(1, n, figsize=(2.2 * n + 1.0, 4.2), sharey=True, squeeze=False)
    shares = series.depth_shares
    shades = np.linspace(0.75, 0.0, len(frames))
    for i, ax in enumerate(axes[0]):
        for shade, k in zip(shades, frames):
            ax.plot(shares[k, i], series.z, color=str(shade), label=f"t = {series.time[k]:.3g} s")
        ax.axhline(0.0, color="k", lw=0.5)
        if exchange_level_dm is not None:
            ax.axhline(exchange_level_dm, color="k", ls=":", lw=0.8)
        ax.set_title(_label(i, series.diameters[i]), fontsize=9, color=class_colour(i, n))
        ax.set_xlim(0.0, 1.0)
        ax.set_xlabel("share of the solid")
    axes[0][0].set_ylabel("z = (height - y_b0) / d_m")
    axes[0][-1].legend(fontsize=7, loc="upper right")
    fig.suptitle(title or "composition by depth" + (" (dotted: base of the exchange layer)"
                                                     if exchange_level_dm is not None else ""),
                 fontsize=10)
    return _save(fig, out_dir, DEPTH_FIG, rect=(0, 0, 1, 0.95))


def centre_of_mass(out_dir: Path, series: CompositionSeries, chosen: int = 0,
                   title: str = "") -> Path:
    """(c) Height of the chosen class's centre of mass above y_b0 against time (the other
    classes thin)."""
    n = len(series.diameters)
    fig, ax = subplots(figsize=(7.0, 4.0))
    for i in range(n):
        ax.plot(series.time, series.com_z[:, i], color=class_colour(i, n),
                lw=2.0 if i == chosen else 0.7, label=_label(i, series.diameters[i]))
    ax.set_xlabel("t (s)")
    ax.set_ylabel("centre of mass: (height - y_b0) / d_m")
    ax.set_title(title or f"centre of mass of class {chosen + 1}")
    ax.legend(fontsize=8)
    return _save(fig, out_dir, CENTRE_FIG)


def crossing(out_dir: Path, flux: ExchangeFlux, diameters: np.ndarray, title: str = "") -> Path:
    """(d) Solid crossed down the base of the exchange layer, per class, against time (the
    active-layer model's is 0)."""
    n = len(diameters)
    fig, ax = subplots(figsize=(7.0, 4.0))
    for i in range(n):
        ax.plot(flux.time, flux.crossed[:, i] * 1e3, color=class_colour(i, n),
                label=f"{_label(i, diameters[i])}: {flux.mean_flux[i] * 1e6:+.3g} um/s")
    ax.axhline(0.0, color="k", ls="--", lw=0.8, label="active-layer model")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("solid crossed down (mm per unit of plan)")
    ax.set_title((f"{title}\n" if title else "")
                 + f"across z = {flux.level_dm:+.2f} d_m (base of the exchange layer)", fontsize=10)
    ax.legend(fontsize=8)
    return _save(fig, out_dir, FLUX_FIG)
