"""fluid rans: the 1-D mixing-length fluid of fix mbs_flow against known answers: the momentum
balance of clear water over a frozen rough bed and its log layer, the laminar film, the momentum
balance with moving grains (and action = reaction), and the grid's output."""

import math
import re

import numpy as np
import pytest

from decks import grain, header, no_contacts
from lammps_output import read_ave_time_vector, read_thermo

RHO, NU = 1000.0, 1.0e-6
STEADY = 1.0e-6          # the spin-up's residual tolerance (SPINUP_TOLERANCE in the fix)


def profile_output(every: int) -> str:
    """The fix's global array (height, U, phi, F_p, nu_t per cell) to prof.txt, and its vector."""
    return (f"fix prof all ave/time {every} 1 {every} f_flow[1] f_flow[2] f_flow[3] f_flow[4] "
            "f_flow[5] mode vector file prof.txt format \" %.17g\"\n"
            "thermo_style custom step f_flow[1] f_flow[3] f_flow[6] f_flow[7] f_flow[8]\n"
            f"thermo_modify format float %.17g\nthermo {every}\n")


def hex_bed(d: float, columns: int, rows: int, y0: float) -> tuple[str, list[tuple[float, float]]]:
    """Rows of touching discs, each row shifted by d/2 and sqrt(3)/2 d up: a rough periodic bed."""
    deck, centres = "", []
    for j in range(rows):
        y = y0 + j * d * math.sqrt(3.0) / 2.0
        for i in range(columns):
            x = (i + 0.25 + 0.5 * (j % 2)) * d
            deck += grain(x, y, d)
            centres.append((x, y))
    return deck, centres


def last_block(path):
    blocks = read_ave_time_vector(path)
    return blocks[max(blocks)]


def spinup_residual(log: str) -> float:
    match = re.search(r"clear-water profile over (\d+) cells, steady residual (\S+) after", log)
    assert match, "the fix reports its spin-up"
    return float(match.group(2))


def integral_above(z_faces_lo, h, values, level):
    """Integral of a per-cell quantity from `level` to the top face."""
    weight = np.clip((z_faces_lo + h - level) / h, 0.0, 1.0)
    return float(np.sum(values * weight) * h)


# ---- clear water over a frozen rough bed --------------------------------------------------------

D, USTAR, DEPTH = 5.0e-3, 0.05, 0.25     # 50 grain diameters of water over three rows
COLUMNS, ROWS, Y0 = 20, 3, 0.01
PHI_MAX = 0.8


def clear_water_deck() -> str:
    bed, centres = hex_bed(D, COLUMNS, ROWS, Y0)
    deck = header(box=(0.0, COLUMNS * D, 0.0, 0.3)) + bed + no_contacts()
    # nothing is integrated: the bed is frozen, its grains feel (and exert) the drag
    deck += (f"fix flow all mbs_flow ustar {USTAR} fluid rans depth {DEPTH} phi_max {PHI_MAX} "
             "turbulence no surface highest\ntimestep 1.0e-4\n")
    return deck + profile_output(1) + "run 1\n"


