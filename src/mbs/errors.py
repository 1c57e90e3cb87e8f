"""How a command reports what it refuses: bad input and a state of the files it cannot go on
from are one line on stderr and exit status 2, never a traceback."""

from __future__ import annotations

import functools
import sys

BAD_INPUT = 2          # exit status of a refused command
INTERRUPTED = 130      # exit status after Ctrl-C (128 + SIGINT)


class Refused(RuntimeError):
    """A step cannot go on with the files and arguments it was given (a directory in use, a bed
    packed from another config, a packing that failed)."""


# what a command reports in one line: a ValueError is bad input (the config's ConfigError and
# the deck checks derive from it), a FileNotFoundError a path that is not there
EXPECTED = (ValueError, FileNotFoundError, Refused)


def reported(func):
    """A command function `func(args) -> int` whose expected errors are reported as
    'mbs COMMAND: error: ...' with exit status BAD_INPUT."""
    @functools.wraps(func)
    def wrapped(args) -> int:
        try:
            return func(args)
        except EXPECTED as exc:
            print(f"mbs {args.command}: error: {exc}", file=sys.stderr)
            return BAD_INPUT
    return wrapped
