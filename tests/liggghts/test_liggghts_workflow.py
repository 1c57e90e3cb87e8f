"""`mbs pack/run/sweep --engine liggghts` on the real LIGGGHTS 3.8 build: the run directory is
one that `mbs post` analyses, packing settles with LIGGGHTS, an error fails that run only, and a
killed run resumes from its LIGGGHTS restart file."""

import json
import os
import signal
import subprocess
import time

import numpy as np
import pytest

from mbs.io.datafile import read_data_atoms
from mbs import physics
from mbs.workflow import config
from mbs.io.files import read_json
from mbs.io.rundir import PackDir, RunDir
from mbs.workflow.runner import prepare_run
from mbs.workflow.sweep import execute_runs

from mbs_cli import MBS, QUICK, read_dump, read_thermo, run_mbs

pytestmark = pytest.mark.usefixtures("liggghts_built")

POST_COLUMNS = ["id", "type", "radius", "x", "y", "z", "vx", "vy", "vz",
                "u_fluid", "v_fluid", "drag_u", "drag_v"]


def test_liggghts_run_gives_a_run_directory_that_mbs_post_analyses(tmp_path, lammps_quick_bed):
    out = tmp_path / "run"
    run_mbs("run", QUICK, "--engine", "liggghts", "--tau-star", "0.3", "--bed", lammps_quick_bed,
            "--set", "run.spinup_time=0.5", "--set", "run.run_time=2", "-o", out)
    record = read_json(out / RunDir.RECORD)
    assert record["status"] == "finished" and record["error"] is None
    assert record["engine"] == "liggghts" and record["log_file"] == "log.liggghts"
    assert record["liggghts_version"].startswith("LIGGGHTS Version LIGGGHTS-PUBLIC 3.8.0")
    assert "atom_style      granular" in (out / RunDir.DECK).read_text()
    # the thermo columns carry the LAMMPS names, and u* is the one in run.json
    rows = read_thermo(out / "log.liggghts")
    assert {"Step", "Time", "y_b", "k_s", "y_top", "ustar", "n_surf"} <= set(rows[0])
    assert all(r["ustar"] == pytest.approx(record["ustar"], rel=1e-7) for r in rows)
    assert rows[-1]["Step"] == record["total_steps"]
    # the dump has the LAMMPS deck's columns, one frame per dump interval over the window
    frames = read_dump(out / RunDir.DUMP)
    steps = sorted(frames)
    assert all(frames[s]["columns"] == POST_COLUMNS for s in steps)
    assert steps == list(range(record["spinup_steps"], record["total_steps"] + 1,
                               record["dump_interval"]))
    last = frames[steps[-1]]["data"]
    assert len(last) == sum(c["n"] for c in record["classes"])
    # exposed grains feel the flow: drag acts downstream where the fluid is faster than the grain
    u_fluid, vx, drag_u = last[:, 9], last[:, 6], last[:, 11]
    moving_fluid = u_fluid > vx + 1e-3
    assert moving_fluid.any() and np.all(drag_u[moving_fluid] > 0)
    # mbs post analyses it: a finite, positive rate for every class at tau* = 0.3
    proc = run_mbs("post", out)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ok"], proc.stderr
    for row in summary["classes"]:
        assert np.isfinite(row["q_star"]) and row["q_star"] > 0 and row["q_star_se"] >= 0


def test_liggghts_packs_the_bed_with_every_grain_settled(tmp_path):
    quick = config.load(QUICK)
    out = tmp_path / "pack"
    run_mbs("pack", QUICK, "--engine", "liggghts", "-o", out)
    record = read_json(out / PackDir.RECORD)
    assert record["status"] == "finished" and record["engine"] == "liggghts"
    assert record["ke_ratio_max"] < record["ke_tolerance"]      # every grain, not the mean
    atoms = read_data_atoms(out / RunDir.BED)       # LIGGGHTS's write_data
    for c in config.class_table(quick):
        sel = atoms[atoms["type"] == c["type"]]
        assert len(sel) == c["n"] and np.allclose(sel["diameter"], c["d"], rtol=1e-12)
    mobile = atoms[atoms["type"] <= len(quick["bed"]["classes"])]
    stats = record["bed"]
    assert (mobile["y"] - 0.5 * mobile["diameter"]).min() > 0.5 * stats["bottom_top"]
    solid = sum(physics.A2 * c["d"] ** 2 * c["n"] for c in quick["bed"]["classes"])
    fraction = solid / (quick["domain"]["length"] * (stats["y_top"] - stats["bottom_top"]))
    assert 0.6 < fraction < 0.95
    # LAMMPS starts from the LIGGGHTS-packed bed too (same data-file columns)
    run_mbs("run", QUICK, "--tau-star", "0.1", "--bed", out, "--set", "run.run_time=0.05",
            "--set", "run.spinup_time=0", "-o", tmp_path / "lammps_run")
    assert read_json(tmp_path / "lammps_run" / RunDir.RECORD)["status"] == "finished"


