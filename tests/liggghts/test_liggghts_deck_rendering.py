"""Every shipped config, in every contact mode, renders a LIGGGHTS deck with the LAMMPS deck's
contact law pair by pair and the model's inertial masses, which LIGGGHTS runs by hand to the
LAMMPS deck's numbers. The rendering checks need no LIGGGHTS; the run is skipped (with the
reason) when it is not built."""

import re
import shutil
import subprocess

import numpy as np
import pytest

from mbs.workflow.bed import box, placement
from mbs.io.datafile import write_data
from mbs.workflow.bed.box import bottom_positions
from mbs import physics
from mbs.io.rundir import RunDir
from mbs.workflow import config, contacts, render

from mbs_cli import SHIPPED, lmp_by_hand, read_dump, read_thermo, short_config

MODES = config.CONTACT_MODES

LAMMPS_ONLY = ("plugin ", "colname", "ternary(", "wall/reflect", "atom_style      sphere",
               "comm_modify")


def _render(tmp_path, path, mode) -> tuple[dict, str]:
    tmp_path.mkdir(parents=True, exist_ok=True)
    cfg = short_config(path, mode)
    bed = box.resolve(cfg)
    types, positions = placement.random_placement(bed.config, bed.box)
    write_data(tmp_path / RunDir.BED, bed, types, positions, bottom_positions(bed.box))
    deck = render.render_run(bed, 0.1, str(path), engine_name="liggghts")
    (tmp_path / RunDir.DECK).write_text(deck)
    return bed.config, deck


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
        assert tables["kt"][i, j] == pytest.approx(p.k_t, rel=1e-7)
        assert tables["gamman_abs"][i, j] == pytest.approx(p.eta_n, rel=1e-7)
        assert tables["gammat_abs"][i, j] == pytest.approx(p.eta_t, rel=1e-7)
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
def test_liggghts_runs_the_rendered_deck_by_hand_as_lammps_does(tmp_path, path, mode):
    """10 steps from the random placement (no contact yet): the same forcing on the same masses,
    so both engines give the same bed level and the same grain positions, to rounding."""
    from mbs.engines import liggghts
    cfg, _ = _render(tmp_path / "lig", path, mode)
    (tmp_path / "lmp").mkdir()
    shutil.copy(tmp_path / "lig" / RunDir.BED, tmp_path / "lmp" / RunDir.BED)
    (tmp_path / "lmp" / RunDir.DECK).write_text(
        render.render_run(box.resolve(cfg), 0.1, str(path)))
    proc = subprocess.run(liggghts.command(RunDir.DECK, 1, None, "log.liggghts"),
                          cwd=tmp_path / "lig", env=liggghts.environment(), capture_output=True,
                          text=True, timeout=300)
    log = (tmp_path / "lig" / "log.liggghts").read_text()
    assert proc.returncode == 0 and "ERROR" not in log, log[-2000:]
    assert "WARNING: fix mbs_flow" not in log           # rmass = rho (s + C_M) V holds
    assert lmp_by_hand(RunDir.DECK, tmp_path / "lmp").returncode == 0
    lig, lmp = (read_thermo(tmp_path / name) for name in ("lig/log.liggghts", "lmp/log.lammps"))
    assert [r["Step"] for r in lig] == [r["Step"] for r in lmp] and lig[-1]["Step"] == 10
    for a, b in zip(lig, lmp):
        for column in ("y_b", "k_s", "y_top", "ustar", "n_surf", "KinEng"):
            assert a[column] == pytest.approx(b[column], rel=1e-7, abs=1e-300), column   # printed digits
    frames = {name: read_dump(tmp_path / name / RunDir.DUMP) for name in ("lig", "lmp")}
    assert sorted(frames["lig"]) == sorted(frames["lmp"]) == [0, 5, 10]
    assert frames["lig"][10]["columns"][-4:] == ["f_flow[1]", "f_flow[2]", "f_flow[3]", "f_flow[4]"]
    # every column, the fix's fluid velocities and drag included, to the dump's 6 significant
    # digits: values that agree to rounding may print one unit apart in the last digit (on beds of
    # thousands of grains some always do), so the bound is one unit of that digit; under rans the
    # two builds (own compilers' flags) round the fluid column's sums and solve differently, so a
    # force agrees to the round-off of its column's largest: drag_v, nearly cancelled (7e-10 N
    # beside drag_u's 9e-5 N), moves in its sixth digit, by up to 2.4e-12 of that column's
    # largest value on the shipped beds; 1e-11 of it on top
    lig10, lmp10 = frames["lig"][10]["data"], frames["lmp"][10]["data"]
    unit = 10.0 ** (np.floor(np.log10(np.maximum(np.abs(lmp10), 1e-300))) - 5)
    largest = np.abs(lmp10).max(axis=0)
    assert np.all(np.abs(lig10 - lmp10) <= 1.000001 * unit + 1e-11 * largest)
    assert sorted(p.name for p in (tmp_path / "lig").glob(RunDir.RESTARTS)) == ["run.10.restart"]
