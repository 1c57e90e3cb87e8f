"""Where the engines' files are: the LAMMPS wheel, its MPICH mpirun, the fix plugin, the
LIGGGHTS binary `make liggghts` built, and any other LAMMPS binary the environment names.

Which LAMMPS runs the decks:
  MBS_LMP unset         the wheel's LAMMPS module, in-process, with the fix plugin
  MBS_LMP=in-tree       the lmp tools/build_lammps.py built (fix compiled in), as a subprocess
  MBS_LMP=/path/to/lmp  a site's lmp binary, as a subprocess; `lmp -h` says whether fix mbs_flow
                        is compiled in (then the decks load no plugin) or the plugin must be loaded
  MBS_MPIRUN            the launcher of several ranks (e.g. 'srun --mpi=pmi2', a site mpirun)

One place answers "which lmp, which mpirun, which plugin" for the CLI, the engines (mbs.engines),
the deck renderer and the tests, so they can never disagree.
"""

from __future__ import annotations

import ctypes
import functools
import json
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

from . import __version__

PLUGIN_NAME = "mbsflowplugin.so"   # ends in plugin.so: LAMMPS auto-loads it from LAMMPS_PLUGIN_PATH
FIX_STYLE = "mbs_flow"


def die_with_parent(sig: int | None = None) -> None:
    """In an engine's or worker's child before exec: the signal `sig` (default SIGKILL) when the
    process that started it dies (Linux PR_SET_PDEATHSIG), so a killed mbs leaves nothing
    writing into a run directory whose lock it no longer holds."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, sig or signal.SIGKILL)   # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def stop_with_parent() -> None:
    """die_with_parent for a launcher (mpirun): SIGTERM, on which it ends its ranks and reaps
    them and its proxies before it exits; SIGKILL would leave them to whoever adopts orphans,
    as <defunct> entries until that process reaps them."""
    die_with_parent(signal.SIGTERM)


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


def mpi_launcher(ranks: int) -> list[str]:
    """The command that starts `ranks` MPI processes: MBS_MPIRUN if set (e.g. 'srun --mpi=pmi2'
    inside a Slurm job, or a site's mpirun), else the wheel's MPICH mpirun."""
    custom = os.environ.get("MBS_MPIRUN", "").strip()
    if custom:
        return [*shlex.split(custom), "-n", str(ranks)]
    return [str(mpirun_path()), "-np", str(ranks)]


def check_launcher() -> None:
    """A set MBS_MPIRUN names a program that exists (FileNotFoundError naming it if not), checked
    before any work: a bad one fails only when the first run on several ranks starts."""
    custom = os.environ.get("MBS_MPIRUN", "").strip()
    if not custom:
        return
    try:
        program = shlex.split(custom)[0]
    except (ValueError, IndexError) as exc:
        raise FileNotFoundError(f"MBS_MPIRUN={custom!r}: not a command line ({exc})") from None
    if shutil.which(program) is None:
        raise FileNotFoundError(f"MBS_MPIRUN={custom!r}: {program!r} is not a program on PATH "
                                "(nor an executable file)")


def cache_dir() -> Path:
    return Path(os.environ.get("MBS_CACHE") or Path.home() / ".cache" / "mbs").expanduser()


def _record(name: str) -> dict:
    """$MBS_CACHE/<name>.json as a tools/build_*.py wrote it ({} if not built)."""
    try:
        record = json.loads((cache_dir() / f"{name}.json").read_text())
    except (OSError, ValueError):
        return {}
    return record if isinstance(record, dict) else {}


def in_tree_record() -> dict:
    """$MBS_CACHE/lammps.json: the LAMMPS with fix mbs_flow in-tree that tools/build_lammps.py
    built ({} if not built)."""
    return _record("lammps")


def site_lmp() -> Path | None:
    """The LAMMPS binary MBS_LMP names (None: the wheel's module runs the decks in-process)."""
    name = os.environ.get("MBS_LMP", "").strip()
    if not name:
        return None
    if name == "in-tree":
        path = in_tree_record().get("path")
        if not path:
            raise FileNotFoundError("MBS_LMP=in-tree: no in-tree LAMMPS built; run "
                                    "`python3 tools/build_lammps.py`")
        name = path
    path = Path(name).expanduser()
    if not (path.is_file() and os.access(path, os.X_OK)):
        raise FileNotFoundError(f"MBS_LMP={name}: not an executable file")
    return path.resolve()


# a deck that fails on a LAMMPS without thermo_modify colname (before mid-2022)
_COLNAME_PROBE = ("units lj\nregion box block 0 1 0 1 0 1\ncreate_box 1 box\n"
                  "thermo_modify colname step S\n")


@functools.lru_cache(maxsize=8)
def binary_styles(path: Path) -> tuple[str, bool, bool]:
    """(version, whether fix mbs_flow is compiled in, whether it names columns: colname) of a
    LAMMPS binary, from `lmp -h` and a two-line probe deck."""
    text = subprocess.run([str(path), "-h"], capture_output=True, text=True, errors="replace",
                          env=binary_env(), timeout=120).stdout
    version = re.search(r"Massively Parallel Simulator - (.+)$", text, re.M)
    fixes = re.split(r"^\* Fix styles:?\s*$", text, maxsplit=1, flags=re.M)
    listed = re.split(r"^\* ", fixes[1], maxsplit=1, flags=re.M)[0].split() if len(fixes) > 1 else []
    with tempfile.TemporaryDirectory() as d:
        Path(d, "in.probe").write_text(_COLNAME_PROBE)
        probe = subprocess.run([str(path), "-in", "in.probe", "-log", "none", "-nocite"], cwd=d,
                               capture_output=True, text=True, errors="replace",
                               env=binary_env(), timeout=120)
    colname = probe.returncode == 0 and "ERROR" not in probe.stdout
    return (version.group(1).strip() if version else ""), FIX_STYLE in listed, colname


def binary_launcher(ranks: int) -> list[str]:
    """How several ranks of the MBS_LMP binary start: MBS_MPIRUN, else the mpirun the in-tree
    build recorded, else the wheel's."""
    if os.environ.get("MBS_MPIRUN", "").strip():
        return mpi_launcher(ranks)
    recorded = in_tree_record().get("mpirun")
    if recorded and os.environ.get("MBS_LMP", "").strip() == "in-tree":
        return [recorded, "-np", str(ranks)]
    return mpi_launcher(ranks)


def binary_env() -> dict:
    """Environment of a LAMMPS binary: its own libraries (no venv library path), one thread."""
    env = dict(os.environ)
    env.setdefault("OMP_NUM_THREADS", "1")
    env.pop("LAMMPS_PLUGIN_PATH", None)
    return env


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
    return _record("liggghts")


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


def lammps_info() -> dict:
    """Which LAMMPS runs the decks, how ranks start, and how fix mbs_flow gets in."""
    binary = site_lmp()
    if binary is None:
        return {"lammps": "wheel module (in-process)", "lammps_version": lammps_version(),
                "lmp": str(lmp_path()), "mpirun": " ".join(mpi_launcher(2)[:-2]) or None,
                "fix": "plugin", "plugin": str(plugin_path())}
    version, in_tree, colname = binary_styles(binary)
    return {"lammps": "binary (subprocess)", "lammps_version": version, "lmp": str(binary),
            "mpirun": " ".join(binary_launcher(2)[:-2]),
            "fix": "in-tree" if in_tree else "plugin", "names_columns": colname,
            "plugin": None if in_tree else str(plugin_path())}


def info() -> dict:
    """What `mbs info --json` prints."""
    return {
        "mbs_version": __version__,
        **lammps_info(),
        "fix_style": FIX_STYLE,
        "liggghts": str(liggghts_path()) if liggghts_path() else None,
        "python": sys.executable,
    }
