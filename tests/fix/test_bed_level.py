"""Bed-level detection on constructed arrangements with a known answer (model.md s5): y_top is
the highest centre (surface highest, the paper's rule) or the highest centre in the packed bed
(surface packed, the default), the surface grains are those within `band` below it, y_b is their
mean centre height (every grain counts alike) and k_s their mean diameter weighted by size
fraction, the paper's d_m convention: sum d^3 / sum d^2 in 2-D (area), sum d^4 / sum d^3 in 3-D
(volume); `roughness number` gives the plain number mean."""

import numpy as np
import pytest

from decks import grain, header, no_contacts, thermo_fix_vector
from lammps_output import read_thermo

# (x, height, diameter): a buried layer, a rough surface, one grain just outside the band
GRAINS = [
    (0.005, 0.010, 4.0e-3), (0.015, 0.010, 4.0e-3), (0.025, 0.010, 4.0e-3),   # buried
    (0.005, 0.0150, 2.0e-3), (0.015, 0.0165, 3.0e-3), (0.025, 0.0170, 1.0e-3),  # surface
    (0.035, 0.0185, 4.0e-3),                                                      # top
    (0.045, 0.0144, 1.0e-3),                                                      # 4.1 mm below top
]


def expected_bed(grains, band, dimension=2, roughness="fraction"):
    heights = np.array([g[1] for g in grains])
    diameters = np.array([g[2] for g in grains])
    top = heights.max()
    surface = heights >= top - band
    d = diameters[surface]
    weight = d ** dimension if roughness == "fraction" else np.ones_like(d)
    return heights[surface].mean(), np.sum(weight * d) / np.sum(weight), top, surface.sum()


def arrangement_deck(band_keyword: str, dimension: int = 2) -> str:
    deck = header(dimension=dimension, box=(0.0, 0.05, 0.0, 0.05) if dimension == 2 else
                  (0.0, 0.05, -0.01, 0.01), zbox=(-0.001, 0.001) if dimension == 2 else (0.0, 0.05))
    for x, h, d in GRAINS:
        deck += grain(x, h, d) if dimension == 2 else grain(x, 0.0, d, z=h)
    return deck + no_contacts() + f"""fix flow all mbs_flow ustar 0.03 fluid loglaw surface highest {band_keyword}
{thermo_fix_vector(1)}run 0
"""


@pytest.mark.parametrize("band_keyword, band", [("", 4.0e-3), ("band 2.5e-3", 2.5e-3),
                                                ("band 0.02", 0.02)])
@pytest.mark.parametrize("dimension", [2, 3])
def test_bed_level_of_constructed_arrangement(lammps, tmp_path, band_keyword, band, dimension):
    lammps(arrangement_deck(band_keyword, dimension))
    row = read_thermo(tmp_path / "run" / "log.lammps")[0]
    y_b, k_s, top, n_surface = expected_bed(GRAINS, band, dimension)
    assert row["f_flow[1]"] == pytest.approx(y_b, rel=1e-12)
    assert row["f_flow[2]"] == pytest.approx(k_s, rel=1e-12)
    assert row["f_flow[3]"] == pytest.approx(top, rel=1e-12)
    assert row["f_flow[5]"] == n_surface
    # the default band (the largest diameter, 4 mm) leaves out the grain 4.1 mm below the top
    if not band_keyword:
        assert n_surface == 4


@pytest.mark.parametrize("keyword, rule", [("", "fraction"), ("roughness fraction", "fraction"),
                                           ("roughness number", "number")])
@pytest.mark.parametrize("dimension", [2, 3])
def test_roughness_weighting(lammps, tmp_path, keyword, rule, dimension):
    lammps(arrangement_deck(keyword, dimension))
    row = read_thermo(tmp_path / "run" / "log.lammps")[0]
    # the default band holds the 2, 3, 1 and 4 mm grains: by hand,
    # number (2+3+1+4)/4 = 2.5 mm; 2-D (8+27+1+64)/(4+9+1+16) = 10/3 mm;
    # 3-D (16+81+1+256)/(8+27+1+64) = 3.54 mm
    by_hand = {"number": 2.5e-3, "fraction": 10.0e-3 / 3.0 if dimension == 2 else 3.54e-3}[rule]
    assert row["f_flow[2]"] == pytest.approx(by_hand, rel=1e-12)
    assert row["f_flow[2]"] == pytest.approx(expected_bed(GRAINS, 4.0e-3, dimension, rule)[1],
                                             rel=1e-12)
    # y_b is the plain mean of the centre heights whatever the roughness rule
    heights = [0.0150, 0.0165, 0.0170, 0.0185]
    assert row["f_flow[1]"] == pytest.approx(np.mean(heights), rel=1e-12)


