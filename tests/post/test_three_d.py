"""A 3-D run (z vertical, y spanwise) with grains placed and moved by hand: per-class transport
per unit width, f0 by volume, the bed surface and the concentration profile have exact answers.
The spanwise y spans far more than the bed is deep, so reading y as the vertical would fail."""

import numpy as np
import pytest

from mbs import physics
from mbs.io.rundir import LOG_FILES, RunDir
from mbs.post import post_run
from mbs.post import synthetic as syn

LENGTH, WIDTH = 0.02, 0.03            # m
D = (1.0e-3, 2.0e-3)                  # m
SPEEDS = (0.04, 0.01)                 # m/s, class 1 and 2
LEVELS = (1.0e-3, 2.5e-3, 4.0e-3)     # m, grain centre heights (z) of three layers
PER_LAYER = (60, 15)                  # grains of class 1 and 2 in each layer
N_FRAMES = 20


def _bed():
    """Grains on three horizontal layers, spread over x and the spanwise y."""
    rng = np.random.default_rng(3)
    types, z = [], []
    for level in LEVELS:
        for t, n in enumerate(PER_LAYER, start=1):
            types += [t] * n
            z += [level] * n
    types, z = np.array(types), np.array(z)
    n = len(types)
    pos = np.column_stack([rng.uniform(0, LENGTH, n), rng.uniform(0, WIDTH, n), z])
    return types, 0.5 * np.array(D)[types - 1], pos


@pytest.fixture
def run3d(tmp_path):
    types, radius, pos = _bed()
    vel = np.zeros_like(pos)
    vel[:, 0] = np.array(SPEEDS)[types - 1]
    vel[:, 2] = 1e-3                  # a vertical velocity that must not enter q
    steps = np.arange(N_FRAMES) * syn.DUMP_EVERY
    syn.write_dump(tmp_path / RunDir.DUMP, steps, types, radius, lambda s: pos, lambda s: vel,
                   (0.0, 0.0, 0.0), (LENGTH, WIDTH, 0.01))
    syn.write_log(tmp_path / LOG_FILES["lammps"],
                  [{"Step": steps, "Time": steps * syn.DT, "y_b": np.full(N_FRAMES, LEVELS[-1]),
                    "k_s": np.full(N_FRAMES, 1.2e-3)}])
    counts = [int(np.sum(types == t)) for t in (1, 2)]
    syn.write_run_json(tmp_path / RunDir.RECORD, syn.class_list(D, counts, dimension=3), syn.DT,
                       LENGTH, width=WIDTH)
    return tmp_path, types, pos


def test_three_d_transport_is_volume_per_unit_width(run3d):
    run, types, _ = run3d
    data = post_run(run, window=(0.0, 1.0))
    counts = np.array([np.sum(types == t) for t in (1, 2)])
    volume = physics.A3 * np.array(D) ** 3 * counts
    f0 = volume / volume.sum()                              # by volume
    d_m = float(np.sum(f0 * np.array(D)))
    assert data["dimension"] == 3
    assert data["width"] == pytest.approx(WIDTH)
    assert data["d_m"] == pytest.approx(d_m, rel=1e-12)
    for i, row in enumerate(data["classes"]):
        q = volume[i] * SPEEDS[i] / (LENGTH * WIDTH)
        assert row["f0"] == pytest.approx(f0[i], rel=1e-12)
        assert row["q"] == pytest.approx(q, rel=1e-7)
        scale = f0[i] * np.sqrt((physics.SPECIFIC_GRAVITY - 1) * physics.GRAVITY * D[i] ** 3)
        assert row["q_star"] == pytest.approx(q / scale, rel=1e-7)


def test_three_d_surface_and_profiles_are_along_z(run3d):
    run, types, pos = run3d
    data = post_run(run, window=(0.0, 1.0))
    # highest centre 4 mm, band d_max = 2 mm: the surface grains are the layers at 2.5 and 4 mm
    top = pos[:, 2] >= LEVELS[-1] - D[1]
    assert data["surface"]["y_b_window_mean"] == pytest.approx(pos[top, 2].mean(), rel=1e-9)
    assert data["surface"]["k_s_window_mean"] == pytest.approx(
        np.mean(np.array(D)[types[top] - 1]), rel=1e-9)
    volume_surface = np.bincount(types[top] - 1, weights=np.array(D)[types[top] - 1] ** 3)
    np.testing.assert_allclose(data["surface"]["composition_initial"],
                               volume_surface / volume_surface.sum(), rtol=1e-9)
    # the concentration profile integrates to the solid volume per unit bed area
    prof = data["profiles"]
    dz = prof["bin_width_dm"] * data["d_m"]
    for i in range(2):
        solid = physics.A3 * D[i] ** 3 * np.sum(types == i + 1) / (LENGTH * WIDTH)
        assert np.sum(prof["concentration"][i]) * dz == pytest.approx(solid, rel=1e-9)
        # every grain of a class moves at one speed: the profile velocity is that speed
        u = np.asarray(prof["velocity"][i], dtype=float)
        np.testing.assert_allclose(u[np.isfinite(u)], SPEEDS[i], rtol=1e-9)


def test_run_json_without_dimension_is_refused(run3d):
    import json
    run, _, _ = run3d
    info = json.loads((run / RunDir.RECORD).read_text())
    del info["domain"]["dimension"]
    (run / RunDir.RECORD).write_text(json.dumps(info))
    data = post_run(run)
    assert data["ok"] is False
    assert "dimension" in json.dumps(data)
