"""A set velocity profile gives an exact exchange-layer thickness and exact concentrations."""

import numpy as np
import pytest

from mbs import physics
from mbs.post import post_run
from mbs.post.exchange import exchange_layer_thickness
from mbs.post.profiles import disc_area_below

D = 1e-3            # one class: d_m = D
Y_B0 = 0.006        # initial bed level written to the log
U_TOP = 0.1         # m/s at z = 0
DELTA = 3.0         # d_m: u(z) = U_TOP (1 + z / DELTA), exactly linear
PER_LEVEL = 4
LEVELS = np.arange(-12, 4)              # grain centres at z = (k + 0.5) * 0.5 d_m


def test_disc_area_below():
    r = np.array([2.0])
    assert disc_area_below(np.array([2.0]), r)[0] == pytest.approx(np.pi * 4)
    assert disc_area_below(np.array([0.0]), r)[0] == pytest.approx(np.pi * 2)
    assert disc_area_below(np.array([-3.0]), r)[0] == 0.0


def profile_run(run_factory):
    z = np.repeat((LEVELS + 0.5) * 0.5, PER_LEVEL)
    n = len(z)
    x = (np.tile(np.arange(PER_LEVEL), len(LEVELS)) + 0.5) * 0.05 / PER_LEVEL
    pos = np.column_stack([x, Y_B0 + z * D])
    vel = np.column_stack([U_TOP * (1 + z / DELTA), np.zeros(n)])
    return run_factory(n_per_class=(n,), diameters=(D,), speeds=None, y_b=Y_B0, n_frames=20,
                       velocity=lambda s: vel, positions=lambda s: pos)


@pytest.mark.parametrize("reader, rel", [("numpy", 1e-9), ("mdanalysis", 1e-5)])
def test_linear_profile_gives_exact_exchange_layer(run_factory, reader, rel):
    # MDAnalysis positions are float32: exact to ~1e-7 relative, so a looser tolerance
    data = post_run(profile_run(run_factory), reader=reader)
    cutoff = 0.01 * np.sqrt((physics.SPECIFIC_GRAVITY - 1) * physics.GRAVITY * D)
    expected = DELTA * (1 - cutoff / U_TOP)          # u(z) = cutoff at z = DELTA (cutoff/U - 1)
    layer = data["exchange_layer"]
    assert layer["cutoff_velocity"] == pytest.approx(cutoff)
    assert layer["thickness_over_dm"] == pytest.approx(expected, rel=rel)
    assert layer["thickness"] == pytest.approx(expected * D, rel=rel)
    assert layer["lower_bound"] is False


def test_profile_values_in_interior_bins(run_factory):
    data = post_run(profile_run(run_factory), reader="numpy")
    prof = data["profiles"]
    z = np.array(prof["z_over_dm"])
    u = np.array(prof["velocity"][0], dtype=float)
    c = np.array(prof["concentration"][0], dtype=float)
    interior = (z > -5.0) & (z < 1.0)
    # symmetric overlaps of a regular lattice: the bin mean of a linear u is u at the bin centre
    np.testing.assert_allclose(u[interior], U_TOP * (1 + z[interior] / DELTA), rtol=1e-9)
    # each level adds PER_LEVEL disc areas per 0.5 d_m of height
    expected_c = PER_LEVEL * np.pi * (D / 2) ** 2 / (0.05 * 0.5 * D)
    np.testing.assert_allclose(c[interior], expected_c, rtol=1e-9)


def test_exchange_layer_lower_bound_and_zero():
    z = np.array([-1.75, -1.25, -0.75, -0.25, 0.25])
    moving = exchange_layer_thickness(z, np.full(5, 1.0), cutoff=0.1)
    assert moving.lower_bound and moving.thickness_dm == 1.75
    still = exchange_layer_thickness(z, np.zeros(5), cutoff=0.1)
    assert still.thickness_dm == 0.0 and "below the cut-off" in still.reason
    assert still.status == "no motion"
    empty = exchange_layer_thickness(z, np.full(5, np.nan), cutoff=0.1)
    assert empty.thickness_dm is None and empty.reason


def test_motion_stopping_above_the_bed_is_a_measured_zero_with_its_level():
    # grains move only above z = 0.5: u = 0.2 at z = 0.75, 0 below; the cut-off 0.1 is crossed
    # half-way between the centres 0.25 and 0.75
    z = np.array([-0.75, -0.25, 0.25, 0.75, 1.25])
    u = np.array([0.0, 0.01, 0.0, 0.2, 0.4])
    layer = exchange_layer_thickness(z, u, cutoff=0.1)
    assert layer.thickness_dm == 0.0 and layer.status == "zero" and not layer.lower_bound
    assert layer.z_stop_dm == pytest.approx(0.5, rel=1e-12)
    assert layer.max_below_bed == pytest.approx(0.01)
    assert "+0.50 d_m, above the initial bed level" in layer.reason
    # the crossing between the centres -0.25 and 0.25 but above z = 0: also a zero
    crossing_above = exchange_layer_thickness(z, np.array([0.0, 0.0, 0.15, 0.2, 0.4]), 0.1)
    assert crossing_above.z_stop_dm == pytest.approx(0.25 - 0.5 / 3, rel=1e-12)
    assert crossing_above.thickness_dm == 0.0 and crossing_above.status == "zero"
    measured = exchange_layer_thickness(z, np.array([0.0, 0.09, 0.15, 0.2, 0.4]), 0.1)
    assert measured.status == "measured" and measured.reason == ""
    assert measured.thickness_dm == pytest.approx(-measured.z_stop_dm)
    assert measured.thickness_dm == pytest.approx(1.0 / 6.0, rel=1e-12)