D_ROW = 2.0e-3
N_ROW = 10                      # touching grains per row (per row and column in 3-D)
Y_ROW0 = 0.0101                 # first row's centres (clear of the strip boundaries, band/4)
Y_SALTATING = Y_ROW0 + 7 * D_ROW


def packed_rows_deck(surface: str, dimension: int) -> str:
    """Three square-stacked rows of touching grains and one grain five diameters above them."""
    length = N_ROW * D_ROW
    if dimension == 2:
        deck = header(box=(0.0, length, 0.0, 0.05))
    else:
        deck = header(dimension=3, box=(0.0, length, 0.0, length), zbox=(0.0, 0.05))
    columns = [((i + 0.5) * D_ROW, (j + 0.5) * D_ROW) for i in range(N_ROW)
               for j in range(N_ROW if dimension == 3 else 1)]
    for row in range(3):
        h = Y_ROW0 + row * D_ROW
        for x, y in columns:
            deck += grain(x, h, D_ROW) if dimension == 2 else grain(x, y, D_ROW, z=h)
    x, y = columns[3]
    deck += grain(x, Y_SALTATING, D_ROW) if dimension == 2 else grain(x, y, D_ROW, z=Y_SALTATING)
    return deck + no_contacts() + f"""fix flow all mbs_flow ustar 0.03 fluid loglaw surface {surface}
{thermo_fix_vector(1)}run 0
"""


@pytest.mark.parametrize("dimension", [2, 3])
def test_packed_surface_is_not_lifted_by_a_saltating_grain(lammps, tmp_path, dimension):
    per_row = N_ROW ** (dimension - 1)
    lammps(packed_rows_deck("packed", dimension))
    row = read_thermo(tmp_path / "run" / "log.lammps")[0]
    # the top of the packed bed is the third row; the band (one diameter) holds rows 2 and 3
    assert row["f_flow[3]"] == pytest.approx(Y_ROW0 + 2 * D_ROW, rel=1e-12)
    assert row["f_flow[1]"] == pytest.approx(Y_ROW0 + 1.5 * D_ROW, rel=1e-12)
    assert row["f_flow[2]"] == pytest.approx(D_ROW, rel=1e-12)
    assert row["f_flow[5]"] == 2 * per_row


@pytest.mark.parametrize("dimension", [2, 3])
def test_highest_surface_follows_the_saltating_grain(lammps, tmp_path, dimension):
    # the paper's literal rule: the one grain above the bed is the whole surface band
    lammps(packed_rows_deck("highest", dimension))
    row = read_thermo(tmp_path / "run" / "log.lammps")[0]
    assert row["f_flow[3]"] == pytest.approx(Y_SALTATING, rel=1e-12)
    assert row["f_flow[1]"] == pytest.approx(Y_SALTATING, rel=1e-12)
    assert row["f_flow[5]"] == 1


def test_ustar_from_equal_style_variable_is_evaluated_every_step(lammps, tmp_path):
    deck = header() + grain(0.01, 0.01, 1.0e-3) + grain(0.02, 0.01, 1.0e-3) + no_contacts()
    deck += """variable ramp equal 0.01+2.0*time
fix flow all mbs_flow ustar v_ramp fluid loglaw turbulence no
timestep 1.0e-3
thermo_style custom step time f_flow[4]
thermo_modify format float %.17g
thermo 1
run 5
"""
    lammps(deck)
    for row in read_thermo(tmp_path / "run" / "log.lammps"):
        assert row["f_flow[4]"] == pytest.approx(0.01 + 2.0 * row["Time"], rel=1e-12)


def test_per_atom_drag_reduces_to_the_total_fluid_force(lammps, tmp_path):
    # grains at rest above the bed level get a streamwise force equal to their drag
    deck = header(box=(0.0, 0.05, 0.0, 0.1))
    for k in range(10):
        deck += grain(0.0025 + 0.005 * k, 0.010 + 0.0004 * k, 2.0e-3)
    deck += no_contacts() + """fix flow all mbs_flow ustar 0.05 fluid loglaw turbulence no band 0.002
compute drag all reduce sum f_flow[3]
compute force all reduce sum fx
thermo_style custom step c_drag c_force
thermo_modify format float %.17g
run 0
"""
    lammps(deck)
    row = read_thermo(tmp_path / "run" / "log.lammps")[0]
    assert row["c_drag"] > 0.0
    assert row["c_drag"] == pytest.approx(row["c_force"], rel=1e-12)
