"""`mbs post RUN_DIR`: all per-run measures in one pass over the dump (a second pass over the
steady window only if the profiles' a-priori window was wrong), written as summary.json plus CSV
tables. Anything that cannot be computed is null in summary.json with the reason in "missing"."""

from __future__ import annotations

import logging
import time as wallclock
from pathlib import Path

import numpy as np

from mbs import physics

from . import defaults
from .base import run_together
from .composition import CompositionInTime, wants_composition
from .composition_pass import finish, run_title
from mbs.io import validity
from mbs.io.records import ABSENT, ClassRate, MixtureRate, Summary
from mbs.io.rundir import LOG_FILES, RunDir, Status
from mbs.io.dump import DumpError
from .exchange import NO_MOTION, ZERO, exchange_layer_thickness
from .integrity import Fault, FrameChecks, value_faults
from mbs.io.thermo import LogError, read_thermo
from .profiles import ClassProfiles
from .reader import DumpSource
from .runinfo import RunInfo, RunInfoError, assign_classes, load_run_info
from .steady import block_average, find_steady_window, first_steady_block
from .surface import BedSurface, bed_surface, surface_rule
from .tables import write_csv, write_json
from .transport import ClassTransport

log = logging.getLogger(__name__)


class WindowError(ValueError):
    """A --window that holds no frame of the run: refused before summary.json is touched."""


class RunSummary:
    """Collects summary.json's parts (typed: the class rates, the mixture's) and the list of
    missing numbers with their reasons; `record()` is the Summary."""

    def __init__(self, run_dir: Path):
        self.data: dict = {"run_dir": str(run_dir), "ok": True, "missing": [], "messages": []}

    def missing(self, quantity: str, reason: str) -> None:
        self.data["missing"].append({"quantity": quantity, "reason": reason})

    def message(self, text: str) -> None:
        self.data["messages"].append(text)

    def record(self) -> Summary:
        return Summary.of(self.data)


class LogReading:
    """The log's thermo columns (None: no usable log) and, if its bed numbers cannot be trusted,
    why (`problem`: a line inside a table that is not a row)."""

    def __init__(self, thermo: dict | None, problem: str | None = None):
        self.thermo, self.problem = thermo, problem

    def has(self, column: str) -> bool:
        return self.thermo is not None and column in self.thermo


def _read_log(run: RunInfo, summary: RunSummary) -> LogReading:
    bad: list[tuple[int, str]] = []
    try:
        thermo = read_thermo(run.log_path, bad)
    except LogError as exc:
        summary.missing("bed level and k_s from the log", str(exc))
        return LogReading(None)
    for col in ("y_b", "k_s"):
        if col not in thermo:
            summary.missing(f"{col} from the log", f"{run.log_path.name} has no thermo column {col}")
    if bad:
        line, text = bad[0]
        problem = (f"{run.log_path.name}: line {line} is not a thermo row of the table above it "
                   f"({text[:40]!r})" + (f", nor are {len(bad) - 1} more lines" if len(bad) > 1
                                         else "") + "; the log's numbers are not used")
        summary.message(problem)
        return LogReading(None, problem)
    problem = _not_finite(run.log_path.name, thermo)
    if problem:
        summary.message(problem)
        return LogReading(None, problem)
    return LogReading(thermo)


# the thermo columns the summary takes numbers from (the fix's bed level, roughness, surface)
LOG_COLUMNS = ("Step", "y_b", "k_s", "n_surf")


def _not_finite(name: str, thermo: dict) -> str | None:
    """Why the log's numbers cannot be used if a row holds NaN or inf in a column the summary
    reads (a row the run could not have printed: its bed level is a number every step)."""
    for column in (c for c in LOG_COLUMNS if c in thermo):
        bad = np.nonzero(~np.isfinite(thermo[column]))[0]
        if len(bad):
            where = (f"step {thermo['Step'][bad[0]]:.0f}" if np.isfinite(thermo["Step"][bad[0]])
                     else f"row {bad[0] + 1}")
            return (f"{name}: the thermo row of {where} holds {column} = "
                    f"{thermo[column][bad[0]]}" + (f", as do {len(bad) - 1} more rows"
                                                   if len(bad) > 1 else "")
                    + "; the log's numbers are not used")
    return None


