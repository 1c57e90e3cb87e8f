"""Where a step of the Table-1 bed goes, in instructions (valgrind's callgrind), per flow mode:
immune to the other jobs of a shared machine, unlike times and perf samples.

    .venv/bin/python bench/callgrind_profile.py DIR [--steps 400] [--spinup 0.05]

The Table-1 bed (inputs/paper_table1.toml, packed and cached as the bench packs it) is spun up at
tau* 0.3 by the deck `mbs run` renders, and from the restart file at the end of the spin-up (the
bed moving, the fluid state in it) the same `--steps` steps are run under callgrind with
`fluid loglaw` and with `fluid rans` appended to the fix line (the last of a keyword wins). Only
the run loop is counted (--toggle-collect on Verlet::run: no set-up, no spin-up of the fluid).
Printed and written to DIR/callgrind.json: instructions per step, the fix's share of them
(FixMbsFlow::post_force, inclusive), and the fix's members and the functions they call, each as
a share of the step.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(HERE))

from mbs import installation  # noqa: E402
from mbs.io.rundir import RunDir  # noqa: E402
from mbs.workflow import config as cfg  # noqa: E402
from mbs.workflow import runner  # noqa: E402

from bed_cache import cached_pack  # noqa: E402
from bed_throughput import bare_deck, with_fluid  # noqa: E402
from lammps_timing import run_deck  # noqa: E402

TABLE1 = REPO / "inputs" / "paper_table1.toml"
TAU_STAR = 0.3
RUN_LOOP = "LAMMPS_NS::Verlet::run(int)"
POST_FORCE = "LAMMPS_NS::FixMbsFlow::post_force(int)"
# callgrind_annotate --inclusive=yes: "  12,345 (12.3%)  file:function [object]"
LINE = re.compile(r"^\s*([\d,]+)\s+\(\s*[\d.]+%\)\s+(?:\S+?:)?(.+?)(?:\s+\[(.+)\])?\s*$")


def moving_bed(workdir: Path, spinup: float) -> tuple[str, Path]:
    """(the rendered run deck, the restart file at the end of the spin-up) of the Table-1 bed."""
    config = cfg.load(TABLE1, [f"run.spinup_time={spinup}", "run.run_time=0.004",
                               f"run.restart_time={spinup}", "run.dump_time=0.002"])
    pack_dir = cached_pack(cfg.load(TABLE1), str(TABLE1), say=lambda text: None)
    run_dir = workdir / "spinup"
    if not RunDir(run_dir).restart_files():
        runner.prepare_run(config, run_dir, TAU_STAR, pack_dir, str(TABLE1))
        deck = (run_dir / RunDir.DECK).read_text()
        run_deck(deck, run_dir)
    restarts = RunDir(run_dir).restart_files()
    if not restarts:
        raise RuntimeError(f"no restart file in {run_dir}")
    return (run_dir / RunDir.DECK).read_text(), restarts[0][1].resolve()


def engine_binary() -> Path:
    """The wheel's own lmp executable (its bin/lmp is a Python launcher that runs it in a child,
    where valgrind would not follow)."""
    spec = importlib.util.find_spec("lammps")
    if spec is None or spec.origin is None:
        raise RuntimeError("the lammps module is not installed")
    return Path(spec.origin).parent / "lmp"


def annotate(out_file: Path) -> dict[str, int]:
    """Inclusive instructions per function of a callgrind output file."""
    text = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", str(out_file)],
                          capture_output=True, text=True, check=True).stdout
    costs: dict[str, int] = {}
    for line in text.splitlines():
        match = LINE.match(line)
        if match:
            name = match.group(2).strip()
            costs[name] = costs.get(name, 0) + int(match.group(1).replace(",", ""))
    return costs


def profile(deck: str, restart: Path, workdir: Path, steps: int) -> dict:
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "in.bench").write_text(bare_deck(deck, f"read_restart    {restart}", steps))
    out_file = workdir / "callgrind.out"
    cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out_file}",
           f"--toggle-collect={RUN_LOOP}", str(engine_binary()), "-in", "in.bench",
           "-log", "log.lammps", "-nocite", "-screen", "none"]
    subprocess.run(cmd, cwd=workdir, env=installation.run_env(), check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    costs = annotate(out_file)
    total = costs.get(RUN_LOOP) or max(costs.values())
    fix = {name: cost for name, cost in costs.items()
           if "FixMbsFlow" in name or "MbsFlow::" in name}
    fix_total = costs.get(POST_FORCE, 0)
    return {"steps": steps, "instructions_per_step": total / steps,
            "fix_share": fix_total / total,
            "fix_parts": {name: round(cost / total, 4) for name, cost in
                          sorted(fix.items(), key=lambda kv: -kv[1])},
            "top": [[name, round(cost / total, 4)] for name, cost in
                    sorted(costs.items(), key=lambda kv: -kv[1])[:25]]}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folder", type=Path)
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--spinup", type=float, default=0.05, help="spin-up of the bed, s")
    args = parser.parse_args(argv)
    if shutil.which("valgrind") is None:
        print("valgrind is not installed")
        return 1
    folder = args.folder.resolve()
    deck, restart = moving_bed(folder, args.spinup)
    result = {}
    for fluid in ("loglaw", "rans"):
        result[fluid] = profile(with_fluid(deck, fluid), restart, folder / fluid, args.steps)
    result["rans_over_loglaw"] = (result["rans"]["instructions_per_step"]
                                  / result["loglaw"]["instructions_per_step"])
    (folder / "callgrind.json").write_text(json.dumps(result, indent=2) + "\n")
    for fluid in ("loglaw", "rans"):
        r = result[fluid]
        print(f"{fluid}: {r['instructions_per_step'] / 1e6:.3f} M instructions per step, "
              f"fix mbs_flow {100 * r['fix_share']:.1f} %")
        for name, share in list(r["fix_parts"].items())[:12]:
            print(f"    {100 * share:6.2f} %  {name}")
    print(f"rans step / loglaw step (instructions): {result['rans_over_loglaw']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
