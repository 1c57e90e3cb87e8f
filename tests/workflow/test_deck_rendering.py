"""Every shipped config renders plain decks that LAMMPS runs by hand (`lmp -in`)."""

import re

import pytest

from mbs.workflow.bed import box, placement
from mbs.io.datafile import read_data_atoms, write_data
from mbs.workflow.bed.box import bottom_positions
from mbs import installation, physics
from mbs.io.rundir import PackDir, RunDir
from mbs.workflow import config, packing, render

from mbs_cli import SHIPPED, lmp_by_hand, read_dump, read_thermo, short_config

MODES = config.CONTACT_MODES


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_rendered_run_deck_runs_by_hand(tmp_path, path, mode):
    cfg = short_config(path, mode)
    bed = box.resolve(cfg)
    types, positions = placement.random_placement(bed.config, bed.box)
    write_data(tmp_path / RunDir.BED, bed, types, positions, bottom_positions(bed.box))
    deck = render.render_run(bed, 0.1, str(path))
    (tmp_path / RunDir.DECK).write_text(deck)

    # every number is spelled out: no template syntax left, the contract's lines are there
    assert "{{" not in deck and "{%" not in deck
    assert f"plugin          load {installation.plugin_path()}" in deck
    assert "thermo_style    custom step time f_flow[1] f_flow[2] f_flow[3] f_flow[4] f_flow[5] ke" in deck
    assert ("dump            traj mobile custom 5 dump.lammpstrj id type radius x y z vx vy vz "
            "f_flow[1] f_flow[2] f_flow[3] f_flow[4]") in deck
    assert "lost error" in deck and "gravity" not in deck.replace("no fix gravity", "")
    n = len(cfg["bed"]["classes"])
    if mode == "hooke_history":
        assert "pair_style      gran/hooke/history" in deck
    else:
        coeffs = re.findall(r"^pair_coeff\s+(\d+) (\d+) hooke", deck, re.M)
        assert len(coeffs) == n * (n + 1) // 2 + n + 1   # every class pair, grain-bottom, bottom-bottom

    proc = lmp_by_hand(RunDir.DECK, tmp_path)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    log = (tmp_path / "log.lammps").read_text()
    assert "WARNING: fix mbs_flow" not in log           # rmass = rho (s + C_M) V holds
    rows = read_thermo(tmp_path / "log.lammps")
    assert rows[-1]["Step"] == 10
    assert rows[-1]["ustar"] == pytest.approx(
        physics.shear_velocity(0.1, config.mean_diameter(cfg)), rel=1e-5)
    frames = read_dump(tmp_path / RunDir.DUMP)
    assert sorted(frames) == [0, 5, 10]
    frame = frames[10]
    assert frame["columns"] == ["id", "type", "radius", "x", "y", "z", "vx", "vy", "vz",
                                "u_fluid", "v_fluid", "drag_u", "drag_v"]
    n_grains = sum(c["n"] for c in cfg["bed"]["classes"])
    assert len(frame["data"]) == n_grains and frame["data"][:, 1].max() == n


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_rendered_pack_deck_states_its_settling_limit(tmp_path, path):
    cfg = config.load(path)
    record = packing.prepare_pack(cfg, tmp_path, str(path))
    deck = (tmp_path / PackDir.DECK).read_text()
    assert "fix             flow mobile mbs_flow ustar 0 " in deck and "turbulence no" in deck
    assert f"variable        ke_tolerance equal {record.ke_tolerance:.8g}" in deck
    # the test is on every grain (max over grains of KE / (W d)), not on the mean
    assert "compute         ke_ratio mobile reduce max v_grain_ke_ratio" in deck
    assert 'if "${ke_ratio_max} < ${ke_tolerance}"' in deck
    atoms = read_data_atoms(tmp_path / PackDir.PLACEMENT)
    n = len(cfg["bed"]["classes"])
    assert (atoms["type"] <= n).sum() == sum(c["n"] for c in cfg["bed"]["classes"])
    assert (atoms["type"] == n + 1).sum() == record.geometry["bottom"]["n"]
