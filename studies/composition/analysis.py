"""The composition study's comparison with Wilcock & Crowe (2003), from its analysed runs.

Per bed (a target surface sand fraction, its replicate beds) and run: each class's W*_i in
Wilcock & Crowe's scaling, W*_i = (s-1) g q_Bi / (F_i u*^3) = (f0_i / F_i) q*_Bi / tau*_i^1.5
(post/formulas.py), F_i its share of that run's bed surface as packed (schedule.SURFACE_MEASURE),
and phi_i = tau / tau_ri with their tau_ri: tau*_rm(F_s) of the bed's F_s times the hiding
function (D_i/D_sm)^b, D_sm the surface's geometric mean. The gravel as one fraction:
W*_g = sum_gravel F_i W*_i / sum_gravel F_i (its rate over its share of the surface). The
replicates at one shear are one point: their mean, with the standard error between them.

The mixture's reference shear tau*_rm per bed, by the project's threshold methods on the
mixture's q*_m against tau*_m (post/thresholds.py, post/onset.py), in order of preference:
  reference  W*_m = q*_m / tau*_m^1.5 = (s-1) g q / u*^3 (the mixture's W* in both scalings)
             rises through 0.002, where the detection limits of the two runs around it are
             below 0.002 (the limit reaches the reference rate);
  fit        q*_m = A (tau*_m - tau*_c)^1.5 extrapolated to zero, where it gives tau*_c > 0;
  onset      the geometric mean of the onset bracket (the last shear without motion and the
             first with), the bracket its interval.
The interval of the first two is the 95 % bootstrap over the replicates. Each is converted to
D_sm: tau*_rm = tau*_cm d_m / D_sm (the same u*).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mbs.io.records import (ClassRate, CompositionRow, CompositionStudyRecord, MixtureRate,
                            RunRecord, read_run)
from mbs.io.rundir import SweepDir
from mbs.post import formulas, thresholds
from mbs.post.defaults import REFERENCE_W_STAR
from mbs.post.onset import motion_onset, moves
from mbs.post.sweep import SweepRun, load_sweep, mixture_points
from mbs.post.trend import rank_correlation

from .beds import sand_fraction
from .schedule import SAND_LIMIT, SURFACE_MEASURE

MAX_RELATIVE_SE = 0.30          # the replicates' standard error over the mean, above threshold
RISES = 0.9                     # Spearman's rank correlation with F_s: "rises" (-RISES: "falls")
W_STAR_FACTOR = 2.0             # the gravel's W* ratio within this factor of Wilcock & Crowe's
TAU_RATIO_TOLERANCE = 0.15      # tau*_rm(F_s)/tau*_rm(0) within this of Wilcock & Crowe's


@dataclass(frozen=True)
class ClassPoint:
    """One class in one run."""
    d: float
    f0: float                   # its share of the bed (disc area)
    f_surface: float            # F_i, its share of the bed's surface as packed
    tau_star_i: float | None
    q_star: float | None
    q_star_se: float | None
    w_star: float | None        # Wilcock & Crowe's W*_i
    phi: float | None           # tau / tau_ri by Wilcock & Crowe

    @property
    def moves(self) -> bool:
        return self.q_star is not None and self.q_star_se is not None and \
            bool(moves(self.q_star, self.q_star_se))


@dataclass(frozen=True)
class RunPoint:
    """One run: its shear, bed, classes and the gravel as one fraction."""
    tau_star_g: float
    replicate: int
    f_s: float
    d_sm: float
    classes: tuple[ClassPoint, ...]
    gravel_w_star: float | None
    f_s_final: float | None = None      # F_s from above at the run's end (the last 10 %)

    @property
    def gravel_moves(self) -> bool:
        return any(c.moves for c in self.classes if c.d >= SAND_LIMIT)


@dataclass(frozen=True)
class Series:
    """A class (or the gravel, d None) over the shears: the replicates' mean and the standard
    error between them (None with fewer than 2) at each tau*_g."""
    d: float | None
    tau_star_g: tuple[float, ...]
    phi: tuple[float | None, ...]
    w_star: tuple[float | None, ...]
    w_star_se: tuple[float | None, ...]
    q_star: tuple[float | None, ...]
    q_star_se: tuple[float | None, ...]
    moving: tuple[bool, ...]            # it moves in every replicate there

    def relative_se_above_onset(self) -> float | None:
        """The largest between-replicate standard error over the mean q* at the shears from
        its first with motion in every replicate on (None where it never moves so)."""
        if True not in self.moving:
            return None
        start = self.moving.index(True)
        found = [se / q for q, se in zip(self.q_star[start:], self.q_star_se[start:])
                 if q is not None and se is not None and q > 0]
        return max(found) if found else None


@dataclass(frozen=True)
class BedResult:
    """One target F_s: its beds as packed, each class's series, the gravel's and the mixture's
    reference shear."""
    name: str
    f_s_target: float
    n_sand: int
    f_s_beds: tuple[float, ...]
    d_sm_beds: tuple[float, ...]
    protrusion_beds: tuple[float | None, ...]
    diameters: tuple[float, ...]
    surface: tuple[float, ...]          # F_i, the mean over the beds
    bulk: tuple[float, ...]
    d_m: float
    classes: tuple[Series, ...]
    gravel: Series
    tau_star_rm: dict
    runs: int                           # analysed runs of the bed's shears and replicates
    planned: int                        # its shears times its replicates
    without_rate: int                   # analysed runs with no steady rate for some class
    f_s_final: tuple[float | None, ...] = field(default=())    # each shear's, mean over beds
    notes: tuple[str, ...] = field(default=())

    @property
    def f_s(self) -> float:
        return float(np.mean(self.f_s_beds))

    @property
    def d_sm(self) -> float:
        return float(np.mean(self.d_sm_beds))


def _class_point(c: ClassRate, shares: dict, f_s: float, d_sm: float) -> ClassPoint:
    f_surface = shares.get(round(c.d, 12), 0.0)
    q, t = c.get("q_star"), c.get("tau_star_i")
    w = (float(formulas.w_star_from_q_star(q, t, c.f0, f_surface))
         if q is not None and t and f_surface > 0 else None)
    phi = (float(formulas.wilcock_crowe_phi(t * c.d / d_sm, c.d / d_sm, f_s))
           if t is not None else None)
    return ClassPoint(c.d, c.f0, f_surface, t, q, c.get("q_star_se"), w, phi)


def run_point(run: SweepRun, record: RunRecord, tau_star_g: float, replicate: int) -> RunPoint:
    """A run's classes in Wilcock & Crowe's scaling, F_i from its bed's shares as packed."""
    shares = record.bed_surface_shares or []
    surface = {round(s["d"], 12): s[SURFACE_MEASURE] for s in shares}
    f_s = sand_fraction(shares)
    d_sm = formulas.surface_mean_diameter([s["d"] for s in shares],
                                          [s[SURFACE_MEASURE] for s in shares])
    classes = tuple(_class_point(c, surface, f_s, d_sm) for c in run.summary.classes)
    gravel = [c for c in classes if c.d >= SAND_LIMIT]
    share = sum(c.f_surface for c in gravel)
    w = (sum(c.f_surface * c.w_star for c in gravel) / share
         if share > 0 and all(c.w_star is not None for c in gravel if c.f_surface > 0) else None)
    final = (run.summary.composition or {}).get("surface_top_final")
    f_s_final = (sum(f for f, c in zip(final, classes) if c.d < SAND_LIMIT)
                 if final is not None and len(final) == len(classes) else None)
    return RunPoint(tau_star_g, replicate, f_s, d_sm, classes, w, f_s_final)


