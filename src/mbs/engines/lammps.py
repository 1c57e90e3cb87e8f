"""LAMMPS: by default the PyPI wheel, driven in this process through its library interface, with
the fix plugin installed beside the package; with MBS_LMP set, a LAMMPS binary (a site build,
the in-tree build of tools/build_lammps.py) run as one subprocess per deck, with the plugin
only if the binary lacks fix mbs_flow (mbs.installation says which)."""

from __future__ import annotations

import contextlib
import ctypes
import os
from pathlib import Path

from mbs import installation
from mbs.io.rundir import LOG_FILES
from mbs.io.dump import FLOW_DUMP_COLUMNS, rename_columns
from mbs.io.thermo import FLOW_THERMO_COLUMNS, last_thermo, rename_thermo_columns

from . import process
from .base import Engine, EngineError, EngineInterrupted, RunResult

LOG_FILE = LOG_FILES["lammps"]


class LammpsError(EngineError):
    """LAMMPS stopped with an error; the message is its ERROR line."""


def error_line(exc: BaseException) -> str:
    text = str(exc).strip()
    for line in text.splitlines():
        if "ERROR" in line:
            return line.strip()
    return text.splitlines()[0] if text else type(exc).__name__


# LAMMPS names a granular pair style's contact-history fix NEIGH_HISTORY_HH<k>, k counting every
# Pair ever built in the process (a static), and restores the history from a restart file only
# into a fix of the same name. A worker that runs several decks in one process would write
# HH3 into a restart that a fresh process reads as HH0: the contact history is dropped silently
# and the resumed run leaves the uninterrupted one. Each deck builds exactly one Pair, so
# starting the count at 0 for every instance gives every restart file the name HH0, as plain lmp.
_PAIR_INSTANCE_COUNTER = "_ZN9LAMMPS_NS4Pair14instance_totalE"   # LAMMPS_NS::Pair::instance_total


def _reset_pair_instance_counter() -> None:
    import lammps
    library = ctypes.CDLL(os.path.join(os.path.dirname(lammps.__file__), "liblammps.so"),
                          mode=ctypes.RTLD_GLOBAL)      # the already-loaded library, same handle
    ctypes.c_int.in_dll(library, _PAIR_INSTANCE_COUNTER).value = 0


def open_lammps(comm=None, log: str | None = None, variables: dict | None = None):
    """A LAMMPS instance on `comm` (None: MPI.COMM_WORLD), quiet on screen."""
    from mpi4py import MPI  # noqa: F401  (before lammps: initialise the wheel's MPICH)
    from lammps import lammps
    _reset_pair_instance_counter()
    args = ["-screen", "none", "-nocite", "-log", "none"]
    for name, value in (variables or {}).items():
        args += ["-var", name, str(value)]
    lmp = lammps(cmdargs=args, comm=comm) if comm is not None else lammps(cmdargs=args)
    if log:
        lmp.command(f"log {log}")
    return lmp


def lammps_version_of(lmp) -> str:
    try:
        version = lmp.extract_global("lammps_version")
        if version:
            return str(version)
    except Exception:  # older modules: no such global
        pass
    return str(lmp.version())


@contextlib.contextmanager
def _in_directory(path: Path):
    """The library resolves the deck's relative file names (bed.data, dumps, restarts) against
    the process's working directory: be there for the deck, and come back."""
    previous = os.getcwd()
    os.chdir(path)
    try:
        yield
    finally:
        os.chdir(previous)


