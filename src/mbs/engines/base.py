"""The engine interface: what the workflow needs from a DEM code to run one rendered deck."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from pathlib import Path


class EngineError(RuntimeError):
    """The engine stopped with an error; the message is its ERROR line, or how its process
    ended (exit_status: the process's return code, negative for a signal) when it left none."""

    def __init__(self, message: str, exit_status: int | None = None):
        super().__init__(message)
        self.exit_status = exit_status


class EngineInterrupted(RuntimeError):
    """The engine was stopped from outside (Ctrl-C, a stopped pool): the run stays resumable."""


@dataclass(frozen=True)
class RunResult:
    """What a finished deck hands back."""
    step: int                       # the last step
    time: float                     # simulated time at that step, s
    version: str                    # the engine's version string, as run.json records it
    values: dict = field(default_factory=dict)      # variables read at the end (LAMMPS only)
    messages: tuple[str, ...] = ()  # the text of the deck's `print "mbs: ..."` lines (LIGGGHTS)


class Engine(ABC):
    """One DEM code. Subclasses set the class attributes and implement run()."""

    name: str                       # as --engine and run.json spell it
    log_file: str                   # the log a deck writes in its run directory
    template_prefix: str            # folder of its deck templates under inputs/templates/
    version_key: str                # run.json / pack.json key of the version that ran
    in_process: bool                # True: runs in this process on an MPI communicator

    def template(self, name: str) -> str:
        """The template file of deck `name` for this engine."""
        return f"{self.template_prefix}{name}"

    def deck_plugin(self) -> str:
        """The fix plugin the deck loads ('' when the fix is compiled in)."""
        return ""

    def deck_colname(self) -> bool:
        """Whether the engine names thermo and dump columns itself (thermo_modify colname,
        dump_modify colname); without, after_run renames them."""
        return True

    def run_fields(self) -> dict:
        """Provenance a run.json records beyond the common keys."""
        return {}

    def after_run(self, run_dir: Path, dump_file: str) -> None:
        """Bring the run directory's outputs to the common form (called even after an error)."""
        return None

    @abstractmethod
    def run(self, deck: str, workdir: Path, *, comm=None, ranks: int = 1,
            variables: dict | None = None, log: str | None = None, append_log: bool = False,
            extract: tuple[str, ...] = ()) -> RunResult:
        """Run the deck file `deck` in `workdir`; raise EngineError with the engine's error line."""
