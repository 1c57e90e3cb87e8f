"""`make bench-smoke` (part of `make test`): every bench script on its smallest bed for a few
steps, so that a broken bench fails the tests instead of the next `make bench`. Not a
measurement: its figures are noise.

    .venv/bin/python bench/smoke.py [--workdir DIR] [--only NAME ...]

bench/run.py --smoke runs the suite's own parts (chute, the Table-1 bed in both flow modes,
drag_velocity, large_beds, ensemble, scaling, post_read, placement, liggghts_bench, yade_compare);
then each script with an entry point of its own runs through it at the smallest sizes:
profile (a perf profile of the smallest deck, where perf runs), fluid_cost, kernel_tuning,
liggghts_throughput, timestep, callgrind_profile (where valgrind is installed) and nothing_moves
(one test's outputs captured and compared with themselves). The beds are the bench's own,
packed once into $MBS_CACHE/bench as the engines are built once into $MBS_CACHE. A failure
prints the part and its error; the exit status is 1 if any part failed.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import shutil
import sys
import tempfile
import time
import traceback
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(HERE))

from mbs.workflow import config as cfg  # noqa: E402
from mbs.workflow import stability  # noqa: E402

import callgrind_profile  # noqa: E402
import fluid_cost  # noqa: E402
import kernel_tuning  # noqa: E402
import liggghts_throughput  # noqa: E402
import nothing_moves  # noqa: E402
import profile as perf_profile  # noqa: E402
import run as bench_run  # noqa: E402
import timestep  # noqa: E402
import yade_compare  # noqa: E402
from bed_cache import cached_pack  # noqa: E402

QUICK = REPO / "inputs" / "quick.toml"
STEPS = 20            # steps of a run where a script takes a step count
SMOKE_TEST = "tests/fix/test_settling.py"    # nothing_moves: a test with dumps, a few seconds


def suite(workdir: Path) -> None:
    code = bench_run.main(["--smoke", "--no-profile", "--out", str(workdir / "smoke.json"),
                           "--workdir", str(workdir / "run")])
    if code:
        raise RuntimeError(f"bench/run.py --smoke exited {code}")


def perf(workdir: Path) -> None:
    if not perf_profile.have_perf():
        print("  perf not usable here: skipped")
        return
    deck_dir = workdir.parent / "run" / "run" / "table1" / "moving_loglaw"    # left by the suite
    if not (deck_dir / "in.bench").exists():
        raise RuntimeError(f"no {deck_dir / 'in.bench'}: the suite did not run")
    found = perf_profile.profile_deck(deck_dir)
    print("  " + perf_profile.summary("Table-1 bed, fluid loglaw", found))


def cost(workdir: Path) -> None:
    config = stability.with_stable_dt(cfg.load(QUICK), str(QUICK))[0]
    bed = cached_pack(config, str(QUICK), say=lambda text: None)
    grains = sum(c["n"] for c in config["bed"]["classes"])
    for mode in fluid_cost.MODES:
        figure, cpu = fluid_cost.run_once(QUICK, bed, workdir / mode, mode, 0.3,
                                          5 * STEPS * config["contacts"]["dt"], grains)
        print(f"  {mode}: {figure:.3g} rank-s per grain-step ({cpu:.0f} % CPU)")


def kernels(workdir: Path) -> None:
    bed = yade_compare.project_bed(1, workdir / "bed", say=lambda text: None)
    kernel_tuning.measure(bed, workdir, STEPS, 1, say=lambda text: print("  " + text))


def liggghts(workdir: Path) -> None:
    overrides = ("run.spinup_time=0.002", "run.run_time=0.002", "run.dump_time=0.001",
                 "run.restart_time=0.002")
    for r in liggghts_throughput.throughput_rows(workdir, repeats=1,
                                                 beds=(("quick", QUICK, overrides),)):
        print(f"  {r['bed']} {r['engine']}: {r['error'] or 'ran'}")
        if r["error"] and "not built" not in r["error"]:
            raise RuntimeError(r["error"])


def time_step(workdir: Path) -> None:
    found = timestep.measure("quick", "hooke_history", workdir, say=lambda text: None)
    print(f"  quick / hooke_history: bounded up to {found['stable_factor']} x the bound")


def callgrind(workdir: Path) -> None:
    if shutil.which("valgrind") is None:
        print("  valgrind not installed: skipped")
        return
    with contextlib.redirect_stdout(io.StringIO()) as out:
        code = callgrind_profile.main([str(workdir), "--steps", "3", "--spinup", "0.002"])
    if code:
        raise RuntimeError(f"callgrind_profile exited {code}: {out.getvalue()[-500:]}")
    print("  " + out.getvalue().strip().splitlines()[-1])


def outputs(workdir: Path) -> None:
    if nothing_moves.capture(workdir / "a", [SMOKE_TEST]) != 0:
        raise RuntimeError(f"pytest {SMOKE_TEST} failed")
    shutil.copytree(workdir / "a" / "outputs", workdir / "b" / "outputs")
    if nothing_moves.compare(workdir / "a", workdir / "b", nothing_moves.FROZEN_TOLERANCE) != 0:
        raise RuntimeError("a capture compared with itself differs")


PARTS = {"run": suite, "profile": perf, "fluid_cost": cost, "kernel_tuning": kernels,
         "liggghts_throughput": liggghts, "timestep": time_step, "callgrind_profile": callgrind,
         "nothing_moves": outputs}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--workdir", type=Path, default=None, help="keep the run folders here")
    parser.add_argument("--only", nargs="+", choices=list(PARTS), default=list(PARTS))
    args = parser.parse_args(argv)
    workdir = (args.workdir or Path(tempfile.mkdtemp(prefix="mbs-bench-smoke-"))).resolve()
    failed, start = [], time.perf_counter()
    for name in args.only:
        began = time.perf_counter()
        print(f"[smoke] {name} ...", flush=True)
        try:
            PARTS[name](workdir / name)
        except Exception:    # every part runs: one broken script must not hide the others
            failed.append(name)
            print(f"[smoke] {name} FAILED:\n{traceback.format_exc()}", flush=True)
        print(f"[smoke] {name}: {time.perf_counter() - began:.1f} s", flush=True)
    print(f"[smoke] {len(args.only) - len(failed)} of {len(args.only)} parts ran in "
          f"{time.perf_counter() - start:.0f} s" + (f"; failed: {', '.join(failed)}" if failed else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
