"""run.profile_time: a run under fluid rans writes the solved flow's cells over its window, one
block per profile step (each cell's height, U, phi, F_p, nu_t), and a resumed run keeps the
blocks before its restart step and writes the rest once."""

import subprocess
import sys
from pathlib import Path

import numpy as np

from mbs.io.avetime import read_vector_blocks, truncate_vector_blocks
from mbs.io.records import read_run
from mbs.io.rundir import RunDir
from mbs.workflow.render import INPUTS_DIR

MBS = Path(sys.prefix) / "bin" / "mbs"


def quick_run(out: Path, fluid: str, spinup: float, window: float) -> None:
    subprocess.run([str(MBS), "run", str(INPUTS_DIR / "quick.toml"), "--tau-star", "0.3",
                    "--set", f'flow.fluid="{fluid}"', "--set", f"run.spinup_time={spinup}",
                    "--set", f"run.run_time={window}", "--set", "run.dump_time=0.01",
                    "--set", "run.profile_time=0.01", "-o", str(out)],
                   check=True, capture_output=True)


def test_a_rans_run_writes_its_profile_over_the_window(tmp_path):
    out = tmp_path / "run"
    quick_run(out, "rans", 0.02, 0.04)
    record = read_run(out)
    blocks = read_vector_blocks(out / RunDir.PROFILE)
    every = round(0.01 / record.dt)
    assert sorted(blocks) == list(range(record.spinup_steps, record.total_steps + 1, every))
    for rows in blocks.values():
        z, u, phi = rows[:, 0], rows[:, 1], rows[:, 2]
        assert np.all(np.diff(z) > 0)                       # cells bottom to free surface
        assert np.all((phi >= 0) & (phi <= 1))
        assert u[-1] > 0 and u[-1] == u.max()              # fastest at the free surface


def test_the_log_law_writes_no_profile(tmp_path):
    out = tmp_path / "run"
    quick_run(out, "loglaw", 0.01, 0.01)
    assert not (out / RunDir.PROFILE).exists()
    assert "ave/time" not in (out / RunDir.DECK).read_text()


def test_a_resume_keeps_the_blocks_before_its_restart_step(tmp_path):
    path = tmp_path / "profile.txt"
    header = "# Time-averaged data\n# TimeStep Number-of-rows\n# Row a b\n"
    block = "{step} 2\n1 0.5 {step}\n2 1.5 {step}\n"
    path.write_text(header + "".join(block.format(step=s) for s in (100, 200, 300)))
    truncate_vector_blocks(path, 200)
    assert path.read_text() == header + block.format(step=100)
    truncate_vector_blocks(tmp_path / "none.txt", 200)     # nothing written yet: nothing made
    assert not (tmp_path / "none.txt").exists()
