"""fix mbs_flow compiled into LIGGGHTS 3.8 gives the model's analytic answers, and the same
per-grain forcing as the LAMMPS plugin: settling velocity in still water, drag on a grain held
above a fixed bed, Nezu's turbulence statistics."""

import math

import numpy as np
import pytest

from mbs import physics

from liggghts_decks import (dump_fix_outputs, grain, header, no_contacts, read_dump, read_thermo,
                            thermo_fix_vector)

SETTLING_DIAMETERS = [0.35e-3, 1.68e-3, 4.47e-3, 5.0e-3]   # Table-1 fine, middle, coarse; 5 mm


def test_terminal_velocity_matches_analytic(liggghts, tmp_path):
    deck = header(box=(0.0, 0.1, 0.0, 1.0))
    for k, d in enumerate(SETTLING_DIAMETERS):
        deck += grain(k + 1, 0.01 + 0.02 * k, 0.9, d)
    # 1.5 s of fall: several relaxation times w_s / g' even for the largest grain
    deck += no_contacts() + f"""fix flow all mbs_flow ustar 0 fluid loglaw turbulence no
fix move all nve/sphere
fix plane all enforce2d
timestep 1.0e-4
{dump_fix_outputs(15000)}run 15000
"""
    proc = liggghts(deck)
    assert "rmass != rho" not in proc.stdout, "the deck's masses must be the sphere's inertial mass"
    frames = read_dump(tmp_path / "run" / "dump.txt")
    start, final = frames[0], frames[15000]
    errors = []
    for k, d in enumerate(SETTLING_DIAMETERS):
        expected = physics.settling_velocity(d)
        assert start["mass"][k] == pytest.approx(physics.inertial_mass(d), rel=1e-12)
        assert final["vx"][k] == 0.0
        errors.append(-final["vy"][k] / expected - 1.0)
        assert -final["vy"][k] == pytest.approx(expected, rel=0.01), f"d = {d}"
        # at terminal velocity drag balances the submerged weight
        assert final["f_flow[4]"][k] == pytest.approx(physics.submerged_weight(d), rel=0.01)
    print("relative settling-velocity errors:", ", ".join(f"{e:+.2e}" for e in errors))


USTAR = 0.05
D_BED = 5.0e-3
N_BED = 10
Y_BED = 0.1


def bed_and_probes(probes, turbulence="no", shelter="exposed", lammps=False):
    """N_BED touching grains in a row at y = Y_BED, plus probes (x, y, d); nothing moves.
    With lammps=True the same deck in LAMMPS syntax (tests/fix/decks.py conventions)."""
    if lammps:
        deck = f"""units si
dimension 2
atom_style sphere
atom_modify map array
boundary p p p
region box block 0.0 {N_BED * D_BED!r} 0.0 0.3 -0.001 0.001
create_box 1 box
plugin load {{plugin}}
comm_modify vel yes
"""
        def add(k, x, y, d):
            return (f"create_atoms 1 single {x!r} {y!r} 0.0 units box\n"
                    f"set atom {k} diameter {d!r} density {physics.inertial_density()!r}\n")
    else:
        deck = header(box=(0.0, N_BED * D_BED, 0.0, 0.3))
        add = grain
    k = 0
    for j in range(N_BED):
        k += 1
        deck += add(k, (j + 0.5) * D_BED, Y_BED, D_BED)
    for x, y, d in probes:
        k += 1
        deck += add(k, x, y, d)
    deck += ("pair_style zero 0.01\npair_coeff * *\n" if lammps else no_contacts())
    deck += f"""fix flow all mbs_flow ustar {USTAR} fluid loglaw turbulence {turbulence} shelter {shelter} seed 4 surface highest drag centre
timestep 1.0e-5
{thermo_fix_vector(1)}"""
    if lammps:
        deck += ("dump d all custom 1 dump.txt " + " ".join(
            "id type radius mass x y z vx vy vz fx fy fz f_flow[1] f_flow[2] f_flow[3] f_flow[4]".split())
                 + "\ndump_modify d sort id format float %.17g\n")
    else:
        deck += dump_fix_outputs(1)
    return deck + "run 0\n"


def drag(u_rel: float, d: float) -> float:
    return 0.5 * physics.RHO_WATER * physics.DRAG_COEFF * abs(u_rel) * u_rel * physics.A2 * d * d


