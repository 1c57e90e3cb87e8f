"""Shared fixtures: run the real LAMMPS (the wheel's lmp, under its MPICH mpirun) with the real
fix plugin. Nothing here mocks the engine."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from mbs import installation

REPO = Path(__file__).resolve().parents[1]


def run_lammps(deck: str, workdir: Path, np: int = 1, check: bool = True,
               timeout: float = 600) -> subprocess.CompletedProcess:
    """Write `deck` to workdir/in.deck and run it with lmp (np ranks); return the process.

    The deck can say `plugin load {plugin}`; {plugin} is replaced by the installed plugin's path.
    """
    workdir.mkdir(parents=True, exist_ok=True)
    path = workdir / "in.deck"
    path.write_text(deck.replace("{plugin}", str(installation.plugin_path())))
    cmd = [str(installation.lmp_path()), "-in", path.name, "-log", "log.lammps", "-nocite"]
    if np > 1:
        cmd = [str(installation.mpirun_path()), "-np", str(np)] + cmd
    proc = subprocess.run(cmd, cwd=workdir, env=installation.run_env(), capture_output=True,
                          text=True, timeout=timeout)
    if check and proc.returncode != 0:
        raise AssertionError(f"LAMMPS failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n{proc.stderr[-2000:]}")
    return proc


@pytest.fixture
def lammps(tmp_path):
    """Call as lammps(deck, np=1, check=True, name='run') -> CompletedProcess, in a fresh folder."""
    def _run(deck: str, np: int = 1, check: bool = True, name: str = "run"):
        return run_lammps(deck, tmp_path / name, np=np, check=check)
    return _run


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO
