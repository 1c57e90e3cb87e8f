"""The `mbs` command. Each command module adds its own subcommands through a `register`
function, so this file stays a dispatcher: info here, pack/run/sweep/status/keys/demo in
mbs.commands.workflow, post/movie/report in mbs.commands.post, reproduce in the paper's study
(mbs.studies.gotoh2000.commands), sorting and composition in theirs."""

from __future__ import annotations

import argparse
import contextlib
import importlib
import io
import json
import logging
import os
import sys

from . import errors, installation

# modules that own subcommands; each defines register(subparsers)
COMMAND_MODULES = ("mbs.commands.workflow", "mbs.studies.gotoh2000.commands",
                   "mbs.studies.sorting.commands", "mbs.studies.composition.commands",
                   "mbs.commands.post")


def _info(args: argparse.Namespace) -> int:
    data = installation.info()
    if args.json:
        print(json.dumps(data, indent=2))
    else:
        width = max(map(len, data))
        for key, value in data.items():
            print(f"{key:<{width}}  {value}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mbs", description="Movable-bed simulator: DEM of graded sediment under flow (LAMMPS)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    p = sub.add_parser("info", help="where LAMMPS, mpirun and the fix plugin are")
    p.add_argument("--json", action="store_true", help="print a JSON object")
    p.set_defaults(func=_info)
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:   # a real missing dependency inside the module: say so
                raise
            continue
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    # the package's progress notes (a long placement, a computed grading) on stderr
    logging.basicConfig(format="[mbs] %(message)s", level=logging.WARNING)
    logging.getLogger("mbs").setLevel(logging.INFO)
    out = sys.stdout = _Output(sys.stdout)
    try:
        code = int(args.func(args) or 0)
        out.flush()
        return code
    except KeyboardInterrupt:
        print("mbs: interrupted", file=sys.stderr)
        return errors.INTERRUPTED
    except OSError as exc:
        if not out.failed:
            raise
        print(f"mbs {args.command}: error: cannot write its output: "
              f"{exc.strerror or exc}", file=sys.stderr)
        # what is left unwritten would fail again at Python's exit: it goes nowhere
        with contextlib.suppress(OSError, ValueError, io.UnsupportedOperation):
            os.dup2(os.open(os.devnull, os.O_WRONLY), out.fileno())
        return errors.FAILURE
    finally:
        sys.stdout = out.stream


class _Output:
    """Standard output, remembering whether writing to it failed (a full disk, a closed pipe:
    said in one line, exit 1, where any other OSError is the command's own)."""

    def __init__(self, stream):
        self.stream, self.failed = stream, False

    def write(self, text):
        try:
            return self.stream.write(text)
        except OSError:
            self.failed = True
            raise

    def flush(self):
        try:
            return self.stream.flush()
        except OSError:
            self.failed = True
            raise

    def __getattr__(self, name):
        return getattr(self.stream, name)


if __name__ == "__main__":
    sys.exit(main())
