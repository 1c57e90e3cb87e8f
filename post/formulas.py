"""Reference formulas to compare with (model.md s8). All take and return numpy-compatible values.

Shields numbers are per class: tau*_i = u*^2 / ((s-1) g d_i); tau*_cm is that of d_m (Wilcock &
Crowe's, at the end, are of the surface mean size D_sm).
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


# --- Wilcock & Crowe (2003), the surface-based model of sand-gravel mixtures (mbs.physics) ---
# Their Shields numbers are of the surface's mean size D_sm, tau*_sm = u*^2 / ((s-1) g D_sm);
# each class's rate is scaled by its share of the surface F_i, not by its share of the bed.


def wilcock_crowe_reference_shields(f_s):
    """tau*_rm = 0.021 + 0.015 exp(-20 F_s): the Shields number of D_sm at which the surface's
    mean size carries the reference rate W* = 0.002, against the surface sand fraction F_s."""
    f = np.asarray(f_s, dtype=float)
    if np.any((f < 0) | (f > 1)):
        raise ValueError("the surface sand fraction F_s must lie in [0, 1]")
    return physics.WC_TAU_STAR_RM_SANDY + physics.WC_TAU_STAR_RM_SAND_FREE * np.exp(
        -physics.WC_SAND_DECAY * f)


def wilcock_crowe_hiding_exponent(d_ratio):
    """b = 0.67 / (1 + exp(1.5 - D_i/D_sm)) of the hiding function."""
    x = np.asarray(d_ratio, dtype=float)
    return physics.WC_HIDING_SCALE / (1.0 + np.exp(physics.WC_HIDING_OFFSET - x))


def wilcock_crowe_hiding_ratio(d_ratio):
    """tau_ri / tau_rm = (D_i/D_sm)^b: a class's reference shear over that of D_sm."""
    x = np.asarray(d_ratio, dtype=float)
    if np.any(x <= 0):
        raise ValueError("D_i/D_sm must be > 0")
    return x ** wilcock_crowe_hiding_exponent(x)


def wilcock_crowe_transport(phi):
    """W*_i(phi), phi = tau/tau_ri: 0.002 phi^7.5 for phi < 1.35, 14 (1 - 0.894/phi^0.5)^4.5
    from there on (the two meet at 1.35 to 3 digits); 0 at phi = 0."""
    p = np.clip(np.asarray(phi, dtype=float), 0.0, None)
    low = physics.WC_W_STAR_REFERENCE * p ** physics.WC_LOW_EXPONENT
    # evaluate the upper branch only where it applies (it is complex below 0.894^2)
    high_phi = np.where(p >= physics.WC_PHI_BREAK, p, physics.WC_PHI_BREAK)
    high = physics.WC_HIGH_COEFF * (1.0 - physics.WC_HIGH_OFFSET / np.sqrt(high_phi)) \
        ** physics.WC_HIGH_EXPONENT
    return np.where(p < physics.WC_PHI_BREAK, low, high)


def wilcock_crowe_phi(tau_star_sm, d_ratio, f_s):
    """phi_i = tau / tau_ri = tau*_sm / (tau*_rm(F_s) (D_i/D_sm)^b), with tau*_sm the
    Shields number of D_sm."""
    return np.asarray(tau_star_sm, dtype=float) / (
        wilcock_crowe_reference_shields(f_s) * wilcock_crowe_hiding_ratio(d_ratio))


def wilcock_crowe_class_rate(tau_star_sm, d_ratio, f_s):
    """W*_i of a class by Wilcock & Crowe: their transport function at its phi_i."""
    return wilcock_crowe_transport(wilcock_crowe_phi(tau_star_sm, d_ratio, f_s))


def surface_mean_diameter(diameters, shares):
    """D_sm, the surface's geometric mean size exp(sum F_i ln D_i / sum F_i) (the mean on the
    logarithmic scale that Wilcock & Crowe's surface grain sizes use)."""
    d, f = np.asarray(diameters, dtype=float), np.asarray(shares, dtype=float)
    if f.sum() <= 0:
        raise ValueError("the surface shares must not all be 0")
    return float(np.exp(np.sum(f * np.log(d)) / f.sum()))


def w_star_from_q_star(q_star_i, tau_star_i, f0_i, f_i):
    """Wilcock & Crowe's W*_i = (s-1) g q_Bi / (F_i u*^3) from the project's
    q*_Bi = q_Bi / (f0_i sqrt((s-1) g d_i^3)) and tau*_i = u*^2 / ((s-1) g d_i) of the same
    class: W*_i = (f0_i / F_i) q*_Bi / tau*_i^1.5 (d_i cancels). f0_i is the class's share of
    the bed (by disc area in 2-D), F_i its share of the surface; q_Bi is the 2-D rate of discs
    as everywhere in the project (docs/post.md)."""
    q, t = np.asarray(q_star_i, dtype=float), np.asarray(tau_star_i, dtype=float)
    return q * np.asarray(f0_i, dtype=float) / (np.asarray(f_i, dtype=float) * t ** 1.5)


def q_star_from_w_star(w_star_i, tau_star_i, f0_i, f_i):
    """The inverse of w_star_from_q_star: q*_Bi = (F_i / f0_i) W*_i tau*_i^1.5."""
    w, t = np.asarray(w_star_i, dtype=float), np.asarray(tau_star_i, dtype=float)
    return w * np.asarray(f_i, dtype=float) * t ** 1.5 / np.asarray(f0_i, dtype=float)
