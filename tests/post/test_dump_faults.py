"""A dump whose time series or values the run could not have written is never a result: each
fault is named in `messages` with the frame's timestep and the summary is not ok. Constructed
dumps (mbs.post.synthetic.make_run: 40 frames every 100 steps, steps 0 .. 3900) with one fault
each."""

import json
import math

import pytest

from mbs import physics
from mbs.cli import main
from mbs.io.dump import HEADER_LINES
from mbs.post import post_run
from mbs.post import synthetic as syn

N_PER = (20, 10, 8, 6, 3)
ATOMS = sum(N_PER)
COLUMNS = syn.DUMP_HEADER.split()


def _frames(run):
    lines = (run / "dump.lammpstrj").read_text().splitlines(keepends=True)
    per = ATOMS + HEADER_LINES
    return [lines[i:i + per] for i in range(0, len(lines), per)]


def _write(run, frames):
    (run / "dump.lammpstrj").write_text("".join(line for frame in frames for line in frame))


def _set(frame, atom, column, value):
    row = frame[HEADER_LINES + atom].split()
    row[COLUMNS.index(column)] = value
    frame[HEADER_LINES + atom] = " ".join(row) + "\n"


def _step(frame, step):
    frame[1] = f"{step}\n"


def _faults(data):
    return [text for text in data["messages"] if "dump.lammpstrj" in text]


def test_a_clean_dump_has_no_faults(run_factory):
    data = post_run(run_factory())
    assert data["ok"] and _faults(data) == []
    assert data["dump_checks"] == {"dump_interval": 100, "faults": []}


def test_duplicated_frame(run_factory):
    run = run_factory()
    frames = _frames(run)
    _write(run, frames[:16] + [list(frames[15])] + frames[16:])
    data = post_run(run)
    assert data["ok"] is False
    assert any("duplicated frame at step 1500" in text for text in _faults(data)), data["messages"]


def test_gap(run_factory):
    """A resume after a dump cut back: 13 frames missing between steps 900 and 2300."""
    run = run_factory()
    frames = _frames(run)
    _write(run, frames[:10] + frames[23:])
    data = post_run(run)
    assert data["ok"] is False
    assert any("gap at step 900 (13 frames missing before step 2300)" in text
               for text in _faults(data)), data["messages"]


def test_frames_out_of_order(run_factory):
    run = run_factory()
    frames = _frames(run)
    frames[5], frames[6] = frames[6], frames[5]
    _write(run, frames)
    data = post_run(run)
    assert data["ok"] is False
    assert any("frame out of order at step 500 (after step 600)" in text for text in _faults(data)), \
        data["messages"]


def test_uneven_spacing(run_factory):
    run = run_factory()
    frames = _frames(run)
    _step(frames[7], 750)
    _write(run, frames)
    data = post_run(run)
    assert data["ok"] is False
    assert any("frame not 100 steps after the one before at steps 750, 800 "
               "(150 steps after step 600)" in text for text in _faults(data)), \
        data["messages"]


@pytest.mark.parametrize("column, value", [("x", "nan"), ("vy", "inf"), ("vx", "-inf")])
def test_non_finite_values(run_factory, column, value):
    run = run_factory()
    frames = _frames(run)
    _set(frames[7], 3, column, value)
    _write(run, frames)
    data = post_run(run)
    assert data["ok"] is False
    assert any("non-finite position or velocity at step 700 (atom 4)" in text
               for text in _faults(data)), data["messages"]
    assert "NaN" not in (run / "summary.json").read_text()


@pytest.mark.parametrize("frame", [0, 9])
def test_negative_radius(run_factory, frame):
    run = run_factory()
    frames = _frames(run)
    _set(frames[frame], 2, "radius", "-0.000175")
    _write(run, frames)
    data = post_run(run)
    assert data["ok"] is False
    text = " ".join(_faults(data) + [m["reason"] for m in data["missing"]])
    assert f"radius <= 0 at step {frame * 100} (atom 3)" in text, data


def test_unknown_atom_type(run_factory):
    run = run_factory()
    frames = _frames(run)
    _set(frames[9], 0, "type", "9")
    _write(run, frames)
    data = post_run(run)
    assert data["ok"] is False
    assert any("unknown atom type at step 900 (atom 1, type 9; the run's types: 1, 2, 3, 4, 5)"
               in text for text in _faults(data)), data["messages"]


def test_one_grain_at_a_million_metres_per_second(run_factory, capsys):
    """The grain makes class 5's q* enormous; U(h) = u* (2.5 ln(h/k_s) + 8.5) at tau* 0.1 and
    h = 0.2 m over k_s = d_m bounds any grain's speed to 10 U(h)."""
    run = run_factory()
    frames = _frames(run)
    for k in (20, 21):
        _set(frames[k], ATOMS - 1, "vx", "1e6")
    _write(run, frames)
    info = json.loads((run / "run.json").read_text())
    surface = info["ustar"] * (2.5 * math.log(0.2 / info["d_m"]) + 8.5)
    assert physics.surface_velocity(info["ustar"], 0.2, info["d_m"]) == pytest.approx(surface)
    assert main(["post", str(run)]) == 1
    data = json.loads((run / "summary.json").read_text())
    assert data["ok"] is False
    limit = f"{10 * surface:.3g} m/s"
    assert any(f"speed above 10 U(h) = {limit} at steps 2000, 2100 (atom {ATOMS}, 1e+06 m/s)"
               in text for text in _faults(data)), data["messages"]
    assert "speed above 10 U(h)" in capsys.readouterr().err


def test_faults_are_counted_not_listed_without_end(run_factory):
    """Every frame duplicated: one message with the first steps and the count."""
    run = run_factory(n_frames=30)
    frames = _frames(run)
    _write(run, [f for frame in frames for f in (frame, list(frame))])
    data = post_run(run)
    [text] = [t for t in _faults(data) if "duplicated" in t]
    assert "duplicated frame at steps 0, 100, 200, 300, 400 and 25 more" in text
