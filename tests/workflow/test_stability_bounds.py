"""Each stability bound against a real blow-up: one grain resting on a frozen grain under its
submerged weight, in the real LAMMPS (gran/hooke/history, fix nve/sphere), nudged normally or
tangentially; at 0.9 of the pair's bound the nudge dies out or stays, at 1.1 it grows by orders
of magnitude. And the bound's formula: the joint spring-dashpot root and its two limits."""

import math

import pytest

from mbs import physics
from mbs.workflow import config, contacts, stability
from mbs.workflow.render import INPUTS_DIR

QUICK = INPUTS_DIR / "quick.toml"
NUDGE = 1e-4          # m/s
STEPS = 400


def resting_pair():
    """The quick bed's largest grain on the frozen bottom: its pair law and the deck's numbers."""
    cfg = config.load(QUICK)
    pair = next(p for p in contacts.pair_table(cfg) if p.label.startswith("class 3")
                and p.label.endswith("frozen bottom"))
    return cfg, pair


def deck(cfg, dt: float, direction: str, gamma_n: float, gamma_t: float, mu: float) -> str:
    """Two 3 mm spheres, the lower frozen; the upper at its equilibrium overlap, nudged; the
    relative velocity at the contact (normal: vz; tangential: vx - r omega_y) printed each step."""
    d = cfg["bed"]["classes"][-1]["d"]
    hh = contacts.hooke_history_coefficients(cfg)
    density = physics.inertial_density()
    g = 5.0
    overlap = density * math.pi / 6 * d ** 3 * g / hh["k_n"]
    nudge = f"0 0 {NUDGE}" if direction == "normal" else f"{NUDGE} 0 0"
    return f"""units si
dimension 3
boundary p p f
atom_style sphere
atom_modify map array
region box block -0.01 0.01 -0.01 0.01 -0.01 1.0
create_box 2 box
create_atoms 2 single 0 0 0
create_atoms 1 single 0 0 {d - overlap!r}
set group all diameter {d}
set group all density {density}
group mobile type 1
group bottom type 2
comm_modify vel yes
neighbor {d / 2} bin
pair_style gran/hooke/history {hh['k_n']!r} {hh['k_t']!r} {gamma_n!r} {gamma_t!r} {mu} 1
pair_coeff * *
timestep {dt!r}
fix integrate mobile nve/sphere
fix hold bottom freeze
fix weight mobile gravity {g} vector 0 0 -1
velocity mobile set {nudge}
compute spin mobile property/atom omegay
variable slip atom {'vz' if direction == 'normal' else f'vx-c_spin*{d / 2!r}'}
compute slip mobile reduce sum v_slip
thermo_style custom step c_slip
thermo_modify format float %.8e
thermo 1
run {STEPS}
"""


def growth(lammps, cfg, dt, direction, gamma_n, gamma_t, mu=0.577) -> float:
    """Largest |relative velocity| over the last 10 % of the run / the nudge (inf: blown apart)."""
    proc = lammps(deck(cfg, dt, direction, gamma_n, gamma_t, mu), check=False,
                  name=f"{direction}-{dt:.4g}")
    if proc.returncode != 0:
        return math.inf
    values = []
    for line in proc.stdout.splitlines():
        words = line.split()
        if len(words) == 2 and words[0].isdigit():
            values.append(abs(float(words[1])))
    assert len(values) == STEPS + 1
    return max(values[-STEPS // 10:]) / NUDGE


def test_joint_bound_is_the_root_of_the_leapfrog_condition_with_its_two_limits():
    _, pair = resting_pair()
    for lam in (1.0, 3.0, 3.5):
        normal, tangential = stability.pair_bounds(pair, lam)
        for b, m, k, eta in ((normal, pair.m_eff, pair.k_n, pair.eta_n),
                             (tangential, pair.m_eff_tangential, pair.k_t, pair.eta_t)):
            assert lam * (k / m * b.dt_max ** 2 + 2 * eta / m * b.dt_max) == pytest.approx(4, rel=1e-12)
    m, k, eta = pair.m_eff, pair.k_n, pair.eta_n
    assert stability.joint_bound(m, k, 0.0, 4.0) == pytest.approx(math.sqrt(m / k), rel=1e-12)
    assert stability.joint_bound(m, k * 1e-12, eta, 4.0) == pytest.approx(m / (2 * eta), rel=1e-6)


def test_packed_bed_bound_uses_the_measured_network_factor():
    cfg = config.load(QUICK)
    bound = stability.critical_bound(cfg)
    lam = stability.NETWORK_FACTOR[2]
    assert bound.mechanism == f"tangential dashpot, network factor {lam:g}"
    assert bound.dt_max == min(b.dt_max for p in contacts.pair_table(cfg)
                               for b in stability.pair_bounds(p, lam))


def test_normal_spring_alone_oscillates_below_2_over_omega_and_blows_up_above(lammps):
    cfg, pair = resting_pair()
    bound = stability.joint_bound(pair.m_eff, pair.k_n, 0.0)
    assert bound == pytest.approx(2 * math.sqrt(pair.m_eff / pair.k_n), rel=1e-12)
    assert growth(lammps, cfg, 0.9 * bound, "normal", 0.0, 0.0) < 2       # undamped: stays
    assert growth(lammps, cfg, 1.1 * bound, "normal", 0.0, 0.0) > 100


def test_damped_normal_contact_is_stable_below_its_joint_bound_and_blows_up_above(lammps):
    cfg, pair = resting_pair()
    gamma_n = pair.eta_n / pair.m_eff
    normal = stability.pair_bounds(pair)[0]
    assert normal.mechanism == "normal dashpot"
    assert growth(lammps, cfg, 0.9 * normal.dt_max, "normal", gamma_n, 0.0) < 1e-3
    assert growth(lammps, cfg, 1.1 * normal.dt_max, "normal", gamma_n, 0.0) > 100


def test_tangential_dashpot_with_both_spins_is_stable_below_its_bound_and_blows_up_above(lammps):
    """The tangential mass is m_eff / 3.5 (the sphere spins): without that factor the bound
    would be 3.5x too long. Friction is high so that sliding never caps the growth."""
    cfg, pair = resting_pair()
    hh = contacts.hooke_history_coefficients(cfg)
    tangential = stability.pair_bounds(pair)[1]
    assert tangential.mechanism == "tangential dashpot"
    args = (hh["gamma_n"], hh["gamma_t"], 100.0)
    assert growth(lammps, cfg, 0.9 * tangential.dt_max, "tangential", *args) < 0.1
    assert growth(lammps, cfg, 1.1 * tangential.dt_max, "tangential", *args) > 100


def test_tangential_damping_option_scales_eta_t_and_lifts_the_tangential_cap():
    base = config.load(QUICK)
    half = config.load(QUICK, ["contacts.tangential_damping=0.5"])
    none = config.load(QUICK, ["contacts.tangential_damping=0"])
    for p, q in zip(contacts.pair_table(base), contacts.pair_table(half)):
        assert q.eta_t == pytest.approx(0.5 * p.eta_t, rel=1e-12) and q.eta_n == p.eta_n
    assert contacts.hooke_history_coefficients(half)["gamma_t"] == pytest.approx(
        0.5 * contacts.hooke_history_coefficients(base)["gamma_t"], rel=1e-12)
    assert stability.critical_bound(base).mechanism.startswith("tangential dashpot")
    assert stability.critical_bound(none).mechanism.startswith("normal dashpot")
    # the tangential dashpot alone caps the quick bed: halving it nearly doubles dt
    assert stability.largest_stable_dt(half) / stability.largest_stable_dt(base) > 1.7
