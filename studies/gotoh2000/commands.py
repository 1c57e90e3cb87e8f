"""`mbs reproduce`: the command line of the study. The study itself (its page draws with
matplotlib) is imported when the command runs, not when `mbs` starts."""

from __future__ import annotations

from pathlib import Path

from mbs.errors import reported
from mbs.workflow import arguments
from mbs.io.rundir import REPRODUCTION_RECORD, check_folder

from .schedule import FULL, QUICK
from .provenance import clean_commit_warning


@reported
def cmd_reproduce(args) -> int:
    args.np = arguments.ranks(args.np)      # a usage error: refused before -o is made
    arguments.check_ranks(args.np)
    from .study import publish, reproduce, write_page
    schedule = QUICK if args.quick else FULL
    out = Path(args.output or ("runs/reproduce-quick" if args.quick else "runs/reproduce"))
    for flag, folder in (("-o", out), ("--publish", args.publish)):
        if folder is not None:      # a file, or a folder of another kind, refused before any run
            check_folder(folder, REPRODUCTION_RECORD, flag)
    if args.page_only:
        code = write_page(out)
    else:
        code = reproduce(out, schedule, ranks=args.np, only=tuple(args.only or ()),
                         estimate_only=args.estimate)
    if args.estimate:
        return code
    if args.publish:
        n = publish(out, args.publish)
        print(f"[reproduce] published {n} files to {args.publish}")
        warning = clean_commit_warning(out, "reproduce")
        if warning:
            print(warning)
    return code


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "reproduce", help="the paper's study: calibration, graded sweep, open choices, report",
        description="Run the uniform calibration sweeps, the graded Table-1 sweep and the "
                    "open-choice variants, report each, and write REPRODUCTION.md. Resumable.")
    p.add_argument("--quick", action="store_true",
                   help="a shortened schedule (minutes; not converged, labelled so)")
    p.add_argument("--np", default="1", help="MPI ranks for each sweep's ensemble")
    p.add_argument("--only", action="append", metavar="SWEEP",
                   help="run only this sweep of the schedule (e.g. graded); repeatable")
    p.add_argument("-o", "--output", type=Path, help="output directory")
    p.add_argument("--estimate", action="store_true",
                   help="print each sweep's estimated cost and the total, run nothing")
    p.add_argument("--page-only", action="store_true",
                   help="write REPRODUCTION.md again from the runs already in the output "
                        "directory, run nothing (after a change to the page)")
    p.add_argument("--publish", type=Path, metavar="DIR",
                   help="then copy the tables, figures and records (no dumps) to DIR, "
                        "e.g. results/paper")
    p.set_defaults(func=cmd_reproduce)
