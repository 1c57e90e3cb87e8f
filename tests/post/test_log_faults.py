"""The bed numbers from log.lammps (y_b0, y_b_final, k_s_final, y_b_rise) come from a log that
covers what they are taken over and whose every thermo row parses; otherwise they are null with
the reason, and the summary is not ok. Constructed logs: 40 thermo rows at the dump's 40 frames
(steps 0 .. 3900), y_b rising linearly from 6 to 7 mm."""

import numpy as np
import pytest

from mbs.io.thermo import read_thermo, thermo_blocks
from mbs.post import post_run
from mbs.post import synthetic as syn

STEPS = np.arange(40) * syn.DUMP_EVERY
Y_B = 0.006 + 0.001 * STEPS / STEPS[-1]
LOG_QUANTITIES = ("y_b_final", "k_s_final", "y_b_rise_window_over_dm")


@pytest.fixture
def run(run_factory):
    run = run_factory()
    syn.write_log(run / "log.lammps", [{"Step": STEPS, "Time": STEPS * syn.DT, "y_b": Y_B,
                                        "k_s": np.full(40, 0.003)}])
    return run


def _lines(run):
    return (run / "log.lammps").read_text().splitlines(keepends=True)


def _row_line(run, step):
    """0-based index of the thermo row of `step`."""
    return next(i for i, line in enumerate(_lines(run)) if line.split()[:1] == [f"{step}"])


def _reasons(data):
    return {m["quantity"]: m["reason"] for m in data["missing"]}


def test_a_whole_log_gives_the_bed_numbers(run):
    data = post_run(run)
    assert data["ok"], data["missing"]
    bed = data["bed"]
    assert bed["y_b0"] == pytest.approx(0.006) and bed["y_b_final"] == pytest.approx(0.007)
    assert bed["y_b_rise_source"] == "log.lammps y_b over the window"


def test_a_log_cut_to_a_third(run):
    path = run / "log.lammps"
    text = path.read_bytes()
    path.write_bytes(text[:len(text) // 3])            # mid-row: the cut a kill leaves
    last = int(read_thermo(path)["Step"][-1])
    assert last < 1500
    data = post_run(run)
    assert data["ok"] is False
    assert all(data["bed"][q] is None for q in LOG_QUANTITIES), data["bed"]
    assert data["bed"]["y_b0"] == pytest.approx(0.006)          # its first row is still there
    reasons = _reasons(data)
    why = f"log.lammps ends at step {last}, before the dump's last frame (step 3900)"
    assert why in reasons["y_b_final, k_s_final from the log"]
    assert "does not cover the window" in reasons["y_b_rise from the log"]
    assert any(why in text for text in data["messages"])


@pytest.mark.parametrize("garbage", ["1500 0.015 0.00@#5 0.003", "1500 0.015",
                                     "\x00\x00\x00 x3fq", "garbage after a run"])
def test_one_garbage_thermo_row(run, garbage):
    lines = _lines(run)
    k = _row_line(run, 1500)
    lines[k] = garbage + "\n"
    (run / "log.lammps").write_text("".join(lines))
    data = post_run(run)
    assert data["ok"] is False
    assert all(data["bed"][q] is None for q in LOG_QUANTITIES), data["bed"]
    assert data["bed"]["y_b0_source"] == "first dump frame"
    why = f"log.lammps: line {k + 1} is not a thermo row of the table above it"
    assert any(why in text for text in data["messages"]), data["messages"]
    assert all(why in reason for q, reason in _reasons(data).items() if "log" in q)


def test_a_warning_inside_a_table_is_not_a_fault(run):
    """LAMMPS prints warnings between thermo rows; the rows after one belong to the table."""
    lines = _lines(run)
    k = _row_line(run, 1500)
    lines.insert(k, "WARNING: Too many neighbors (src/neighbor.cpp:100)\n")
    (run / "log.lammps").write_text("".join(lines))
    data = post_run(run)
    assert data["ok"], data["missing"]
    assert data["bed"]["y_b_final"] == pytest.approx(0.007)


def test_a_killed_runs_cut_off_last_row_is_no_fault():
    lines = ["Step Time y_b\n", "0 0 0.006\n", "100 0.001 0.0061\n", "200 0.00"]
    bad = []
    blocks = thermo_blocks(lines, bad)
    assert bad == [] and [row[0] for row in blocks[0][1]] == [0, 100]
    bad = []
    thermo_blocks(lines[:3] + ["200 0.00\n", "300 0.003 0.0063\n"], bad)
    assert bad == [(4, "200 0.00")]