def _log_missing(summary: RunSummary, quantity: str, reason: str) -> None:
    """A number from the log that the log cannot give: null, the reason, not ok."""
    summary.data["ok"] = False
    summary.missing(quantity, reason)


def post_run(run_dir: str | Path, reader: str = "numpy",
             window: tuple[float, float] | None = None, write: bool = True) -> dict:
    """Analyse one run directory; return summary.json's content (also written unless
    write=False)."""
    return analyse_run(run_dir, reader, window, write).to_json()


def analyse_run(run_dir: str | Path, reader: str = "numpy",
                window: tuple[float, float] | None = None, write: bool = True) -> Summary:
    """Analyse one run directory; its Summary (summary.json, written unless write=False)."""
    run_dir = Path(run_dir)
    summary = RunSummary(run_dir)
    data = summary.data
    started = wallclock.perf_counter()
    try:
        run = load_run_info(run_dir)
    except RunInfoError as exc:
        data["ok"] = False
        summary.missing("everything", str(exc))
        if write and run_dir.is_dir():
            write_json(RunDir(run_dir).summary, summary.record().to_json())
        return summary.record()
    if window is not None:
        _check_window(run, window, summary)
    data.update(status=run.status, tau_star=run.tau_star, ustar=run.ustar, d_m=run.d_m,
                seed=run.record.get("seed"), reader=reader)
    if run.status != Status.FINISHED:
        summary.message(f"{RunDir.RECORD} status is {run.status!r}"
                        + (f" (error: {run.record.error})" if run.record.error else "")
                        + "; the frames present are analysed")
    data["classes"] = tuple(ClassRate(index=c.index, type=c.type, d=c.d, d_over_dm=c.d / run.d_m,
                                      f0=c.f0, n_run=c.n, tau_star_i=run.tau_star_of(c.d))
                            for c in run.classes)
    logged = _read_log(run, summary)

    try:
        with np.errstate(invalid="ignore", over="ignore"):  # NaN frames are faults in messages
            _analyse_dump(run, summary, logged, reader, window, write)
    except (DumpError, RunInfoError) as exc:
        data["ok"] = False
        summary.missing("transport rates, profiles, exchange layer, surface composition", str(exc))
    except (ValueError, IndexError) as exc:    # malformed numbers a reader passed through
        data["ok"] = False
        summary.missing("transport rates, profiles, exchange layer, surface composition",
                        f"{run.dump_path}: unreadable ({type(exc).__name__}: {exc})")
    # the analysis time is logged, not stored: summary.json holds only what the run determines,
    # so the same run analysed anywhere gives the same file
    log.info("post %s: %s frames in %.2f s", run_dir, data.get("n_frames", 0),
             wallclock.perf_counter() - started)
    record = summary.record()
    if write:
        write_json(RunDir(run_dir).summary, record.to_json())
    return record


def _check_window(run: RunInfo, window: tuple[float, float], summary: RunSummary) -> None:
    """WindowError if no frame of the dump lies in the window (an unreadable dump is reported by
    the analysis instead); a window reaching beyond the frames is cut to them, and said."""
    try:
        source = DumpSource(run.dump_path, run.dt, dimension=run.dimension)
        t_first, t_last = source.frame(0).time, source.frame(-1).time
    except (DumpError, ValueError, IndexError):
        return
    eps = 1e-9 * max(1.0, abs(t_last))
    if window[0] > t_last + eps or window[1] < t_first - eps:
        raise WindowError(f"--window {window[0]:g} {window[1]:g} holds no frame of the run (its "
                          f"frames run from {t_first:g} to {t_last:g} s)")
    if window[0] < t_first - eps or window[1] > t_last + eps:
        summary.message(f"--window {window[0]:g} {window[1]:g} reaches beyond the run's frames "
                        f"({t_first:g} to {t_last:g} s): the window is cut to "
                        f"{max(window[0], t_first):g} to {min(window[1], t_last):g} s")


