"""Surface shares of constructed beds with known answers, the sorting check, and the settling
method on real LAMMPS: with packing.settle = alike every class falls at one terminal speed."""

import logging
import math

import numpy as np
import pytest

from mbs.workflow.bed import box
from mbs.io.datafile import write_data
from mbs import physics
from mbs.io.rundir import PackDir
from mbs.workflow import config, packing, render
from mbs.surface_shares import solid_shares, top_shares
from mbs.workflow.sorting import SortedBed, bed_shares, check_sorting, sorted_classes

from mbs_cli import QUICK


def test_a_fine_on_each_of_two_coarse_discs_owns_its_own_width_from_above():
    # five touching coarse discs (d 2) over a 10-long period, a fine disc (d 1) resting on top of
    # two of them: from above the fines own 2 x 1 of the 10
    types = np.array([2] * 5 + [1, 1])
    diameters = np.array([2.0] * 5 + [1.0, 1.0])
    positions = np.array([[1 + 2 * k, 1.0] for k in range(5)] + [[3.0, 2.5], [7.0, 2.5]])
    top = top_shares(types, diameters, positions, 2, 10.0)
    assert top == pytest.approx([0.2, 0.8], abs=0.01)
    # the discs' solid shares: 2 x pi/4 of fines against 5 x pi of coarse
    assert solid_shares(types, diameters, 2, 2) == pytest.approx([2 / 22, 20 / 22])


def test_a_fine_under_a_coarse_disc_is_not_seen_and_the_period_wraps():
    # a coarse disc across the periodic end (centre x = 0) covers [-1, 1] and [9, 10]; a fine
    # disc right below it is hidden; a fine elsewhere alone covers its own width
    types = np.array([2, 1, 1])
    diameters = np.array([2.0, 1.0, 1.0])
    positions = np.array([[0.0, 3.0], [0.2, 1.0], [5.0, 1.0]])
    top = top_shares(types, diameters, positions, 2, 10.0)
    assert top == pytest.approx([1 / 3, 2 / 3], abs=0.01)      # of the 3 covered units


def test_in_3d_a_sphere_on_a_sphere_owns_its_disc_of_the_plan():
    types = np.array([2, 1])
    diameters = np.array([2.0, 1.0])
    positions = np.array([[5.0, 5.0, 1.0], [5.0, 5.0, 2.5]])
    top = top_shares(types, diameters, positions, 2, 10.0, 10.0)
    assert top == pytest.approx([0.25, 0.75], abs=0.01)        # (pi/4) / pi of the covered plan


def _veneer_bed():
    """A quick-config bed whose top layer is all fines over coarse grains (a sorted bed)."""
    cfg = config.load(QUICK)
    rows = []
    for k in range(10):                                 # coarse row (class 3, 3 mm)
        rows.append((3, 3.0e-3, 1.5e-3 + 3.0e-3 * k, 3.0e-3))
    for k in range(20):                                 # fines on top (class 1, 1.5 mm)
        rows.append((1, 1.5e-3, 0.75e-3 + 1.5e-3 * k, 5.25e-3))
    for k in range(5):                                  # class 2 at the bottom
        rows.append((2, 2.0e-3, 1.0e-3 + 6.0e-3 * k, 1.0e-3))
    atoms = np.array([(i + 1, t, d, x, y, 0.0) for i, (t, d, x, y) in enumerate(rows)],
                     dtype=[("id", int), ("type", int), ("diameter", float), ("x", float),
                            ("y", float), ("z", float)])
    return cfg, atoms


def test_a_veneer_of_fines_is_named_sorted_warned_or_refused(caplog):
    cfg, atoms = _veneer_bed()
    shares = bed_shares(cfg, atoms)
    assert [s["top"] for s in shares] == pytest.approx([1.0, 0.0, 0.0], abs=0.01)
    # band: centres within d_max = 3 mm below the highest (5.25 mm): fines and the coarse row
    fines, coarse = 20 * 1.5 ** 2, 10 * 3.0 ** 2
    assert [s["band"] for s in shares] == pytest.approx(
        [fines / (fines + coarse), 0.0, coarse / (fines + coarse)])
    assert sum(s["bulk"] for s in shares) == pytest.approx(1.0)
    assert [s["class"] for s in sorted_classes(shares, 2.0, "top")] == [1, 2, 3]
    # the band share: fines 0.31 of the band against 0.31 of the bed, class 2 absent from it
    assert [s["class"] for s in sorted_classes(shares, 2.0, "band")] == [2]
    with caplog.at_level(logging.WARNING, logger="mbs.workflow.sorting"):
        found = check_sorting(cfg, shares, "constructed bed")
    assert [s["class"] for s in found] == [2]
    assert "class 2 (2 mm)" in caplog.text
    refusing = config.load(QUICK, ['packing.on_sorted="refuse"', 'packing.sorted_share="top"'])
    with pytest.raises(SortedBed, match="class 1 .1.5 mm."):
        check_sorting(refusing, shares, "constructed bed")
    lenient = config.load(QUICK, ["packing.sorted_factor=1e9", 'packing.sorted_share="top"'])
    assert check_sorting(lenient, [s for s in shares if s["top"] > 0], "constructed bed") == []


def _free_fall_speeds(tmp_path, method: str) -> tuple[dict, dict]:
    """Vertical speed of one isolated grain of each quick class after 0.2 s of free fall in the
    pack deck, and the config it ran with."""
    cfg = config.load(QUICK, [f'packing.settle="{method}"', "packing.check_time=0.1",
                              "packing.max_time=0.2"])
    packing.prepare_pack(cfg, tmp_path)
    bed = box.resolve(cfg)
    stable, geom = bed.config, bed.box
    classes = config.class_table(stable)
    types = np.array([c["type"] for c in classes])
    # far apart, high in the box: 0.2 s at < 0.4 m/s falls < 80 mm, the column top is above that
    positions = np.array([[(0.2 + 0.3 * k) * geom["length"], geom["top"] - 0.01, 0.0]
                          for k in range(len(classes))])
    write_data(tmp_path / PackDir.PLACEMENT, bed, types, positions, box.bottom_positions(geom))
    packing.execute_pack(tmp_path)
    speeds = {}
    lines = (tmp_path / PackDir.BED).read_text().splitlines()
    for line in lines[lines.index("Velocities") + 2:]:
        if not line.strip():
            break
        atom_id, _, vy = line.split()[:3]
        speeds[int(atom_id)] = -float(vy)
    return {c["type"]: speeds[k + 1] for k, c in enumerate(classes)}, stable


def test_settling_alike_gives_every_class_one_terminal_speed(tmp_path):
    speeds, cfg = _free_fall_speeds(tmp_path / "alike", "alike")
    alike = render.settle_alike(box.resolve(cfg))
    # v(t) = v_t (1 - exp(-rate t)) from rest, the same for every class
    expected = alike["speed"] * (1.0 - math.exp(-alike["rate"] * 0.2))
    assert alike["speed"] == pytest.approx(physics.settling_velocity(1.5e-3))
    for v in speeds.values():
        assert v == pytest.approx(expected, rel=1e-3)


def test_settling_by_drag_lets_the_larger_grains_fall_faster(tmp_path):
    speeds, _ = _free_fall_speeds(tmp_path / "drag", "drag")
    # quadratic drag: terminal speed sqrt(d), reached within 0.2 s by these grains
    for t, d in ((1, 1.5e-3), (2, 2.0e-3), (3, 3.0e-3)):
        assert speeds[t] == pytest.approx(physics.settling_velocity(d), rel=0.02)