def _mean_se(values: list[float | None]) -> tuple[float | None, float | None]:
    got = [v for v in values if v is not None and math.isfinite(v)]
    if not got:
        return None, None
    se = float(np.std(got, ddof=1) / math.sqrt(len(got))) if len(got) >= 2 else None
    return float(np.mean(got)), se


def series(points: list[RunPoint], taus: tuple[float, ...], d: float | None) -> Series:
    """Class d's series (the gravel's for d None) over the shears `taus`."""
    phi, w, w_se, q, q_se, moving = [], [], [], [], [], []
    for tau in taus:
        here = [p for p in points if p.tau_star_g == tau]
        if d is None:
            rows = [(None, p.gravel_w_star, None, p.gravel_moves) for p in here]
        else:
            found = [next((c for c in p.classes if abs(c.d - d) < 1e-12), None) for p in here]
            rows = [(c.phi, c.w_star, c.q_star, c.moves) for c in found if c is not None]
        phi.append(_mean_se([r[0] for r in rows])[0])
        mean, se = _mean_se([r[1] for r in rows])
        w.append(mean)
        w_se.append(se)
        mean, se = _mean_se([r[2] for r in rows])
        q.append(mean)
        q_se.append(se)
        moving.append(bool(rows) and all(r[3] for r in rows))
    return Series(d, taus, tuple(phi), tuple(w), tuple(w_se), tuple(q), tuple(q_se),
                  tuple(moving))


