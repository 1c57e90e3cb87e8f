"""The bed's composition by depth and over time (vertical sorting), per frame and class:

  - `top`: the share of the bed's plan where the topmost grain surface belongs to the class
    (mbs.surface_shares.top_shares), over the grains at or below the flow's y_top: a grain above
    it is in the flow's load, not on the bed's surface;
  - `band`: the class's solid share (d^2 in 2-D, d^3 in 3-D) in the surface band, the fix's own
    band under the run's flow.surface rule (post/surface.py);
  - the class's solid in each depth bin relative to the initial mean bed level y_b0, per unit of
    plan (m: area per length in 2-D, volume per area in 3-D), each grain split over the bins it
    spans by its exact area or volume in each (post/profiles.py's bins), and its share of the
    bin's solid;
  - the height of the class's centre of mass (solid-weighted mean centre height) above y_b0, in
    units of d_m (negative: below the initial bed level).

From these: the surface's mean diameter d_s = sum_i share_i d_i (the definition of d_m applied to
the surface's shares, band and top) and its ratio to the bulk's d_m (the run's mixture).
Computed when a run has at least COMPOSITION_MIN_FRAMES frames over at least
COMPOSITION_MIN_SECONDS (post/defaults.py); "initial" is the first frame, "final" the mean over
the last COMPOSITION_FINAL_FRACTION of the frames.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mbs.io.frame import GrainFrame
from mbs.io.rundir import RunDir
from mbs.surface_shares import top_shares

from . import defaults
from .base import FrameAnalysis
from .exchange_flux import ExchangeFlux
from .profiles import bin_edges, bin_overlap
from .runinfo import RunInfo, assign_classes
from .surface import bed_surface, roughness_rule, surface_rule
from .tables import read_csv, write_csv


def wants_composition(n_frames: int, duration: float) -> bool:
    """Whether a run is long enough for its composition over time to mean something."""
    return (n_frames >= defaults.COMPOSITION_MIN_FRAMES
            and duration >= defaults.COMPOSITION_MIN_SECONDS - 1e-9)


@dataclass(frozen=True)
class CompositionSeries:
    """The per-frame measures of one run (arrays; class index last but for `solid`)."""
    time: np.ndarray            # (frames,) s
    diameters: np.ndarray       # (classes,) m
    d_bulk: float               # the mixture's d_m, m
    top: np.ndarray             # (frames, classes) share of the plan seen from above
    band: np.ndarray            # (frames, classes) solid share in the surface band
    z_edges: np.ndarray         # (bins + 1,) units of d_m above y_b0
    solid: np.ndarray           # (frames, classes, bins) solid per unit of plan, m
    com_z: np.ndarray           # (frames, classes) centre-of-mass height above y_b0, units of d_m
    d_m: float                  # the unit of z, m

    @property
    def z(self) -> np.ndarray:
        return 0.5 * (self.z_edges[1:] + self.z_edges[:-1])

    @property
    def depth_shares(self) -> np.ndarray:
        """(frames, classes, bins) each class's share of the solid in each bin (NaN: empty)."""
        total = self.solid.sum(axis=1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(total > 0, self.solid / total, np.nan)

    @property
    def d_surface_band(self) -> np.ndarray:
        return self.band @ self.diameters

    @property
    def d_surface_top(self) -> np.ndarray:
        return self.top @ self.diameters

    def final(self, values: np.ndarray) -> np.ndarray:
        """Mean over the last COMPOSITION_FINAL_FRACTION of the frames (at least one)."""
        k = max(1, int(round(defaults.COMPOSITION_FINAL_FRACTION * len(self.time))))
        return values[-k:].mean(axis=0)


def change_depth(series: CompositionSeries, threshold: float = defaults.SORTING_SHARE_CHANGE
                 ) -> float | None:
    """How deep the bed sorted: the lower edge (units of d_m above y_b0) of the lowest bin
    where some class's share at the end (the final mean) differs from its share in the first
    frame by more than `threshold`; None if no bin changed that much."""
    shares = series.depth_shares
    if not len(series.time):
        return None
    change = np.abs(series.final(shares) - shares[0])           # (classes, bins)
    changed = np.nonzero(np.nan_to_num(change, nan=0.0).max(axis=0) > threshold)[0]
    return float(series.z_edges[changed[0]]) if len(changed) else None


def half_time(time: np.ndarray, values: np.ndarray,
              smooth_frames: int = defaults.SORTING_SMOOTH_FRAMES) -> float | None:
    """How fast: the first time the running mean (over smooth_frames frames, at the mean time
    of those frames) of `values` has gone half of the way from its first value to its final
    one (the mean of the last COMPOSITION_FINAL_FRACTION); None if it does not change."""
    values = np.asarray(values, dtype=float)
    k = max(1, min(smooth_frames, len(values)))
    running = np.convolve(values, np.ones(k) / k, mode="valid")
    centres = np.convolve(np.asarray(time, dtype=float), np.ones(k) / k, mode="valid")
    start = float(running[0])
    end = float(values[-max(1, int(round(defaults.COMPOSITION_FINAL_FRACTION * len(values)))):]
                .mean())
    if end == start:
        return None
    gone = (running - start) / (end - start)
    reached = np.nonzero(gone >= 0.5)[0]
    return float(centres[reached[0]]) if len(reached) else None


class CompositionInTime(FrameAnalysis):
    """results.series: a CompositionSeries of every frame seen (MDAnalysis AnalysisBase style:
    _prepare, _single_frame, _conclude)."""

    def __init__(self, run: RunInfo, y_b0: float, window=None,
                 z_top: float = defaults.PROFILE_TOP_DM,
                 bin_width: float = defaults.PROFILE_BIN_WIDTH_DM, source=None):
        super().__init__(source, window)
        self.run_info, self.y_b0 = run, float(y_b0)
        self.z_top, self.bin_width = z_top, bin_width

    def _prepare(self):
        self._class_of = None
        self._edges = None
        self._top, self._band, self._solid, self._com = [], [], [], []
        self._d_max = max(c.d for c in self.run_info.classes)

    def _single_frame(self, frame: GrainFrame):
        run, n = self.run_info, len(self.run_info.classes)
        if self._class_of is None:
            self._class_of = assign_classes(frame.diameter, run.classes)
            self._edges = bin_edges(frame, self.y_b0, run.d_m, self.bin_width, self.z_top)
        y_top, _, _, band = bed_surface(frame, self._class_of, n, self._d_max, *surface_rule(run),
                                        roughness_rule(run))
        self._band.append(band)
        self._top.append(_top_view(frame, self._class_of, n, y_top))
        overlap = bin_overlap(frame, self.y_b0 + self._edges * run.d_m)
        solid = np.zeros((n, overlap.shape[1]))
        np.add.at(solid, self._class_of, overlap)
        self._solid.append(solid / frame.bed_area)
        weight = frame.diameter ** frame.dimension
        mass = np.bincount(self._class_of, weights=weight, minlength=n)
        moment = np.bincount(self._class_of, weights=weight * frame.height, minlength=n)
        with np.errstate(invalid="ignore", divide="ignore"):
            self._com.append((moment / mass - self.y_b0) / run.d_m)

    def _conclude(self):
        run, n = self.run_info, len(self.run_info.classes)
        n_bins = 0 if self._edges is None else len(self._edges) - 1
        self.results.series = CompositionSeries(
            time=self.times, diameters=run.diameters, d_bulk=run.d_m,
            top=np.array(self._top).reshape(-1, n), band=np.array(self._band).reshape(-1, n),
            z_edges=np.zeros(0) if self._edges is None else self._edges,
            solid=np.array(self._solid).reshape(-1, n, n_bins),
            com_z=np.array(self._com).reshape(-1, n), d_m=run.d_m)


def _top_view(frame: GrainFrame, class_of: np.ndarray, n_classes: int, y_top: float) -> np.ndarray:
    """Shares of the plan seen from above, over the grains with centres at or below y_top."""
    bed = frame.height <= y_top
    axes = [frame.x - frame.box_lo[0]]
    if frame.dimension == 3:
        axes.append(frame.y - frame.box_lo[1])
    positions = np.column_stack(axes + [frame.height])[bed]
    return top_shares(class_of[bed] + 1, frame.diameter[bed], positions, n_classes, frame.length,
                      frame.width if frame.dimension == 3 else 0.0)


@dataclass(frozen=True)
class CompositionSummary:
    """summary.json's `composition` block: the surface and the classes' depths at the start and
    the end, and what crossed the base of the exchange layer."""
    n_frames: int
    duration: float                         # s, first to last frame
    bin_width_dm: float
    d_bulk: float                           # m
    surface_top_initial: list[float]
    surface_top_final: list[float]
    surface_band_initial: list[float]
    surface_band_final: list[float]
    d_surface_band_initial: float           # m
    d_surface_band_final: float
    d_surface_top_initial: float
    d_surface_top_final: float
    centre_of_mass_z_initial_dm: list[float]
    centre_of_mass_z_final_dm: list[float]
    exchange_flux: ExchangeFlux | None
    files: list[str] = field(default_factory=list)
    definition: str = ("top: share of the plan seen from above (grains at or below the flow's "
                       "y_top); band: solid share in the fix's surface band; d_surface = sum_i "
                       "share_i d_i; centre of mass: solid-weighted mean height above y_b0 in "
                       "d_m; final: mean over the last "
                       f"{defaults.COMPOSITION_FINAL_FRACTION:.0%} of the frames")

    def as_dict(self) -> dict:
        out = {k: getattr(self, k) for k in self.__dataclass_fields__ if k != "exchange_flux"}
        out.update(d_surface_band_over_bulk_initial=self.d_surface_band_initial / self.d_bulk,
                   d_surface_band_over_bulk_final=self.d_surface_band_final / self.d_bulk,
                   exchange_flux=None if self.exchange_flux is None else
                   self.exchange_flux.as_dict())
        return out


def summarise(series: CompositionSeries, flux: ExchangeFlux | None,
              files: list[str]) -> CompositionSummary:
    t = series.time
    return CompositionSummary(
        n_frames=len(t), duration=float(t[-1] - t[0]) if len(t) else 0.0,
        bin_width_dm=float(series.z_edges[1] - series.z_edges[0]) if len(series.z_edges) > 1
        else defaults.PROFILE_BIN_WIDTH_DM, d_bulk=series.d_bulk,
        surface_top_initial=series.top[0].tolist(),
        surface_top_final=series.final(series.top).tolist(),
        surface_band_initial=series.band[0].tolist(),
        surface_band_final=series.final(series.band).tolist(),
        d_surface_band_initial=float(series.d_surface_band[0]),
        d_surface_band_final=float(series.final(series.d_surface_band)),
        d_surface_top_initial=float(series.d_surface_top[0]),
        d_surface_top_final=float(series.final(series.d_surface_top)),
        centre_of_mass_z_initial_dm=series.com_z[0].tolist(),
        centre_of_mass_z_final_dm=series.final(series.com_z).tolist(),
        exchange_flux=flux, files=files)


def write_tables(run_dir: Path, series: CompositionSeries, flux: ExchangeFlux | None) -> list[str]:
    """composition.csv, composition_depth.csv and (with a flux) exchange_flux.csv; their names."""
    n = len(series.diameters)
    classes = range(1, n + 1)
    write_csv(run_dir / RunDir.COMPOSITION_CSV,
              ["time"] + [f"top_{i}" for i in classes] + [f"band_{i}" for i in classes]
              + ["d_surface_band", "d_surface_top", "d_surface_band_over_bulk"]
              + [f"com_z_over_dm_{i}" for i in classes],
              [series.time] + list(series.top.T) + list(series.band.T)
              + [series.d_surface_band, series.d_surface_top,
                 series.d_surface_band / series.d_bulk] + list(series.com_z.T))
    n_frames, n_bins = len(series.time), len(series.z)
    shares = series.depth_shares
    write_csv(run_dir / RunDir.COMPOSITION_DEPTH_CSV,
              ["time", "z_over_dm"] + [f"solid_{i}" for i in classes]
              + [f"share_{i}" for i in classes],
              [np.repeat(series.time, n_bins), np.tile(series.z, n_frames)]
              + [series.solid[:, i, :].ravel() for i in range(n)]
              + [shares[:, i, :].ravel() for i in range(n)])
    files = [RunDir.COMPOSITION_CSV, RunDir.COMPOSITION_DEPTH_CSV]
    if flux is not None:
        write_csv(run_dir / RunDir.EXCHANGE_FLUX_CSV,
                  ["time"] + [f"solid_below_{i}" for i in classes]
                  + [f"crossed_down_{i}" for i in classes] + [f"flux_down_{i}" for i in classes],
                  [series.time] + list(flux.solid_below.T) + list(flux.crossed.T)
                  + list(flux.flux.T))
        files.append(RunDir.EXCHANGE_FLUX_CSV)
    return files


def read_series(run_dir: Path, run: RunInfo) -> CompositionSeries:
    """The CompositionSeries of a post-processed run, back from its two tables (9 digits)."""
    n = len(run.classes)
    table = read_csv(run_dir / RunDir.COMPOSITION_CSV)
    depth = read_csv(run_dir / RunDir.COMPOSITION_DEPTH_CSV)
    n_frames = len(table["time"])
    z = depth["z_over_dm"][:len(depth["z_over_dm"]) // max(1, n_frames)]
    width = float(z[1] - z[0]) if len(z) > 1 else defaults.PROFILE_BIN_WIDTH_DM
    solid = np.stack([depth[f"solid_{i}"].reshape(n_frames, -1) for i in range(1, n + 1)], axis=1)
    return CompositionSeries(
        time=table["time"], diameters=run.diameters, d_bulk=run.d_m,
        top=np.column_stack([table[f"top_{i}"] for i in range(1, n + 1)]),
        band=np.column_stack([table[f"band_{i}"] for i in range(1, n + 1)]),
        z_edges=np.append(z - 0.5 * width, z[-1] + 0.5 * width) if len(z) else np.zeros(0),
        solid=solid, com_z=np.column_stack([table[f"com_z_over_dm_{i}"]
                                            for i in range(1, n + 1)]), d_m=run.d_m)
