"""What can be known before packing is checked before packing: a launcher (MBS_MPIRUN) that
is not a program, a 3-D box narrower than two largest grains; both exit 2 with nothing
written. A packing that runs and fails (not settled) is a failure: exit 1."""

import os

import pytest

from mbs_cli import QUICK, run_mbs

LAUNCHERS = {"trailing semicolon": "mpirun;", "no such program": "no-such-mpirun -np",
             "unbalanced quote": "'srun --mpi=pmi2"}


@pytest.mark.parametrize("command", [["run", "--tau-star", "0.1", "--np", "2"],
                                     ["sweep", "--tau-star", "0.1,0.2", "--np", "2"]],
                         ids=["run", "sweep"])
@pytest.mark.parametrize("launcher", list(LAUNCHERS))
def test_bad_launcher_refused_before_packing(tmp_path, command, launcher):
    value = LAUNCHERS[launcher]
    out = tmp_path / "out"
    proc = run_mbs(command[0], QUICK, *command[1:], "-o", out, check=False,
                   env=dict(os.environ, MBS_MPIRUN=value))
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert proc.stderr.startswith(f"mbs {command[0]}: error: MBS_MPIRUN={value!r}: ")
    assert proc.stderr.count("\n") == 1 and not out.exists()


def test_narrow_3d_box_refused_before_packing(tmp_path):
    out = tmp_path / "out"
    proc = run_mbs("pack", QUICK, "--set", "domain.dimension=3", "--set", "domain.width=0.005",
                   "-o", out, check=False)
    assert proc.returncode == 2
    assert "domain.width: 0.005 m is narrower than two largest grains (0.006 m)" in proc.stderr
    assert not out.exists()


def test_packing_that_does_not_settle_is_a_failure(tmp_path):
    proc = run_mbs("pack", QUICK, "--set", "packing.max_time=0.01", "-o", tmp_path / "p",
                   check=False)
    assert proc.returncode == 1 and "packing failed in" in proc.stderr
    assert "not settled after" in proc.stderr
