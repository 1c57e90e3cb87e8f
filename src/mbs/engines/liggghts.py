"""Drive the LIGGGHTS 3.8 binary (`make liggghts`, fix mbs_flow compiled in) through a rendered
deck: one subprocess per deck, under Debian's Open MPI mpirun when it has several ranks.

LIGGGHTS has no Python module on the wheel's MPICH, so where the LAMMPS engine drives an
instance in-process, a LIGGGHTS run is `liggghts -in DECK`: the deck's `print "mbs: ..."` lines
and the log carry what LAMMPS would hand back through its library interface. Errors come back as
LiggghtsError (an EngineError) with LIGGGHTS's ERROR line.

LIGGGHTS has no dump_modify colname: its dumps head the fix's per-atom columns f_flow[1..4].
rename_dump_columns gives them the LAMMPS decks' names, so that mbs post reads both engines'
run directories alike.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from mbs import installation
from mbs.io.dump import FLOW_DUMP_COLUMNS, rename_columns
from mbs.io.rundir import LOG_FILES
from mbs.io.thermo import last_thermo

from . import process
from .base import Engine, EngineError, EngineInterrupted, RunResult

LOG_FILE = LOG_FILES["liggghts"]
SCREEN_FILE = "liggghts.out"        # stdout/stderr of the process (mpirun's messages, crashes)
VERSION_LINE = re.compile(r"^LIGGGHTS \((Version [^)]*)\)")


class LiggghtsError(EngineError):
    """LIGGGHTS stopped with an error; the message is its ERROR line."""


class LiggghtsInterrupted(EngineInterrupted):
    """The LIGGGHTS process was stopped from outside (Ctrl-C, stop_all): the run stays resumable."""


def binary() -> Path:
    path = installation.liggghts_path()
    if path is None:
        raise FileNotFoundError("LIGGGHTS is not built: run `make liggghts` (tools/build_liggghts.py)")
    return path


def command(deck: str, ranks: int = 1, variables: dict | None = None,
            log: str | None = None) -> list[str]:
    """The command line of one LIGGGHTS run (`log` None: no log opened at start-up)."""
    cmd = [str(binary()), "-in", deck, "-screen", "none", "-log", log or "none"]
    for name, value in (variables or {}).items():
        cmd += ["-var", name, str(value)]
    if ranks > 1:
        cmd = [str(installation.liggghts_mpirun()), "-np", str(ranks)] + cmd
    return cmd


def environment() -> dict:
    env = dict(os.environ, OMP_NUM_THREADS="1")
    # Open MPI refuses root unless told (CI containers run as root) and more ranks than cores
    env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1")
    return env


def run_deck(deck: str, workdir: Path, ranks: int = 1, variables: dict | None = None,
             log: str = LOG_FILE, append_log: bool = False) -> RunResult:
    """Run the deck file `deck` in `workdir` on `ranks` MPI ranks (RunResult.messages: the text of the
    deck's `print "mbs: ..."` lines).

    A deck that appends to its log (a resumed run) opens the log itself: LIGGGHTS's -log
    truncates. Raises LiggghtsError with the ERROR line, LiggghtsInterrupted if stopped.
    """
    workdir = Path(workdir).resolve()
    cmd = command(deck, ranks, variables, None if append_log else log)
    text = process.run(cmd, workdir, workdir / log, append_log, environment(), SCREEN_FILE,
                       LiggghtsError, LiggghtsInterrupted, "LIGGGHTS", launched=ranks > 1)
    version = next((m.group(1) for line in text.splitlines() if (m := VERSION_LINE.match(line))),
                   installation.liggghts_record().get("version"))
    step, time = last_thermo(text)
    return RunResult(step=step, time=time, version=f"LIGGGHTS {version}",
                     messages=process.messages(text))


def rename_dump_columns(path: Path) -> bool:
    """Give a LIGGGHTS dump's f_flow[1..4] columns the LAMMPS decks' names (True if changed)."""
    return rename_columns(path, FLOW_DUMP_COLUMNS)


class Liggghts(Engine):
    name = "liggghts"
    log_file = LOG_FILE
    template_prefix = "liggghts/"
    version_key = "liggghts_version"
    in_process = False

    def run_fields(self) -> dict:
        built = installation.liggghts_record()       # the fix is compiled into the binary
        return dict(lammps_version=None, plugin=None, liggghts=str(installation.liggghts_path()),
                    liggghts_version=None, liggghts_build_key=built.get("key"),
                    mpirun=str(installation.liggghts_mpirun()))

    def after_run(self, run_dir: Path, dump_file: str) -> None:
        rename_dump_columns(Path(run_dir) / dump_file)

    def run(self, deck, workdir, *, comm=None, ranks=1, variables=None, log=None,
            append_log=False, extract=()) -> RunResult:
        return run_deck(deck, workdir, ranks=ranks, variables=variables, log=log or LOG_FILE,
                        append_log=append_log)


LIGGGHTS = Liggghts()
