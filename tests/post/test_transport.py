"""Grains moving at set speeds give an exact q_Bi and q*_Bi."""

import json

import numpy as np
import pytest

from mbs import physics
from mbs.post import post_run
from mbs.post import synthetic as syn

LENGTH = syn.LENGTH

N_PER = (20, 10, 8, 6, 3)
SPEEDS = (0.05, 0.04, 0.03, 0.02, 0.01)


def exact_q(i):
    d = syn.TABLE1_D[i]
    return physics.A2 * d ** 2 * N_PER[i] * SPEEDS[i] / LENGTH


@pytest.mark.parametrize("reader", ["mdanalysis", "numpy"])
def test_constant_speeds_give_exact_rates(run_factory, reader):
    run = run_factory()
    data = post_run(run, reader=reader)
    classes = syn.class_list(syn.TABLE1_D, N_PER)
    for i, row in enumerate(data["classes"]):
        assert row["n_grains"] == N_PER[i]
        assert row["q"] == pytest.approx(exact_q(i), rel=1e-7)
        scale = classes[i]["f0"] * np.sqrt((physics.SPECIFIC_GRAVITY - 1) * physics.GRAVITY
                                           * syn.TABLE1_D[i] ** 3)
        assert row["q_star"] == pytest.approx(exact_q(i) / scale, rel=1e-7)
        assert row["q_se"] == pytest.approx(0.0, abs=1e-12 * exact_q(i))
    assert data["window"]["steady"] is True
    assert data["window"]["n_frames"] == 40
    written = json.loads((run / "summary.json").read_text())
    assert written["classes"][0]["q"] == pytest.approx(exact_q(0), rel=1e-7)


def test_oscillating_speed_mean_and_time_series(run_factory):
    """u = U (1 + 0.5 sin(2 pi k / 8)) over whole periods: mean U; CSV has the series."""
    n_frames, u0 = 64, 0.02
    n = sum(N_PER)

    def velocity(step):
        k = step // 100
        v = np.zeros((n, 2))
        v[:, 0] = u0 * (1 + 0.5 * np.sin(2 * np.pi * k / 8))
        return v
    run = run_factory(n_frames=n_frames, velocity=velocity)
    data = post_run(run, window=(0.0, 1.0))
    d = np.repeat(syn.TABLE1_D, N_PER)
    cls = np.repeat(np.arange(5), N_PER)
    for i, row in enumerate(data["classes"]):
        expected = physics.A2 * np.sum(d[cls == i] ** 2) * u0 / LENGTH
        assert row["q"] == pytest.approx(expected, rel=1e-7)
        assert row["q_se"] > 0
    table = np.genfromtxt(run / "transport.csv", delimiter=",", names=True)
    assert len(table) == n_frames
    # frame 2: sin(pi/2) = 1 -> 1.5 U
    assert table["q_1"][2] == pytest.approx(1.5 * physics.A2 * np.sum(d[cls == 0] ** 2) * u0
                                            / LENGTH, rel=1e-7)
    assert table["time"][3] == pytest.approx(3 * 100 * 1e-5)


def test_given_window_selects_frames(run_factory):
    run = run_factory(n_frames=50)
    data = post_run(run, window=(0.01, 0.03))     # steps 1000..3000 -> frames 10..30
    assert data["window"]["method"] == "given"
    assert data["window"]["n_frames"] == 21
    assert data["window"]["t_start"] == pytest.approx(0.01)


def test_analysis_takes_its_source_and_records_frames_and_times(run_factory):
    """The AnalysisBase shape: source in __init__, frames and times recorded by the base class,
    results readable as a dict and as attributes; a window keeps only its frames."""
    from mbs.post import ClassTransport, DumpSource, load_run_info
    run = run_factory(n_frames=10)
    info = load_run_info(run)
    source = DumpSource(info.dump_path, info.dt)
    every = ClassTransport(info, source=source).run()
    steps = np.arange(10) * syn.DUMP_EVERY
    np.testing.assert_array_equal(every.frames, np.arange(10))
    np.testing.assert_allclose(every.times, steps * syn.DT, rtol=1e-12)
    assert every.results["q"] is every.results.q
    assert every.results.q[:, 0] == pytest.approx(exact_q(0), rel=1e-7)
    later = ClassTransport(info, window=(5 * syn.DUMP_EVERY * syn.DT, 1.0), source=source).run()
    np.testing.assert_array_equal(later.frames, np.arange(5, 10))
