"""Wilcock & Crowe (2003)'s surface-based model (mbs/post/formulas.py) against values worked by
hand, and the conversion between their W*_i and the project's q*_Bi."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mbs import physics
from mbs.post import formulas


def test_the_reference_shields_number_falls_with_the_surface_sand_fraction():
    # tau*_rm = 0.021 + 0.015 exp(-20 F_s):
    #   F_s = 0:   0.021 + 0.015 * 1                      = 0.036
    #   F_s = 0.1: 0.021 + 0.015 * exp(-2) = 0.021 + 0.015 * 0.135335 = 0.0230300
    #   F_s = 0.3: 0.021 + 0.015 * exp(-6) = 0.021 + 0.015 * 0.00247875 = 0.0210372
    got = formulas.wilcock_crowe_reference_shields([0.0, 0.1, 0.3])
    assert got == pytest.approx([0.036, 0.0230300, 0.0210372], abs=5e-8)
    with pytest.raises(ValueError, match="F_s"):
        formulas.wilcock_crowe_reference_shields(1.2)


def test_the_hiding_exponent_and_ratio():
    # b = 0.67 / (1 + exp(1.5 - D_i/D_sm)):
    #   D_i/D_sm = 0.5: 0.67 / (1 + e^1)    = 0.67 / 3.718282 = 0.180191
    #   D_i/D_sm = 1:   0.67 / (1 + e^0.5)  = 0.67 / 2.648721 = 0.252952
    #   D_i/D_sm = 3:   0.67 / (1 + e^-1.5) = 0.67 / 1.223130 = 0.547775
    b = formulas.wilcock_crowe_hiding_exponent([0.5, 1.0, 3.0])
    assert b == pytest.approx([0.180191, 0.252952, 0.547775], abs=1e-6)
    # tau_ri/tau_rm = (D_i/D_sm)^b: 0.5^0.180191 = exp(-0.693147 * 0.180191) = 0.882586;
    # 1 at D_sm itself; 3^0.547775 = exp(1.098612 * 0.547775) = 1.825387
    ratio = formulas.wilcock_crowe_hiding_ratio([0.5, 1.0, 3.0])
    assert ratio == pytest.approx([0.882586, 1.0, 1.825387], abs=1e-6)


def test_the_transport_function_on_both_branches():
    # phi < 1.35: W* = 0.002 phi^7.5
    #   phi = 0.5: 0.002 / 2^7.5 = 0.002 / 181.019 = 1.10485e-5
    #   phi = 1:   0.002 (the reference rate, by construction)
    # phi >= 1.35: W* = 14 (1 - 0.894 / phi^0.5)^4.5
    #   phi = 2: 14 (1 - 0.894 / 1.414214)^4.5 = 14 * 0.367847^4.5 = 14 * 0.0111045 = 0.155463
    got = formulas.wilcock_crowe_transport([0.5, 1.0, 2.0])
    assert got == pytest.approx([1.10485e-5, 0.002, 0.155463], rel=1e-5)
    # the branches meet at 1.35: 0.002 * 1.35^7.5 = 0.0189904, 14 * 0.230567^4.5 = 0.0189984
    below, at = formulas.wilcock_crowe_transport([1.35 - 1e-9, 1.35])
    assert below == pytest.approx(0.0189904, rel=1e-5) and at == pytest.approx(0.0189984, rel=1e-5)
    assert formulas.wilcock_crowe_transport(0.0) == 0.0


def test_a_class_rate_puts_phi_1_at_its_reference_shear():
    # the surface's mean size on a surface without sand: tau*_sm = 0.036 is its reference shear
    assert formulas.wilcock_crowe_phi(0.036, 1.0, 0.0) == pytest.approx(1.0)
    assert formulas.wilcock_crowe_class_rate(0.036, 1.0, 0.0) == pytest.approx(0.002)
    # a class twice D_sm on a sandy surface (F_s 0.3): tau_ri = 0.0210372 * 2^b, b(2) =
    # 0.67 / (1 + e^-0.5) = 0.67 / 1.606531 = 0.417048, 2^b = 1.335192, tau*_ri(sm) = 0.0280887
    assert formulas.wilcock_crowe_phi(0.0280887, 2.0, 0.3) == pytest.approx(1.0, rel=1e-5)


def test_the_surface_mean_is_the_geometric_mean_of_the_surface():
    # half of the surface 1 mm, half 4 mm: exp((ln 1 + ln 4) / 2) mm = 2 mm
    assert formulas.surface_mean_diameter([1e-3, 4e-3], [0.5, 0.5]) == pytest.approx(2e-3)
    # shares that do not sum to 1 are normalised; a class absent from the surface adds nothing
    assert formulas.surface_mean_diameter([1e-3, 2e-3, 4e-3], [1.0, 0.0, 1.0]) == \
        pytest.approx(2e-3)
    with pytest.raises(ValueError):
        formulas.surface_mean_diameter([1e-3], [0.0])


def test_w_star_and_q_star_convert_into_each_other_by_the_definitions():
    s, g = physics.SPECIFIC_GRAVITY, physics.GRAVITY
    d, f_surface, f_bed, tau = 2.44e-3, 0.3, 0.5, 0.08
    # W*_i = 0.01 by its definition, (s-1) g q_Bi / (F_i u*^3), gives the class's q_Bi ...
    ustar = math.sqrt(tau * (s - 1) * g * d)
    q = 0.01 * f_surface * ustar ** 3 / ((s - 1) * g)
    # ... and the project's q*_Bi = q_Bi / (f0_i sqrt((s-1) g d_i^3)) of that rate
    q_star = q / (f_bed * math.sqrt((s - 1) * g * d ** 3))
    # by hand: q*_Bi = W* F_i tau*^1.5 / f0_i = 0.01 * 0.3 * 0.08^1.5 / 0.5 = 0.006 * 0.0226274
    assert q_star == pytest.approx(1.357645e-4, rel=1e-6)
    assert formulas.w_star_from_q_star(q_star, tau, f_bed, f_surface) == pytest.approx(0.01)
    assert formulas.q_star_from_w_star(0.01, tau, f_bed, f_surface) == pytest.approx(q_star)
    # the diameter cancels: the same q*_Bi and tau*_i give the same W*_i for any d_i
    assert formulas.w_star_from_q_star(np.array([q_star, q_star]), tau, f_bed, f_surface) == \
        pytest.approx([0.01, 0.01])
    # with the surface as the bed (F_i = f0_i) it is the project's W*_i = q*_Bi / tau*_i^1.5
    assert formulas.w_star_from_q_star(q_star, tau, 0.4, 0.4) == pytest.approx(q_star / tau ** 1.5)