def detection_limit(q_se: float, d: float, length: float, duration: float) -> float:
    """Smallest q_B (m^2/s) a run tells from zero: the larger of DETECTION_SIGMAS block errors
    and one grain of diameter d stepping DETECTION_STEP_DIAMETERS diameters over the window
    (A2 d^2 x step / (L T), q_B's own definition for that one step)."""
    step = (physics.A2 * d ** 2 * defaults.DETECTION_STEP_DIAMETERS * d / (length * duration)
            if duration > 0 else np.inf)
    return float(max(defaults.DETECTION_SIGMAS * q_se, step))


def _analyse_dump(run: RunInfo, summary: RunSummary, logged: LogReading, reader: str,
                  window: tuple[float, float] | None, write: bool) -> None:
    data = summary.data
    thermo = logged.thermo
    run_dir = run.run_dir
    source = DumpSource(run.dump_path, run.dt, reader=reader, dimension=run.dimension)
    first = source.frame(0)
    checks = FrameChecks(run, run.dump_interval)
    for kind, detail, _ in value_faults(first, checks.types, checks.limit, checks.limit_name):
        if kind == "radius <= 0":           # the classes are assigned by diameter from here
            raise DumpError(Fault(kind, (first.step,), detail).message(run.dump_path.name)
                            + ": its grains cannot be put in size classes")
    class_of = assign_classes(first.diameter, run.classes)
    data["n_frames"] = source.n_frames
    data["dump_truncated"] = source.truncated
    data["length"] = first.length
    data["dimension"], data["width"] = run.dimension, run.width    # width: None in 2-D
    y_b0 = _initial_bed_level(summary, run, logged, first, class_of)

    prior = window or (run.spinup_time, np.inf)
    transport, surface = ClassTransport(run), BedSurface(run)
    profiles = ClassProfiles(run, y_b0, window=prior)
    composition = _composition_analysis(run, source, y_b0)
    try:
        run_together(source, [checks, transport, surface, profiles]
                     + ([composition] if composition else []))
    finally:                    # the faults seen are said even if a later frame stopped the pass
        _report_dump_faults(summary, checks, run.dump_path.name)
    _check_validity(run, source, summary)
    if source.truncated:        # said only once every frame read (a changed atom count is not this)
        summary.message(f"{run.dump_path.name} ends inside a frame (truncated); the "
                        f"{source.n_frames} complete frames are used")
    tr = transport.results

    steady = find_steady_window(tr.time, tr.q_total, run.spinup_time, window)
    steady = _rates_window(run, tr, steady, first.length, window, summary)
    in_prior = np.nonzero((tr.time >= prior[0] - 1e-9) & (tr.time <= prior[1] + 1e-9))[0]
    prior_range = (in_prior[0], in_prior[-1] + 1) if len(in_prior) else (0, 0)
    if steady.n_frames > 0 and prior_range != (steady.i_start, steady.i_end):
        profiles = ClassProfiles(run, y_b0, window=(steady.t_start, steady.t_end))
        run_together(source, [profiles], steady.i_start, steady.i_end)
    if not steady.steady:
        summary.message(f"no steady window: {steady.reason}")

    duration = steady.t_end - steady.t_start if steady.n_frames else 0.0
    data["classes"] = tuple(_class_rate(run, i, row, tr, steady, first.length, duration, summary)
                            for i, row in enumerate(data["classes"]))
    i0, i1 = steady.i_start, steady.i_end
    if steady.steady:
        est = block_average(tr.q_total[i0:i1])
        scale = run.grain_velocity_scale(run.d_m) * run.d_m
        d_min = min(c.d for c in run.classes)
        data["total"] = MixtureRate(q=est.mean, q_se=est.standard_error, q_star=est.mean / scale,
                                    q_star_se=est.standard_error / scale, n_blocks=est.n_blocks,
                                    q_star_detection=detection_limit(est.standard_error, d_min,
                                                                     first.length, duration) / scale)
    else:
        data["total"] = None
        summary.missing("q, q* of the mixture", f"run never reached a steady window: {steady.reason}")

    pr = profiles.results
    cutoff = defaults.EXCHANGE_CUTOFF_FRACTION * run.grain_velocity_scale(run.d_m)
    layer = exchange_layer_thickness(pr.z, pr.velocity_all, cutoff)
    data["exchange_layer"] = layer.as_dict()
    data["exchange_layer"].update(
        thickness=None if layer.thickness_dm is None else layer.thickness_dm * run.d_m,
        cutoff_definition=(f"mean grain velocity < {defaults.EXCHANGE_CUTOFF_FRACTION:g} "
                           "sqrt((s-1) g d_m), scanning down from the initial bed level"),
        steady=steady.steady,
        window_duration=steady.t_end - steady.t_start if steady.n_frames else None)
    if layer.status in (ZERO, NO_MOTION):
        summary.message(f"exchange layer 0 over the {steady.t_end - steady.t_start:.3g} s "
                        f"window: {layer.reason}")
    if layer.thickness_dm is None:
        summary.missing("exchange-layer thickness", layer.reason)
    data["composition"] = _composition_block(run, composition, data["exchange_layer"], write)
    if not steady.steady:
        summary.message("profiles and exchange layer are averaged over a window that is not steady")
    data["profiles"] = {"z_over_dm": pr.z, "bin_width_dm": defaults.PROFILE_BIN_WIDTH_DM,
                        "n_frames": pr.n_frames,
                        "velocity": pr.velocity, "concentration": pr.concentration,
                        "velocity_all": pr.velocity_all, "fluid_velocity_all": pr.fluid_all}

    sr = surface.results
    win = slice(i0, i1) if i1 > i0 else slice(None)
    data["surface"] = {"composition_initial": sr.composition[0],
                       "composition_window_mean": sr.composition[win].mean(axis=0),
                       "y_b_window_mean": float(sr.y_b[win].mean()),
                       "k_s_window_mean": float(sr.k_s[win].mean())}
    _final_bed_level(summary, run, logged, int(tr.step.max()))
    _flow_bed_level(summary, run, logged, steady, y_b0, data["surface"]["y_b_window_mean"], pr)
    if write:
        _write_tables(run_dir, run, tr, sr, pr, thermo)
        _write_class_table(run_dir, data["classes"])
        data["files"] = [RunDir.SUMMARY, RunDir.CLASSES_CSV, RunDir.TRANSPORT_CSV,
                         RunDir.SURFACE_CSV, RunDir.PROFILES_CSV] \
            + ([RunDir.THERMO_CSV] if thermo is not None else []) \
            + (data["composition"] or {}).get("files", [])