@pytest.mark.parametrize("np_ranks", [1, 2])
def test_drag_on_held_grain_follows_log_law(liggghts, tmp_path, np_ranks):
    d, height = 2.0e-3, 3.0e-3
    liggghts(bed_and_probes([(0.0125, Y_BED + height, d)]), np=np_ranks)
    vector = read_thermo(tmp_path / "run" / "log.liggghts")[0]
    frame = read_dump(tmp_path / "run" / "dump.txt")[0]

    # surface band = one largest diameter below the top: every grain here; y_b is their number
    # mean height, k_s their size-fraction-weighted diameter (2-D: sum d^3 / sum d^2)
    y_b = (N_BED * Y_BED + Y_BED + height) / (N_BED + 1)
    k_s = (N_BED * D_BED ** 3 + d ** 3) / (N_BED * D_BED ** 2 + d ** 2)
    assert vector["f_flow[1]"] == pytest.approx(y_b, rel=1e-12)
    assert vector["f_flow[2]"] == pytest.approx(k_s, rel=1e-12)
    assert vector["f_flow[3]"] == pytest.approx(Y_BED + height, rel=1e-12)
    assert vector["f_flow[4]"] == pytest.approx(USTAR)
    assert vector["f_flow[5]"] == N_BED + 1

    z = Y_BED + height - y_b
    u_mean = physics.log_law_velocity(z, USTAR, k_s)
    assert u_mean == pytest.approx(USTAR * (math.log(z / k_s) / 0.4 + 8.5))
    probe = N_BED
    assert frame["f_flow[1]"][probe] == pytest.approx(u_mean, rel=1e-12)
    assert frame["f_flow[2]"][probe] == 0.0
    assert frame["f_flow[3]"][probe] == pytest.approx(drag(u_mean, d), rel=1e-12)
    assert frame["fx"][probe] == pytest.approx(drag(u_mean, d), rel=1e-12)
    assert frame["fy"][probe] == pytest.approx(-physics.submerged_weight(d), rel=1e-12)
    assert all(frame["f_flow[1]"][:N_BED] == 0.0)
    print(f"held grain: z = {z:.6e} m, k_s = {k_s:.6e} m, U = {u_mean:.6f} m/s, "
          f"drag = {frame['fx'][probe]:.6e} N (analytic {drag(u_mean, d):.6e} N)")


def test_same_forcing_as_the_lammps_plugin(liggghts, lammps, tmp_path):
    """With turbulence on, the counter-based draws make the forcing a function of (seed, id,
    step) only: both engines give every grain the same fluid velocity and drag."""
    probes = [(0.002 + 0.004 * k, Y_BED + 1e-3 * (k + 1), 1.0e-3 + 2e-4 * k) for k in range(12)]
    liggghts(bed_and_probes(probes, turbulence="yes"), name="lig")
    lammps(bed_and_probes(probes, turbulence="yes", lammps=True), name="lmp")
    lig = read_dump(tmp_path / "lig" / "dump.txt")[0]
    lmp = read_dump(tmp_path / "lmp" / "dump.txt")[0]
    for col in ("f_flow[1]", "f_flow[2]", "f_flow[3]", "f_flow[4]", "fx", "fy"):
        np.testing.assert_allclose(lig[col], lmp[col], rtol=1e-12, atol=1e-300, err_msg=col)
    assert np.any(lig["f_flow[2]"] != 0.0)     # turbulence really was on


USTAR_T = 0.04
INTERVAL = 7
N_GRAINS = 2000
N_DRAWS = 4


