"""Size classes from a grading: a sieve curve or a lognormal given by d16, d50 and d84.

Conventions (docs/workflow.md, "Gradings"):
- a class is the interval between two consecutive sieves; its diameter is the geometric mean of
  its bounding sieves, d_i = sqrt(d_lo d_hi) (the midpoint on the phi scale);
- the fraction of a class is the difference of percent finer at its bounding sieves, by mass or
  by number (`basis`). By mass, the counts are n_i ~ p_i / d_i^3 in 3-D (the grains' volume) and
  n_i ~ p_i / d_i^2 in 2-D, where the bed's fractions are disc areas: a 2-D bed reproduces the
  sieve curve's mass fractions as area fractions, as the paper's Table 1 does;
- d16/d50/d84: a lognormal on the phi scale (phi = -log2(d / 1 mm)) centred on d50 with
  sigma_phi = (phi16 - phi84) / 2 (Folk and Ward), cut at phi50 +- GRADING_SPAN_SIGMA sigma_phi
  and split into `n_classes` equal phi intervals (or equal intervals of d, spacing = "linear");
- the counts are the fractions scaled to `n_grains` in all, rounded, at least one grain a class.
"""

from __future__ import annotations

import logging
import math

import numpy as np

log = logging.getLogger(__name__)

GRADING_SPAN_SIGMA = 3.0    # the lognormal is cut at +- 3 sigma_phi (99.7 % of it kept)
CURVE_END_TOLERANCE = 1e-6  # percent: a sieve curve starts at 0 and ends at 100 within this
SPACINGS = ("phi", "linear")
BASES = ("mass", "number")


class GradingError(ValueError):
    """A grading cannot give classes (the key is named by the config's checker)."""

    def __init__(self, key: str, reason: str):
        self.key, self.reason = key, reason
        super().__init__(f"{key}: {reason}")


def phi(d_m: np.ndarray | float) -> np.ndarray:
    """Krumbein phi of a diameter in metres: -log2(d / 1 mm)."""
    return -np.log2(np.asarray(d_m, dtype=float) / 1e-3)


def diameter_of_phi(p: np.ndarray | float) -> np.ndarray:
    return 1e-3 * 2.0 ** (-np.asarray(p, dtype=float))


def sieve_fractions(d: list[float], percent_finer: list[float]) -> tuple[np.ndarray, np.ndarray]:
    """(class diameters, class fractions) from a cumulative sieve curve: one class per interval
    between consecutive sieves, empty intervals dropped."""
    sieves, finer = np.asarray(d, dtype=float), np.asarray(percent_finer, dtype=float)
    if len(sieves) != len(finer):
        raise GradingError("grading.percent_finer",
                           f"has {len(finer)} values for {len(sieves)} sieves in grading.d")
    if len(sieves) < 2:
        raise GradingError("grading.d", "needs at least two sieves (one class)")
    for key, values in (("grading.d", sieves), ("grading.percent_finer", finer)):
        bad = np.nonzero(~np.isfinite(values))[0]
        if len(bad):
            raise GradingError(key, f"value {bad[0] + 1} is {values[bad[0]]} (not a finite "
                                    "number)")
    if np.any(np.diff(sieves) <= 0) or sieves[0] <= 0:
        raise GradingError("grading.d", "sieve sizes must be positive and strictly ascending")
    if np.any(np.diff(finer) < 0) or finer[0] < 0 or finer[-1] > 100:
        raise GradingError("grading.percent_finer", "must rise from >= 0 to <= 100")
    # the sediment outside the sieves has no size: renormalising it away would change the
    # mixture without a word
    if finer[-1] < 100.0 - CURVE_END_TOLERANCE:
        raise GradingError("grading.percent_finer",
                           f"ends at {finer[-1]:g} %: the {100.0 - finer[-1]:.4g} % coarser than "
                           f"the last sieve ({sieves[-1]:g} m) would be dropped; end the curve "
                           "with a sieve that passes 100 %")
    if finer[0] > CURVE_END_TOLERANCE:
        raise GradingError("grading.percent_finer",
                           f"starts at {finer[0]:g} %: the {finer[0]:.4g} % finer than the "
                           f"first sieve ({sieves[0]:g} m) would be dropped; start the curve "
                           "with a sieve that passes 0 %")
    fractions = np.diff(finer)
    keep = fractions > 0
    if not keep.any():
        raise GradingError("grading.percent_finer", "no sieve interval holds any sediment")
    centres = np.sqrt(sieves[:-1] * sieves[1:])
    return centres[keep], fractions[keep] / fractions[keep].sum()


