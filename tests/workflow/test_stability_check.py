"""The stability check of every class pair refuses, names the pair, or shortens dt."""

import math

import pytest

from mbs.workflow import config, contacts, stability
from mbs.workflow.render import INPUTS_DIR

TABLE1 = INPUTS_DIR / "paper_table1.toml"


def test_paper_mode_at_the_papers_graded_step_is_refused_naming_the_smallest_pair():
    cfg = config.load(TABLE1, ['contacts.mode="paper"', "contacts.dt=2e-6"])
    with pytest.raises(stability.UnstableTimestep) as err:
        stability.check(cfg, str(TABLE1))
    message = str(err.value)
    assert "class 1 (0.35 mm) - class 1 (0.35 mm)" in message
    assert str(TABLE1) in message and "contacts.dt" in message
    dt_ok = stability.largest_stable_dt(cfg)
    assert f"{dt_ok:.3g}" in message
    # the known instability: 1.5e-7 s is above the bound (DEVELOPERS.md)
    assert stability.critical_bound(cfg).dt_max < 1.5e-7
    # ... and the step it proposes passes
    ok = config.load(TABLE1, ['contacts.mode="paper"', f"contacts.dt={dt_ok!r}"])
    assert stability.check(ok).dt == dt_ok


def test_bound_is_the_explicit_dashpot_limit_of_the_smallest_pair():
    """Tangential direction, m_t = m_eff / 3.5 (rotation included), in a 2-D packing of network
    factor lambda: lambda (k_t/m_t dt^2 + 2 eta_t/m_t dt) = 4, dashpot-dominated and within
    0.5 % of the dashpot limit 2 m_t / (lambda eta_t) for the heavily damped smallest pair."""
    cfg = config.load(TABLE1, ['contacts.mode="paper"'])
    ref = contacts.reference_constants(cfg)
    m_t = 0.5 * contacts.physics.inertial_mass(0.35e-3) / 3.5
    lam = stability.NETWORK_FACTOR[2]
    bound = stability.critical_bound(cfg)
    assert bound.mechanism == f"tangential dashpot, network factor {lam:g}"
    dt = bound.dt_max
    assert lam * (ref.k_t / m_t * dt ** 2 + 2 * ref.eta_t / m_t * dt) == pytest.approx(4, rel=1e-12)
    assert dt == pytest.approx(2.0 * m_t / ref.eta_t / lam, rel=5e-3)


def test_a_packed_grain_divides_the_limits_by_lambda_and_sqrt_lambda():
    pair = contacts.pair_table(config.load(TABLE1, ['contacts.mode="paper"']))[0]
    for m, k, eta in ((pair.m_eff, pair.k_n, pair.eta_n), (pair.m_eff_tangential, pair.k_t, pair.eta_t)):
        assert stability.joint_bound(m, k, 0.0, 9) == pytest.approx(
            stability.joint_bound(m, k, 0.0) / 3, rel=1e-12)
        assert stability.joint_bound(m, k * 1e-12, eta, 9) == pytest.approx(
            stability.joint_bound(m, k * 1e-12, eta) / 9, rel=1e-6)


def test_shorten_policy_runs_below_the_bound_and_keeps_the_constants():
    cfg = config.load(TABLE1, ['contacts.mode="paper"', "contacts.dt=2e-6",
                               'contacts.dt_policy="shorten"'])
    stable, report = stability.with_stable_dt(cfg)
    assert report.shortened and report.dt < report.critical.dt_max * 0.8 * 1.0000001
    assert contacts.reference_constants(stable) == contacts.reference_constants(cfg)


def test_hooke_history_is_stable_at_4e6_and_each_mode_costs_what_its_bound_says():
    cfg = config.load(TABLE1)
    assert cfg["contacts"]["mode"] == "hooke_history"
    assert stability.check(cfg).dt == 4.0e-6
    cost = {mode: stability.steps_per_second(config.load(TABLE1, [f'contacts.mode="{mode}"']))
            for mode in config.CONTACT_MODES}
    # absolute dashpots cost ~45x the constant-ratio ones; mass-proportional damping is cheapest
    assert cost["paper"] / cost["scaled"] > 30
    assert cost["hooke_history"] < cost["scaled"] < cost["paper"]


def test_uniform_bed_at_the_papers_uniform_step_is_refused_by_the_tangential_dashpot():
    """With rotating spheres in a packed 2-D bed, the paper's 2e-4 s exceeds the tangential
    dashpot bound, and so does 1e-4 s (at which the packed bed jitters and never settles)."""
    path = INPUTS_DIR / "uniform_5mm.toml"
    for dt in (2e-4, 1e-4):
        with pytest.raises(stability.UnstableTimestep, match="tangential dashpot"):
            stability.check(config.load(path, [f"contacts.dt={dt}"]))
    assert stability.check(config.load(path)).dt == 3.0e-5


@pytest.mark.parametrize("path", sorted(INPUTS_DIR.glob("*.toml")), ids=lambda p: p.stem)
def test_shipped_configs_are_stable(path):
    cfg = config.load(path)
    report = stability.check(cfg)
    assert not report.shortened
    assert math.isfinite(report.critical.dt_max)
