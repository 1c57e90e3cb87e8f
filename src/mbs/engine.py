"""Where the engines' files are: the LAMMPS wheel, its MPICH mpirun, the fix plugin, and the
LIGGGHTS binary `make liggghts` built.

One place answers "which lmp, which mpirun, which plugin" for the CLI, the engines (mbs.engines),
the deck renderer and the tests, so they can never disagree.
"""

from __future__ import annotations

import functools
import os
import sys
from pathlib import Path

PLUGIN_NAME = "mbsflowplugin.so"   # ends in plugin.so: LAMMPS auto-loads it from LAMMPS_PLUGIN_PATH
FIX_STYLE = "mbs_flow"


def die_with_parent() -> None:
    """In an engine's or worker's child before exec: SIGKILL when the process that started it
    dies (Linux PR_SET_PDEATHSIG), so a killed mbs leaves nothing writing into a run directory
    whose lock it no longer holds."""
    import ctypes
    import signal
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)   # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):
        pass


def venv_bin() -> Path:
    """The bin/ of the Python environment running us (the venv's mpirun lives there)."""
    return Path(sys.prefix) / "bin"


def plugin_dir() -> Path:
    return Path(__file__).resolve().parent / "lib"


def plugin_path() -> Path:
    """Absolute path of the installed fix plugin; a clear error if the build did not install it."""
    path = plugin_dir() / PLUGIN_NAME
    if not path.is_file():
        raise FileNotFoundError(
            f"fix plugin not found at {path}: reinstall the package (make install) so CMake builds it")
    return path


def lmp_path() -> Path:
    return venv_bin() / "lmp"


def mpirun_path() -> Path:
    """The wheel's MPICH mpirun, by path: Debian's Open MPI mpirun on PATH cannot start it."""
    return venv_bin() / "mpirun"


def run_env(base: dict | None = None) -> dict:
    """Environment for an lmp subprocess: finds MPICH's libmpi and auto-loads the plugin."""
    env = dict(os.environ if base is None else base)
    lib = str(Path(sys.prefix) / "lib")
    env["LD_LIBRARY_PATH"] = os.pathsep.join(p for p in (lib, env.get("LD_LIBRARY_PATH")) if p)
    env["LAMMPS_PLUGIN_PATH"] = str(plugin_dir())
    env.setdefault("OMP_NUM_THREADS", "1")
    return env


@functools.lru_cache(maxsize=1)
def lammps_version() -> str:
    """Version string of the LAMMPS library that runs our decks (e.g. '22 Jul 2025 - Update 4')."""
    from mpi4py import MPI  # noqa: F401  (must precede lammps: MPICH symbols)
    from lammps import lammps
    lmp = lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        return str(lmp.extract_global("lammps_version") or lmp.version())
    finally:
        lmp.close()


def liggghts_record() -> dict:
    """$MBS_CACHE/liggghts.json as tools/build_liggghts.py wrote it ({} if not built)."""
    import json
    cache = Path(os.environ.get("MBS_CACHE") or Path.home() / ".cache" / "mbs").expanduser()
    try:
        record = json.loads((cache / "liggghts.json").read_text())
    except (OSError, ValueError):
        return {}
    return record if isinstance(record, dict) else {}


def liggghts_path() -> Path | None:
    """The LIGGGHTS 3.8 binary with fix mbs_flow compiled in, or None if `make liggghts` has not
    built it. tools/build_liggghts.py records it in $MBS_CACHE/liggghts.json (MBS_CACHE defaults
    to ~/.cache/mbs) with the mpirun to start it by: Debian's Open MPI, not the wheel's MPICH."""
    try:
        path = Path(liggghts_record()["path"])
    except (KeyError, TypeError):
        return None
    return path if path.is_file() and os.access(path, os.X_OK) else None


def liggghts_mpirun() -> Path:
    """The mpirun LIGGGHTS was built against (Debian's Open MPI), never the wheel's MPICH one."""
    return Path(liggghts_record().get("mpirun") or "/usr/bin/mpirun")


def info() -> dict:
    """What `mbs info --json` prints."""
    from . import __version__
    return {
        "mbs_version": __version__,
        "lammps_version": lammps_version(),
        "lmp": str(lmp_path()),
        "mpirun": str(mpirun_path()),
        "plugin": str(plugin_path()),
        "fix_style": FIX_STYLE,
        "liggghts": str(liggghts_path()) if liggghts_path() else None,
        "python": sys.executable,
    }
