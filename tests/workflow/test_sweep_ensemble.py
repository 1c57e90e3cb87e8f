"""`mbs sweep --np 2`: two LAMMPS instances on split communicators, one run each."""

import json

import numpy as np
import pytest

from mbs.io.rundir import PackDir

from mbs_cli import QUICK, read_dump, read_thermo, run_mbs
from test_pack_and_run import RUN_KEYS


@pytest.mark.mpi
def test_two_run_ensemble_under_mpirun(tmp_path):
    out = tmp_path / "sweep"
    proc = run_mbs("sweep", QUICK, "--tau-star", "0.1,0.3", "--np", "2", "-o", out)
    assert "runs 2/2 done" in proc.stdout

    sweep = json.loads((out / "sweep.json").read_text())
    assert sweep["tau_star"] == [0.1, 0.3]
    assert [r["status"] for r in sweep["runs"]] == ["finished", "finished"]
    assert (out / "pack" / "bed.data").is_file() and (out / "pack" / PackDir.PICTURE).is_file()

    surface_speed = {}
    for tau in (0.1, 0.3):
        run_dir = out / f"tau_{tau:.4f}"
        record = json.loads((run_dir / "run.json").read_text())
        assert RUN_KEYS <= set(record) and record["status"] == "finished"
        assert record["tau_star"] == tau
        for name in ("in.run", "bed.data", "log.lammps", "dump.lammpstrj"):
            assert (run_dir / name).is_file()
        # one rank per run: each log says so
        assert "on 1 procs" in (run_dir / "log.lammps").read_text()
        rows = read_thermo(run_dir / "log.lammps")
        assert rows[-1]["ustar"] == pytest.approx(record["ustar"], rel=1e-7)
        frames = read_dump(run_dir / "dump.lammpstrj")
        speeds = []
        for frame in frames.values():
            data = dict(zip(frame["columns"], frame["data"].T))
            top = data["y"] > data["y"].max() - 3e-3
            speeds.append(data["vx"][top].mean())
        surface_speed[tau] = np.mean(speeds)
    # three times the shear stress drives the surface grains clearly faster
    assert surface_speed[0.3] > 1.5 * surface_speed[0.1] > 0
