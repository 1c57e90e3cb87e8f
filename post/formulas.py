"""Reference formulas to compare with (model.md s8). All take and return numpy-compatible values.

Shields numbers are per class: tau*_i = u*^2 / ((s-1) g d_i); tau*_cm is that of d_m.
"""

from __future__ import annotations

import numpy as np

from mbs import physics

LOG10_19 = np.log10(19.0)
ASHIDA_MICHIUE_FINE_LIMIT = 0.4     # d_i/d_m at and below which the Ashida-Michiue correction applies
ASHIDA_MICHIUE_FINE_COEFF = 0.85    # tau*_ci/tau*_cm = 0.85 d_m/d_i there
ASHIDA_MICHIUE_BEDLOAD_COEFF = 17.0
MPM_COEFF = 8.0
MPM_CRITICAL = 0.047
WONG_PARKER_COEFF = 3.97            # Wong & Parker (2006), J. Hydraul. Eng. 132(11), eq. 23:
WONG_PARKER_CRITICAL = 0.0495       # MPM's own data refitted without its form drag correction


def egiazaroff_ratio(d_ratio):
    """Egiazaroff (1965): tau*_ci/tau*_cm = [log10 19 / log10(19 d_i/d_m)]^2.

    Defined for d_i/d_m > 1/19 (the formula diverges there); raises ValueError below.
    """
    x = np.asarray(d_ratio, dtype=float)
    if np.any(x <= 1.0 / 19.0):
        raise ValueError("Egiazaroff's formula needs d_i/d_m > 1/19")
    return (LOG10_19 / np.log10(19.0 * x)) ** 2


def ashida_michiue_ratio(d_ratio):
    """Ashida & Michiue (1972): 0.85 d_m/d_i for d_i/d_m <= 0.4, Egiazaroff above."""
    x = np.asarray(d_ratio, dtype=float)
    fine = x <= ASHIDA_MICHIUE_FINE_LIMIT
    # evaluate Egiazaroff only where it applies (it diverges at 1/19 < 0.4)
    coarse = np.where(fine, 1.0, x)
    return np.where(fine, ASHIDA_MICHIUE_FINE_COEFF / np.where(fine, x, 1.0),
                    egiazaroff_ratio(coarse))


def ashida_michiue_bedload(tau_star_i, tau_star_ci, tau_star_ei=None):
    """Ashida & Michiue bedload law per class:
    q*_Bi = 17 tau*_ei^1.5 (1 - tau*_ci/tau*_i) (1 - sqrt(tau*_ci/tau*_i)), 0 for tau*_i <= tau*_ci.
    tau*_ei (effective shear) defaults to tau*_i (plane bed)."""
    t = np.asarray(tau_star_i, dtype=float)
    tc = np.asarray(tau_star_ci, dtype=float)
    te = t if tau_star_ei is None else np.asarray(tau_star_ei, dtype=float)
    ratio = np.divide(tc, t, out=np.full(np.broadcast(t, tc).shape, np.inf), where=t > 0)
    q = ASHIDA_MICHIUE_BEDLOAD_COEFF * np.clip(te, 0, None) ** 1.5 \
        * (1.0 - ratio) * (1.0 - np.sqrt(np.clip(ratio, 0, None)))
    return np.where(ratio < 1.0, q, 0.0)


def meyer_peter_mueller(tau_star):
    """Meyer-Peter & Mueller (uniform sediment): q* = 8 (tau* - 0.047)^1.5, 0 below 0.047."""
    t = np.asarray(tau_star, dtype=float)
    return MPM_COEFF * np.clip(t - MPM_CRITICAL, 0.0, None) ** 1.5


def wong_parker(tau_star):
    """Wong & Parker (uniform sediment): q* = 3.97 (tau* - 0.0495)^1.5, 0 below 0.0495."""
    t = np.asarray(tau_star, dtype=float)
    return WONG_PARKER_COEFF * np.clip(t - WONG_PARKER_CRITICAL, 0.0, None) ** 1.5


def ashida_michiue_class_threshold(d_ratio, tau_star_cm: float = physics.TAU_STAR_CM):
    """tau*_ci of a class from the Ashida-Michiue correction and tau*_cm (mbs.physics)."""
    return tau_star_cm * ashida_michiue_ratio(d_ratio)


def ashida_michiue_class_rate(tau_star_i, d_ratio, tau_star_cm: float = physics.TAU_STAR_CM):
    """q*_Bi of a class by Ashida & Michiue at its own threshold (the hiding correction on
    tau*_cm): the reference the graded sweep's rates are compared with."""
    return ashida_michiue_bedload(tau_star_i, ashida_michiue_class_threshold(d_ratio, tau_star_cm))