def test_clear_water_over_frozen_bed_balances_momentum_and_has_a_log_layer(lammps, tmp_path):
    proc = lammps(clear_water_deck())
    assert spinup_residual(proc.stdout) < STEADY
    z, u, phi, fp, nut = last_block(tmp_path / "run" / "prof.txt").T
    vector = read_thermo(tmp_path / "run" / "log.lammps")[-1]
    h = z[1] - z[0]
    surface = z[-1] + h / 2
    g_drive = USTAR ** 2 / DEPTH

    # the paper's rule on the bed at rest: the band (one diameter) holds the two top rows
    y_top = Y0 + (ROWS - 1) * D * math.sqrt(3.0) / 2.0
    y_b = y_top - D * math.sqrt(3.0) / 4.0
    assert vector["f_flow[8]"] == pytest.approx(y_b, rel=1e-12)
    assert surface == pytest.approx(y_b + DEPTH, rel=1e-12)
    assert h <= 0.25 * D * (1 + 1e-12)
    # phi: the exact overlap of the discs with the strips integrates to their area
    assert np.sum(phi) * h * COLUMNS * D == pytest.approx(COLUMNS * ROWS * math.pi * D * D / 4,
                                                         rel=1e-12)

    # the total stress at the initial bed level (fluid shear + drag on the grains above it) is
    # the weight of the water above it along the slope: rho G int_{y_b}^{z_s} (1 - phi) dz
    lo = z - h / 2
    water_above = integral_above(lo, h, 1.0 - phi, y_b)
    assert vector["f_flow[7]"] == pytest.approx(RHO * g_drive * water_above, rel=0.01)

    # above the roughness tops the fluid shear stress carries it all: rho G (z_s - z), which at
    # the bed top is rho u*^2 less the part of the depth below the tops, (y_top + r - y_b)/depth
    # the closure of the model: l_m = kappa int (phi_max - phi)/phi_max dz, phi counted as
    # phi_max below the highest cell that reaches it; the stress on the faces between cells
    packed_top = np.max(np.nonzero(phi >= PHI_MAX)[0], initial=-1)
    phi_c = np.where(np.arange(phi.size) <= packed_top, PHI_MAX, np.minimum(phi, PHI_MAX))
    lm = 0.4 * np.cumsum(1.0 - phi_c / PHI_MAX)[:-1] * h      # on the faces between cells
    z_face = z[:-1] + h / 2
    gradient = np.diff(u) / h
    eps_face = 1.0 - (phi[:-1] + phi[1:]) / 2
    stress = RHO * eps_face * (NU + lm ** 2 * np.abs(gradient)) * gradient
    top = y_top + D / 2
    clear = z_face > top
    np.testing.assert_allclose(stress[clear], RHO * g_drive * (surface - z_face[clear]), rtol=0.01)
    first = np.argmax(clear)
    assert stress[first] == pytest.approx(RHO * USTAR ** 2,
                                          rel=0.01 + (z_face[first] - y_b) / DEPTH)
    # the reported eddy viscosity is that closure (mean of a cell's two faces)
    nut_face = np.concatenate([[0.0], lm ** 2 * np.abs(gradient), [0.0]])
    np.testing.assert_allclose(nut, (nut_face[:-1] + nut_face[1:]) / 2, rtol=1e-9, atol=1e-15)

    # log layer from 2 k_s to 0.2 depth above the bed (k_s = d): U against ln(z - z_d), z_d the
    # origin of the mixing length (the solid the model's closure counts below)
    z_d = lo[0] + np.sum(phi_c / PHI_MAX) * h
    band = (z > y_b + 2 * D) & (z < y_b + 0.2 * DEPTH)
    slope = np.polyfit(np.log(z[band] - z_d), u[band], 1)[0]
    kappa_fit = USTAR / slope
    assert kappa_fit == pytest.approx(0.4, rel=0.10), kappa_fit


# ---- laminar film -------------------------------------------------------------------------------

def test_laminar_film_is_half_poiseuille(lammps, tmp_path):
    d, y_grain, bottom, depth, ustar = 1.0e-3, 1.0e-3, 2.0e-3, 5.0e-3, 2.0e-3
    # one grain below the grid (it only sets the bed level): the grid holds clear water
    deck = header(box=(0.0, 0.01, 0.0, 0.01)) + grain(0.005, y_grain, d) + no_contacts()
    deck += (f"fix flow all mbs_flow ustar {ustar} fluid rans mixing_length no turbulence no "
             f"depth {depth} bottom {bottom} grid 0.1 surface highest\ntimestep 1.0e-4\n")
    proc = lammps(deck + profile_output(1) + "run 1\n")
    assert spinup_residual(proc.stdout) < STEADY
    z, u, phi, fp, nut = last_block(tmp_path / "run" / "prof.txt").T
    film = y_grain + depth - bottom
    assert z[0] - (z[1] - z[0]) / 2 == pytest.approx(bottom, rel=1e-12)
    assert np.all(phi == 0.0) and np.all(fp == 0.0) and np.all(nut == 0.0)
    g_drive = ustar ** 2 / depth
    zeta = z - bottom
    analytic = g_drive / NU * (film * zeta - zeta ** 2 / 2)
    np.testing.assert_allclose(u, analytic, rtol=0, atol=0.01 * analytic.max())
    assert u.max() == pytest.approx(g_drive * film ** 2 / (2 * NU), rel=0.01)


# ---- moving grains ------------------------------------------------------------------------------

