"""Composition by depth and over time on a synthetic sinking layer with exact answers
(mbs.post.synthetic.make_sinking_layer: fines of 1 mm sinking 0.1 mm a frame through coarse
grains of 2 mm, bins 1 mm high with edges at whole mm), in 2-D and 3-D; the flux across a level
on constructed cases; `mbs post` writing the tables and figures; and a real short run."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mbs.post import post_run
from mbs.post.base import run_together
from mbs.post.composition import CompositionInTime, wants_composition
from mbs.post.exchange_flux import exchange_flux, solid_below_level
from mbs.post.reader import DumpSource
from mbs.post.runinfo import load_run_info
from mbs.post.synthetic import LAYER_LENGTH, make_sinking_layer
from mbs.post.tables import read_csv

from mbs_cli import QUICK, run_mbs

N_FRAMES = 21           # fine centres at 2.5, 2.4, ..., 0.5 mm


def _series(run_dir):
    run = load_run_info(run_dir)
    analysis = CompositionInTime(run, y_b0=0.002)
    run_together(DumpSource(run.dump_path, run.dt, dimension=run.dimension), [analysis])
    return analysis.results.series


def _fine_solid_per_plan(dimension):
    """The fines' solid per unit of plan: 10 discs of 1 mm over 10 mm, or 100 spheres over
    10 x 10 mm."""
    if dimension == 2:
        return 10 * math.pi * 0.5e-3 ** 2 / LAYER_LENGTH
    return 100 * math.pi / 6 * 1e-3 ** 3 / LAYER_LENGTH ** 2


@pytest.fixture(params=[2, 3], ids=["2d", "3d"])
def layer(request, tmp_path):
    run_dir = make_sinking_layer(tmp_path / f"layer{request.param}", request.param, N_FRAMES)
    return request.param, run_dir, _series(run_dir)


def test_shares_by_depth_are_exact(layer):
    dimension, _, s = layer
    def bin_of(height_mm):     # the bin whose lower edge is at height_mm
        return int(np.argmin(np.abs(s.z_edges[:-1] - (height_mm - 2.0) / 2.0)))
    shares = s.depth_shares
    # t = 0: fines alone in 2-3 mm, coarse alone in 0-1 and 1-2 mm, nothing above 3 mm
    assert shares[0, 0, bin_of(2.0)] == pytest.approx(1.0, abs=1e-12)
    assert shares[0, 1, bin_of(1.0)] == pytest.approx(1.0, abs=1e-12)
    assert shares[0, 1, bin_of(0.0)] == pytest.approx(1.0, abs=1e-12)
    assert np.isnan(shares[0, 0, bin_of(3.0)])
    # frame 10: fine centres at 1.5 mm, all inside 1-2 mm with the coarse grains' upper halves,
    # which hold the same solid: half and half
    assert shares[10, 0, bin_of(1.0)] == pytest.approx(0.5, abs=1e-12)
    assert shares[10, 1, bin_of(0.0)] == pytest.approx(1.0, abs=1e-12)
    # every grain's solid is counted once, split over the bins it spans
    total = s.solid.sum(axis=2)
    assert total[:, 0] == pytest.approx(np.full(N_FRAMES, _fine_solid_per_plan(dimension)),
                                        rel=1e-12)
    assert total[:, 1] == pytest.approx(np.full(N_FRAMES, 2 * _fine_solid_per_plan(dimension)),
                                        rel=1e-12)


def test_centre_of_mass_and_surface(layer):
    dimension, _, s = layer
    # fines' centre (2.5 - 0.1 k) mm, y_b0 2 mm, d_m 2 mm; the coarse grains stay at -0.5 d_m
    k = np.arange(N_FRAMES)
    assert s.com_z[:, 0] == pytest.approx((0.5 - 0.1 * k) / 2.0, abs=1e-9)
    assert s.com_z[:, 1] == pytest.approx(np.full(N_FRAMES, -0.5), abs=1e-9)
    # the band (highest centre, one d_max deep) holds both layers throughout: fines 1/3 of the
    # solid (10 x 1 against 5 x 4 in 2-D, 100 x 1 against 25 x 8 in 3-D)
    assert s.band[:, 0] == pytest.approx(np.full(N_FRAMES, 1 / 3), abs=1e-12)
    assert s.d_surface_band / s.d_bulk == pytest.approx(np.full(N_FRAMES, (5 / 3) / 2), rel=1e-12)
    # seen from above: fines only at the start; at the end the coarse grains hide them
    if dimension == 2:
        assert s.top[0].tolist() == [1.0, 0.0]
        assert s.top[-1].tolist() == [0.0, 1.0]
    else:
        # touching spheres on a square lattice cover pi/4 of the plan; the rest shows coarse
        # grains or nothing
        assert math.pi / 4 - 0.02 <= s.top[0, 0] <= 1.0
        assert s.top[-1, 0] < 0.25
    assert s.top.sum(axis=1) == pytest.approx(np.ones(N_FRAMES))


def test_flux_across_a_level_of_the_synthetic_layer(layer):
    dimension, _, s = layer
    # the level z = -0.5 d_m (1 mm): the fines cross it from frame 10 (centres at 1.5 mm) to
    # frame 20 (0.5 mm); at frame 15 their centres lie on it, half their solid below
    flux = exchange_flux(s.time, s.solid, s.z_edges, -0.5, "test")
    fines = _fine_solid_per_plan(dimension)
    assert flux.crossed[:11, 0] == pytest.approx(np.zeros(11), abs=1e-18)
    assert flux.crossed[15, 0] == pytest.approx(0.5 * fines, rel=1e-12)
    assert flux.crossed[-1, 0] == pytest.approx(fines, rel=1e-12)
    assert flux.crossed[:, 1] == pytest.approx(np.zeros(N_FRAMES), abs=1e-18)
    assert np.nansum(flux.flux[:, 0] * np.gradient(s.time)) == pytest.approx(fines, rel=1e-9)


def test_flux_of_grains_moved_across_a_level_by_known_amounts():
    """Constructed bins: at frame k, m_k grains of solid v each move from the bin above the
    level to the bin below; the flux is m_k v / dt and the crossed solid their sum."""
    edges = np.array([-2.0, -1.0, 0.0, 1.0])             # level -1.0 is an edge
    moved = np.array([0, 3, 1, 0, 2])
    v, dt = 2.0e-6, 0.1
    below = 10 * v + np.cumsum(moved) * v
    above = 20 * v - np.cumsum(moved) * v
    solid = np.zeros((5, 2, 3))
    solid[:, 0, 0] = below
    solid[:, 0, 1] = above
    solid[:, 1, :] = 7 * v                                # a class that does not move
    time = np.arange(5) * dt
    flux = exchange_flux(time, solid, edges, -1.0, "constructed")
    assert flux.flux[1:, 0] == pytest.approx(moved[1:] * v / dt, rel=1e-12)
    assert flux.crossed[:, 0] == pytest.approx(np.cumsum(moved) * v - moved[0] * v, rel=1e-12)
    assert flux.flux[1:, 1] == pytest.approx(np.zeros(4), abs=1e-18)
    assert np.isnan(flux.flux[0]).all()
    # a level inside a bin takes that bin's solid in proportion (spread evenly over the bin)
    inside = solid_below_level(solid, edges, -1.25)
    assert inside[:, 0] == pytest.approx(0.75 * below, rel=1e-12)


def test_wants_composition_from_20_frames_over_1_s():
    assert wants_composition(20, 1.0) and wants_composition(200, 20.0)
    assert not wants_composition(19, 5.0) and not wants_composition(100, 0.99)


def test_post_writes_the_tables_and_figures(tmp_path):
    run_dir = make_sinking_layer(tmp_path / "run", 2, N_FRAMES)      # 21 frames over 1.0 s
    data = post_run(run_dir)
    block = data["composition"]
    assert block["n_frames"] == N_FRAMES and block["duration"] == pytest.approx(1.0)
    for name in ("composition.csv", "composition_depth.csv", "composition_surface.png",
                 "composition_depth.png", "composition_centre.png"):
        assert (run_dir / name).is_file() and name in data["files"]
    table = read_csv(run_dir / "composition.csv")
    assert table["com_z_over_dm_1"][-1] == pytest.approx(-0.75, abs=1e-9)
    assert block["centre_of_mass_z_initial_dm"][0] == pytest.approx(0.25, abs=1e-9)
    saved = json.loads((run_dir / "summary.json").read_text())
    assert saved["composition"]["surface_band_initial"][0] == pytest.approx(1 / 3)
    # the flux is written wherever the run's exchange layer is defined
    assert (block["exchange_flux"] is None) == ("exchange_flux.csv" not in data["files"])


def test_a_short_run_has_no_composition_and_the_flag_needs_a_summary(tmp_path):
    run_dir = make_sinking_layer(tmp_path / "short", 2, 10)
    assert post_run(run_dir)["composition"] is None
    bare = make_sinking_layer(tmp_path / "bare", 2, 10)
    proc = run_mbs("post", bare, "--composition", check=False)
    assert proc.returncode == 2 and "summary.json" in proc.stderr
    assert not (bare / "composition.csv").exists()
    proc = run_mbs("post", run_dir, "--composition")
    assert (run_dir / "composition.csv").is_file()
    assert json.loads((run_dir / "summary.json").read_text())["composition"]["n_frames"] == 10


def test_a_real_short_run(tmp_path):
    """The quick bed under flow, 0.2 s of spin-up then 1 s dumped every 0.05 s (21 frames): the
    composition is part of `mbs post`, its shares are fractions that sum to 1 and the bins hold
    every grain."""
    out = tmp_path / "real"
    run_mbs("run", QUICK, "--tau-star", "0.3", "-o", out, "--set", "run.spinup_time=0.2",
            "--set", "run.run_time=1.0", "--set", "run.dump_time=0.05")
    data = post_run(out)
    block = data["composition"]
    assert block is not None and block["n_frames"] == 21
    s = read_csv(out / "composition.csv")
    for prefix in ("top", "band"):
        total = sum(s[f"{prefix}_{i}"] for i in (1, 2, 3))
        assert total == pytest.approx(np.ones(21), abs=1e-8)     # 9 digits in the CSV
    info = json.loads((out / "run.json").read_text())
    depth = read_csv(out / "composition_depth.csv")
    first = depth["time"] == depth["time"][0]
    for i, c in enumerate(info["classes"], 1):
        # the bins reach from the bed's bottom to 10 d_m above the bed: every grain at t = 0
        solid = c["n"] * math.pi / 4 * c["d"] ** 2 / info["domain"]["length"]
        assert depth[f"solid_{i}"][first].sum() == pytest.approx(solid, rel=1e-7)
    assert 0.5 < block["d_surface_band_initial"] / block["d_bulk"] < 2.0


def test_how_deep_and_how_fast(layer):
    from mbs.post.composition import change_depth, half_time
    _, _, s = layer
    # the fines end (frames 19-20, the last tenth) in the bins 0-1 and 1-2 mm: the lowest bin
    # that changed is 0-1 mm, z = -1 d_m
    assert change_depth(s) == pytest.approx(-1.0)
    # the fines' centre (0.5 - 0.1 k) / 2 d_m: its running mean over frames j..j+9 is
    # (0.05 - 0.1 j) / 2, the last two frames' mean -0.725, so half way (-0.35) is first
    # reached at j = 8, whose frames 8..17 have the mean time 12.5 x 0.05 s
    assert half_time(s.time, s.com_z[:, 0]) == pytest.approx(0.625)
    assert half_time(s.time, s.com_z[:, 1]) is None


def test_the_series_read_back_from_the_tables(tmp_path):
    from mbs.post.composition import read_series
    run_dir = make_sinking_layer(tmp_path / "run", 3, N_FRAMES)
    post_run(run_dir)
    back, s = read_series(run_dir, load_run_info(run_dir)), _series(run_dir)
    for name in ("time", "top", "band", "z_edges", "com_z"):
        assert getattr(back, name) == pytest.approx(getattr(s, name), rel=1e-8, abs=1e-12)
    assert back.solid == pytest.approx(s.solid, rel=1e-8, abs=1e-15)
