"""Every shipped config, in every contact mode, renders a LIGGGHTS deck with the LAMMPS deck's
contact law pair by pair and the model's inertial masses, which LIGGGHTS runs by hand. The
rendering checks need no LIGGGHTS; the run is skipped (with the reason) when it is not built."""

import re
import subprocess

import numpy as np
import pytest

from mbs import engine, physics
from mbs.workflow import config, contacts, packing, render, stability

from mbs_cli import SHIPPED, read_dump, read_thermo
from test_deck_rendering import MODES, _short

LAMMPS_ONLY = ("plugin ", "colname", "ternary(", "wall/reflect", "atom_style      sphere",
               "comm_modify")


def _render(tmp_path, path, mode) -> tuple[dict, str]:
    cfg = _short(path, mode)
    stable, report = stability.with_stable_dt(cfg)
    geom = packing.geometry(stable)
    types, positions = packing.random_placement(stable, geom)
    packing.write_data(tmp_path / render.BED_DATA, stable, geom, types, positions)
    deck = render.render_run(stable, report, geom, 0.1, str(path), engine_name="liggghts")
    (tmp_path / render.RUN_DECK).write_text(deck)
    return stable, deck


def _table(deck: str, name: str) -> np.ndarray:
    line = re.search(rf"^fix\s+{name} all property/global {name} peratomtypepair (\d+) (.*)$",
                     deck, re.M)
    n = int(line.group(1))
    return np.array(line.group(2).split(), dtype=float).reshape(n, n)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_liggghts_deck_has_the_lammps_contact_law_and_masses(tmp_path, path, mode):
    cfg, deck = _render(tmp_path, path, mode)
    assert "{{" not in deck and "{%" not in deck
    commands = "\n".join(line for line in deck.splitlines() if not line.lstrip().startswith("#"))
    for word in LAMMPS_ONLY:
        assert word not in commands, word
    assert not re.search(r"^dump_modify.*\bdelay\b", commands, re.M)
    assert "pair_style      gran model hooke/stiffness tangential history absolute_damping on" in deck
    n_types = len(cfg["bed"]["classes"]) + 1
    tables = {name: _table(deck, name) for name in
              ("kn", "kt", "gamman_abs", "gammat_abs", "coefficientFriction")}
    for table in tables.values():
        assert table.shape == (n_types, n_types) and np.array_equal(table, table.T)
    gamma = contacts.hooke_history_coefficients(cfg)
    for p in contacts.pair_table(cfg):
        i, j = p.type_i - 1, p.type_j - 1
        assert tables["kn"][i, j] == pytest.approx(p.k_n, rel=1e-7)
        assert tables["kt"][i, j] == pytest.approx(p.k_s, rel=1e-7)
        assert tables["gamman_abs"][i, j] == pytest.approx(p.eta_n, rel=1e-7)
        assert tables["gammat_abs"][i, j] == pytest.approx(p.eta_s, rel=1e-7)
        assert tables["coefficientFriction"][i, j] == cfg["material"]["mu"]
        if mode == "hooke_history":      # LAMMPS damps with m_eff gamma: the same dashpot
            assert tables["gamman_abs"][i, j] == pytest.approx(p.m_eff * gamma["gamma_n"], rel=1e-7)
            assert tables["gammat_abs"][i, j] == pytest.approx(p.m_eff * gamma["gamma_t"], rel=1e-7)
    material = cfg["material"]
    for c in config.class_table(cfg):
        mass = re.search(rf"^set\s+type {c['type']} mass (\S+)", deck, re.M).group(1)
        assert float(mass) == pytest.approx(
            physics.inertial_mass(c["d"], s=material["s"], c_m=material["c_m"],
                                  rho=material["rho"]), rel=1e-7)


@pytest.mark.usefixtures("liggghts_built")
@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_liggghts_runs_the_rendered_deck_by_hand(tmp_path, path, mode):
    from mbs.workflow import liggghts
    cfg, _ = _render(tmp_path, path, mode)
    proc = subprocess.run(liggghts.command(render.RUN_DECK, 1, None, "log.liggghts"),
                          cwd=tmp_path, env=liggghts.environment(), capture_output=True,
                          text=True, timeout=300)
    log = (tmp_path / "log.liggghts").read_text()
    assert proc.returncode == 0 and "ERROR" not in log, log[-2000:]
    assert "WARNING: fix mbs_flow" not in log           # rmass = rho (s + C_M) V holds
    rows = read_thermo(tmp_path / "log.liggghts")
    assert rows[-1]["Step"] == 10
    assert rows[-1]["ustar"] == pytest.approx(
        physics.shear_velocity(0.1, config.mean_diameter(cfg)), rel=1e-5)
    frames = read_dump(tmp_path / render.DUMP_FILE)
    assert sorted(frames) == [0, 5, 10]
    assert frames[10]["columns"][-4:] == ["f_flow[1]", "f_flow[2]", "f_flow[3]", "f_flow[4]"]
    assert len(frames[10]["data"]) == sum(c["n"] for c in cfg["bed"]["classes"])
    assert sorted(p.name for p in tmp_path.glob(render.RESTART_PATTERN)) == ["run.10.restart"]