def moving_sheet_deck(steps: int) -> str:
    d, columns = 2.0e-3, 20
    bed, centres = hex_bed(d, columns, 3, 0.004)
    deck = header(box=(0.0, columns * d, 0.0, 0.06)) + bed
    n_bed = len(centres)
    # a sheet of grains one diameter above the bed, dragged along at a fixed speed
    y_sheet = centres[-1][1] + 1.5 * d
    for i in range(columns // 2):
        deck += grain((2 * i + 0.5) * d, y_sheet, d)
    # the sheet moves from the start, so the spin-up converges the steady state with it, and the
    # coupled steps must keep it
    deck += no_contacts() + f"group sheet id > {n_bed}\nvelocity sheet set 0.5 0.0 0.0\n"
    deck += ("fix flow all mbs_flow ustar 0.03 fluid rans depth 0.04 turbulence no "
             "surface highest coupling_every 5\n"
             "fix carry sheet move linear 0.5 0.0 0.0\ntimestep 1.0e-3\n")
    deck += (profile_output(steps) + "compute drag all reduce sum f_flow[3]\n"
             "compute grains all property/atom radius\n"
             "variable drag_per_volume atom f_flow[3]*0.75/c_grains\n"
             "compute slab all reduce sum v_drag_per_volume\n"
             "thermo_style custom step f_flow[7] f_flow[8] c_drag c_slab\n")
    return deck + f"run {steps}\n"


def test_momentum_balance_with_moving_grains(lammps, tmp_path):
    steps = 2000
    lammps(moving_sheet_deck(steps))
    z, u, phi, fp, nut = last_block(tmp_path / "run" / "prof.txt").T
    h = z[1] - z[0]
    rows = read_thermo(tmp_path / "run" / "log.lammps")
    g_drive = 0.03 ** 2 / 0.04
    wall = RHO * (1.0 - phi[0]) * NU * u[0] / (h / 2)     # fluid stress at the bottom
    balance = wall + np.sum(fp) * h
    water = np.sum(1.0 - phi) * h                         # pores included
    assert balance == pytest.approx(RHO * g_drive * water, rel=0.02)
    # the sheet is faster than the water around it: the grains push the fluid there
    sheet_cells = (phi > 0) & (z > 0.004 + 2 * 2.0e-3 * math.sqrt(3) / 2 + 1.0e-3)
    assert np.any(fp[sheet_cells] < 0)
    # action = reaction: the fluid's drag sink is the grains' drag, in 2-D per unit volume of
    # each grain's slab (drag * disc area / sphere volume = 0.75 F / r per unit length)
    length = 20 * 2.0e-3
    assert np.sum(fp) * h * length == pytest.approx(rows[-1]["c_slab"], rel=1e-3)


def test_hindrance_multiplies_the_drag_by_the_local_porosity_power(lammps, tmp_path):
    xi = 3.1
    # drag volume: one velocity per grain, the factor of its centre's cell
    deck = clear_water_deck().replace("turbulence no",
                                      f"turbulence no hindrance {xi} drag volume cd_law constant")
    deck = deck.replace("run 1\n", "dump d all custom 1 dump.txt id y vx f_flow[1] f_flow[3]\n"
                        "dump_modify d sort id format float %.17g\nrun 1\n")
    lammps(deck)
    from lammps_output import read_dump
    frame = read_dump(tmp_path / "run" / "dump.txt")[1]
    z, u, phi, fp, nut = last_block(tmp_path / "run" / "prof.txt").T
    h = z[1] - z[0]
    cell = np.floor((frame["y"] - (z[0] - h / 2)) / h).astype(int)
    u_seen = frame["f_flow[1]"]
    plain = 0.5 * RHO * 0.4 * math.pi / 4 * D * D * np.abs(u_seen) * u_seen   # grains at rest
    moving = np.abs(u_seen) > 1e-6
    np.testing.assert_allclose(frame["f_flow[3]"][moving] / plain[moving],
                               (1.0 - phi[cell[moving]]) ** -xi, rtol=1e-9)
    assert np.all((1.0 - phi[cell[moving]]) ** -xi > 1.5)    # the bed's cells: a real factor


def test_hindrance_at_its_limit_converges_over_a_packed_bed(lammps, tmp_path):
    """The largest accepted exponent (10: Richardson-Zaki's are 2.4-4.65) over the touching
    rows, where phi reaches about 0.9 and the factor (1 - phi)^-10 about 1e10: a finite profile
    (1000 overflowed the factor to inf and the NaN profile crashed the engine; now refused)."""
    proc = lammps(clear_water_deck().replace("turbulence no", "turbulence no hindrance 10"))
    assert spinup_residual(proc.stdout) < STEADY
    z, u, phi, fp, nut = last_block(tmp_path / "run" / "prof.txt").T
    assert np.all(np.isfinite(u)) and u.max() > 0.0
    assert np.max((1.0 - phi[phi < 1.0]) ** -10.0) > 1.0e6


def disc_below(u):
    """Fraction of a disc's area below height u (in radii from its centre)."""
    u = np.clip(u, -1.0, 1.0)
    return 0.5 + (u * np.sqrt(1.0 - u * u) + np.arcsin(u)) / math.pi


def sphere_below(u):
    """Fraction of a sphere's volume below height u (in radii from its centre)."""
    u = np.clip(u, -1.0, 1.0)
    return 0.25 * (2.0 + 3.0 * u - u ** 3)


def test_frontal_drag_sums_the_drag_of_each_slice_on_its_cell(lammps, tmp_path):
    """drag frontal: a grain reaching above the packed bed's top (the highest cell at phi_max)
    feels 0.5 rho C_D sum_k a_k |U_k| U_k over the cells it crosses, a_k its frontal disc's
    overlap with cell k (grains at rest, no fluctuation); a grain below it the drag of U
    averaged over its volume; and the cells' drag is the grains' (action = reaction: they
    differ only by the solve's linearised update of F_p within the step)."""
    deck = clear_water_deck().replace("turbulence no", "turbulence no drag frontal cd_law constant")
    deck = deck.replace("run 1\n", "dump d all custom 1 dump.txt id y radius f_flow[1] f_flow[3]\n"
                        "dump_modify d sort id format float %.17g\nrun 1\n")
    lammps(deck)
    from lammps_output import read_dump
    frame = read_dump(tmp_path / "run" / "dump.txt")[1]
    z, u, phi, fp, nut = last_block(tmp_path / "run" / "prof.txt").T
    h = z[1] - z[0]
    faces = np.concatenate([z - h / 2, [z[-1] + h / 2]])
    packed_level = faces[np.max(np.nonzero(phi >= PHI_MAX)[0]) + 1]
    expected, exposed = [], frame["y"] + frame["radius"] > packed_level
    for y, r, up in zip(frame["y"], frame["radius"], exposed):
        if up:
            area = math.pi * r * r * np.diff(disc_below((faces - y) / r))
            expected.append(0.5 * RHO * 0.4 * np.sum(area * np.abs(u) * u))
        else:
            mean = np.sum(np.diff(sphere_below((faces - y) / r)) * u)
            expected.append(0.5 * RHO * 0.4 * abs(mean) * mean * math.pi * r * r)
    assert 0 < exposed.sum() < exposed.size          # the top row reaches above it, the rest not
    np.testing.assert_allclose(frame["f_flow[3]"], expected, rtol=1e-9, atol=1e-15)
    # the cells' drag per unit volume (2-D: per grain slab of 4 r / 3) sums to the grains' drag
    slab = np.sum(np.array(expected) * 0.75 / frame["radius"])
    assert np.sum(fp) * h * COLUMNS * D == pytest.approx(slab, rel=1e-6)


# ---- the shear lift (lift C_L) -------------------------------------------------------------------

def test_shear_lift_over_a_frozen_bed_is_wiberg_and_smiths(lammps, tmp_path):
    """Clear water over the three frozen rows, the crest grains straddling the steep U at the
    bed's top: each grain's vertical fluid force (drag_v, no vertical flow and the grains at
    rest) is 0.5 rho C_L A2 d^2 (U_top^2 - U_bottom^2) with U of the cells holding its top and
    bottom in the solved profile; without lift it is 0."""
    c_l = 0.2
    bed, centres = hex_bed(D, COLUMNS, ROWS, Y0)
    forces = {}
    for lift in (0.0, c_l):
        name = f"lift_{lift}"
        out = tmp_path / name
        deck = header(box=(0.0, COLUMNS * D, 0.0, 0.3)) + bed + no_contacts()
        deck += (f"fix flow all mbs_flow ustar {USTAR} fluid rans depth {DEPTH} phi_max "
                 f"{PHI_MAX} turbulence no surface highest lift {lift}\ntimestep 1.0e-4\n"
                 "dump d all custom 1 dump.txt id y radius f_flow[4]\n"
                 "dump_modify d sort id format float %.17g\n")
        lammps(deck + profile_output(1) + "run 1\n", name=name)
        rows = last_block(out / "prof.txt")
        forces[lift] = (read_dump_columns(out / "dump.txt"), rows)
    (no_lift, _), (with_lift, rows) = forces[0.0], forces[c_l]
    assert np.all(no_lift["f_flow[4]"] == 0.0)
    z, u = rows[:, 0], rows[:, 1]
    h = z[1] - z[0]

    def cell_u(height):      # U of the cell holding each height, 0 below the grid's bottom
        bottom = z[0] - 0.5 * h
        k = np.clip(np.floor((height - bottom) / h).astype(int), 0, len(u) - 1)
        return np.where(height > bottom, u[k], 0.0)

    y, r = with_lift["y"], with_lift["radius"]
    want = 0.5 * RHO * c_l * math.pi / 4.0 * (2 * r) ** 2 * (cell_u(y + r) ** 2 - cell_u(y - r) ** 2)
    top = y > y.max() - 1e-9
    assert want[top].min() > 0.0                  # the top row spans the steepest U
    np.testing.assert_allclose(with_lift["f_flow[4]"], want, rtol=1e-9, atol=1e-12 * want.max())


def read_dump_columns(path):
    """The last frame of a dump as {column: array}, sorted by id."""
    lines = path.read_text().splitlines()
    start = max(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
    names = lines[start].split()[2:]
    table = np.array([line.split() for line in lines[start + 1:]], dtype=float)
    return dict(zip(names, table.T))
