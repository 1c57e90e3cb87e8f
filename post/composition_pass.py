"""The composition over time of one run directory, as part of `mbs post` (summary.py adds the
analysis to its one pass over the dump and calls finish) or alone (`mbs post RUN_DIR
--composition`: one pass of its own, with the initial bed level and the exchange layer of the
run's summary.json)."""

from __future__ import annotations

import logging
import math
from pathlib import Path

from mbs.io.files import RecordError, shown
from mbs.io.records import read_summary
from mbs.io.rundir import RunDir

from . import composition_figures as figures
from .base import run_together
from .composition import CompositionInTime, CompositionSeries, summarise, write_tables
from .exchange import LOWER_BOUND, MEASURED, NO_MOTION, ZERO
from .exchange_flux import ExchangeFlux, exchange_flux
from .reader import DumpSource
from .runinfo import RunInfo, RunInfoError, load_run_info
from .tables import write_json

log = logging.getLogger(__name__)

SUMMARY_KEY = "composition"


def exchange_level(layer: dict | None) -> tuple[float, str] | None:
    """(z_e in d_m, what it is) from summary.json's exchange_layer block: the base of the layer,
    0 where the thickness is a measured 0, None where it is undefined."""
    if not layer or layer.get("thickness_over_dm") is None:
        return None
    status = layer.get("status")
    if status in (ZERO, NO_MOTION):
        return 0.0, f"initial bed level (exchange layer: {status})"
    if status in (MEASURED, LOWER_BOUND):
        return -float(layer["thickness_over_dm"]), f"base of the exchange layer ({status})"
    return None


def finish(series: CompositionSeries, layer: dict | None, run_dir: Path | None,
           title: str = "") -> dict:
    """The summary block of a finished CompositionInTime, with its tables and figures written
    to run_dir (None: nothing written)."""
    flux: ExchangeFlux | None = None
    level = exchange_level(layer)
    if level is not None and len(series.time) and len(series.z_edges) > 1:
        flux = exchange_flux(series.time, series.solid, series.z_edges, *level)
    files: list[str] = []
    if run_dir is not None and len(series.time):
        files = write_tables(run_dir, series, flux)
        drawn = [figures.surface_shares(run_dir, series, title),
                 figures.depth_profiles(run_dir, series, None, level[0] if level else None,
                                        title),
                 figures.centre_of_mass(run_dir, series, 0, title)]
        if flux is not None:
            drawn.append(figures.crossing(run_dir, flux, series.diameters, title))
        files += [p.name for p in drawn]
    return summarise(series, flux, files).as_dict()


def post_composition(run_dir: str | Path, reader: str = "numpy") -> dict:
    """Compute the composition alone and write it into the run's summary.json (which must
    exist: the initial bed level and the exchange layer come from it). RunInfoError if the
    run directory or its summary cannot be used."""
    run_dir = Path(run_dir)
    run: RunInfo = load_run_info(run_dir)
    path = RunDir(run_dir).summary
    try:
        summary = read_summary(run_dir)
    except RecordError as exc:
        raise RunInfoError(f"{exc} (the composition uses its initial bed level and exchange "
                           "layer)") from None
    y_b0 = (summary.bed or {}).get("y_b0")
    if isinstance(y_b0, bool) or not isinstance(y_b0, (int, float)) or not math.isfinite(y_b0):
        raise RunInfoError(f"{path}: bed.y_b0: {shown(y_b0)} is not a number (the run could not "
                           "be analysed)")
    source = DumpSource(run.dump_path, run.dt, reader=reader, dimension=run.dimension)
    analysis = CompositionInTime(run, y_b0)
    run_together(source, [analysis])
    block = finish(analysis.results.series, summary.get("exchange_layer"), run_dir,
                   run_title(run))
    files = sorted(set(summary.files or []) | set(block["files"]))
    write_json(path, summary.with_fields(**{SUMMARY_KEY: block, "files": files}).to_json())
    return block


def run_title(run: RunInfo) -> str:
    tau = f"tau*_m {run.tau_star:g}, " if run.tau_star is not None else ""
    return f"{run.run_dir.name}: {tau}{run.dimension}-D, flow {run.fluid}"
