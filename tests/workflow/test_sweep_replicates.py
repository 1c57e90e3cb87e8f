"""`mbs sweep --replicates 2`: two independent beds and turbulence seeds at one tau*, named
tau_X_r1/_r2 on pack_r1/_r2, combined by `mbs report` into one point."""

import json

import numpy as np

from mbs.io.datafile import read_data_atoms
from mbs.workflow import config
from mbs.io.rundir import RunDir, SweepDir
from mbs.workflow.sweep import replicate_config

from mbs_cli import QUICK, run_mbs


def test_names_and_seeds_of_replicates():
    assert SweepDir.run_name(0.1) == "tau_0.1000" and SweepDir.pack_name() == "pack"
    assert SweepDir.run_name(0.1, 2, 3) == "tau_0.1000_r2" and SweepDir.pack_name(3, 3) == "pack_r3"
    cfg = config.load(QUICK)
    third = replicate_config(cfg, 3)
    assert third["packing"]["seed"] == cfg["packing"]["seed"] + 2
    assert third["flow"]["seed"] == cfg["flow"]["seed"] + 2
    assert replicate_config(cfg, 1) == cfg


def test_two_replicates_are_two_beds_and_one_reported_point(tmp_path):
    out = tmp_path / "sweep"
    run_mbs("sweep", QUICK, "--tau-star", "0.1", "--replicates", "2",
            "--set", "run.spinup_time=0", "--set", "run.run_time=0.16",
            "--set", "run.dump_time=0.01", "-o", out)
    sweep = json.loads((out / "sweep.json").read_text())
    assert [r["dir"] for r in sweep["runs"]] == ["tau_0.1000_r1", "tau_0.1000_r2"]
    assert all(r["status"] == "finished" for r in sweep["runs"])
    beds = [read_data_atoms(out / f"pack_r{k}" / RunDir.BED) for k in (1, 2)]
    assert not np.allclose(beds[0]["y"], beds[1]["y"])          # independent beds
    seeds = [json.loads((out / f"tau_0.1000_r{k}" / "run.json").read_text())["seed"]
             for k in (1, 2)]
    assert seeds[1] == seeds[0] + 1                            # independent turbulence
    run_mbs("report", out)
    thresholds = json.loads((out / "report" / "thresholds.json").read_text())
    assert thresholds["replicates"] == 2
