"""Runs outside the model's validity are marked suspect with the reason, never finished and ok:
grains held at the box top, a bed thinner than MIN_BED_LAYERS largest grains, fewer grains than
one layer of the surface band."""

import json

import numpy as np

from mbs.io import validity
from mbs.io.frame import GrainFrame
from mbs.post import post_run

from mbs_cli import QUICK, run_mbs


def _frame(y, d, top):
    n = len(y)
    z = np.zeros(n)
    return GrainFrame(step=100, box_lo=np.zeros(3), box_hi=np.array([0.03, top, 0.0]),
                      ids=np.arange(n), types=np.ones(n, int), diameter=np.asarray(d, float),
                      x=z, y=np.asarray(y, float), vx=z, vy=z, u_fluid=z, v_fluid=z,
                      drag_u=z, drag_v=z)


def test_bed_counts():
    quick = [{"d": 1.5e-3, "n": 80}, {"d": 2e-3, "n": 60}, {"d": 3e-3, "n": 30}]
    assert validity.bed_problems(quick, 2, 0.03) == []
    one = validity.bed_problems([{"d": 3e-3, "n": 1}], 2, 0.03)
    # one 3 mm disc over 30 mm: pi/4 (3 mm)^2 / 30 mm = 0.079 d thick; a row needs 10 grains
    assert "0.079 largest diameters thick" in one[0] and "needs 10" in one[1]
    # 3-D: 20 x 10 mm period of 3 mm spheres, one layer is ceil(6.67 * 3.33) = 23 grains
    assert "needs 23" in validity.bed_problems([{"d": 3e-3, "n": 20}], 3, 0.02, 0.01)[-1]


def test_grains_at_the_top():
    top = 0.1
    assert validity.top_problem(_frame([0.01, 0.05], [2e-3, 2e-3], top)) is None
    assert "1 grains reach the box top" in validity.top_problem(
        _frame([0.01, top - 1e-3], [2e-3, 2e-3], top))


def test_high_shear_run_is_suspect(tmp_path, quick_bed):
    """tau* = 50 on the quick bed: grains are thrown to the reflecting lid (0.138 m) within
    0.4 s; the run finishes but is suspect, the command says why and fails, post refuses it."""
    out = tmp_path / "t50"
    proc = run_mbs("run", QUICK, "--tau-star", "50", "--set", "run.spinup_time=0.1",
                   "--set", "run.run_time=0.3", "--set", "run.dump_time=0.002", "--bed", quick_bed,
                   "-o", out, check=False)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "suspect" in proc.stdout and "box top" in proc.stdout
    record = json.loads((out / "run.json").read_text())
    assert record["status"] == "finished" and record["validity"] == "suspect"
    assert any("box top" in r for r in record["validity_reasons"])
    summary = post_run(out)
    assert summary["ok"] is False and summary["validity"]["status"] == "suspect"


def test_one_grain_bed_is_suspect(tmp_path):
    out = tmp_path / "one"
    proc = run_mbs("run", QUICK, "--set", "bed.classes=[{d=3e-3,n=1}]", "--tau-star", "0.1",
                   "--set", "run.spinup_time=0", "--set", "run.run_time=0.02",
                   "--set", "run.dump_time=0.01", "-o", out, check=False)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    record = json.loads((out / "run.json").read_text())
    assert record["validity"] == "suspect"
    assert any("thinner than 2" in r for r in record["validity_reasons"])
    summary = post_run(out)
    assert summary["ok"] is False
    assert any("thinner than 2" in m["reason"] for m in summary["missing"])


def test_a_flow_shallower_than_ten_largest_grains_is_suspect(tmp_path):
    """flow.depth = 0.02 m over 3 mm grains: 6.7 largest diameters. A run recorded without the
    check (older run.json) is flagged by post."""
    assert validity.depth_problem(0.03, 3e-3) is None
    assert "6.7 largest diameters, shallower than 10" in validity.depth_problem(0.02, 3e-3)
    from mbs.post.synthetic import make_run
    run = make_run(tmp_path / "run", n_frames=20, config={"flow": {"depth": 0.02}})
    summary = post_run(run)
    assert summary["ok"] is False and summary["validity"]["status"] == "suspect"
    # the synthetic bed's largest class is 4.47 mm: 0.02 m is 4.5 of them
    assert any("4.5 largest diameters" in r for r in summary["validity"]["reasons"])
