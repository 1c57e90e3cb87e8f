"""A sweep directory: its runs (every subdirectory with run.json), their summaries (computed
by `post` when missing or older than the run's files) and the per-class points of the sweep."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mbs.errors import os_error_text
from mbs.io.files import RecordError
from mbs.io.records import Summary, read_summary
from mbs.io.rundir import RunDir, Status, SweepDir

from .incubation import Counted, class_rate, mixture_rate
from .summary import analyse_run


@dataclass
class SweepRun:
    run_dir: Path
    summary: Summary            # a summary.json's dict is read into one

    def __post_init__(self):
        if isinstance(self.summary, dict):
            self.summary = Summary.from_json(self.summary)

    @property
    def tau_star(self) -> float | None:
        return self.summary.get("tau_star")

    @property
    def n_classes(self) -> int:
        return self.summary.n_classes


def _is_current(run_dir: Path) -> bool:
    run = RunDir(run_dir)
    if not run.summary.is_file():
        return False
    newest = max((p.stat().st_mtime for p in run.summary_inputs() if p.is_file()), default=0.0)
    return run.summary.stat().st_mtime >= newest


def _current_summary(run_dir: Path) -> Summary | None:
    """The run's summary.json if it is newer than the run's files and readable, else None."""
    if not _is_current(run_dir):
        return None
    try:
        return read_summary(run_dir)
    except (OSError, RecordError):      # garbled or mistyped: analysed again
        return None


def load_sweep(sweep_dir: Path, reader: str = "numpy", redo: bool = False,
               log=print) -> tuple[list[SweepRun], list[str], list[str]]:
    """Runs sorted by tau*, notes about subdirectories that were skipped and the names of the
    run directories left out (not finished)."""
    runs, notes, skipped = [], [], []
    for link in SweepDir(sweep_dir).linked_runs():      # nothing read or written through one
        notes.append(f"{link.name}: a symbolic link to a folder elsewhere, not followed")
        skipped.append(link.name)
    for sub in (run.path for run in SweepDir(sweep_dir).run_dirs()):
        summary = _current_summary(sub) if not redo else None
        if summary is None:
            log(f"mbs report: post {sub.name}")
            try:
                summary = analyse_run(sub, reader=reader)
            except OSError as exc:      # e.g. a read-only run directory
                notes.append(f"{sub.name}: not analysed ({os_error_text(exc)})")
                skipped.append(sub.name)
                continue
        unreadable = summary.unreadable()
        if unreadable:                  # run.json missing or garbled: one run, not the report
            notes.append(f"{sub.name}: not analysed ({unreadable})")
            skipped.append(sub.name)
            continue
        if summary.get("tau_star") is None:
            notes.append(f"{sub.name}: no tau_star in {RunDir.RECORD} (not a flow run), skipped")
            continue
        if summary.get("status") != Status.FINISHED:
            # a killed or failed run's window is partial: never a result
            detail = "; ".join(m["reason"] for m in summary.missing or [])
            notes.append(f"{sub.name}: not finished (status {summary.get('status')!r}"
                         + (f", {detail}" if detail else "") + "), not used")
            skipped.append(sub.name)
            continue
        if not summary.ok:
            reasons = "; ".join(m["reason"] for m in summary.missing or [])
            notes.append(f"{sub.name}: not analysed ({reasons})")
        runs.append(SweepRun(sub, summary))
    runs = _one_bed(runs, notes, skipped)
    runs.sort(key=lambda r: r.tau_star)
    return runs, notes, skipped


def _classes(run: SweepRun) -> tuple:
    return tuple(round(c.d, 12) for c in run.summary.classes or ())


def _one_bed(runs: list[SweepRun], notes: list[str], skipped: list[str]) -> list[SweepRun]:
    """The uniform runs and the graded runs of the sweep's size classes (those most of its
    graded runs have): a graded run of other classes (another config's, copied in) is said and
    left out, since each class's points are read run by run."""
    tables = [_classes(r) for r in runs]
    graded = [t for t in tables if len(t) > 1]
    if not graded:
        return runs
    common = max(set(graded), key=lambda t: (graded.count(t), -graded.index(t)))
    for run, table in zip(runs, tables):
        if len(table) > 1 and table != common:
            notes.append(f"{run.run_dir.name}: not used (its classes, d = "
                         f"{', '.join(f'{d * 1e3:.3g}' for d in table)} mm, are not the "
                         f"sweep's {', '.join(f'{d * 1e3:.3g}' for d in common)} mm)")
            skipped.append(run.run_dir.name)
    return [r for r, t in zip(runs, tables) if len(t) <= 1 or t == common]


def combine_replicates(tau: np.ndarray, q: np.ndarray, se: np.ndarray,
                       group: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """Runs at one tau* (replicates: independent beds and turbulence) as one point.

    q* is the replicates' mean; its error the larger of the spread between replicates
    (std / sqrt(N), N >= 2) and the within-run block errors (sqrt(sum se^2) / N): with two or
    three replicates the spread alone can come out near zero by chance.
    """
    key = tau if group is None else group
    order = sorted(set(np.round(key[np.isfinite(key)], 10)))
    out = {k: [] for k in ("tau_star", "q_star", "q_star_se", "se_between", "se_within", "n")}
    for value in order:
        sel = np.isclose(key, value, rtol=0, atol=1e-10)
        qs, ses = q[sel & np.isfinite(q)], se[sel & np.isfinite(q)]
        n = len(qs)
        between = float(np.std(qs, ddof=1) / np.sqrt(n)) if n >= 2 else np.nan
        within = float(np.sqrt(np.nansum(ses ** 2)) / n) if n and np.isfinite(ses).any() else np.nan
        out["tau_star"].append(float(np.nanmean(tau[sel])))
        out["q_star"].append(float(qs.mean()) if n else np.nan)
        out["q_star_se"].append(float(np.nanmax([between, within]))
                                if np.isfinite([between, within]).any() else np.nan)
        out["se_between"].append(between)
        out["se_within"].append(within)
        out["n"].append(n)
    return {k: np.array(v, dtype=float) for k, v in out.items()}


def between_replicate_errors(points: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Combined points with the spread between the replicate beds (std / sqrt N) as each one's
    error where N >= 2, the block error of its one run where a shear has one bed: Fig. 4's bars
    (the beds differ more than one run's windows do)."""
    between = np.asarray(points["se_between"], dtype=float)
    return {**points, "q_star_se": np.where(np.isfinite(between) & (points["n"] >= 2), between,
                                            points["se_within"])}


def _numbers(rates: list[Counted]) -> tuple[np.ndarray, np.ndarray]:
    return (np.array([math.nan if c.q_star is None else c.q_star for c in rates]),
            np.array([math.nan if c.q_star_se is None else c.q_star_se for c in rates]))


def class_points(runs: list[SweepRun], i: int) -> dict[str, np.ndarray]:
    """tau*_i, q*_i and its standard error of class i, replicates at one tau* combined (NaN
    where missing; a bed that has not started within its run counts as 0: post/incubation.py)."""
    q, se = _numbers([class_rate(r.summary, i) for r in runs])
    return combine_replicates(np.array([r.summary.classes[i].number("tau_star_i") for r in runs]),
                              q, se, np.array([r.tau_star for r in runs], dtype=float))


def mixture_points(runs: list[SweepRun]) -> dict[str, np.ndarray]:
    """tau*_m and the mixture's q*_m (sum q_Bi over sqrt((s-1) g d_m^3)), replicates combined
    (a bed that has not started counts as 0)."""
    q, se = _numbers([mixture_rate(r.summary) for r in runs])
    return combine_replicates(np.array([r.tau_star for r in runs], dtype=float), q, se)