def _mixture_rows(runs: list[SweepRun]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per run: tau*_m, q*_m, its standard error and detection limit (NaN where missing)."""
    totals = [r.summary.total or MixtureRate() for r in runs]
    return (np.array([r.tau_star for r in runs], dtype=float),
            np.array([t.number("q_star") for t in totals]),
            np.array([t.number("q_star_se") for t in totals]),
            np.array([t.number("q_star_detection") for t in totals]))


def reference_resolved(runs: list[SweepRun]) -> tuple[bool, str]:
    """Whether the mixture's W*_m rises through the reference rate between two shears whose
    runs' detection limits in W* (their largest) lie below it; and why not."""
    tau, q, _, det = _mixture_rows(runs)
    shears = sorted(set(np.round(tau[np.isfinite(tau)], 10)))
    w, limit = [], []
    for t in shears:
        sel = np.isclose(tau, t, rtol=0, atol=1e-10)
        good = sel & np.isfinite(q)
        w.append(float(q[good].mean()) / t ** 1.5 if good.any() else math.nan)
        limit.append(float(np.nanmax(det[sel])) / t ** 1.5 if np.isfinite(det[sel]).any()
                     else math.nan)
    j = thresholds.first_rise(w, REFERENCE_W_STAR)
    if j is None:
        return False, "W*_m does not rise through 0.002 along the sweep"
    worst = max(limit[j], limit[j + 1])
    if not worst < REFERENCE_W_STAR:
        return False, (f"the runs around W*_m = 0.002 (tau*_m {shears[j]:.4g}, "
                       f"{shears[j + 1]:.4g}) see W* down to {worst:.2g} only")
    return True, ""


def mixture_threshold(runs: list[SweepRun], d_m: float, d_sm: float) -> dict:
    """tau*_rm of a bed by the first method that gives one (module docstring), on D_sm: value,
    low, high, method, reason (why the methods before it gave none), the onset bracket."""
    if not runs:
        return {"value": None, "low": None, "high": None, "method": None,
                "reason": "no analysed run", "onset": None}
    mix = mixture_points(runs)
    tau, q, _, _ = _mixture_rows(runs)
    to_sm = d_m / d_sm
    onset = motion_onset([(t, None if not math.isfinite(v) else v,
                           None if not math.isfinite(e) else e)
                          for t, v, e in zip(mix["tau_star"], mix["q_star"], mix["q_star_se"])])
    bracket = [None if b is None else b * to_sm for b in onset]
    why = []
    resolved, reason = reference_resolved(runs)
    order = (["reference"] if resolved else []) + ["fit"]
    if not resolved:
        why.append(f"reference: {reason}")
    for method in order:
        found = thresholds.estimate_threshold(method, mix["tau_star"], mix["q_star"],
                                              mix["q_star_se"])
        if found.value is not None and found.value > 0:
            interval = thresholds.bootstrap_interval(method, tau, q, tau)
            return {"value": found.value * to_sm,
                    "low": None if interval["low"] is None else interval["low"] * to_sm,
                    "high": None if interval["high"] is None else interval["high"] * to_sm,
                    "method": method, "reason": "; ".join(why), "onset": bracket,
                    "interval": "95 % bootstrap over the replicates" + (
                        f" ({interval['reason']})" if interval["reason"] else "")}
        why.append(f"{method}: {found.reason or 'no positive value'}")
    if bracket[0] is not None and bracket[1] is not None:
        return {"value": math.sqrt(bracket[0] * bracket[1]), "low": bracket[0],
                "high": bracket[1], "method": "onset", "reason": "; ".join(why),
                "onset": bracket, "interval": "the onset bracket"}
    why.append("onset: the sweep does not bracket where the mixture starts to move")
    return {"value": None, "low": None, "high": None, "method": None, "reason": "; ".join(why),
            "onset": bracket}


def bed_result(out_dir: Path, bed: dict, tau_stars_g: tuple[float, ...]) -> BedResult:
    """One target's analysed runs (load_sweep analyses those not yet analysed)."""
    sweep = SweepDir(Path(out_dir) / bed["name"])
    n = len(bed["packs"])
    found, notes, _ = load_sweep(sweep.path, log=lambda _text: None)
    by_name = {r.run_dir.name: r for r in found if r.summary.ok}
    points, used = [], []
    for tau_g, tau_m in zip(tau_stars_g, bed["tau_star_m"]):
        for k in range(1, n + 1):
            run = by_name.get(SweepDir.run_name(tau_m, k, n))
            if run is not None:
                used.append(run)
                points.append(run_point(run, read_run(run.run_dir) or RunRecord(), tau_g, k))
    without = sum(any(c.get("q_star") is None for c in run.summary.classes) for run in used)
    packs = bed["packs"]
    diameters = tuple(packs[0]["diameters"])
    surface = tuple(float(np.mean([p[SURFACE_MEASURE][i] for p in packs]))
                    for i in range(len(diameters)))
    bulk = tuple(float(np.mean([p["bulk"][i] for p in packs])) for i in range(len(diameters)))
    d_m = sum(b * d for b, d in zip(bulk, diameters))
    d_sm = float(np.mean([p["d_sm"] for p in packs]))
    return BedResult(
        bed["name"], bed["f_s_target"], bed["n_sand"], tuple(p["f_s"] for p in packs),
        tuple(p["d_sm"] for p in packs), tuple(p["protrusion"] for p in packs), diameters,
        surface, bulk, d_m, tuple(series(points, tau_stars_g, d) for d in diameters),
        series(points, tau_stars_g, None), mixture_threshold(used, d_m, d_sm), len(used),
        n * len(tau_stars_g), without,
        tuple(_mean_se([p.f_s_final for p in points if p.tau_star_g == t])[0]
              for t in tau_stars_g), tuple(notes))


def results(out_dir: Path, record: CompositionStudyRecord) -> list[BedResult]:
    taus = tuple(record.tau_star_g)
    return [bed_result(out_dir, bed, taus) for bed in record.beds]


# ------------------------------------------------------------------ Wilcock & Crowe's numbers

def wc_gravel_w_star(bed: BedResult, tau_star_g: float, d_g: float) -> float:
    """Wilcock & Crowe's W* of the bed's gravel at tau*_g (its classes' W*_i weighted by F_i),
    with the bed's F_s, surface shares and D_sm as packed."""
    tau_sm = tau_star_g * d_g / bed.d_sm
    gravel = [(d, f) for d, f in zip(bed.diameters, bed.surface) if d >= SAND_LIMIT and f > 0]
    rates = [float(formulas.wilcock_crowe_class_rate(tau_sm, d / bed.d_sm, bed.f_s))
             for d, _ in gravel]
    return sum(f * w for (_, f), w in zip(gravel, rates)) / sum(f for _, f in gravel)


def fixed_shear(beds: list[BedResult]) -> tuple[float | None, str]:
    """The shear of the gravel's W* comparison: the lowest tau*_g at which the gravel moves in
    every replicate of every bed (its W* measurable everywhere), else the highest with a W* in
    every bed; and how it was chosen."""
    taus = beds[0].gravel.tau_star_g
    for k, tau in enumerate(taus):
        if all(b.gravel.moving[k] for b in beds):
            return tau, "the lowest shear at which the gravel moves in every bed"
    for k in reversed(range(len(taus))):
        if all(b.gravel.w_star[k] is not None for b in beds):
            return taus[k], ("the highest shear with a W* in every bed: at no shear does the "
                             "gravel move in every replicate of every bed")
    return None, "no shear has the gravel's W* in every bed"


def rows(beds: list[BedResult], d_g: float) -> tuple[list[CompositionRow], float | None, str]:
    """composition.json's rows (the first bed is F_s = 0), the fixed shear and why."""
    tau_fixed, how = fixed_shear(beds)
    k = beds[0].gravel.tau_star_g.index(tau_fixed) if tau_fixed is not None else None
    zero = beds[0]
    out = []
    for bed in beds:
        rm = bed.tau_star_rm
        wc = float(formulas.wilcock_crowe_reference_shields(bed.f_s))
        wc_zero = float(formulas.wilcock_crowe_reference_shields(zero.f_s))
        base = zero.tau_star_rm.get("value")
        w = None if k is None else bed.gravel.w_star[k]
        w_zero = None if k is None else zero.gravel.w_star[k]
        w_wc = None if tau_fixed is None else wc_gravel_w_star(bed, tau_fixed, d_g)
        w_wc_zero = None if tau_fixed is None else wc_gravel_w_star(zero, tau_fixed, d_g)
        out.append(CompositionRow(
            f_s_target=bed.f_s_target, f_s=bed.f_s, f_s_beds=list(bed.f_s_beds),
            n_sand=bed.n_sand, d_sm=bed.d_sm, tau_star_rm=rm, tau_star_rm_wc=wc,
            tau_star_rm_ratio=(rm["value"] / base if rm.get("value") is not None and base
                               else None),
            tau_star_rm_ratio_wc=wc / wc_zero, gravel_w_star=w,
            gravel_w_star_se=None if k is None else bed.gravel.w_star_se[k],
            gravel_w_star_wc=w_wc,
            gravel_w_star_ratio=w / w_zero if w is not None and w_zero else None,
            gravel_w_star_ratio_wc=(w_wc / w_wc_zero if w_wc is not None and w_wc_zero
                                    else None)))
    return out, tau_fixed, how


# ------------------------------------------------------------------------------ targets

@dataclass(frozen=True)
class Verdict:
    target: str
    met: bool | None            # None: no data
    figure: str                 # what was measured
    by: str = ""                # by how much it is missed

    def line(self) -> str:
        mark = "no data" if self.met is None else ("met" if self.met else "missed")
        return f"**{mark}**: {self.target}: {self.figure}" + (f"; {self.by}" if self.by else "")

    def as_dict(self) -> dict:
        return {"target": self.target, "met": self.met, "figure": self.figure, "by": self.by}


def _fmt(v, digits: int = 3) -> str:
    return "—" if v is None else f"{v:.{digits}g}"


def _missing(what: str, values: list, at: str = "") -> str:
    where = f" at {at}" if at else ""
    if len(values) < 3:
        return f"a trend needs at least 3 beds, the study has {len(values)}"
    return f"{what} missing{where} in {sum(v is None for v in values)} of {len(values)} beds"


def verdicts(table: list[CompositionRow], tau_fixed: float | None) -> list[Verdict]:
    """The issue's three targets from the rows."""
    f_s = [r.f_s for r in table]
    at = "—" if tau_fixed is None else f"tau*_g {tau_fixed:g}"
    w = [r.gravel_w_star for r in table]
    out = []
    target = f"the gravel's W* at a fixed shear rises with F_s (Spearman's rho >= {RISES:g})"
    if all(v is not None for v in w) and len(w) >= 3:
        rho = rank_correlation(f_s, w)
        out.append(Verdict(target, rho >= RISES, f"rho {rho:.2f} at {at}, W* "
                           + ", ".join(_fmt(v) for v in w),
                           "" if rho >= RISES else f"{RISES - rho:.2f} short"))
    else:
        out.append(Verdict(target, None, _missing("W*", w, at)))
    last, wc = table[-1].gravel_w_star_ratio, table[-1].gravel_w_star_ratio_wc
    target = (f"its ratio between F_s = {table[-1].f_s_target:g} and 0 within a factor "
              f"{W_STAR_FACTOR:g} of Wilcock & Crowe's at the same shear")
    if last is not None and wc:
        factor = last / wc
        ok = 1 / W_STAR_FACTOR <= factor <= W_STAR_FACTOR
        out.append(Verdict(target, ok, f"{_fmt(last)} against {_fmt(wc)} ({at}): "
                           f"{_fmt(factor)} times theirs",
                           "" if ok else f"off by a factor {_fmt(max(factor, 1 / factor))}, "
                           f"{_fmt(max(factor, 1 / factor) / W_STAR_FACTOR)} beyond {W_STAR_FACTOR:g}"))
    else:
        out.append(Verdict(target, None, f"no ratio at {at}"))
    ratios = [r.tau_star_rm_ratio for r in table]
    target = (f"tau*_rm falls with F_s (rho <= -{RISES:g}) and tau*_rm(F_s)/tau*_rm(0) lies "
              f"within {TAU_RATIO_TOLERANCE:g} of Wilcock & Crowe's at every F_s")
    if all(v is not None for v in ratios) and len(ratios) >= 3:
        rho = rank_correlation(f_s, [r.tau_star_rm["value"] for r in table])
        off = [abs(v - r.tau_star_rm_ratio_wc) for v, r in zip(ratios, table)]
        worst = int(np.argmax(off))
        ok = rho <= -RISES and off[worst] <= TAU_RATIO_TOLERANCE
        missed = []
        if rho > -RISES:
            missed.append(f"rho {rho - (-RISES):.2f} above -{RISES:g}")
        if off[worst] > TAU_RATIO_TOLERANCE:
            missed.append(f"at F_s {table[worst].f_s:.3f} the ratio is {off[worst]:.3f} off, "
                          f"{off[worst] - TAU_RATIO_TOLERANCE:.3f} beyond {TAU_RATIO_TOLERANCE:g}")
        out.append(Verdict(target, ok, f"rho {rho:.2f}; ratios " + ", ".join(
            f"{v:.3f} ({r.tau_star_rm_ratio_wc:.3f})" for v, r in zip(ratios, table))
            + " (Wilcock & Crowe's in brackets)", "; ".join(missed)))
    else:
        out.append(Verdict(target, None, _missing("tau*_rm", ratios)))
    return out
