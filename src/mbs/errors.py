"""How a command reports what it refuses: bad input and a state of the files it cannot go on
from are one line on stderr and exit status 2, never a traceback."""

from __future__ import annotations

import functools
import sys

FAILURE = 1            # exit status of a command the machine stopped (a read-only or full disk)
BAD_INPUT = 2          # exit status of a refused command
INTERRUPTED = 130      # exit status after Ctrl-C (128 + SIGINT)


class Refused(RuntimeError):
    """A step cannot go on with the files and arguments it was given (a directory in use, a bed
    packed from another config, a packing that failed)."""


class Failed(RuntimeError):
    """A step ran and failed (a packing that did not settle): a failure, exit status FAILURE,
    not bad input."""


# what a command reports in one line: a ValueError is bad input (the config's ConfigError and
# the deck checks derive from it), a FileNotFoundError a path that is not there
EXPECTED = (ValueError, FileNotFoundError, Refused)


def os_error_text(exc: OSError) -> str:
    """One line for an OSError writing or reading a run's files (a read-only or full disk):
    the file and the system's reason."""
    return (f"{exc.filename}: " if exc.filename else "") + f"{exc.strerror or exc}"


def reported(func):
    """A command function `func(args) -> int` whose expected errors are reported as
    'mbs COMMAND: error: ...' with exit status BAD_INPUT (one line per problem where the error
    carries several, as a config's ConfigError does in `errors`), and an OSError of the machine
    (a read-only or full disk) and a Failed step as one line with exit status FAILURE."""
    @functools.wraps(func)
    def wrapped(args) -> int:
        try:
            return func(args)
        except Failed as exc:
            print(f"mbs {args.command}: error: {exc}", file=sys.stderr)
            return FAILURE
        except EXPECTED as exc:
            for problem in getattr(exc, "errors", None) or [exc]:
                print(f"mbs {args.command}: error: {problem}", file=sys.stderr)
            return BAD_INPUT
        except OSError as exc:
            print(f"mbs {args.command}: error: {os_error_text(exc)}", file=sys.stderr)
            return FAILURE
    return wrapped
