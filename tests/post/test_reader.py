"""Both readers give the raw file's values in SI units, box origin included."""

import numpy as np
import pytest

from mbs.post import DumpSource, read_thermo
from mbs.io.dump import scan_dump
from mbs.post import synthetic as syn


def raw_frames(path, n_atoms):
    """The file's numbers by hand (no shared code with the readers)."""
    lines = path.read_text().splitlines()
    per = n_atoms + 9
    out = []
    for k in range(len(lines) // per):
        block = lines[k * per:(k + 1) * per]
        lo = np.array([float(block[5 + j].split()[0]) for j in range(3)])
        table = np.array([[float(v) for v in line.split()] for line in block[9:]])
        out.append((int(block[1]), lo, table))
    return out


@pytest.fixture
def offset_run(run_factory):
    # box origin far from zero, so the MDAnalysis shift matters
    return run_factory(box_lo=(-0.02, 0.001, -1e-3), box_hi=(0.03, 0.05, 1e-3), n_frames=5)


def test_mdanalysis_positions_velocities_match_raw_file(offset_run):
    dump = offset_run / "dump.lammpstrj"
    source = DumpSource(dump, dt=1e-5, reader="mdanalysis")
    raw = raw_frames(dump, scan_dump(dump).n_atoms)
    for (_, frame), (step, lo, table) in zip(source.frames(), raw):
        assert frame.step == step
        assert frame.time == pytest.approx(step * 1e-5)
        np.testing.assert_allclose(frame.box_lo, lo)
        # float32 positions: absolute error below 1e-8 m at these coordinates
        np.testing.assert_allclose(frame.x, table[:, 3], atol=1e-8, rtol=0)
        np.testing.assert_allclose(frame.y, table[:, 4], atol=1e-8, rtol=0)
        # no unit conversion of velocities (m/s in, m/s out)
        np.testing.assert_allclose(frame.vx, table[:, 6], rtol=1e-6)
        np.testing.assert_allclose(frame.diameter, 2 * table[:, 2], rtol=1e-12)
        assert frame.length == pytest.approx(0.05)


def test_numpy_and_mdanalysis_readers_agree(offset_run):
    dump = offset_run / "dump.lammpstrj"
    a = list(DumpSource(dump, 1e-5, "mdanalysis").frames())
    b = list(DumpSource(dump, 1e-5, "numpy").frames())
    assert len(a) == len(b) == 5
    for (_, fa), (_, fb) in zip(a, b):
        np.testing.assert_array_equal(fa.ids, fb.ids)
        np.testing.assert_array_equal(fa.types, fb.types)
        np.testing.assert_allclose(fa.y, fb.y, atol=1e-8, rtol=0)
        np.testing.assert_allclose(fa.vx, fb.vx, rtol=1e-6)


def test_frame_selection_and_single_frame(offset_run):
    source = DumpSource(offset_run / "dump.lammpstrj", 1e-5, "numpy")
    assert [i for i, _ in source.frames(1, 5, 2)] == [1, 3]
    assert source.frame(-1).step == 400


def test_log_reader_joins_blocks(tmp_path):
    path = tmp_path / "log.lammps"
    syn.write_log(path, [{"Step": np.array([0, 100, 200]), "y_b": np.array([1.0, 2.0, 3.0])},
                         {"Step": np.array([200, 300]), "y_b": np.array([3.5, 4.0]),
                          "k_s": np.array([0.1, 0.2])}])
    thermo = read_thermo(path)
    np.testing.assert_array_equal(thermo["Step"], [0, 100, 200, 300])
    np.testing.assert_array_equal(thermo["y_b"], [1.0, 2.0, 3.5, 4.0])   # repeated step: later block
    assert np.isnan(thermo["k_s"][0]) and thermo["k_s"][3] == 0.2