def _rates_window(run: RunInfo, tr, steady, length: float, window, summary: RunSummary):
    """The window the rates are taken over: the spin-up's (or the given one), else the first
    steady block of a bed that started late. Sets summary.json's window with the incubation
    (where the bed moves steadily from: the spin-up window's start if it is steady with the
    mixture beyond its detection limit, else the first steady block's; None: no steady motion
    within the run), the time of the last frame (`observed`) and whether the mixture's mean beats
    its detection limit over the window the rates are taken over (`moving`)."""
    d_min = min(c.d for c in run.classes)

    def moving(est, duration: float) -> bool:
        return est.mean > detection_limit(est.standard_error, d_min, length, duration)

    def moves_over(w) -> bool:
        return w.n_frames >= 2 and moving(block_average(tr.q_total[w.i_start:w.i_end]),
                                          w.t_end - w.t_start)

    seen = moves_over(steady)
    if steady.steady and seen and window is None:
        start = steady.t_start
    else:
        block = first_steady_block(tr.time, tr.q_total, moving, run.spinup_time)
        start = block.t_start if block is not None else None
        if not steady.steady and block is not None and window is None:
            summary.message(f"no steady window from the spin-up on ({steady.reason}): the bed "
                            f"moves steadily from t = {block.t_start:.4g} s, its first steady "
                            "block, and the rates are taken over that block")
            steady, seen = block, True
    observed = float(tr.time[-1]) if len(tr.time) else None
    if start is None and not steady.steady and observed is not None:
        summary.message(f"the bed reached no steady motion within t = {observed:.4g} s (no window "
                        "to the last frame is steady with the mixture beyond its detection limit)")
    summary.data["window"] = {**steady.as_dict(), "incubation": start, "observed": observed,
                              "moving": bool(seen)}
    return steady


