"""mbs drives a LAMMPS it did not install: MBS_LMP names a binary (here the LAMMPS 29 Sep 2021
of Debian's source package with fix mbs_flow compiled in-tree, tools/build_lammps.py), the
decks then load no plugin, and the physics is the fix's: terminal settling velocity on 2 ranks.
The wheel's own lmp named the same way lacks the in-tree fix, so the decks load the plugin."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from mbs import physics

from mbs_cli import QUICK, run_mbs

DIAMETERS = [1.68e-3, 4.47e-3]

SETTLE = """units si
dimension 2
atom_style sphere
atom_modify map array
boundary p p p
region box block 0 0.1 0 1.0 -0.001 0.001
create_box 1 box
create_atoms 1 single 0.02 0.9 0 units box
create_atoms 1 single 0.07 0.9 0 units box
set atom 1 diameter {d0} density 3150
set atom 2 diameter {d1} density 3150
fix flow all mbs_flow ustar 0 fluid loglaw turbulence no
fix move all nve/sphere
fix plane all enforce2d
pair_style zero 0.01
pair_coeff * *
comm_modify cutoff 0.02
timestep 1.0e-4
variable vy1 equal vy[1]
variable vy2 equal vy[2]
run 15000
print "vy ${{vy1}} ${{vy2}}"
"""


def env_with(**extra) -> dict:
    return {**os.environ, **extra}


def test_info_names_the_lammps_and_how_the_fix_gets_in(in_tree_lmp):
    info = json.loads(run_mbs("info", "--json", env=env_with(MBS_LMP="in-tree")).stdout)
    assert info["lmp"] == str(in_tree_lmp) and info["lammps"] == "binary (subprocess)"
    assert info["lammps_version"] == "29 Sep 2021 - Update 2"
    assert info["fix"] == "in-tree" and info["plugin"] is None
    assert info["names_columns"] is False          # no thermo_modify colname before mid-2022
    wheel_lmp = Path(sys.prefix) / "bin" / "lmp"
    info = json.loads(run_mbs("info", "--json", env=env_with(MBS_LMP=str(wheel_lmp))).stdout)
    assert info["fix"] == "plugin" and info["plugin"].endswith("mbsflowplugin.so")
    assert info["lammps_version"].startswith("22 Jul 2025")
    default = json.loads(run_mbs("info", "--json").stdout)
    assert default["lammps"] == "wheel module (in-process)" and default["fix"] == "plugin"


def test_in_tree_fix_settles_grains_at_the_analytic_velocity_on_two_ranks(in_tree_lmp, tmp_path):
    (tmp_path / "in.settle").write_text(SETTLE.format(d0=DIAMETERS[0], d1=DIAMETERS[1]))
    record = json.loads((Path(in_tree_lmp).parents[2] / "lammps.json").read_text())
    r = subprocess.run([record["mpirun"], "-np", "2", str(in_tree_lmp), "-in", "in.settle",
                        "-log", "none"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert "on 2 procs" in r.stdout
    line = next(ln for ln in r.stdout.splitlines() if ln.startswith("vy "))
    for d, vy in zip(DIAMETERS, map(float, line.split()[1:])):
        assert -vy == pytest.approx(physics.settling_velocity(d), rel=0.01), f"d = {d}"


def test_mbs_run_with_the_in_tree_lammps(in_tree_lmp, tmp_path):
    """A whole pack + run through MBS_LMP=in-tree: the run finishes, records the binary and
    no plugin, and its outputs carry the columns mbs post reads (renamed after the run)."""
    out = tmp_path / "run"
    run_mbs("run", QUICK, "--tau-star", "0.3", "--set", "run.spinup_time=0.05",
            "--set", "run.run_time=0.1", "-o", out, env=env_with(MBS_LMP="in-tree"), timeout=600)
    record = json.loads((out / "run.json").read_text())
    assert record["status"] == "finished" and record["lmp"] == str(in_tree_lmp)
    assert record["plugin"] is None and record["lammps_version"] == "29 Sep 2021 - Update 2"
    assert "plugin          load" not in (out / "in.run").read_text()
    head = (out / "dump.lammpstrj").read_text().split("ITEM: ATOMS", 2)[1].splitlines()[0]
    assert head.split()[-4:] == ["u_fluid", "v_fluid", "drag_u", "drag_v"]
    post = run_mbs("post", out, check=False)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "finished" and summary["n_frames"] > 0, post.stdout
