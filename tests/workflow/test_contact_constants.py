"""Contact constants from the time step (model.md s4) and the three contact modes."""

import math

import pytest

from mbs import physics
from mbs.workflow import config, contacts
from mbs.workflow.render import INPUTS_DIR


def test_known_answer_of_model_md():
    """d = 5 mm, dt = 2e-4 s, alpha_cn = 1: m 2.062e-4 kg, k_n 254.3, k_t 97.8, eta 0.458, 0.284."""
    c = contacts.constants_from_timestep(5.0e-3, 2.0e-4, alpha_cn=1.0)
    assert c.mass == pytest.approx(2.062e-4, rel=1e-3)
    assert c.k_n == pytest.approx(254.3, rel=1e-3)
    assert c.k_t == pytest.approx(97.8, rel=1e-3)
    assert c.eta_n == pytest.approx(0.458, rel=1e-3)
    assert c.eta_t == pytest.approx(0.284, rel=1e-3)


def test_contact_period_is_twenty_steps():
    """Two equal grains (m_eff = m/2) on k_n oscillate with T = 2 pi sqrt(m_eff/k_n) = 20 dt."""
    dt = 3.0e-6
    c = contacts.constants_from_timestep(1.0e-3, dt)
    assert 2 * math.pi * math.sqrt(0.5 * c.mass / c.k_n) == pytest.approx(20 * dt, rel=1e-12)


def test_paper_constants_of_the_largest_table1_grain():
    """The 4.47 mm grain at 2e-4 s, alpha 1.3: k_n = 182 N/m, eta_n = 0.425 N s/m (DEVELOPERS)."""
    cfg = config.load(INPUTS_DIR / "paper_table1.toml")
    ref = contacts.reference_constants(cfg)
    assert ref.k_n == pytest.approx(182, rel=0.01)
    assert ref.eta_n == pytest.approx(0.425, rel=0.01)


def _pairs(mode):
    cfg = config.load(INPUTS_DIR / "paper_table1.toml", [f'contacts.mode="{mode}"'])
    return contacts.pair_table(cfg)


def test_modes_agree_at_the_largest_pair_and_differ_where_they_should():
    largest = {mode: [p for p in _pairs(mode) if p.type_i == p.type_j == 5][0]
               for mode in config.CONTACT_MODES}
    for mode in config.CONTACT_MODES:
        assert largest[mode].eta_n == pytest.approx(largest["paper"].eta_n, rel=1e-12)
        assert largest[mode].k_n == pytest.approx(largest["paper"].k_n, rel=1e-12)
    paper, scaled, hooke = _pairs("paper"), _pairs("scaled"), _pairs("hooke_history")
    # paper: one absolute dashpot; scaled: one damping ratio; hooke_history: eta / m_eff constant
    assert len({round(p.eta_n, 12) for p in paper}) == 1
    ratio = scaled[0].damping_ratio
    assert all(p.damping_ratio == pytest.approx(ratio, rel=1e-12) for p in scaled)
    assert ratio == pytest.approx(physics.DAMPING_ALPHA_CN * math.sqrt(2.0), rel=1e-12)
    gamma = hooke[0].eta_n / hooke[0].m_eff
    assert all(p.eta_n / p.m_eff == pytest.approx(gamma, rel=1e-12) for p in hooke)
    # the absolute dashpot over-damps the smallest pair by (d_max/d_min)^1.5 = 46 times
    small = [p for p in paper if p.type_i == p.type_j == 1][0]
    assert small.damping_ratio / ratio == pytest.approx((4.47 / 0.35) ** 1.5, rel=1e-9)


def test_pairs_include_the_frozen_bottom_with_the_grain_mass():
    cfg = config.load(INPUTS_DIR / "quick.toml")
    pairs = contacts.pair_table(cfg)
    n = len(cfg["bed"]["classes"])
    assert len(pairs) == n * (n + 1) // 2 + n
    bottom = [p for p in pairs if p.type_j == n + 1]
    for p in bottom:
        d = cfg["bed"]["classes"][p.type_i - 1]["d"]
        assert p.m_eff == pytest.approx(physics.inertial_mass(d), rel=1e-12)
