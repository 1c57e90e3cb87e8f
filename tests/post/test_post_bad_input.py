"""Bad input gives a clear message and a summary.json that says what is missing and why."""

import json

import numpy as np
import pytest

from mbs import physics
from mbs.cli import main
from mbs.post import post_run
from mbs.post import synthetic as syn

N_PER = (20, 10, 8, 6, 3)


def summary_of(run):
    return json.loads((run / "summary.json").read_text())


def test_missing_dump(run_factory, capsys):
    run = run_factory()
    (run / "dump.lammpstrj").unlink()
    assert main(["post", str(run)]) == 1
    data = summary_of(run)
    assert data["ok"] is False
    assert any("not found" in m["reason"] for m in data["missing"])
    assert "not found" in capsys.readouterr().err


def test_not_a_run_dir(tmp_path, capsys):
    assert main(["post", str(tmp_path)]) == 1
    assert "no run.json" in capsys.readouterr().err


def test_truncated_dump_uses_complete_frames(run_factory):
    run = run_factory(n_frames=30)
    path = run / "dump.lammpstrj"
    text = path.read_bytes()
    per_frame = len(text) // 30
    path.write_bytes(text[:int(per_frame * 29.5)])         # half of frame 30 is gone
    data = post_run(run)
    assert data["ok"] and data["dump_truncated"] is True and data["n_frames"] == 29
    assert any("truncated" in m for m in data["messages"])
    q1 = physics.A2 * syn.TABLE1_D[0] ** 2 * N_PER[0] * 0.05 / syn.LENGTH
    assert data["classes"][0]["q"] == pytest.approx(q1, rel=1e-7)


def test_dump_truncated_inside_first_frame(run_factory):
    run = run_factory(n_frames=3)
    path = run / "dump.lammpstrj"
    path.write_bytes(path.read_bytes()[:500])
    data = post_run(run)
    assert data["ok"] is False and "no complete frame" in data["missing"][0]["reason"]


def test_never_steady(run_factory):
    n = sum(N_PER)

    def accelerating(step):            # speed grows linearly for the whole run
        v = np.zeros((n, 2))
        v[:, 0] = 1e-4 * step
        return v
    run = run_factory(n_frames=60, velocity=accelerating)
    data = post_run(run)
    assert data["window"]["steady"] is False
    assert all(row["q"] is None and row["q_star"] is None for row in data["classes"])
    reasons = [m["reason"] for m in data["missing"] if m["quantity"].startswith("q, q* of class")]
    assert len(reasons) == 5 and all("steady" in r for r in reasons)
    text = (run / "summary.json").read_text()
    assert "NaN" not in text


def test_class_with_no_grains(run_factory):
    classes = syn.class_list(syn.TABLE1_D, N_PER) + [{"type": 6, "d": 6e-3, "n": 0, "f0": 0.0}]
    run = run_factory(run_classes=classes)
    data = post_run(run)
    assert data["ok"]
    empty = data["classes"][5]
    assert empty["n_grains"] == 0 and empty["q"] is None
    assert any("no grains" in m["reason"] and "class 6" in m["quantity"] for m in data["missing"])
    assert data["classes"][0]["q"] == pytest.approx(
        physics.A2 * syn.TABLE1_D[0] ** 2 * N_PER[0] * 0.05 / syn.LENGTH, rel=1e-7)
    # CSV: empty cells, not NaN
    assert "nan" not in (run / "classes.csv").read_text().lower()


def test_atom_count_changes(run_factory):
    run = run_factory(n_frames=4)
    path = run / "dump.lammpstrj"
    lines = path.read_text().splitlines(keepends=True)
    per = sum(N_PER) + 9
    frame2 = lines[per:2 * per]
    frame2[3] = f"{sum(N_PER) - 1}\n"
    del frame2[-1]
    path.write_text("".join(lines[:per] + frame2 + lines[2 * per:]))
    for reader in ("numpy", "mdanalysis"):
        data = post_run(run, reader=reader)
        assert data["ok"] is False
        assert any("atom count" in m["reason"] for m in data["missing"]), reader


def test_diameter_matching_no_class(run_factory):
    classes = syn.class_list(syn.TABLE1_D[:4], N_PER[:4])   # class 5 missing from run.json
    data = post_run(run_factory(run_classes=classes))
    assert data["ok"] is False and "match no class" in data["missing"][0]["reason"]


@pytest.mark.parametrize("window", [("5", "6"), ("0.04", "0.05"), ("0.0395", "1")])
def test_a_window_outside_the_frames_is_refused(run_factory, capsys, window):
    """The frames run from 0 to 0.039 s (40 frames, 100 steps of 1e-5 s apart)."""
    run = run_factory()
    assert main(["post", str(run)]) == 0
    before = (run / "summary.json").read_bytes()
    capsys.readouterr()
    assert main(["post", str(run), "--window", *window]) == 2
    err = capsys.readouterr().err
    assert f"--window {window[0]} {window[1]}" in err and "0 to 0.039 s" in err, err
    assert (run / "summary.json").read_bytes() == before


def test_a_window_overlapping_the_frames_is_used(run_factory):
    data = post_run(run_factory(), window=(0.02, 6.0))
    assert data["window"]["t_start"] == pytest.approx(0.02)
    assert data["window"]["t_end"] == pytest.approx(0.039)
