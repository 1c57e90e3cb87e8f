"""The `mbs` command. Each command module adds its own subcommands through a `register`
function, so this file stays a dispatcher: info here, pack/run/sweep/status/keys/demo in
mbs.commands.workflow, post/movie/report in mbs.commands.post, reproduce in the paper's study
(mbs.studies.gotoh2000.commands), sorting and composition in theirs."""

from __future__ import annotations

import argparse
import importlib
import json
import logging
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
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("mbs: interrupted", file=sys.stderr)
        return errors.INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
