"""Subcommands `mbs post RUN_DIR`, `mbs movie RUN_DIR` and `mbs report SWEEP_DIR` (registered by
mbs.cli). The movie and the report draw with matplotlib: imported when they run, not when `mbs`
starts."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from mbs.errors import os_error_text
from mbs.io.rundir import LOG_FILES, RunDir, SweepDir
from mbs.post.composition_pass import post_composition
from mbs.post.movie import MovieRequestError, make_movie
from mbs.post.runinfo import RunInfoError
from mbs.post.summary import WindowError, analyse_run


def _post(args: argparse.Namespace) -> int:
    window = tuple(args.window) if args.window else None
    if window and not (all(map(math.isfinite, window)) and 0 <= window[0] < window[1]):
        # refused before anything is read: the run's summary.json stays as it was
        print(f"mbs post: error: --window T0 T1 needs 0 <= T0 < T1 (finite, seconds), got "
              f"{window[0]:g} {window[1]:g}", file=sys.stderr)
        return 2
    if args.composition:
        return _composition(args)
    try:
        summary = analyse_run(Path(args.run_dir), reader=args.reader, window=window)
    except WindowError as exc:
        print(f"mbs post: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:          # a read-only or full disk
        print(f"mbs post: error: {os_error_text(exc)}", file=sys.stderr)
        return 1
    out = RunDir(args.run_dir).summary
    for text in summary.messages:
        print(f"mbs post: note: {text}", file=sys.stderr)
    for item in summary.missing:
        print(f"mbs post: missing {item['quantity']}: {item['reason']}", file=sys.stderr)
    if not summary.ok:
        print(f"mbs post: {args.run_dir}: could not analyse the run; see {out}", file=sys.stderr)
        return 1
    print(f"{'class':>5} {'d [mm]':>7} {'f0':>7} {'q* ':>11} {'+-':>9}")
    for row in summary.classes:
        q, se = row.get("q_star"), row.get("q_star_se")
        qs = f"{q:11.4g} {se:9.2g}" if q is not None else f"{'--':>11} {'':>9}"
        print(f"{row.index:>5} {row.d * 1e3:7.3f} {row.f0:7.4f} {qs}")
    print(f"wrote {out}")
    return 0


def _composition(args: argparse.Namespace) -> int:
    try:
        block = post_composition(Path(args.run_dir), reader=args.reader)
    except RunInfoError as exc:
        print(f"mbs post --composition: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {', '.join(block['files'])} and the composition block of {RunDir.SUMMARY} "
          f"in {args.run_dir}")
    return 0


def _movie(args: argparse.Namespace) -> int:
    try:
        out = make_movie(Path(args.run_dir), args.output, colour=args.colour,
                         max_frames=args.max_frames)
    except MovieRequestError as exc:
        print(f"mbs movie: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"mbs movie: error: {os_error_text(exc)}", file=sys.stderr)
        return 1
    except ValueError as exc:           # the run: run.json, the dump
        print(f"mbs movie: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {out}")
    return 0


def _report(args: argparse.Namespace) -> int:
    from mbs.post.report import make_report
    try:
        return make_report(Path(args.sweep_dir), reader=args.reader, redo=args.redo)
    except OSError as exc:
        print(f"mbs report: error: {os_error_text(exc)}", file=sys.stderr)
        return 1


def register(subparsers) -> None:
    p = subparsers.add_parser("post", help="per-class transport, profiles, exchange layer of a run",
                              description=f"Analyse RUN_DIR ({RunDir.RECORD}, {RunDir.DUMP}, "
                                          f"{LOG_FILES['lammps']}); write {RunDir.SUMMARY} and "
                                          "CSV tables there.")
    p.add_argument("run_dir", metavar="RUN_DIR")
    p.add_argument("--window", nargs=2, type=float, metavar=("T0", "T1"),
                   help="steady window in seconds (default: detected after spinup_time)")
    p.add_argument("--reader", choices=("mdanalysis", "numpy"), default="numpy",
                   help="dump reader (default: numpy, the faster; mdanalysis gives the same numbers)")
    p.add_argument("--composition", action="store_true",
                   help="only the composition by depth and over time (needs the run's "
                        f"{RunDir.SUMMARY}; part of every `mbs post` of a run of >= 20 frames over "
                        ">= 1 s)")
    p.set_defaults(func=_post)

    p = subparsers.add_parser("movie", help="an animation of a run (GIF, or MP4 with ffmpeg)",
                              description="Animate RUN_DIR's dump: grains in side view (a "
                                          "spanwise slice in 3-D) coloured by class or speed, "
                                          "with the log's bed level y_b and the time.")
    p.add_argument("run_dir", metavar="RUN_DIR")
    p.add_argument("-o", "--output", type=Path, help="movie file, .gif or .mp4 "
                                                     f"(default RUN_DIR/{RunDir.MOVIE})")
    p.add_argument("--colour", choices=("class", "speed"), default="class")
    p.add_argument("--max-frames", type=int, default=80,
                   help="at most this many dump frames, evenly strided (default 80)")
    p.set_defaults(func=_movie)

    p = subparsers.add_parser("report", help="figures and a markdown report of a sweep",
                              description="Post-process every run under SWEEP_DIR (each subdir "
                                          f"with {RunDir.RECORD}), then write "
                                          f"SWEEP_DIR/{SweepDir.REPORT}/ figures (PNG, PDF) and "
                                          f"{SweepDir.REPORT_MD}.")
    p.add_argument("sweep_dir", metavar="SWEEP_DIR")
    p.add_argument("--reader", choices=("mdanalysis", "numpy"), default="numpy")
    p.add_argument("--redo", action="store_true", help=f"re-run `post` even if {RunDir.SUMMARY} is current")
    p.set_defaults(func=_report)