def test_fluctuations_have_nezu_rms_profile_and_zero_mean(liggghts, tmp_path):
    rng = np.random.default_rng(11)
    deck = header(box=(0.0, 1.0, 0.0, 0.4))
    heights = rng.uniform(0.02, 0.32, N_GRAINS)
    for k, h in enumerate(heights):
        deck += grain(k + 1, (k + 0.5) / N_GRAINS, float(h), 1.0e-3)
    steps = INTERVAL * (N_DRAWS - 1)
    deck += no_contacts() + f"""fix flow all mbs_flow ustar {USTAR_T} fluid loglaw turbulence_interval {INTERVAL} band 1.0 shelter none seed 2024 drag centre
timestep 1.0e-5
{thermo_fix_vector(INTERVAL)}{dump_fix_outputs(INTERVAL)}run {steps}
"""
    liggghts(deck)
    rows = read_thermo(tmp_path / "run" / "log.liggghts")
    frames = read_dump(tmp_path / "run" / "dump.txt")
    assert len(frames) == N_DRAWS and len(rows) == N_DRAWS
    xi_u, xi_v, zs = [], [], []
    for row, frame in zip(rows, frames.values()):
        z = frame["y"] - row["f_flow[1]"]
        mean = np.array([physics.log_law_velocity(zk, USTAR_T, row["f_flow[2]"]) for zk in z])
        scale = USTAR_T * np.exp(-np.maximum(z, 0.0) / physics.FLOW_DEPTH)
        xi_u.append((frame["f_flow[1]"] - mean) / scale)
        xi_v.append(frame["f_flow[2]"] / scale)
        zs.append(z)
    xi_u, xi_v, z = map(np.concatenate, (xi_u, xi_v, zs))
    n = xi_u.size
    assert abs(xi_u.mean()) < 4 * physics.NEZU_U_RMS / np.sqrt(n)
    assert abs(xi_v.mean()) < 4 * physics.NEZU_V_RMS / np.sqrt(n)
    assert xi_u.std() == pytest.approx(physics.NEZU_U_RMS, abs=4 * physics.NEZU_U_RMS / np.sqrt(2 * n))
    assert xi_v.std() == pytest.approx(physics.NEZU_V_RMS, abs=4 * physics.NEZU_V_RMS / np.sqrt(2 * n))
    for part in (z > 0.07, (z > 0.0) & (z < 0.03)):     # the exp(-z/h) profile, high and low
        m = part.sum()
        assert xi_u[part].std() == pytest.approx(physics.NEZU_U_RMS,
                                                 abs=4 * physics.NEZU_U_RMS / np.sqrt(2 * m))
    assert abs(np.corrcoef(xi_u, xi_v)[0, 1]) < 4 / np.sqrt(n)
    print(f"turbulence (n = {n}): mean u'/u*e = {xi_u.mean():+.4f}, v' {xi_v.mean():+.4f}; "
          f"rms u' {xi_u.std():.4f} (2.30), v' {xi_v.std():.4f} (1.27)")


def two_held_grains() -> str:
    deck = header(box=(0.0, 0.1, 0.0, 1.0))
    deck += grain(1, 0.01, 0.1, 5.0e-3) + grain(2, 0.02, 0.103, 5.0e-3)
    return deck + no_contacts()


def test_ustar_from_an_equal_style_variable(liggghts, tmp_path):
    # the LIGGGHTS branch of the variable lookup (Variable::find takes char * there)
    liggghts(two_held_grains() + f"""variable us equal 0.01*step
fix flow all mbs_flow ustar v_us fluid loglaw turbulence no
timestep 1.0e-5
{thermo_fix_vector(1)}run 5
""")
    rows = read_thermo(tmp_path / "run" / "log.liggghts")
    assert [r["f_flow[4]"] for r in rows] == pytest.approx([0.01 * k for k in range(6)])


def test_bad_keyword_is_a_clean_liggghts_error(liggghts):
    proc = liggghts(two_held_grains() + "fix flow all mbs_flow ustar 0.01 bogus 3\n", check=False)
    assert proc.returncode != 0
    assert "ERROR: Unknown fix mbs_flow keyword 'bogus'" in proc.stdout


def test_restart_continues_the_turbulence_sequence(liggghts, tmp_path):
    """The seed comes back from the restart file (the deck does not repeat it), so the draws
    after a restart are those of an uninterrupted run."""
    flow = "fix flow all mbs_flow ustar 0.05 fluid loglaw turbulence_interval 3 band 1.0 shelter none"
    tail = f"timestep 1.0e-5\n{dump_fix_outputs(3)}"
    liggghts(two_held_grains() + f"{flow} seed 99\n{tail}run 12\n", name="whole")
    liggghts(two_held_grains() + f"{flow} seed 99\n{tail}run 6\nwrite_restart r.bin\n", name="part")
    liggghts(f"""read_restart {tmp_path / 'part' / 'r.bin'}
atom_modify sort 0 0
communicate single vel yes
{no_contacts()}{flow}
{tail}run 6
""", name="rest")
    whole = read_dump(tmp_path / "whole" / "dump.txt")
    rest = read_dump(tmp_path / "rest" / "dump.txt")
    for step in (9, 12):
        np.testing.assert_array_equal(rest[step]["f_flow[1]"], whole[step]["f_flow[1]"])
        np.testing.assert_array_equal(rest[step]["f_flow[2]"], whole[step]["f_flow[2]"])
    assert whole[9]["f_flow[2]"][0] != whole[6]["f_flow[2]"][0]   # a fresh draw at step 9
