"""End to end on real LAMMPS: pack the quick bed, run it under flow, check the run directory."""

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from mbs.io.datafile import read_data_atoms
from mbs import installation, physics
from mbs.post.surface import packed_top
from mbs.workflow import config
from mbs.io.files import read_json
from mbs.io.rundir import PackDir, RunDir
from mbs.workflow.runner import prepare_run
from mbs.workflow.sweep import execute_runs

from mbs_cli import QUICK, read_dump, read_thermo, run_mbs

RUN_KEYS = {"status", "error", "tau_star", "ustar", "seed", "d_m", "classes", "domain", "dt",
            "dump_interval", "spinup_time", "run_time", "material", "contact_mode", "dump_file",
            "log_file", "lammps_version", "plugin", "plugin_version", "git_revision",
            "wall_time", "config", "config_file"}


def test_packed_bed_is_settled_dense_and_pictured(quick_bed, quick_config):
    record = json.loads((quick_bed / PackDir.RECORD).read_text())
    assert record["status"] == "finished"
    assert record["ke_ratio_max"] < record["ke_tolerance"]      # every grain, not the mean
    # at rest, the fix's packed-bed surface lies within the surface band below the paper's
    # y_top (the highest centre): a mixed surface may hold a grain perched above the packed strips
    bed = read_data_atoms(quick_bed / RunDir.BED)
    mobile = bed[bed["type"] <= len(quick_config["bed"]["classes"])]
    frame = SimpleNamespace(box_lo=np.zeros(3),
                            box_hi=np.array([0.0, record["geometry"]["top"], 0.0]),
                            height=mobile["y"].astype(float),
                            diameter=mobile["diameter"].astype(float),
                            dimension=2, vertical=1, bed_area=record["geometry"]["length"])
    d_max = quick_config["bed"]["classes"][-1]["d"]
    y_packed = packed_top(frame, d_max, quick_config["flow"]["packed_fraction"])
    assert frame.height.max() - d_max < y_packed <= frame.height.max()
    assert (quick_bed / PackDir.PICTURE).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    atoms = read_data_atoms(quick_bed / RunDir.BED)
    n = len(quick_config["bed"]["classes"])
    for c in config.class_table(quick_config):         # class i is type i, all grains kept
        sel = atoms[atoms["type"] == c["type"]]
        assert len(sel) == c["n"] and np.allclose(sel["diameter"], c["d"])
    # a settled 2-D bed of discs: solid fraction of the layer between bottom and surface
    stats = record["bed"]
    solid = sum(physics.A2 * c["d"] ** 2 * c["n"] for c in quick_config["bed"]["classes"])
    fraction = solid / (quick_config["domain"]["length"] * (stats["y_top"] - stats["bottom_top"]))
    assert 0.6 < fraction < 0.95
    # every grain rests above the frozen bottom
    mobile = atoms[atoms["type"] <= n]
    assert (mobile["y"] - 0.5 * mobile["diameter"]).min() > 0.5 * stats["bottom_top"]


def test_same_seed_gives_the_same_bed_and_another_seed_another(tmp_path, quick_bed):
    run_mbs("pack", QUICK, "-o", tmp_path / "again")
    run_mbs("pack", QUICK, "--set", "packing.seed=8", "-o", tmp_path / "other")
    first = read_data_atoms(quick_bed / RunDir.BED)
    again = read_data_atoms(tmp_path / "again" / RunDir.BED)
    other = read_data_atoms(tmp_path / "other" / RunDir.BED)
    assert np.array_equal(first, again)
    assert not np.allclose(first["y"], other["y"])


def test_run_without_turbulence_applies_the_log_law(tmp_path, quick_bed, quick_config):
    """tau* = 0.3 on d_m: u* in the log is physics.shear_velocity, and every grain's fluid
    velocity is the exposed fraction of the rough-wall log law at its height (flow.drag = centre,
    the rule that reads the law at the centre)."""
    out = tmp_path / "run"
    run_mbs("run", QUICK, "--tau-star", "0.3", "--bed", quick_bed, "--set", "flow.turbulence=false",
            "--set", "flow.fluid=loglaw", "--set", "flow.drag=centre", "-o", out)
    record = json.loads((out / RunDir.RECORD).read_text())
    assert RUN_KEYS <= set(record)
    assert record["status"] == "finished" and record["error"] is None
    d_m = config.mean_diameter(quick_config)
    assert record["d_m"] == pytest.approx(d_m)
    assert record["ustar"] == pytest.approx(physics.shear_velocity(0.3, d_m), rel=5e-8)   # 8 digits in the deck
    assert [c["type"] for c in record["classes"]] == [1, 2, 3]
    assert sum(c["f0"] for c in record["classes"]) == pytest.approx(1.0)
    assert record["plugin"] == str(installation.plugin_path())
    assert record["lammps_version"] and record["wall_time"] > 0
    for name in ("in.run", "bed.data", "log.lammps", "dump.lammpstrj"):
        assert (out / name).is_file()

    thermo = {int(r["Step"]): r for r in read_thermo(out / "log.lammps")}
    frames = read_dump(out / "dump.lammpstrj")
    spinup = round(record["spinup_time"] / record["dt"])
    total = spinup + round(record["run_time"] / record["dt"])
    assert min(frames) == spinup and max(frames) == total
    assert sorted(frames) == list(range(spinup, total + 1, record["dump_interval"]))
    kappa, ar = physics.KARMAN, physics.LOG_LAW_AR
    for step, frame in frames.items():
        data = dict(zip(frame["columns"], frame["data"].T))
        assert len(data["id"]) == 170 and set(data["type"]) == {1.0, 2.0, 3.0}
        row = thermo[step]
        assert row["ustar"] == pytest.approx(record["ustar"], rel=1e-7)
        z = data["y"] - row["y_b"]
        d = 2 * data["radius"]
        exposure = np.clip((z + 0.5 * d) / d, 0.0, 1.0)
        z0 = row["k_s"] * math.exp(-kappa * ar)
        law = np.where(z > z0, record["ustar"] * (np.log(np.maximum(z, z0) / row["k_s"]) / kappa + ar), 0.0)
        # the dump prints y to 6 digits (1e-7 m here): allow for it where the law is steep
        dy = 1e-7
        tolerance = 1e-5 * law + law * dy / d + record["ustar"] / kappa * dy / np.maximum(z, z0)
        clear = np.abs(z - z0) > dy              # not on the threshold U = 0
        assert np.all(np.abs(data["u_fluid"] - exposure * law)[clear] <= tolerance[clear])
        assert np.all(data["v_fluid"] == 0.0)
    # the flow moves the surface downstream
    last = dict(zip(frames[total]["columns"], frames[total]["data"].T))
    first = dict(zip(frames[spinup]["columns"], frames[spinup]["data"].T))
    surface = first["y"] > first["y"].max() - quick_config["bed"]["classes"][-1]["d"]
    assert np.mean(np.unwrap(last["x"], period=0.03)[surface] - first["x"][surface]) > 0 or \
        np.mean(last["vx"][surface]) > 0


def test_a_lammps_error_fails_that_run_only(tmp_path, quick_bed, quick_config):
    dirs = [tmp_path / "broken", tmp_path / "fine"]
    for d in dirs:
        prepare_run(quick_config, d, 0.2, quick_bed, str(QUICK))
    deck = dirs[0] / "in.run"
    deck.write_text(deck.read_text().replace("wall/reflect", "wall/nonexistent"))
    statuses = execute_runs(dirs, ranks=1, ranks_per_run=1, retry_failed=False, log_dir=tmp_path)
    assert statuses == {dirs[0]: "failed", dirs[1]: "finished"}
    broken = read_json(dirs[0] / RunDir.RECORD)
    assert broken["error"].startswith("ERROR: Unrecognized fix style 'wall/nonexistent'")


def test_seeds_pack_one_bed_per_seed_and_tabulate_their_surfaces(tmp_path, quick_bed, quick_config):
    seed = quick_config["packing"]["seed"]
    proc = run_mbs("pack", QUICK, "--seeds", f"{seed},{seed + 1}", "-o", tmp_path)
    first = read_data_atoms(quick_bed / RunDir.BED)
    same = read_data_atoms(tmp_path / f"seed_{seed}" / RunDir.BED)
    other = read_data_atoms(tmp_path / f"seed_{seed + 1}" / RunDir.BED)
    assert np.array_equal(first, same) and not np.allclose(first["y"], other["y"])
    table = (tmp_path / "seeds.md").read_text()
    assert table.strip() in proc.stdout
    rows = {int(r.split("|")[1]): r for r in table.splitlines()[2:]}
    assert set(rows) == {seed, seed + 1}
    for s in rows:
        shares = read_json(tmp_path / f"seed_{s}" / PackDir.RECORD)["surface_shares"]
        assert math.isclose(sum(c["top"] for c in shares), 1.0, abs_tol=1e-9)
        assert rows[s].count(f"{shares[0]['top']:.3f}, {shares[0]['band']:.3f}") >= 1


def test_a_seed_out_of_range_is_refused_before_any_bed_is_packed(tmp_path):
    proc = run_mbs("pack", QUICK, "--seeds", "1,3000000000", "-o", tmp_path, check=False)
    assert proc.returncode == 2 and "--seeds" in proc.stderr and "2147483647" in proc.stderr
    assert not (tmp_path / "seed_1").exists()


@pytest.mark.parametrize("text, seeds", [("1-3,7", [1, 2, 3, 7]), ("5", [5]), ("2,2-3", [2, 3])])
def test_seed_lists_read_as_ranges_and_single_seeds(text, seeds):
    from mbs.workflow.arguments import seeds as parse_seeds
    assert parse_seeds(text) == seeds


@pytest.mark.parametrize("text", ["0-2", "a", "1-", ""])
def test_bad_seed_lists_are_refused_naming_the_option(text):
    from mbs.workflow.arguments import seeds as parse_seeds
    with pytest.raises(ValueError, match="--seeds"):
        parse_seeds(text)
