"""A head-on collision of two grains gives the same restitution coefficient in LIGGGHTS and in
LAMMPS, and both give the analytic restitution of a linear spring-dashpot,
e = exp(-pi zeta / sqrt(1 - zeta^2)), zeta = eta_n / (2 sqrt(m_eff k_n)).

Contact mapping (docs/liggghts.md): LAMMPS `pair_style granular` hooke k_n eta_n + linear_history
+ `damping velocity` (absolute dashpot) <-> LIGGGHTS `pair_style gran model hooke/stiffness
tangential history absolute_damping on` with `fix property/global kn kt gamman_abs gammat_abs
coefficientFriction` (peratomtypepair). No fluid: the fix is not in these decks.
"""

import math

import pytest

from mbs import physics

from liggghts_decks import grain, header, read_dump

K_N = 254.3                   # N/m: model.md s4's k_n for a 5 mm grain, dt = 2e-4 s
NU = physics.POISSON_RATIO
K_S = K_N / (2.0 * (1.0 + NU))
MU = physics.FRICTION_COEFF
DT = 2.0e-6                   # ~1000 steps per contact: integration error far below the tolerance
V0 = 0.1                      # m/s, each grain towards the other
STEPS = 6000


def contact_constants(d1: float, d2: float, zeta: float):
    m1, m2 = physics.inertial_mass(d1), physics.inertial_mass(d2)
    m_eff = m1 * m2 / (m1 + m2)
    eta_n = 2.0 * zeta * math.sqrt(m_eff * K_N)
    eta_s = eta_n / math.sqrt(2.0 * (1.0 + NU))
    return m1, m2, m_eff, eta_n, eta_s


def analytic_restitution(zeta: float) -> float:
    return math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta * zeta))


def positions(d1: float, d2: float):
    gap = 2.0e-4                              # closes in 1 ms at 0.2 m/s
    x1 = 0.05
    return x1, x1 + 0.5 * (d1 + d2) + gap, 0.05


def common_tail() -> str:
    return f"""group g1 id 1
group g2 id 2
velocity g1 set {V0!r} 0.0 0.0
velocity g2 set {-V0!r} 0.0 0.0
fix move all nve/sphere
fix plane all enforce2d
timestep {DT!r}
"""


def liggghts_deck(d1, d2, zeta):
    m1, m2, _, eta_n, eta_s = contact_constants(d1, d2, zeta)
    x1, x2, y = positions(d1, d2)
    deck = header(box=(0.0, 0.1, 0.0, 0.1))
    deck += f"""neighbor 5.0e-4 bin
neigh_modify delay 0
fix kn all property/global kn peratomtypepair 1 {K_N!r}
fix kt all property/global kt peratomtypepair 1 {K_S!r}
fix gn all property/global gamman_abs peratomtypepair 1 {eta_n!r}
fix gt all property/global gammat_abs peratomtypepair 1 {eta_s!r}
fix cf all property/global coefficientFriction peratomtypepair 1 {MU!r}
pair_style gran model hooke/stiffness tangential history absolute_damping on
pair_coeff * *
"""
    deck += grain(1, x1, y, d1, mass=m1) + grain(2, x2, y, d2, mass=m2)
    deck += common_tail() + f"""dump d all custom {STEPS} dump.txt id mass x y vx vy
dump_modify d sort id format "%d %.17g %.17g %.17g %.17g %.17g"
run {STEPS}
"""
    return deck


def lammps_deck(d1, d2, zeta):
    m1, m2, _, eta_n, eta_s = contact_constants(d1, d2, zeta)
    x1, x2, y = positions(d1, d2)
    rho = physics.inertial_density()
    return f"""units si
dimension 2
atom_style sphere
atom_modify map array
boundary p p p
region box block 0.0 0.1 0.0 0.1 -0.001 0.001
create_box 1 box
comm_modify vel yes
neighbor 5.0e-4 bin
neigh_modify delay 0
create_atoms 1 single {x1!r} {y!r} 0.0 units box
create_atoms 1 single {x2!r} {y!r} 0.0 units box
set atom 1 diameter {d1!r} density {rho!r}
set atom 2 diameter {d2!r} density {rho!r}
set atom 1 mass {m1!r}
set atom 2 mass {m2!r}
pair_style granular
pair_coeff * * hooke {K_N!r} {eta_n!r} tangential linear_history {K_S!r} {eta_s / eta_n!r} {MU!r} damping velocity
{common_tail()}dump d all custom {STEPS} dump.txt id mass x y vx vy
dump_modify d sort id format float %.17g
run {STEPS}
"""


def restitution(frames) -> tuple[float, dict]:
    """e = -(relative normal velocity after) / (before), from the first and last dump frames."""
    start, end = frames[0], frames[STEPS]
    v_before = start["vx"][1] - start["vx"][0]         # grain 2 relative to grain 1 (< 0)
    v_after = end["vx"][1] - end["vx"][0]
    return -v_after / v_before, {"start": start, "end": end}


CASES = [(5.0e-3, 5.0e-3, 0.1), (5.0e-3, 5.0e-3, 0.3), (5.0e-3, 3.0e-3, 0.3)]


@pytest.mark.parametrize("d1, d2, zeta", CASES)
def test_head_on_restitution_is_the_same_in_both_engines(liggghts, lammps, tmp_path, d1, d2, zeta):
    liggghts(liggghts_deck(d1, d2, zeta), name="lig")
    lammps(lammps_deck(d1, d2, zeta), name="lmp")
    e_lig, lig = restitution(read_dump(tmp_path / "lig" / "dump.txt"))
    e_lmp, lmp = restitution(read_dump(tmp_path / "lmp" / "dump.txt"))
    e_th = analytic_restitution(zeta)
    m1, m2 = physics.inertial_mass(d1), physics.inertial_mass(d2)
    for run in (lig, lmp):
        # the grains carry the sphere's inertial mass in both engines and have separated
        assert run["start"]["mass"][0] == pytest.approx(m1, rel=1e-12)
        assert run["start"]["mass"][1] == pytest.approx(m2, rel=1e-12)
        assert run["end"]["x"][1] - run["end"]["x"][0] > 0.5 * (d1 + d2)
        # momentum is conserved by the contact
        p0 = m1 * run["start"]["vx"][0] + m2 * run["start"]["vx"][1]
        p1 = m1 * run["end"]["vx"][0] + m2 * run["end"]["vx"][1]
        assert p1 == pytest.approx(p0, abs=1e-12 * m1 * V0)
        assert run["end"]["vy"][0] == 0.0 and run["end"]["vy"][1] == 0.0
    print(f"d1 = {d1 * 1e3:g} mm, d2 = {d2 * 1e3:g} mm, zeta = {zeta}: e LIGGGHTS = {e_lig:.10f}, "
          f"LAMMPS = {e_lmp:.10f}, analytic = {e_th:.10f} "
          f"(LIGGGHTS - LAMMPS = {e_lig - e_lmp:+.2e}, LAMMPS - analytic = {e_lmp - e_th:+.2e})")
    assert e_lig == pytest.approx(e_lmp, rel=1e-6)
    assert e_lmp == pytest.approx(e_th, rel=5e-3)
    assert e_lig == pytest.approx(e_th, rel=5e-3)
