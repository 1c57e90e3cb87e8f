"""`mbs post` on a real LAMMPS run of the quick deck (tests/post/data, made by make_fixture.py):
the numbers stay what they were (regression, fixed data) and obey the physics of real data."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from mbs import physics
from mbs.post import post_run
from mbs.post.tables import read_csv

DATA = Path(__file__).parent / "data"
EXPECTED = json.loads((DATA / "expected.json").read_text())
REL = 1e-9                          # fixed data, same arithmetic: only summation-order noise
HEX_PACKING = np.pi / (2 * np.sqrt(3))   # densest packing of equal discs


def _fixture_module():
    spec = importlib.util.spec_from_file_location("make_fixture", DATA / "make_fixture.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def real_run(tmp_path_factory):
    run_dir = _fixture_module().unpack(tmp_path_factory.mktemp("real") / "tau_0.3")
    summary = post_run(run_dir, reader="numpy")
    return run_dir, json.loads((run_dir / "summary.json").read_text()), summary


def _close(actual, expected, rel=REL):
    if isinstance(expected, dict):
        for key, value in expected.items():
            _close(actual[key], value, rel)
    elif isinstance(expected, list):
        assert len(actual) == len(expected)
        for a, e in zip(actual, expected):
            _close(a, e, rel)
    elif isinstance(expected, float):
        assert actual == pytest.approx(expected, rel=rel, abs=1e-15)
    else:
        assert actual == expected


def test_the_fixture_is_a_finished_real_run(real_run):
    run_dir, data, _ = real_run
    info = json.loads((run_dir / "run.json").read_text())
    assert info["status"] == "finished" and info["lammps_version"]
    assert data["ok"] and not data["missing"] and data["n_frames"] == EXPECTED["n_frames"] == 31
    assert [c["n_grains"] for c in data["classes"]] == [c["n"] for c in info["classes"]]


@pytest.mark.parametrize("part", ["classes", "total", "window", "bed", "surface", "profiles",
                                  "exchange_layer"])
def test_numbers_match_the_stored_values(real_run, part):
    _close(real_run[1][part], EXPECTED[part])


def test_exchange_layer_of_the_short_run_is_a_stated_zero(real_run):
    layer = real_run[1]["exchange_layer"]
    assert layer["thickness_over_dm"] == 0.0 and layer["status"] == "zero"
    assert layer["z_motion_stops_over_dm"] > 0
    assert layer["max_velocity_below_bed_over_cutoff"] < 1.0
    assert "above the initial bed level" in layer["note"]
    assert any("exchange layer 0" in m for m in real_run[1]["messages"])


def test_mixture_rate_is_the_sum_of_the_class_rates(real_run):
    run_dir, data, _ = real_run
    total = data["total"]["q"]
    assert total == pytest.approx(sum(c["q"] for c in data["classes"]), rel=1e-12)
    series = read_csv(run_dir / "transport.csv")
    parts = sum(series[f"q_{i + 1}"] for i in range(3))
    np.testing.assert_allclose(series["q_total"], parts, rtol=1e-8)   # CSV keeps 9 digits
    scale = np.sqrt((physics.SPECIFIC_GRAVITY - 1) * physics.GRAVITY * data["d_m"] ** 3)
    assert data["total"]["q_star"] == pytest.approx(total / scale, rel=1e-12)


def test_class_rates_recomputed_from_the_raw_dump(real_run):
    """q_Bi = (1/L) sum A2 d^2 u_p per frame, read straight from the text, averaged over the
    steady window."""
    run_dir, data, _ = real_run
    lines = (run_dir / "dump.lammpstrj").read_text().splitlines()
    n = int(lines[3])
    cols = lines[8].split()[2:]
    per_frame = n + 9
    w = data["window"]
    q = []
    for k in range(w["i_start"], w["i_end"]):
        head = lines[k * per_frame:(k + 1) * per_frame]
        length = float(head[5].split()[1]) - float(head[5].split()[0])
        atoms = np.array([row.split() for row in head[9:]], dtype=float)
        d = 2 * atoms[:, cols.index("radius")]
        weight = physics.A2 * d ** 2 * atoms[:, cols.index("vx")] / length
        cls = np.searchsorted([1.75e-3, 2.5e-3], d)         # 1.5, 2, 3 mm
        q.append(np.bincount(cls, weights=weight, minlength=3))
    np.testing.assert_allclose(np.mean(q, axis=0), [c["q"] for c in data["classes"]], rtol=1e-12)


def test_rate_is_the_integral_of_concentration_times_velocity(real_run):
    """sum_z c_i(z) u_i(z) dz = q_i: the profiles split every grain's area over the bins, so the
    depth integral of the area flux gives the transport rate of the same window back."""
    data = real_run[1]
    prof = data["profiles"]
    dz = prof["bin_width_dm"] * data["d_m"]
    for i, row in enumerate(data["classes"]):
        c = np.array(prof["concentration"][i], dtype=float)
        u = np.nan_to_num(np.array(prof["velocity"][i], dtype=float))
        assert np.sum(c * u) * dz == pytest.approx(row["q"], rel=1e-9)


def test_concentration_and_surface_composition_are_physical(real_run):
    run_dir, data, _ = real_run
    c = np.array(data["profiles"]["concentration"], dtype=float).sum(axis=0)
    z = np.array(data["profiles"]["z_over_dm"])
    assert np.all(c >= 0) and np.all(c <= 1.0)
    bulk = (z > -7) & (z < -1)                 # inside the bed, away from bottom and surface
    assert 0.7 < c[bulk].mean() <= HEX_PACKING
    assert np.all(c[z > 4] == 0)               # nothing flies 4 d_m above the bed at tau* = 0.3
    surface = read_csv(run_dir / "surface.csv")
    fractions = np.column_stack([surface[f"surface_fraction_{i + 1}"] for i in range(3)])
    np.testing.assert_allclose(fractions.sum(axis=1), 1.0, rtol=1e-8)
    assert np.all(fractions >= 0)
    assert sum(data["surface"]["composition_window_mean"]) == pytest.approx(1.0, rel=1e-12)


def test_mdanalysis_reader_gives_the_same_rates(real_run, tmp_path):
    run_dir = _fixture_module().unpack(tmp_path / "run")
    data = post_run(run_dir, reader="mdanalysis", write=False)
    for row, expected in zip(data["classes"], EXPECTED["classes"]):
        assert row["q"] == pytest.approx(expected["q"], rel=1e-5)   # float32 inside MDAnalysis
    assert data["window"]["i_start"] == EXPECTED["window"]["i_start"]


def test_bed_level_from_the_dump_is_the_fix_s_own(real_run):
    """The fix (surface band below the highest centre, this deck's rule) wrote y_b and k_s to the
    log; the post-processing recomputes them from the dumped grains of the same steps."""
    run_dir, data, _ = real_run
    surface, thermo = read_csv(run_dir / "surface.csv"), read_csv(run_dir / "thermo.csv")
    dt = json.loads((run_dir / "run.json").read_text())["dt"]
    index = np.searchsorted(thermo["Step"], np.round(surface["time"] / dt))
    assert np.all(thermo["Step"][index] * dt == pytest.approx(surface["time"], rel=1e-12))
    # the dump's 6 significant digits round centres of 0.01-0.1 m by at most 5e-8 m (the log's
    # 8 digits by far less); a mean of rounded centres is off by no more than that
    np.testing.assert_allclose(surface["y_b"], thermo["y_b"][index], rtol=0, atol=5.1e-8)
    np.testing.assert_allclose(surface["k_s"], thermo["k_s"][index], rtol=1e-7)
    assert data["bed"]["y_b_rise_source"] == "log.lammps y_b over the window"


def test_report_on_the_real_run_states_the_zero_layer(tmp_path):
    from mbs.cli import main
    sweep = tmp_path / "sweep"
    _fixture_module().unpack(sweep / "tau_0.3000")
    assert main(["report", str(sweep)]) == 0
    text = (sweep / "report" / "report.md").read_text()
    z_stop = EXPECTED["exchange_layer"]["z_motion_stops_over_dm"]
    assert f"0 (motion stops at z = {z_stop:+.2f} d_m, above the initial bed)" in text
    assert "tau_0.3000: note: exchange layer 0 over the 0.15 s window" in text
    for name in ("fig3_thresholds", "fig4_fractional_transport", "fig5_velocity_profiles",
                 "fig6_exchange_layer"):
        assert (sweep / "report" / f"{name}.png").stat().st_size > 5000
