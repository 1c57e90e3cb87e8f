"""The criteria REPRODUCTION.md judges the reproduction by: each a constant with its reason, and
a pure function from the sweeps' numbers to a small frozen verdict (a mark and the numbers
behind it). sections.py writes the page's text from the verdicts; tests read the verdicts alone.

Two kinds of verdict: a finding of the paper (model.md s8) is marked agreed / partly / not; a
check of the graded bed against Ashida–Michiue is met / not met / no data.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from mbs.post import formulas
from mbs.post.incubation import class_rate, incubation, mixture_rate, not_started, observed
from mbs.post.onset import motion_onset, moves
from mbs.post.steady import FIRST_BLOCK
from mbs.post.sweep import SweepRun
from mbs.post.trend import loglog_slope, power_law, rank_correlation

AGREED, PARTLY, NOT = "agreed", "partly", "not"
MET, NOT_MET, NO_DATA = "met", "not met", "no data"

# --- the paper's findings
THRESHOLD_TOLERANCE = 0.25      # |ratio / Ashida-Michiue - 1| within this (or 2 s.e.): agreed
RATE_FACTOR_AGREED = 2.0        # geometric-mean q*_Bi ratio within 1/2..2: agreed
RATE_FACTOR_PARTLY = 5.0        # ... within 1/5..5: partly
PROFILE_SPREAD_AGREED = 0.3     # class spread of u_p/u* at the bed surface: agreed below this
FIG5_TAUS = (0.06, 0.6)         # the profiles are read at the runs nearest these tau* (Fig. 5)
PROFILE_LEVELS = (2.0, 1.0, 0.0, -1.0, -2.0)    # z = (y - y_b0)/d_m of the profile table
EXCHANGE_MIN_RUNS = 3           # runs with a positive exchange-layer thickness a trend needs
EXCHANGE_RANK_AGREED = 0.8      # the thickening is agreed above this rank correlation

# --- the calibration on uniform sediment
CALIBRATION_MIN_TAU = 0.1       # alpha_cn is judged where MPM is a fit to data: tau* >= 2 x 0.047
CALIBRATION_SLOPE_RANGE = (0.2, 1.0)    # tau* of the log-log slope of q* (well above threshold)

# --- the graded bed against Ashida–Michiue
COARSE_D_RATIO = 0.4                 # d_i/d_m at and above which tau*_ci/tau*_cm is judged ...
COARSE_RATIO_TOLERANCE = 0.30        # ... within this of Ashida-Michiue
FINE_DIMENSIONAL = (0.5, 1.5)        # the finer classes: tau_ci/tau_cm (A-M 0.85) within this
TAU_CM_RANGE = (0.02, 0.08)          # tau*_cm of the mixture within this
COARSEST_SHEAR = 0.1                 # the coarsest class moves at tau*_m >= this ...
COARSEST_RATE_FACTOR = 2.0           # ... at a rate within this factor of Ashida-Michiue

# --- rates judged where they can be judged
# Near its threshold a class's Ashida-Michiue rate falls to zero, and any shift of the simulated
# threshold gives ratios of 1e-4..0.1 there: rates are judged from ABOVE_THRESHOLD on, more than
# twice A-M's tau*_cm = 0.05, where every class of the Table-1 bed is at 1.9 times or more its
# own A-M threshold (the coarsest's lies at tau*_m 0.063); below it they are reported.
ABOVE_THRESHOLD = 0.12
RATE_TARGET = 2.0               # above the threshold: every class's geometric mean within 1/2..2
SPREAD_TARGET = 0.30            # ... its between-replicate s.e. at most this fraction of its mean

# --- where the simulation departs
HIGH_SHEAR = 0.3                # "high shear" for the comparison of rates with Ashida-Michiue
HARDLY_MOVES = 4                # a class hardly moves if it moves in at most 1/4 of the runs


def geometric_mean(ratios) -> float | None:
    """Of the positive finite values; None without one."""
    good = [r for r in ratios if r is not None and r > 0 and math.isfinite(r)]
    return float(np.exp(np.mean(np.log(good)))) if good else None


# ----------------------------------------------------------------------------- thresholds

class ClassThreshold(NamedTuple):
    method: str | None      # "reference", "fit" or None (no threshold)
    row: dict               # the class's row of that method in thresholds.json
    result: dict            # that method's whole result


def class_threshold(data: dict, k: int) -> ClassThreshold:
    """Class k's threshold by the rule of the marks: the reference method where it gives a
    ratio tau*_ci/tau*_cm, else the fitted law where that does, else whichever gives a tau*_ci
    alone. A tau*_ci at or below zero is not a threshold (the class moved at every shear of the
    sweep) and counts as none."""
    methods = data.get("methods", {})
    rows = {m: next((r for r in methods.get(m, {}).get("classes", []) if r["class"] == k), {})
            for m in ("reference", "fit")}
    for need_ratio in (True, False):
        for method, row in rows.items():
            value = row.get("tau_star_ci", {}).get("value")
            if value is not None and value > 0 and (row.get("ratio") is not None or not need_ratio):
                return ClassThreshold(method, row, methods[method])
    return ClassThreshold(None, {}, {})


def agrees(ratio: float, uncertainty: float | None, target: float) -> bool:
    """Within THRESHOLD_TOLERANCE of the target, or within 2 s.e. of it where the s.e. is small
    enough to tell (at most THRESHOLD_TOLERANCE of the ratio): a ratio known to +-100 % agrees
    with anything and is not counted as agreeing."""
    if abs(ratio / target - 1) <= THRESHOLD_TOLERANCE:
        return True
    return (uncertainty is not None and uncertainty <= THRESHOLD_TOLERANCE * abs(ratio)
            and abs(ratio - target) <= 2 * uncertainty)


INSIDE, SIMULATED_BELOW, SIMULATED_ABOVE, NO_BRACKET = (
    "yes", "no: simulated below", "no: simulated above", "no bracket")


@dataclass(frozen=True)
class Onset:
    """A class's motion-onset bracket (in tau*_i), the bracket of tau*_ci/tau*_cm it implies
    with the mixture's, and whether Ashida-Michiue's ratio lies inside (INSIDE, ...)."""
    number: int
    d_over_dm: float
    onset: tuple
    ratio: tuple
    ashida_michiue: float
    verdict: str


@dataclass(frozen=True)
class Onsets:
    mixture: tuple                  # the mixture's bracket in tau*_m
    classes: tuple[Onset, ...]


def onsets(runs: list[SweepRun]) -> Onsets | None:
    """Motion-onset brackets of the analysed graded runs (None without runs); a bed that has not
    started within its run is a run without motion (post/incubation.py)."""
    if not runs:
        return None
    mix = motion_onset([(r.tau_star, *mixture_rate(r.summary)[:2]) for r in runs])
    out = []
    for i, c in enumerate(runs[0].summary.classes):
        lo, hi = motion_onset([(r.summary.classes[i].tau_star_i, *class_rate(r.summary, i)[:2])
                               for r in runs])
        r_lo = lo / mix[1] if (lo is not None and mix[1]) else None
        r_hi = hi / mix[0] if (hi is not None and mix[0]) else None
        am = float(formulas.ashida_michiue_ratio(c.d_over_dm))
        inside = (r_lo is None or am >= r_lo) and (r_hi is None or am <= r_hi)
        verdict = INSIDE if inside else (SIMULATED_BELOW if r_hi is not None and am > r_hi
                                         else SIMULATED_ABOVE)
        if r_lo is None and r_hi is None:
            verdict = NO_BRACKET
        out.append(Onset(i + 1, c.d_over_dm, (lo, hi), (r_lo, r_hi), am, verdict))
    return Onsets(mix, tuple(out))


@dataclass(frozen=True)
class ThresholdMark:
    """The finding 'tau*_ci/tau*_cm follows Egiazaroff / Ashida-Michiue'."""
    mark: str
    agreeing: int           # classes within the tolerance of Ashida-Michiue ...
    judged: int             # ... of those with a ratio
    decreasing: bool        # the ratio decreases monotonically with d_i/d_m
    onsets: Onsets | None


def threshold_mark(data: dict, graded: list[SweepRun]) -> ThresholdMark | None:
    """None where the graded sweep has no thresholds (no report)."""
    if not data.get("methods"):
        return None
    verdicts, ratios = [], []
    for c in sorted(data.get("classes", []), key=lambda c: c["class"]):
        am = c.get("ashida_michiue")
        row = class_threshold(data, c["class"]).row
        r, u = row.get("ratio"), row.get("ratio_uncertainty")
        if r is not None and am:
            ratios.append((c["d_over_dm"], r))
            verdicts.append(agrees(r, u, am))
    decreasing = len(ratios) >= 2 and all(b[1] < a[1] for a, b in zip(ratios, ratios[1:]))
    if verdicts and all(verdicts):
        mark = AGREED
    elif decreasing:
        mark = PARTLY
    else:
        mark = NOT
    found = onsets(graded)
    if found and found.classes and not verdicts:    # no ratio to judge: the onsets decide
        inside = [o for o in found.classes if o.verdict == INSIDE]
        if inside and len(inside) < len(found.classes):
            mark = PARTLY
        elif len(inside) == len(found.classes):
            mark = AGREED
    return ThresholdMark(mark, sum(verdicts), len(verdicts), decreasing, found)


# ----------------------------------------------------------------------------- transport

@dataclass(frozen=True)
class RatePoint:
    """A class at a run against Ashida-Michiue's rate at its tau*_i, as the sweep counts it (a bed
    that has not started: q* 0, post/incubation.py)."""
    q_star: float | None
    q_star_se: float | None
    ashida_michiue: float
    ratio: float | None     # q*_Bi / A-M where both are positive


@dataclass(frozen=True)
class RunState:
    """How a run's bed moved: its rates' window, its incubation, the time it was watched."""
    name: str
    tau_star: float
    rated: bool                 # it has a mixture rate
    not_started: bool           # no steady motion within `observed` (counted as q* 0)
    late: bool                  # its rates are over its first steady block, from `incubation`
    unsteady: bool              # it moves, but never steadily: no rate
    incubation: float | None    # where its bed moves steadily from [s]
    observed: float | None      # its last frame [s]


def run_state(run: SweepRun) -> RunState:
    s = run.summary
    w = s.get("window") or {}
    rated = (s.total or {}).get("q_star") is not None
    at_rest = not_started(s)
    return RunState(run.run_dir.name, run.tau_star, rated, at_rest,
                    late=rated and w.get("method") == FIRST_BLOCK,
                    unsteady=not rated and not at_rest and bool(w.get("moving")),
                    incubation=incubation(s), observed=observed(s))


def rate_points(runs: list[SweepRun]) -> list[list[RatePoint]]:
    """Per run (as given), per class."""
    table = []
    for r in runs:
        row = []
        for i, c in enumerate(r.summary.classes):
            am = float(formulas.ashida_michiue_class_rate(c.tau_star_i, c.d_over_dm))
            q, se, _, _ = class_rate(r.summary, i)
            row.append(RatePoint(q, se, am,
                                 q / am if (q is not None and am > 0 and q > 0) else None))
        table.append(row)
    return table


@dataclass(frozen=True)
class ClassAtShear:
    """A class at one shear: the replicate beds' mean q*_Bi and its between-replicate standard
    error (std / sqrt N, N >= 2), against Ashida-Michiue."""
    mean: float | None
    se_between: float | None
    se_within: float | None     # what the runs' block errors alone give: sqrt(sum se^2) / N
    beds: int                   # beds with a rate as the sweep counts it ...
    not_started: int            # ... of which had not started (counted as 0)
    ashida_michiue: float
    ratio: float | None         # mean / A-M where both are positive

    @property
    def relative_se(self) -> float | None:
        return (self.se_between / self.mean if self.se_between is not None and self.mean
                and self.mean > 0 else None)


@dataclass(frozen=True)
class BedsAgainstWindows:
    """How much more the replicate beds differ than their runs' windows are noisy, at the shears
    above the threshold: se_between / se_within over the classes and shears that move there (the
    class's mean beyond DETECTION_SIGMAS of its block errors). Near 1 the beds agree within the
    noise and longer windows would shrink the spread; well above 1 only more beds do."""
    median: float | None
    low: float | None
    high: float | None
    n: int


def beds_against_windows(runs: list[SweepRun]) -> BedsAgainstWindows:
    ratios = [c.se_between / c.se_within for s in shears(runs)
              if s.tau_star >= ABOVE_THRESHOLD - 1e-9 for c in s.classes
              if c.se_between is not None and c.se_within and c.mean is not None
              and moves(c.mean, c.se_within)]
    if not ratios:
        return BedsAgainstWindows(None, None, None, 0)
    return BedsAgainstWindows(float(np.median(ratios)), min(ratios), max(ratios), len(ratios))


@dataclass(frozen=True)
class Shear:
    tau_star: float
    runs: int
    classes: tuple[ClassAtShear, ...]


def shears(runs: list[SweepRun]) -> list[Shear]:
    """The sweep's shears (runs at one tau* are replicate beds), lowest first."""
    by_tau: dict[float, list[SweepRun]] = {}
    for r in runs:
        by_tau.setdefault(round(r.tau_star, 6), []).append(r)
    out = []
    for tau in sorted(by_tau):
        group = by_tau[tau]
        cells = []
        for i, c in enumerate(group[0].summary.classes):
            am = float(formulas.ashida_michiue_class_rate(c.tau_star_i, c.d_over_dm))
            counted = [class_rate(r.summary, i) for r in group]
            rated = [x for x in counted if x.q_star is not None and math.isfinite(x.q_star)]
            qs = [x.q_star for x in rated]
            mean = float(np.mean(qs)) if qs else None
            se = float(np.std(qs, ddof=1) / math.sqrt(len(qs))) if len(qs) >= 2 else None
            errors = [x.q_star_se for x in rated if x.q_star_se is not None]
            within = (math.sqrt(sum(e * e for e in errors)) / len(errors)
                      if errors and len(errors) == len(rated) else None)
            cells.append(ClassAtShear(mean, se, within, len(qs),
                                      sum(x.not_started for x in counted), am,
                                      mean / am if mean is not None and mean > 0 and am > 0
                                      else None))
        out.append(Shear(group[0].tau_star, len(group), tuple(cells)))
    return out


@dataclass(frozen=True)
class ClassRates:
    """A class's geometric-mean ratio to Ashida-Michiue over a range of shears (the replicates'
    means), with the shears and runs it is taken over."""
    ratio: float | None
    shears: int                 # shears with a positive mean and A-M rate ...
    of_shears: int              # ... of the shears in the range
    runs: int                   # the runs at those shears
    not_started: int            # ... of which had not started (counted as 0)


def class_rates(rows: list[Shear], i: int) -> ClassRates:
    ratios = [s.classes[i].ratio for s in rows]
    judged = [s for s, r in zip(rows, ratios) if r is not None]
    return ClassRates(geometric_mean(ratios), len(judged), len(rows),
                      sum(s.classes[i].beds for s in judged),
                      sum(s.classes[i].not_started for s in judged))


@dataclass(frozen=True)
class RateMark:
    """The finding 'fractional transport rates agree with Ashida-Michiue', judged above the
    threshold (tau*_m >= ABOVE_THRESHOLD) and reported near it (below)."""
    mark: str
    above: tuple[ClassRates, ...]       # per class
    near: tuple[ClassRates, ...]

    @property
    def ratios(self) -> tuple[float | None, ...]:
        return tuple(c.ratio for c in self.above)


def rate_mark(runs: list[SweepRun]) -> RateMark:
    rows = shears(runs)
    n = len(rows[0].classes) if rows else 0
    above = [s for s in rows if s.tau_star >= ABOVE_THRESHOLD - 1e-9]
    near = [s for s in rows if s.tau_star < ABOVE_THRESHOLD - 1e-9]
    high = tuple(class_rates(above, i) for i in range(n))
    gms = [c.ratio for c in high]
    known = [g for g in gms if g is not None]
    complete = bool(known) and len(known) == len(gms)
    if complete and all(1 / RATE_FACTOR_AGREED <= g <= RATE_FACTOR_AGREED for g in known):
        mark = AGREED
    elif complete and all(1 / RATE_FACTOR_PARTLY <= g <= RATE_FACTOR_PARTLY for g in known):
        mark = PARTLY
    else:
        mark = NOT
    return RateMark(mark, high, tuple(class_rates(near, i) for i in range(n)))


def missed_by(ratio: float | None, factor: float) -> float | None:
    """How many times a ratio lies outside 1/factor..factor (1: inside; None: no ratio)."""
    if ratio is None:
        return None
    return max(1.0, ratio / factor, 1 / (ratio * factor))


# ----------------------------------------------------------------------------- profiles

@dataclass(frozen=True)
class ProfileAtShear:
    target: float                               # the FIG5_TAUS value ...
    tau_star: float                             # ... and the nearest run's tau*
    u_over_ustar: tuple[tuple[float, ...], ...]  # per class, at PROFILE_LEVELS
    spread: float | None                        # (max - min)/mean of u_p/u* at z = 0
    inflected: bool | None                      # mixture concave above, convex below the bed


@dataclass(frozen=True)
class ProfileMark:
    """The finding 'per-class velocity profiles inflected and nearly the same for all classes'."""
    mark: str
    shears: tuple[ProfileAtShear, ...]
    spread_at_highest: float | None
    inflected: bool             # at every shear where it can be told
    inflected_runs: int
    judged_runs: int


def _profile_at(run: SweepRun, target: float) -> ProfileAtShear:
    p = run.summary.profiles
    z = np.array(p["z_over_dm"])
    ustar = run.summary.ustar
    levels, at_surface = [], []
    for vel in p["velocity"]:
        v = np.array([np.nan if x is None else x for x in vel]) / ustar
        levels.append(tuple(float(np.interp(lv, z, v)) for lv in PROFILE_LEVELS))
        s = float(np.interp(0.0, z, v))
        if math.isfinite(s) and s > 0:
            at_surface.append(s)
    allv = np.array([np.nan if x is None else x for x in p["velocity_all"]]) / ustar
    fin = np.isfinite(allv)
    inflected = None
    if fin.sum() > 4:
        zz, vv = z[fin], allv[fin]
        d2 = np.gradient(np.gradient(vv, zz), zz)
        above, below = d2[(zz > 0.25) & (zz < 3)], d2[(zz < -0.25) & (zz > -3)]
        if above.size and below.size:
            # inflected: concave above the bed (u'' < 0), convex below (u'' > 0)
            inflected = bool(np.median(above) < 0 < np.median(below))
    spread = ((max(at_surface) - min(at_surface)) / np.mean(at_surface) if len(at_surface) > 1
              else None)
    return ProfileAtShear(target, run.tau_star, tuple(levels), spread, inflected)


def profile_mark(graded: list[SweepRun]) -> ProfileMark | None:
    """None where no run has profiles."""
    runs = [r for r in graded if r.summary.profiles]
    if not runs:
        return None
    shears = tuple(_profile_at(min(runs, key=lambda x: abs(math.log(x.tau_star / tau))), tau)
                   for tau in FIG5_TAUS)
    highest = max(shears, key=lambda s: s.tau_star).spread
    judged = [s.inflected for s in shears if s.inflected is not None]
    same = highest is not None and highest < PROFILE_SPREAD_AGREED
    inflected = bool(judged) and all(judged)
    mark = AGREED if same and inflected else (PARTLY if same or inflected else NOT)
    return ProfileMark(mark, shears, highest, inflected, sum(judged), len(judged))


# ----------------------------------------------------------------------------- exchange layer

@dataclass(frozen=True)
class ExchangeMark:
    """The finding 'the exchange layer thickens as tau* grows': delta/d_m = a tau*^b."""
    mark: str
    n_runs: int                     # runs with a positive thickness
    exponent: float | None = None
    prefactor: float | None = None
    rank_correlation: float | None = None


def exchange_mark(runs: list[SweepRun]) -> ExchangeMark:
    pts = [(r.tau_star, t) for r in runs
           if (t := (r.summary.exchange_layer or {}).get("thickness_over_dm")) is not None
           and t > 0]
    if len(pts) < EXCHANGE_MIN_RUNS:
        return ExchangeMark(NOT, len(pts))
    lt, ld = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    b, a = power_law([p[0] for p in pts], [p[1] for p in pts])
    rho = rank_correlation(lt, ld)
    mark = AGREED if (b > 0 and rho > EXCHANGE_RANK_AGREED) else (PARTLY if b > 0 else NOT)
    return ExchangeMark(mark, len(pts), b, a, rho)


# ----------------------------------------------------------------------------- calibration

@dataclass(frozen=True)
class CalibrationFit:
    """One uniform-bed curve (flow mode, alpha_cn) against Meyer-Peter & Mueller."""
    mode: str
    alpha: float
    ratio_to_mpm: float | None      # geometric mean of q*/q*_MPM at tau* >= CALIBRATION_MIN_TAU
    n_points: int
    slope: float | None             # log-log slope of q* over CALIBRATION_SLOPE_RANGE
    n_slope: int


def calibration_fit(mode: str, alpha: float, points) -> CalibrationFit:
    """points: (tau*, q*, s.e.) of the curve."""
    ratios = [q / float(formulas.meyer_peter_mueller(t)) for t, q, _ in points
              if q is not None and q > 0 and t >= CALIBRATION_MIN_TAU]
    slope, n_slope = loglog_slope([(t, q) for t, q, _ in points], *CALIBRATION_SLOPE_RANGE)
    return CalibrationFit(mode, alpha, geometric_mean(ratios), len(ratios), slope, n_slope)


def chosen_alpha(fits: list[CalibrationFit]) -> float | None:
    """The alpha_cn whose geometric-mean ratio to MPM is closest to 1 (of one flow mode)."""
    good = [f for f in fits if f.ratio_to_mpm]
    return min(good, key=lambda f: abs(math.log(f.ratio_to_mpm))).alpha if good else None


# ----------------------------------------------------------------------------- Ashida-Michiue checks

@dataclass(frozen=True)
class IntervalCheck:
    status: str
    with_interval: tuple[int, ...]      # classes whose tau*_ci has a bootstrap interval
    n_classes: int


@dataclass(frozen=True)
class ClassCheck:
    status: str
    values: tuple[tuple[int, float | None, str | None], ...]    # (class, value, method)
    targets: tuple[float, ...]          # Ashida-Michiue's ratio of each judged class


@dataclass(frozen=True)
class TauCmCheck:
    status: str
    values: tuple[tuple[str, float | None], ...]                # (method, tau*_cm)


@dataclass(frozen=True)
class CoarsestCheck:
    status: str
    d_over_dm: float | None
    moving: int                 # runs at tau*_m >= COARSEST_SHEAR where it beats its detection limit
    runs: int
    ratio: float | None         # geometric mean of q*_Bi / A-M there


@dataclass(frozen=True)
class RateCheck:
    """Every class's geometric-mean q*_Bi / A-M above the threshold within 1/RATE_TARGET..
    RATE_TARGET: per class (class, ratio, how many times outside, shears judged)."""
    status: str
    values: tuple[tuple[int, float | None, float | None, int], ...]


@dataclass(frozen=True)
class SpreadCheck:
    """Every class's rate at each shear above the threshold with a between-replicate s.e. at most
    SPREAD_TARGET of its mean: per class (class, the largest s.e./mean, at tau*_m, shears
    judged, shears with one bed or no positive mean)."""
    status: str
    values: tuple[tuple[int, float | None, float | None, int, int], ...]
    beds: tuple[int, ...]       # the fewest and most beds at those shears


@dataclass(frozen=True)
class AshidaMichiueChecks:
    """The graded bed against Ashida-Michiue, in the order of the page's table."""
    intervals: IntervalCheck
    coarse: ClassCheck          # d_i/d_m >= COARSE_D_RATIO: tau*_ci/tau*_cm
    fine: ClassCheck            # the finer classes: tau_ci/tau_cm = (tau*_ci/tau*_cm) d_i/d_m
    tau_cm: TauCmCheck
    coarsest: CoarsestCheck
    rates: RateCheck            # above the threshold, within RATE_TARGET
    spread: SpreadCheck         # ... to SPREAD_TARGET between the replicates


def rate_check(mark: RateMark) -> RateCheck:
    values = tuple((k + 1, c.ratio, missed_by(c.ratio, RATE_TARGET), c.shears)
                   for k, c in enumerate(mark.above))
    verdicts = [m is not None and m <= 1.0 for _, _, m, _ in values]
    return RateCheck(NO_DATA if not any(c.of_shears for c in mark.above) else _status(verdicts),
                     values)


def spread_check(runs: list[SweepRun]) -> SpreadCheck:
    above = [s for s in shears(runs) if s.tau_star >= ABOVE_THRESHOLD - 1e-9]
    n = len(above[0].classes) if above else 0
    values, verdicts = [], []
    for i in range(n):
        rel = [(s.classes[i].relative_se, s.tau_star) for s in above]
        known = [(r, t) for r, t in rel if r is not None]
        worst = max(known) if known else (None, None)
        values.append((i + 1, worst[0], worst[1], len(known), len(rel) - len(known)))
        verdicts.append(len(known) == len(rel) and worst[0] <= SPREAD_TARGET)
    beds = [c.beds for s in above for c in s.classes]
    return SpreadCheck(_status(verdicts), tuple(values),
                       (min(beds), max(beds)) if beds else ())


def _status(verdicts: list[bool]) -> str:
    return NO_DATA if not verdicts else (MET if all(verdicts) else NOT_MET)


def _class_check(found, select, value, ok) -> ClassCheck:
    values, verdicts = [], []
    for c, (method, row, _) in found:
        if not select(c):
            continue
        v = value(c, row) if method and row.get("ratio") is not None else None
        verdicts.append(v is not None and ok(c, v))
        values.append((c["class"], v, method))
    return ClassCheck(_status(verdicts), tuple(values),
                      tuple(c["ashida_michiue"] for c, _ in found if select(c)))


def _coarsest(classes: list[dict], runs: list[SweepRun]) -> CoarsestCheck:
    high = [r for r in runs if r.tau_star >= COARSEST_SHEAR - 1e-9]
    ratios, moving = [], 0
    for r in high:
        c = r.summary.classes[-1]
        am = float(formulas.ashida_michiue_class_rate(c.tau_star_i, c.d_over_dm))
        q, det = c.get("q_star"), c.get("q_star_detection")
        if q is not None and det is not None and q > det:
            moving += 1
            if am > 0:
                ratios.append(q / am)
    gm = geometric_mean(ratios)
    ok = bool(high) and moving == len(high) and gm is not None and \
        1 / COARSEST_RATE_FACTOR <= gm <= COARSEST_RATE_FACTOR
    return CoarsestCheck(NO_DATA if not high else (MET if ok else NOT_MET),
                         classes[-1]["d_over_dm"] if classes else None, moving, len(high), gm)


def ashida_michiue_checks(data: dict, runs: list[SweepRun]) -> AshidaMichiueChecks:
    """One graded sweep: its thresholds.json and its analysed runs."""
    classes = data.get("classes", [])
    found = [(c, class_threshold(data, c["class"])) for c in classes]
    with_interval = tuple(c["class"] for c, (m, row, _) in found
                          if m and (row.get("tau_star_ci_interval") or {}).get("low") is not None
                          and (row.get("tau_star_ci_interval") or {}).get("high") is not None)
    intervals = IntervalCheck(NO_DATA if not classes else
                              (MET if len(with_interval) == len(classes) else NOT_MET),
                              with_interval, len(classes))
    coarse = _class_check(found, lambda c: c["d_over_dm"] >= COARSE_D_RATIO,
                          lambda c, row: row["ratio"],
                          lambda c, v: abs(v / c["ashida_michiue"] - 1) <= COARSE_RATIO_TOLERANCE)
    lo, hi = FINE_DIMENSIONAL
    fine = _class_check(found, lambda c: c["d_over_dm"] < COARSE_D_RATIO,
                        lambda c, row: row["ratio"] * c["d_over_dm"], lambda c, v: lo <= v <= hi)
    cm = {m: data["methods"][m]["tau_star_cm"].get("value") for m in data.get("methods", {})}
    method = next((m for m in ("reference", "fit") if cm.get(m) is not None), None)
    value = cm.get(method)
    lo, hi = TAU_CM_RANGE
    tau_cm = TauCmCheck(NO_DATA if value is None else (MET if lo <= value <= hi else NOT_MET),
                        tuple(cm.items()))
    return AshidaMichiueChecks(intervals, coarse, fine, tau_cm, _coarsest(classes, runs),
                               rate_check(rate_mark(runs)), spread_check(runs))


# ----------------------------------------------------------------------------- departures

@dataclass(frozen=True)
class HardlyMoving:
    number: int
    moving: int             # runs where the class moves by the detection rule ...
    runs: int               # ... of these
    max_tau_star_i: float


def hardly_moving(graded: list[SweepRun]) -> list[HardlyMoving]:
    """The classes that move in at most 1/HARDLY_MOVES of the runs."""
    out = []
    for i in range(len(graded[0].summary.classes) if graded else 0):
        moving = sum(1 for r in graded if moves(r.summary.classes[i].get("q_star") or 0,
                                                 r.summary.classes[i].get("q_star_se") or 0))
        if moving <= len(graded) // HARDLY_MOVES:
            out.append(HardlyMoving(i + 1, moving, len(graded),
                                    max(r.summary.classes[i].tau_star_i for r in graded)))
    return out


def high_shear_ratios(graded: list[SweepRun]) -> dict[int, float]:
    """Per class (numbered from 1): the geometric mean of q*_Bi / A-M over the runs at
    tau*_m >= HIGH_SHEAR where both are positive; classes without such a run left out."""
    n = len(graded[0].summary.classes) if graded else 0
    high = {i: [] for i in range(n)}
    for r in graded:
        if r.tau_star < HIGH_SHEAR:
            continue
        for i, c in enumerate(r.summary.classes):
            am = float(formulas.ashida_michiue_class_rate(c.tau_star_i, c.d_over_dm))
            if c.get("q_star") and c.q_star > 0 and am > 0:
                high[i].append(c.q_star / am)
    return {i + 1: geometric_mean(v) for i, v in high.items() if v}


def rate_groups(ratios: dict[int, float]) -> dict[str, list[int]]:
    """The classes within a factor 2 of the formula, below half of it and above twice."""
    return {"within a factor 2": [k for k, g in ratios.items() if 0.5 <= g <= 2],
            "below half": [k for k, g in ratios.items() if g < 0.5],
            "above twice": [k for k, g in ratios.items() if g > 2]}
