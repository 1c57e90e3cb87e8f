"""Critical Shields number of each class from a sweep (model.md s7, Fig. 3), two methods.

reference: Parker/Wilcock reference transport. W*_i = q*_Bi / tau*_i^1.5 (q* as in
  transport.py, tau*_i = u*^2/((s-1) g d_i)); tau*_ri is where W*_i first rises through
  W*_r = 0.002 along the sweep, interpolated linearly in (log tau*, log W*) between the two
  bracketing runs. Uncertainty: half the spread of the crossings obtained with W* +- its standard
  error at both runs (if a bound does not bracket any more, the full distance to the bracket end).
fit: extrapolating a fitted law to zero. q* = A (tau* - tau*_c)^1.5 is fitted as the straight
  line q*^(2/3) = a tau* + b by ordinary least squares over the runs with q* > 0;
  tau*_c = -b/a, uncertainty from the fit's covariance (first-order propagation). Needs
  MIN_FIT_POINTS runs.
tau*_cm: the same method applied to the mixture as a whole (q*_m = sum_i q_Bi /
  sqrt((s-1) g d_m^3) against tau*_m). Ratios tau*_ci/tau*_cm carry the relative uncertainties
  added in quadrature (correlations ignored).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, asdict

import numpy as np

from . import defaults

METHODS = ("reference", "fit")


@dataclass
class Threshold:
    value: float | None
    uncertainty: float | None
    method: str
    n_points: int
    reason: str = ""        # why value is None, or a caveat

    def as_dict(self) -> dict:
        return asdict(self)


def first_rise(w, target: float) -> int | None:
    """The first j with w[j] < target <= w[j + 1] along the sweep (None if w never rises
    through target there)."""
    for j in range(len(w) - 1):
        if w[j] < target <= w[j + 1]:
            return j
    return None


def _crossing(log_t: np.ndarray, w: np.ndarray, target: float) -> float | None:
    """log tau* where w first rises through target (linear in log w if both ends > 0)."""
    j = first_rise(w, target)
    if j is None:
        return None
    a, b = w[j], w[j + 1]
    if a > 0:
        fa, fb, ft = math.log(a), math.log(b), math.log(target)
    else:
        fa, fb, ft = a, b, target
    return float(log_t[j] + (ft - fa) / (fb - fa) * (log_t[j + 1] - log_t[j]))


def reference_threshold(tau_star, q_star, q_star_se=None,
                        w_ref: float = defaults.REFERENCE_W_STAR) -> Threshold:
    t = np.asarray(tau_star, dtype=float)
    q = np.asarray(q_star, dtype=float)
    se = np.zeros_like(q) if q_star_se is None else np.nan_to_num(np.asarray(q_star_se, float))
    ok = np.isfinite(t) & np.isfinite(q) & (t > 0)
    t, q, se = t[ok], q[ok], se[ok]
    order = np.argsort(t)
    t, q, se = t[order], q[order], se[order]
    n = len(t)
    if n < 2:
        return Threshold(None, None, "reference", n,
                         f"needs at least 2 runs with a transport rate, got {n}")
    w = q / t ** 1.5
    w_se = se / t ** 1.5
    log_t = np.log(t)
    centre = _crossing(log_t, w, w_ref)
    if centre is None:
        side = "below" if np.all(w < w_ref) else "above"
        return Threshold(None, None, "reference", n,
                         f"W* stays {side} {w_ref:g} over tau* = {t[0]:.4g}..{t[-1]:.4g}: "
                         "the sweep does not bracket the reference transport rate")
    lo = _crossing(log_t, w + w_se, w_ref)      # more transport: crossing at lower tau*
    hi = _crossing(log_t, w - w_se, w_ref)
    lo = log_t[0] if lo is None else lo
    hi = log_t[-1] if hi is None else hi
    value = math.exp(centre)
    return Threshold(value, 0.5 * abs(math.exp(hi) - math.exp(lo)), "reference", n)


def fitted_law_threshold(tau_star, q_star, min_points: int = defaults.MIN_FIT_POINTS) -> Threshold:
    t = np.asarray(tau_star, dtype=float)
    q = np.asarray(q_star, dtype=float)
    ok = np.isfinite(t) & np.isfinite(q) & (q > 0)
    t, q = t[ok], q[ok]
    n = len(t)
    if n < min_points:
        return Threshold(None, None, "fit", n,
                         f"needs at least {min_points} runs with q* > 0 to fit q* = A (tau* - "
                         f"tau*_c)^1.5, got {n}")
    if len(np.unique(t)) < 2:
        return Threshold(None, None, "fit", n,
                         f"the {n} runs with q* > 0 are all at tau* = {t[0]:.4g}: a line needs "
                         "two shear stresses")
    y = q ** (2.0 / 3.0)
    design = np.vstack([t, np.ones(n)]).T
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    a, b = coef
    if a <= 0:
        return Threshold(None, None, "fit", n,
                         "the fitted transport rate does not grow with tau* (slope <= 0)")
    tc = -b / a
    resid = y - design @ coef
    dof = n - 2
    if dof > 0:
        sigma2 = float(resid @ resid) / dof
        cov = sigma2 * np.linalg.inv(design.T @ design)
        var = (cov[1, 1] + tc ** 2 * cov[0, 0] + 2 * tc * cov[0, 1]) / a ** 2
        unc = math.sqrt(max(var, 0.0))
    else:
        unc = None
    reason = "" if tc > 0 else "the fit extrapolates to tau*_c <= 0"
    return Threshold(float(tc), unc, "fit", n, reason)


def estimate_threshold(method: str, tau_star, q_star, q_star_se=None) -> Threshold:
    if method == "reference":
        return reference_threshold(tau_star, q_star, q_star_se)
    if method == "fit":
        return fitted_law_threshold(tau_star, q_star)
    raise ValueError(f"unknown threshold method {method!r}; choose from {METHODS}")


def bootstrap_interval(method: str, tau_star, q_star, group, draws: int = defaults.BOOTSTRAP_DRAWS,
                       level: float = defaults.BOOTSTRAP_LEVEL,
                       seed: int = defaults.BOOTSTRAP_SEED) -> dict:
    """Interval of the threshold over replicates: at each tau* (runs sharing `group`) the
    replicates are drawn with replacement, their mean q* taken, the threshold estimated again;
    the central `level` of the estimates that exist. Needs at least one tau* with 2 replicates."""
    t, q, g = (np.asarray(a, dtype=float) for a in (tau_star, q_star, group))
    keys = sorted(set(np.round(g[np.isfinite(g)], 10)))
    members = [np.nonzero(np.isclose(g, k, rtol=0, atol=1e-10) & np.isfinite(q))[0] for k in keys]
    members = [m for m in members if len(m)]
    if not members or max(len(m) for m in members) < 2:
        return {"low": None, "high": None, "draws": 0, "found": 0,
                "reason": "fewer than 2 replicates at every tau*"}
    rng = np.random.default_rng(seed)
    tau_mean = np.array([t[m].mean() for m in members])
    found = []
    for _ in range(draws):
        q_mean = np.array([q[rng.choice(m, size=len(m))].mean() for m in members])
        th = estimate_threshold(method, tau_mean, q_mean)
        if th.value is not None and np.isfinite(th.value):
            found.append(th.value)
    if not found:
        return {"low": None, "high": None, "draws": draws, "found": 0,
                "reason": "no resample gives a threshold"}
    lo, hi = np.percentile(found, [50 * (1 - level), 50 * (1 + level)])
    return {"low": float(lo), "high": float(hi), "draws": draws, "found": len(found),
            "reason": "" if len(found) == draws else
            f"{draws - len(found)} of {draws} resamples give no threshold"}


def threshold_ratio(ci: Threshold, cm: Threshold) -> tuple[float | None, float | None, str]:
    """(tau*_ci/tau*_cm, uncertainty, reason if missing)."""
    if ci.value is None:
        return None, None, f"tau*_ci missing: {ci.reason}"
    if cm.value is None or cm.value <= 0:
        return None, None, f"tau*_cm missing: {cm.reason or 'not positive'}"
    ratio = ci.value / cm.value
    if ci.uncertainty is None or cm.uncertainty is None or ci.value == 0:
        return ratio, None, ""
    rel = math.hypot(ci.uncertainty / ci.value, cm.uncertainty / cm.value)
    return ratio, abs(ratio) * rel, ""
