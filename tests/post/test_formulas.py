"""Reference formulas against values computed by hand (model.md s8)."""

import numpy as np
import pytest

from mbs import physics
from mbs.post import formulas


def test_egiazaroff_is_one_at_the_mean_diameter():
    assert formulas.egiazaroff_ratio(1.0) == pytest.approx(1.0, abs=1e-15)


def test_egiazaroff_hand_values():
    # d/d_m = 0.5: (log10 19 / log10 9.5)^2 = (1.278754 / 0.977724)^2 = 1.307888^2 = 1.710573
    assert formulas.egiazaroff_ratio(0.5) == pytest.approx(1.710573, rel=1e-6)
    # d/d_m = 2: (1.278754 / log10 38 = 1.579784)^2 = 0.809448^2 = 0.655207
    assert formulas.egiazaroff_ratio(2.0) == pytest.approx(0.655207, rel=1e-5)


def test_egiazaroff_refuses_its_singularity():
    with pytest.raises(ValueError):
        formulas.egiazaroff_ratio(1.0 / 19.0)


def test_ashida_michiue_fine_branch_and_egiazaroff_above():
    # fine: 0.85 d_m/d_i; 0.2 -> 4.25, 0.4 (included) -> 2.125
    np.testing.assert_allclose(formulas.ashida_michiue_ratio([0.2, 0.4]), [4.25, 2.125])
    # above 0.4 it is Egiazaroff
    assert formulas.ashida_michiue_ratio(0.5) == pytest.approx(1.710573, rel=1e-6)
    # class 1 of Table 1 (d/d_m = 0.141): 0.85 / 0.141 = 6.028369
    assert formulas.ashida_michiue_ratio(0.141) == pytest.approx(6.028369, rel=1e-6)


def test_ashida_michiue_bedload_hand_value():
    # 17 * 0.1^1.5 * (1 - 0.5) * (1 - sqrt 0.5) = 17 * 0.0316228 * 0.5 * 0.2928932 = 0.0787278
    assert formulas.ashida_michiue_bedload(0.1, 0.05) == pytest.approx(0.0787278, rel=1e-6)
    assert formulas.ashida_michiue_bedload(0.04, 0.05) == 0.0
    # effective shear enters only as tau*_e^1.5: doubling it scales q* by 2^1.5
    assert formulas.ashida_michiue_bedload(0.1, 0.05, 0.2) == pytest.approx(0.0787278 * 2 ** 1.5,
                                                                           rel=1e-6)


def test_meyer_peter_mueller_hand_values():
    # 8 (0.1 - 0.047)^1.5 = 8 * 0.053^1.5 = 8 * 0.01220152 = 0.0976121
    assert formulas.meyer_peter_mueller(0.1) == pytest.approx(0.0976121, rel=1e-6)
    assert formulas.meyer_peter_mueller(0.047) == 0.0
    assert formulas.meyer_peter_mueller(0.03) == 0.0


def test_wong_parker_hand_values():
    # 3.97 (0.1 - 0.0495)^1.5 = 3.97 * 0.0505^1.5 = 3.97 * 0.01134846 = 0.0450534
    assert formulas.wong_parker(0.1) == pytest.approx(0.0450534, rel=1e-6)
    assert formulas.wong_parker(0.0495) == 0.0
    # far above threshold it is half of MPM: (8 / 3.97) at equal excess
    assert formulas.meyer_peter_mueller(10.0) / formulas.wong_parker(10.0) == pytest.approx(2.0, rel=0.01)


def test_class_threshold_uses_the_physics_tau_star_cm():
    assert physics.TAU_STAR_CM == 0.05
    assert formulas.ashida_michiue_class_threshold(0.2) == pytest.approx(0.05 * 4.25)


def test_the_class_rate_is_the_law_at_the_class_threshold():
    # d_i/d_m = 0.2: tau*_ci = 0.05 x 4.25 = 0.2125; at tau*_i = 0.425 = 2 tau*_ci the law gives
    # 17 x 0.425^1.5 x (1 - 0.5)(1 - sqrt 0.5) = 0.69 x ... computed by the law itself
    assert formulas.ashida_michiue_class_rate(0.425, 0.2) == pytest.approx(
        17 * 0.425 ** 1.5 * 0.5 * (1 - 0.5 ** 0.5), rel=1e-12)
    assert formulas.ashida_michiue_class_rate(0.2, 0.2) == 0.0        # below its threshold