def lognormal_fractions(d16: float, d50: float, d84: float, n_classes: int,
                        spacing: str = "phi") -> tuple[np.ndarray, np.ndarray]:
    """(class diameters, mass fractions) of the lognormal through d16, d50, d84."""
    if not d16 < d50 < d84:
        raise GradingError("grading.d50", f"needs d16 < d50 < d84, got {d16}, {d50}, {d84}")
    if n_classes < 1:
        raise GradingError("grading.n_classes", f"must be >= 1, got {n_classes}")
    phi50 = float(phi(d50))
    sigma = 0.5 * float(phi(d16) - phi(d84))
    lo, hi = phi50 - GRADING_SPAN_SIGMA * sigma, phi50 + GRADING_SPAN_SIGMA * sigma
    if spacing == "phi":
        edges = np.linspace(hi, lo, n_classes + 1)              # phi falls as d grows
    elif spacing == "linear":
        edges = phi(np.linspace(float(diameter_of_phi(hi)), float(diameter_of_phi(lo)),
                                n_classes + 1))
    else:
        raise GradingError("grading.spacing", f"unknown value {spacing!r} (allowed: phi, linear)")
    cdf = np.array([0.5 * math.erfc((e - phi50) / (sigma * math.sqrt(2.0))) for e in edges])
    sieves = diameter_of_phi(edges)
    return sieve_fractions(list(sieves), list(100.0 * (cdf - cdf[0]) / (cdf[-1] - cdf[0])))


def counts_from_fractions(diameters: np.ndarray, fractions: np.ndarray, n_grains: int,
                          basis: str, dimension: int) -> np.ndarray:
    """Grain counts per class: fractions by number, or by mass turned into numbers through the
    grains' volume (3-D) or disc area (2-D)."""
    if basis == "number":
        share = fractions
    elif basis == "mass":
        share = fractions / diameters ** dimension
    else:
        raise GradingError("grading.basis", f"unknown value {basis!r} (allowed: mass, number)")
    share = share / share.sum()
    if len(share) > n_grains:
        raise GradingError("grading.n_classes", f"{len(share)} classes cannot each hold a grain "
                           f"of grading.n_grains = {n_grains}")
    expected = share * n_grains
    short = np.flatnonzero(expected < 0.5)
    if len(short):
        # rounded to no grain, the class would get one anyway and the bed would not be the
        # grading (nor hold n_grains)
        i = int(short[0])
        raise GradingError("grading.n_grains",
                           f"{n_grains} grains give class {i + 1} ({diameters[i] * 1e3:.3g} mm, "
                           f"{share[i]:.3g} of the grains by number) {expected[i]:.2g} of a "
                           f"grain: {len(short)} of the {len(share)} classes cannot be met; "
                           f"give at least {math.ceil(0.5 / share.min())} grains or fewer "
                           "classes")
    return np.rint(expected).astype(int)


def classes_from_grading(grading: dict, dimension: int) -> list[dict]:
    """[{d, n}, ...] ascending, from a validated [grading] table."""
    if grading.get("d"):
        diameters, fractions = sieve_fractions(grading["d"], grading["percent_finer"])
        basis = grading["basis"]
    else:
        diameters, fractions = lognormal_fractions(grading["d16"], grading["d50"],
                                                   grading["d84"], grading["n_classes"],
                                                   grading["spacing"])
        basis = "mass"
    counts = counts_from_fractions(diameters, fractions, grading["n_grains"], basis, dimension)
    classes = [{"d": float(d), "n": int(n)} for d, n in zip(diameters, counts)]
    power = dimension
    total = sum(c["n"] * c["d"] ** power for c in classes)
    d_m = sum(c["n"] * c["d"] ** power / total * c["d"] for c in classes)
    log.info("grading: %d classes, %d grains, d_m = %.4g mm; f0 = %s", len(classes),
             sum(c["n"] for c in classes), d_m * 1e3,
             ", ".join(f"{c['n'] * c['d'] ** power / total:.4f}" for c in classes))
    return classes
