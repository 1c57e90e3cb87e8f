"""`mbs sorting segregation|vertical`: the command line of the sorting studies."""

from __future__ import annotations

from pathlib import Path

from mbs.errors import reported
from mbs.workflow import arguments
from mbs.io.rundir import CASE_SET_RECORD, check_folder

from . import segregation, vertical
from .cases import estimate, publish_runs, run_cases

STUDIES = {"segregation": (segregation, Path("runs/segregation"), Path("results/segregation")),
           "vertical": (vertical, Path("runs/sorting"), Path("results/sorting"))}


@reported
def cmd_sorting(args) -> int:
    module, default_out, default_page = STUDIES[args.study]
    if args.tau_star is not None and args.study != "vertical":
        raise ValueError("--tau-star: only for `mbs sorting vertical` (the segregation cases "
                         f"are set by their coarse Shields number {segregation.COARSE_SHIELDS:g})")
    # before any config is read or bed packed, as for `mbs sweep`
    taus = arguments.tau_stars(args.tau_star) if args.tau_star is not None else None
    args.np = arguments.ranks(args.np)
    arguments.check_ranks(args.np)
    the_cases = vertical.cases(tuple(taus)) if taus else module.cases()
    extra = (f'flow.fluid="{args.fluid}"',) if args.fluid else ()
    out = Path(args.output or default_out)
    # a file, or a folder of another kind, refused before anything is made
    check_folder(out, CASE_SET_RECORD, "-o")
    if args.publish:
        check_folder(args.publish, CASE_SET_RECORD, "--publish")
    if args.estimate:
        estimate(the_cases, args.np, extra, label=args.study)
        return 0
    if args.page_only and not (out / CASE_SET_RECORD).is_file():
        raise ValueError(f"--page-only -o {out}: holds no {CASE_SET_RECORD}; run the study "
                         "there first")
    if not args.page_only:
        run_cases(the_cases, out, args.np, extra, label=args.study)
    page = module.write_readme(out, Path(args.publish or out), the_cases)
    print(f"[{args.study}] wrote {page}")
    if args.publish and Path(args.publish).resolve() != out.resolve():
        n = publish_runs(the_cases, out, args.publish)
        print(f"[{args.study}] published {n} files of the runs to {args.publish}")
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "sorting", help="composition over time: the segregation benchmark, the Table-1 bed",
        description="segregation: fines over coarse grains after Chassagne et al. (2020), "
                    "3 runs, README with its targets; vertical: the 150 mm Table-1 bed for 20 s "
                    "at two Shields numbers, a page of what sorted. Prints the cost first; "
                    "resumable.")
    p.add_argument("study", choices=sorted(STUDIES))
    p.add_argument("--np", default="1", help="MPI ranks for the ensemble (one a run)")
    p.add_argument("-o", "--output", type=Path,
                   help="run directory (default runs/segregation or runs/sorting)")
    p.add_argument("--estimate", action="store_true", help="print the cost, run nothing")
    p.add_argument("--page-only", action="store_true",
                   help="write the page again from the runs in the output, run nothing")
    p.add_argument("--publish", type=Path, metavar="DIR",
                   help="write the page and its figures to DIR (e.g. results/segregation) "
                        "instead of the output directory, with each run's records, tables "
                        "and figures (no dumps)")
    p.add_argument("--fluid", choices=("loglaw", "rans"),
                   help="flow.fluid of every case (default: the configs', the workflow's default)")
    p.add_argument("--tau-star", metavar="A,B", help="vertical: the mixture Shields numbers "
                   f"(default {','.join(f'{t:g}' for t in vertical.TAU_STARS)})")
    p.set_defaults(func=cmd_sorting)