def _class_rate(run: RunInfo, i: int, row: ClassRate, tr, steady, length: float,
                duration: float, summary: RunSummary) -> ClassRate:
    """Class i's rates over the steady window (None, with the reason in summary.missing, where
    they cannot be measured)."""
    row = row.with_fields(n_grains=int(tr.n_grains[i]), q=None, q_se=None, q_star=None,
                          q_star_se=None, q_star_detection=None, n_blocks=None)
    name = f"class {i + 1} (d = {row.d * 1e3:.3g} mm)"
    if tr.n_grains[i] == 0:
        summary.missing(f"q, q* of {name}", "no grains of this class in the dump")
        return row
    if not steady.steady:
        summary.missing(f"q, q* of {name}", f"run never reached a steady window: {steady.reason}")
        return row
    est = block_average(tr.q[steady.i_start:steady.i_end, i])
    row = row.with_fields(q=est.mean, q_se=est.standard_error, n_blocks=est.n_blocks)
    size = run.classes[i]
    if not size.f0 > 0:
        summary.missing(f"q* of {name}", f"f0 = 0 in {RunDir.RECORD}")
        return row
    scale = size.f0 * run.grain_velocity_scale(size.d) * size.d
    return row.with_fields(q_star=est.mean / scale, q_star_se=est.standard_error / scale,
                           q_star_detection=detection_limit(est.standard_error, row.d, length,
                                                            duration) / scale)


def _composition_analysis(run: RunInfo, source: DumpSource, y_b0: float):
    """The composition over time (post/composition.py) for a run long enough (its frames times
    run.json's dump interval, read before any frame is parsed), else None."""
    duration = (source.n_frames - 1) * float(run.record.dump_interval or 0) * run.dt
    return CompositionInTime(run, y_b0) if wants_composition(source.n_frames, duration) else None


def _composition_block(run: RunInfo, composition, layer: dict, write: bool) -> dict | None:
    """summary.json's composition block (None: a run too short for sorting to be measured)."""
    if composition is None:
        return None
    return finish(composition.results.series, layer, run.run_dir if write else None,
                  run_title(run))


def _report_dump_faults(summary: RunSummary, checks: FrameChecks, name: str) -> None:
    """Each fault of the dump's frames as a message; any fault makes the summary not ok."""
    faults = checks.faults()
    summary.data["dump_checks"] = {"dump_interval": checks.dump_interval,
                                   "faults": [f.as_dict() for f in faults]}
    for fault in faults:
        summary.message(fault.message(name))
    if faults:
        summary.data["ok"] = False
        summary.missing("a consistent dump",
                        f"{name}: {'; '.join(f.kind for f in faults)} (see messages): frames "
                        "the run could not have written, so its numbers are not a result")


