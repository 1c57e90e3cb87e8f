"""The shipped 3-D config end to end on real LAMMPS: `mbs run inputs/quick3d.toml --tau-star 0.3`
then `mbs post` with the window it detects, and the per-class transport per unit width it
reports recomputed from the raw dump text with numpy alone (no project code):
q_i = (1/(L W)) sum pi/6 d^3 u over the reported window. The run as shipped (4 s of flow, 2 s
of it spin-up) takes 35 s of one core."""

import json
import math

import numpy as np
import pytest

from mbs.workflow.render import INPUTS_DIR

from mbs_cli import run_mbs

QUICK3D = INPUTS_DIR / "quick3d.toml"


def raw_transport(dump_text: str, diameters: list[float], dt: float, t0: float, t1: float):
    """(times, per-class q per frame) of the frames with t0 <= step dt <= t1, from the dump's
    text."""
    lines = dump_text.splitlines()
    times, rates, i = [], [], 0
    while i < len(lines):
        step, n = int(lines[i + 1]), int(lines[i + 3])
        bounds = [list(map(float, lines[i + 5 + k].split()[:2])) for k in range(3)]
        columns = lines[i + 8].split()[2:]
        table = np.array([row.split() for row in lines[i + 9:i + 9 + n]], dtype=float)
        i += 9 + n
        if not (t0 - 1e-9 <= step * dt <= t1 + 1e-9):
            continue
        d = 2.0 * table[:, columns.index("radius")]
        u = table[:, columns.index("vx")]
        area = (bounds[0][1] - bounds[0][0]) * (bounds[1][1] - bounds[1][0])
        times.append(step * dt)
        rates.append([np.sum((math.pi / 6.0 * d ** 3 * u)[np.isclose(d, di, rtol=1e-6)]) / area
                      for di in diameters])
    return np.array(times), np.array(rates)


@pytest.fixture(scope="module")
def run3d(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("quick3d") / "run"
    run_mbs("run", QUICK3D, "--tau-star", "0.3", "-o", run_dir, timeout=900)
    run_mbs("post", run_dir)
    return run_dir


def test_three_d_run_posts_with_z_vertical(run3d):
    info = json.loads((run3d / "run.json").read_text())
    summary = json.loads((run3d / "summary.json").read_text())
    assert info["domain"]["dimension"] == 3 and summary["dimension"] == 3
    # the bed level from the dump's z agrees with the fix's own y_b (the log) to a grain size
    y_b_dump = summary["surface"]["y_b_window_mean"]
    y_b_log = summary["bed"]["y_b_final"]
    assert abs(y_b_dump - y_b_log) < max(c["d"] for c in info["classes"])
    # f0 by volume
    volume = [c["n"] * c["d"] ** 3 for c in info["classes"]]
    for c, v in zip(info["classes"], volume):
        assert c["f0"] == pytest.approx(v / sum(volume), rel=1e-12)


def test_three_d_transport_matches_a_plain_reading_of_the_dump(run3d):
    info = json.loads((run3d / "run.json").read_text())
    summary = json.loads((run3d / "summary.json").read_text())
    window = summary["window"]
    # the shipped run reaches a steady window after its spin-up, found by mbs post itself
    assert summary["ok"] and window["steady"] and window["method"] == "spinup+MSER-5"
    assert window["t_start"] >= info["spinup_time"] - 1e-9
    diameters = [c["d"] for c in sorted(info["classes"], key=lambda c: c["d"])]
    times, q = raw_transport((run3d / "dump.lammpstrj").read_text(), diameters, info["dt"],
                             window["t_start"], window["t_end"])
    assert len(times) == window["n_frames"] >= 16
    # the per-frame series mbs post wrote, over the reported window
    series = np.genfromtxt(run3d / "transport.csv", delimiter=",", names=True)
    inside = (series["time"] >= window["t_start"] - 1e-9) & (series["time"] <= window["t_end"] + 1e-9)
    np.testing.assert_allclose(series["time"][inside], times, rtol=1e-12)
    for i in range(len(diameters)):
        np.testing.assert_allclose(series[f"q_{i + 1}"][inside], q[:, i], rtol=1e-6, atol=1e-15)
    # every class's window mean, as reported, to rounding
    rows = sorted(summary["classes"], key=lambda c: c["d"])
    assert [row["d"] for row in rows] == diameters
    for row, expected in zip(rows, q.mean(axis=0)):
        assert row["q"] == pytest.approx(expected, rel=1e-9)
    assert np.all(q.mean(axis=0) > 0.0)     # at tau* = 0.3 every class moves
