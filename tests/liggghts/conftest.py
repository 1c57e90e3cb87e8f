"""Run the real LIGGGHTS 3.8 built by `make liggghts` (fix mbs_flow compiled in), under Debian's
Open MPI mpirun when np > 1. Every test here is skipped, with the reason, when it is not built."""

from __future__ import annotations

import functools
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from mbs import installation


def liggghts_mpirun() -> str:
    """The mpirun recorded by the build (Debian's Open MPI), not the wheel's MPICH."""
    path = installation.liggghts_path()
    try:
        record = json.loads((path.parents[2] / "liggghts.json").read_text())
        return record["mpirun"]
    except (AttributeError, OSError, ValueError, KeyError):
        return "/usr/bin/mpirun"


def run_liggghts(deck: str, workdir: Path, np: int = 1, check: bool = True,
                 timeout: float = 600) -> subprocess.CompletedProcess:
    """Write `deck` to workdir/in.deck and run LIGGGHTS on it (np ranks); return the process."""
    binary = installation.liggghts_path()
    if binary is None:
        pytest.skip("LIGGGHTS is not built: run `make liggghts`")
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "in.deck").write_text(deck)
    cmd = [str(binary), "-in", "in.deck", "-log", "log.liggghts"]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    if np > 1:
        # Open MPI refuses root unless told; CI containers often run as root
        env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
                   OMPI_MCA_rmaps_base_oversubscribe="1")
        cmd = [liggghts_mpirun(), "-np", str(np)] + cmd
    proc = subprocess.run(cmd, cwd=workdir, env=env, capture_output=True, text=True,
                          errors="replace", timeout=timeout)
    if check and (proc.returncode != 0 or "ERROR" in proc.stdout):
        raise AssertionError(f"LIGGGHTS failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n"
                             f"{proc.stderr[-2000:]}")
    return proc


BUILD_SCRIPT = Path(__file__).resolve().parents[2] / "tools" / "build_liggghts.py"


@functools.lru_cache(maxsize=1)
def build_status() -> tuple[bool, str]:
    """(usable, reason): built, and from the fix sources now in fixes/src (build_liggghts.py --check)."""
    if installation.liggghts_path() is None:
        return False, "LIGGGHTS is not built: run `make liggghts` (needs apt-get, cmake, g++, Open MPI)"
    r = subprocess.run([sys.executable, str(BUILD_SCRIPT), "--check"], capture_output=True, text=True)
    if r.returncode != 0:
        return False, f"LIGGGHTS build does not match fixes/src ({r.stdout.strip()})"
    return True, ""


@pytest.fixture(scope="session")
def liggghts_built() -> None:
    """Skip (with the reason) unless LIGGGHTS is built from the fix sources now in fixes/src."""
    usable, reason = build_status()
    if not usable:
        pytest.skip(reason)


@pytest.fixture(scope="session")
def lammps_quick_bed(tmp_path_factory) -> Path:
    """The quick bed packed once per session with LAMMPS: the initial condition both engines
    start from."""
    from mbs_cli import QUICK, run_mbs
    pack_dir = tmp_path_factory.mktemp("quick_lammps") / "pack"
    run_mbs("pack", QUICK, "-o", pack_dir)
    return pack_dir


@pytest.fixture
def liggghts(tmp_path):
    """Call as liggghts(deck, np=1, check=True, name='run') -> CompletedProcess, in a fresh folder."""
    usable, reason = build_status()
    if not usable:
        pytest.skip(reason)

    def _run(deck: str, np: int = 1, check: bool = True, name: str = "run"):
        return run_liggghts(deck, tmp_path / name, np=np, check=check)
    return _run