def test_a_liggghts_error_fails_that_run_only(tmp_path, lammps_quick_bed):
    quick = config.load(QUICK, ["run.run_time=0.05", "run.spinup_time=0"])
    dirs = [tmp_path / "broken", tmp_path / "fine"]
    for d in dirs:
        prepare_run(quick, d, 0.2, lammps_quick_bed, str(QUICK), engine_name="liggghts")
    deck = dirs[0] / RunDir.DECK
    deck.write_text(deck.read_text().replace("nve/sphere", "nve/nonexistent"))
    statuses = execute_runs(dirs, ranks=2, ranks_per_run=1, retry_failed=False, log_dir=tmp_path)
    assert statuses == {dirs[0]: "failed", dirs[1]: "finished"}
    broken = read_json(dirs[0] / RunDir.RECORD)
    assert broken["error"].startswith("ERROR: Invalid fix style")


def test_killed_liggghts_run_resumes_to_the_uninterrupted_result(tmp_path, lammps_quick_bed):
    """Killed (SIGKILL on mbs: LIGGGHTS dies with it) between restart files, the same command
    resumes from the newest readable restart file, to a dump byte-identical to the
    uninterrupted run's (the deck writes its restart files with write_restart between
    segments, so that they hold the current contact history)."""
    common = ["run", str(QUICK), "--engine", "liggghts", "--tau-star", "0.2",
              "--bed", str(lammps_quick_bed), "--set", "run.run_time=4"]
    run_mbs(*common, "-o", tmp_path / "whole")
    out = tmp_path / "run"
    args = [str(MBS), *common, "-o", str(out)]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and len(RunDir(out).restart_files()) < 3:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    time.sleep(0.5)                                  # LIGGGHTS gets SIGKILL from the kernel
    record = read_json(out / RunDir.RECORD)
    assert record["status"] == "running" and record["started"]
    killed_at = RunDir(out).restart_files()[0][0]
    assert killed_at < record["total_steps"], "the run ended before the kill: make it longer"
    killed = read_dump(out / RunDir.DUMP)

    run_mbs(*args[1:])
    record = read_json(out / RunDir.RECORD)
    assert record["status"] == "finished" and record["resumed_from"] is not None
    resumed_step = int(record["resumed_from"].split(".")[1])
    assert resumed_step <= killed_at
    frames = read_dump(out / RunDir.DUMP)
    assert sorted(frames) == list(range(record["spinup_steps"], record["total_steps"] + 1,
                                        record["dump_interval"]))
    before = [s for s in killed if s <= resumed_step and s in frames]
    assert before, "no frame before the restart step"
    for s in before:
        assert np.array_equal(frames[s]["data"], killed[s]["data"])
    steps = [int(r["Step"]) for r in read_thermo(out / "log.liggghts")]
    assert steps[-1] == record["total_steps"]
    assert (out / RunDir.DUMP).read_bytes() == (tmp_path / "whole" / RunDir.DUMP).read_bytes()


def test_liggghts_sweep_runs_its_runs_and_records_the_engine(tmp_path, lammps_quick_bed):
    out = tmp_path / "sweep"
    run_mbs("sweep", QUICK, "--engine", "liggghts", "--tau-star", "0.05,0.3", "--np", "2",
            "--bed", lammps_quick_bed, "--set", "run.run_time=0.5", "-o", out)
    sweep = json.loads((out / "sweep.json").read_text())
    assert sweep["engine"] == "liggghts"
    assert [r["status"] for r in sweep["runs"]] == ["finished", "finished"]
    # six times the shear: the surface grains move clearly faster
    speed = {}
    for r in sweep["runs"]:
        last = read_dump(out / r["dir"] / RunDir.DUMP)
        vx = np.concatenate([f["data"][:, 6] for f in last.values()])
        speed[r["tau_star"]] = np.percentile(vx, 95)
    assert speed[0.3] > 3 * max(speed[0.05], 1e-4)
    # the same directory refuses the other engine
    proc = run_mbs("sweep", QUICK, "--tau-star", "0.05", "--bed", lammps_quick_bed,
                   "--set", "run.run_time=0.5", "-o", out, check=False)
    assert proc.returncode == 2 and "liggghts" in proc.stderr