def _check_validity(run: RunInfo, source: DumpSource, summary: RunSummary) -> None:
    """A run outside the model (mbs.io.validity) is never a result: ok false, with the reason.
    The runner checked the bed and every frame (run.json validity); a run without that record
    has its first, middle and last frames checked here."""
    reasons = list(run.record.validity_reasons or [])
    checked = run.record.validity is not ABSENT
    for index in [] if checked else sorted({0, source.n_frames // 2, source.n_frames - 1}):
        problem = validity.top_problem(source.frame(index))
        if problem:
            reasons.append(problem)
            break
    shallow = (validity.depth_problem(float(run.flow["depth"]), max(run.diameters))
               if isinstance(run.flow.get("depth"), (int, float)) else None)
    if shallow and shallow not in reasons:      # runs checked before the depth was
        reasons.append(shallow)
    summary.data["validity"] = {"status": validity.SUSPECT if reasons else validity.VALID,
                                "reasons": reasons}
    if reasons:
        summary.data["ok"] = False
        for reason in reasons:
            summary.missing("a valid run", reason)


def _initial_bed_level(summary: RunSummary, run: RunInfo, logged: LogReading, first,
                       class_of: np.ndarray) -> float:
    """The initial mean bed level: the log's first y_b (if the log starts with the dump), else
    the first frame's by the same definition."""
    thermo = logged.thermo
    y_b0, source = 0.0, ""
    if logged.has("y_b") and thermo["Step"][0] > first.step:
        summary.message(f"{run.log_path.name} starts at step {thermo['Step'][0]:.0f}, after the "
                        f"dump's first frame (step {first.step}): y_b0 is the frame's")
    elif logged.has("y_b") and np.isfinite(thermo["y_b"][0]):
        y_b0, source = float(thermo["y_b"][0]), f"{LOG_FILES['lammps']} first thermo row"
    if not source:
        d_max = max(c.d for c in run.classes)
        y_b0 = bed_surface(first, class_of, len(run.classes), d_max, *surface_rule(run))[1]
        source = "first dump frame"
    summary.data["bed"] = {"y_b0": y_b0, "y_b0_source": source}
    return y_b0


def _final_bed_level(summary: RunSummary, run: RunInfo, logged: LogReading, last_step: int) -> None:
    """The log's last y_b and k_s, if the log reaches the dump's last frame."""
    bed = summary.data["bed"]
    bed.update(y_b_final=None, k_s_final=None)
    if logged.problem:
        _log_missing(summary, "y_b_final, k_s_final from the log", logged.problem)
        return
    if not logged.has("y_b"):
        return
    steps = logged.thermo["Step"]
    if steps[-1] < last_step:
        reason = (f"{run.log_path.name} ends at step {steps[-1]:.0f}, before the dump's last "
                  f"frame (step {last_step}): cut or corrupt")
        summary.message(reason)
        _log_missing(summary, "y_b_final, k_s_final from the log", reason)
        return
    bed.update(y_b_final=float(logged.thermo["y_b"][-1]),
               k_s_final=float(logged.thermo["k_s"][-1]) if logged.has("k_s") else None)


def _window_rows(run: RunInfo, steps: np.ndarray, steady) -> tuple[np.ndarray, str | None]:
    """Which thermo rows lie in the steady window, and why they do not cover it (None: they do:
    rows at its ends and no gap longer than a thermo interval)."""
    s0, s1 = round(steady.t_start / run.dt), round(steady.t_end / run.dt)
    inside = (steps >= s0 - 0.5) & (steps <= s1 + 0.5)
    rows = steps[inside]
    interval = run.record.thermo_interval or run.dump_interval or 1
    if len(rows) and rows[0] - s0 < interval and s1 - rows[-1] < interval and \
            not np.any(np.diff(rows) > interval):
        return inside, None
    held = (f"its rows there run from step {rows[0]:.0f} to {rows[-1]:.0f}"
            + (f" with gaps of up to {np.diff(rows).max():.0f} steps" if len(rows) > 1 else "")
            if len(rows) else "it has no row there")
    return inside, (f"{run.log_path.name} does not cover the window (steps {s0} to {s1}): "
                    f"{held}")


def _flow_bed_level(summary: RunSummary, run: RunInfo, logged: LogReading, steady, y_b0: float,
                    y_b_window: float, pr) -> None:
    """How far the flow's bed level sits above the initial bed level over the window (the log's
    y_b, i.e. the fix's own definition, whichever `surface` rule the deck chose; without it the
    fix's default rule recomputed from the dump), with how many surface grains (log's n_surf)
    and what fluid velocity the grains just above z = 0 see: under `fluid loglaw` a surface band
    held up by a few moving grains leaves the grains of the initial bed surface below the log
    law's zero level (the note says so); under `fluid rans` y_b does not enter the forcing."""
    bed = summary.data["bed"]
    above = np.nonzero((pr.z > 0) & np.isfinite(pr.fluid_all))[0]
    fluid = float(pr.fluid_all[above[0]]) if len(above) else None
    bed["fluid_velocity_above_bed"] = fluid
    source = "dump frames (surface band below the highest centre)"
    n_surf, thermo = None, logged.thermo
    uncovered = logged.problem             # a corrupt logged: said when it was read
    if logged.has("y_b") and steady.n_frames:
        inside, uncovered = _window_rows(run, thermo["Step"], steady)
        if uncovered:
            summary.message(uncovered)
        elif np.isfinite(thermo["y_b"][inside]).any():
            y_b_window = float(np.nanmean(thermo["y_b"][inside]))
            source = f"{LOG_FILES['lammps']} y_b over the window"
            if "n_surf" in thermo:
                n_surf = float(np.nanmean(thermo["n_surf"][inside]))
    if uncovered:
        bed.update(y_b_rise_window_over_dm=None, y_b_rise_source=None, n_surf_window_mean=None)
        _log_missing(summary, "y_b_rise from the log", uncovered)
        return
    rise = (y_b_window - y_b0) / run.d_m
    bed.update(y_b_rise_window_over_dm=rise, y_b_rise_source=source, n_surf_window_mean=n_surf)
    if rise > defaults.FLOW_BED_RISE_NOTE_DM and run.fluid == "loglaw":
        summary.message(
            f"the flow's bed level y_b ({source}) averages {rise:+.2f} d_m above the initial bed "
            "level" + (f", on {n_surf:.1f} surface grains on average" if n_surf is not None else "")
            + ": moving grains hold the fix's surface band up, so the grains of the initial bed "
            "surface lie near or below the log law's zero level"
            + (f" (mean fluid velocity at the grains of the bin z = {pr.z[above[0]]:+.2f} d_m: "
               f"{fluid:.3g} m/s = {fluid / run.ustar:.2g} u*)" if fluid is not None and run.ustar
               else "") + "; this thins the exchange layer")


def _write_class_table(run_dir: Path, rows: tuple[ClassRate, ...]) -> None:
    keys = ["class", "type", "d", "d_over_dm", "f0", "n_grains", "tau_star_i", "q", "q_se",
            "q_star", "q_star_se", "q_star_detection", "n_blocks"]
    columns = [[np.nan if r.get(k) is None else r.get(k) for r in rows] for k in keys]
    write_csv(run_dir / RunDir.CLASSES_CSV, keys, columns)


def _write_tables(run_dir: Path, run: RunInfo, tr, sr, pr, thermo) -> None:
    n = len(run.classes)
    write_csv(run_dir / RunDir.TRANSPORT_CSV,
              ["step", "time"] + [f"q_{i + 1}" for i in range(n)]
              + [f"q_star_{i + 1}" for i in range(n)] + ["q_total", "q_star_total"],
              [tr.step, tr.time] + [tr.q[:, i] for i in range(n)]
              + [tr.q_star[:, i] for i in range(n)] + [tr.q_total, tr.q_star_total])
    write_csv(run_dir / RunDir.SURFACE_CSV,
              ["time", "y_top", "y_b", "k_s"] + [f"surface_fraction_{i + 1}" for i in range(n)],
              [sr.time, sr.y_top, sr.y_b, sr.k_s] + [sr.composition[:, i] for i in range(n)])
    write_csv(run_dir / RunDir.PROFILES_CSV,
              ["z_over_dm"] + [f"u_{i + 1}" for i in range(n)]
              + [f"c_{i + 1}" for i in range(n)] + ["u_all", "u_fluid_all"],
              [pr.z] + [pr.velocity[i] for i in range(n)]
              + [pr.concentration[i] for i in range(n)] + [pr.velocity_all, pr.fluid_all])
    if thermo is not None:
        names = list(thermo)
        write_csv(run_dir / RunDir.THERMO_CSV, names, [thermo[k] for k in names])