def run_deck(deck: str, workdir: Path, comm=None, variables: dict | None = None,
             log: str = LOG_FILE, append_log: bool = False,
             extract: tuple[str, ...] = ()) -> RunResult:
    """Run the deck file `deck` in `workdir` on `comm`.

    `extract` names equal-style variables (v) or string variables (s:name) read at the end into
    RunResult.values. Raises LammpsError with LAMMPS's error line.
    """
    lmp = None
    with _in_directory(Path(workdir).resolve()):
        try:
            lmp = open_lammps(comm, log=None, variables=variables)
            lmp.command(f"log {log}{' append' if append_log else ''}")
            lmp.file(deck)
            from lammps import LMP_VAR_EQUAL, LMP_VAR_STRING
            values = {}
            for name in extract:
                if name.startswith("s:"):
                    values[name[2:]] = lmp.extract_variable(name[2:], None, LMP_VAR_STRING)
                else:
                    values[name] = lmp.extract_variable(name, None, LMP_VAR_EQUAL)
            return RunResult(step=int(lmp.get_thermo("step")), time=float(lmp.get_thermo("time")),
                             version=lammps_version_of(lmp), values=values)
        except Exception as exc:  # LAMMPS reports every error as a plain Exception
            raise LammpsError(error_line(exc)) from exc
        finally:
            if lmp is not None:
                lmp.close()


class LammpsInterrupted(EngineInterrupted):
    """The LAMMPS process was stopped from outside: the run stays resumable."""


SCREEN_FILE = "lammps.out"          # stdout/stderr of a LAMMPS binary (mpirun's messages, crashes)
WRAPPER_DECK = ".mbs-log.lmp"       # opens the log as the in-process driver does, then the deck


def run_binary_deck(binary: Path, deck: str, workdir: Path, ranks: int = 1,
                    variables: dict | None = None, log: str = LOG_FILE,
                    append_log: bool = False) -> RunResult:
    """Run the deck with the LAMMPS binary on `ranks` ranks; RunResult.messages holds the text of
    the deck's `print "mbs: ..."` lines (a subprocess hands back no variables)."""
    workdir = Path(workdir).resolve()
    (workdir / WRAPPER_DECK).write_text(f"log {log}{' append' if append_log else ''}\n"
                                        f"include {deck}\n")
    cmd = [str(binary), "-in", WRAPPER_DECK, "-screen", "none", "-log", "none", "-nocite"]
    for name, value in (variables or {}).items():
        cmd += ["-var", name, str(value)]
    if ranks > 1:
        cmd = [*installation.binary_launcher(ranks), *cmd]
    text = process.run(cmd, workdir, workdir / log, append_log, installation.binary_env(),
                       SCREEN_FILE, LammpsError, LammpsInterrupted, "LAMMPS",
                       launched=ranks > 1)
    version = installation.binary_styles(binary)[0]
    step, time = last_thermo(text)
    return RunResult(step=step, time=time, version=version, messages=process.messages(text))


class Lammps(Engine):
    name = "lammps"
    log_file = LOG_FILE
    template_prefix = ""
    version_key = "lammps_version"

    @property
    def in_process(self) -> bool:
        return installation.site_lmp() is None

    def deck_plugin(self) -> str:
        binary = installation.site_lmp()
        if binary is not None and installation.binary_styles(binary)[1]:
            return ""                   # fix mbs_flow is compiled into the binary
        return str(installation.plugin_path())

    def deck_colname(self) -> bool:
        binary = installation.site_lmp()
        return binary is None or installation.binary_styles(binary)[2]

    def after_run(self, run_dir: Path, dump_file: str) -> None:
        if not self.deck_colname():       # an older LAMMPS: name the fix's columns here
            rename_columns(Path(run_dir) / dump_file, FLOW_DUMP_COLUMNS)
            rename_thermo_columns(Path(run_dir) / LOG_FILE, FLOW_THERMO_COLUMNS)

    def run_fields(self) -> dict:
        binary = installation.site_lmp()
        if binary is None:
            return {}
        return {"lmp": str(binary), "plugin": self.deck_plugin() or None,
                "mpirun": " ".join(installation.binary_launcher(2)[:-2])}

    def run(self, deck, workdir, *, comm=None, ranks=1, variables=None, log=None,
            append_log=False, extract=()) -> RunResult:
        binary = installation.site_lmp()
        if binary is not None:
            return run_binary_deck(binary, deck, workdir, ranks=ranks, variables=variables,
                                   log=log or LOG_FILE, append_log=append_log)
        return run_deck(deck, workdir, comm=comm, variables=variables, log=log or LOG_FILE,
                        append_log=append_log, extract=extract)


LAMMPS = Lammps()
