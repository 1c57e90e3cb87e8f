"""`mbs composition`: the command line of the composition study."""

from __future__ import annotations

from pathlib import Path

from mbs import installation
from mbs.errors import reported
from mbs.io.rundir import COMPOSITION_RECORD, check_folder
from mbs.workflow import arguments

from .page import write_page
from ..gotoh2000.provenance import clean_commit_warning
from .schedule import FULL, QUICK, check_shears
from .study import publish, run_study


@reported
def cmd_composition(args) -> int:
    # before any bed is packed, as for `mbs sweep`
    taus = arguments.tau_stars(args.tau_star) if args.tau_star is not None else None
    args.np = arguments.ranks(args.np)
    arguments.check_ranks(args.np)
    schedule = QUICK if args.quick else FULL
    if taus:
        schedule = schedule.with_shears(check_shears(tuple(taus)))
    out = Path(args.output or ("runs/composition-quick" if args.quick else "runs/composition"))
    # a file, or a folder of another kind, refused before anything is made
    check_folder(out, COMPOSITION_RECORD, "-o")
    if args.publish:
        check_folder(args.publish, COMPOSITION_RECORD, "--publish")
    if args.np > 1 and not (args.estimate or args.page_only):
        installation.check_launcher()
    if args.estimate:
        run_study(out, schedule, args.np, estimate_only=True)
        return 0
    if not args.page_only:
        run_study(out, schedule, args.np)
    dest = Path(args.publish or out)
    print(f"[composition] wrote {write_page(out, dest)}")
    if args.publish and dest.resolve() != out.resolve():
        print(f"[composition] published {publish(out, dest)} files of the runs to {dest}")
        warning = clean_commit_warning(out, "composition")
        if warning:
            print(warning)
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "composition", help="what the sand does to the gravel, against Wilcock & Crowe (2003)",
        description="The Table-1 gravel with sand at five surface sand fractions (a packing "
                    "survey finds the sand for each), replicate beds swept over the gravel's "
                    "Shields number, each class's W* against Wilcock & Crowe's transport "
                    "function and the mixture's reference shear against theirs; a page with "
                    "the targets marked. Prints the cost first; resumable.")
    p.add_argument("--quick", action="store_true",
                   help="a tiny schedule (about a minute; not converged, labelled so)")
    p.add_argument("--np", default="1", help="MPI ranks for the ensemble (one a run)")
    p.add_argument("-o", "--output", type=Path,
                   help="run directory (default runs/composition or runs/composition-quick)")
    p.add_argument("--estimate", action="store_true", help="print the cost, run nothing")
    p.add_argument("--page-only", action="store_true",
                   help="write the page again from the runs in the output, run nothing")
    p.add_argument("--publish", type=Path, metavar="DIR",
                   help="write the page, its figures and composition.json to DIR (e.g. "
                        "results/composition) instead of the output directory, with the runs' "
                        "records and tables (no dumps)")
    p.add_argument("--tau-star", metavar="A,B,...",
                   help="the shears on the gravel's d_m, tau*_g (default "
                        f"{','.join(f'{t:g}' for t in FULL.tau_stars_g)})")
    p.set_defaults(func=cmd_composition)
