"""A change to fix mbs_flow that must not move any result, shown: the committed test decks that
exercise the fix are run once with the code before the change and once after, their outputs
(dumps, thermo blocks, fluid profiles, data files, the fix's log lines) are collected under one
folder per side, and the two folders are compared line for line, to the last printed digit.

    .venv/bin/python bench/nothing_moves.py capture DIR     the test decks' outputs -> DIR/outputs
    .venv/bin/python bench/nothing_moves.py collect DIR     DIR/pytest normalised again
    .venv/bin/python bench/nothing_moves.py frozen DIR      frozen-bed forces -> DIR/frozen
    .venv/bin/python bench/nothing_moves.py compare BEFORE AFTER [--frozen-tolerance 1e-12]

`capture` runs pytest on TESTS with --basetemp DIR/pytest (the tests' run folders are kept) and
copies what the fix wrote, in normalised form: the thermo blocks of each log (timings, memory
and command echoes left out: they vary from run to run or name the temporary folder), the lines
the fix itself prints, and every dump, profile and data file as written. `frozen` writes the
per-grain fluid force of the project's packed Table-1 bed (2-D) and of a 3-D bed, frozen, in both
flow modes and all three drag rules, with turbulence: a speed change that alters round-off is
held to FROZEN_TOLERANCE of each column's largest value. `compare` prints, per file, whether it
is identical, and exits 1 if any differs (or, for the frozen forces, departs beyond the
tolerance). Set MBS_CACHE to the cache of the engines built from the code under test.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent

# the decks of issue 29's list: settling of three sizes, rank invariance, kill-and-resume byte
# identity, the LIGGGHTS cross-engine check, clear water and the pocket, the reference outputs;
# and every other test of the fix alone (its decks exercise each keyword)
TESTS = ["tests/fix", "tests/liggghts", "tests/workflow/test_sweep_resume.py",
         "tests/workflow/test_resume_kill_positions.py", "tests/workflow/test_three_d_run.py",
         "tests/workflow/test_pack_and_run.py"]
# output files kept whole (the fix's dumps, fix ave/time profiles, data files)
KEPT = re.compile(r"(dump.*|.*\.lammpstrj|prof.*\.txt|profile.*\.txt|fluid.*\.txt|.*\.data)$")
LOGS = re.compile(r"log\.(lammps|liggghts)$")
# lines of a data file or dump header that name the engine's version or the time
VARYING = re.compile(r"^(LAMMPS data file|LIGGGHTS data file)")
NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^[-+]?(nan|inf)$", re.I)
SOURCE_LINE = re.compile(r" \([^()\s]*\.cpp:\d+\)")
FROZEN_TOLERANCE = 1e-12
FROZEN_BEDS = {2: REPO / "inputs" / "paper_table1.toml", 3: REPO / "inputs" / "quick3d.toml"}


def thermo_and_fix_lines(log: Path) -> list[str]:
    """The thermo blocks of a log (the header and the rows, LIGGGHTS's CPU column left out) and
    the lines the fix prints (its spin-up report, warnings, errors; the source line they name
    left out: it moves with any edit of the file)."""
    out, cpu = [], None
    for line in log.read_text(errors="replace").splitlines():
        words = line.split()
        if words[:1] == ["Step"]:
            cpu = words.index("CPU") if "CPU" in words else None
        elif not words or not all(NUMBER.match(word) for word in words):
            if line.startswith(("fix mbs_flow", "WARNING: fix mbs_flow", "ERROR")):
                out.append(SOURCE_LINE.sub("", line))
            continue
        if cpu is not None and len(words) > cpu:
            words = words[:cpu] + words[cpu + 1:]
        out.append(" ".join(words))
    return out


def log_rows(lines: list[str]) -> dict[tuple[str, str], str]:
    """A normalised log's thermo rows keyed by (their block's header, their step), and its other
    lines keyed by their position among those: a run killed and resumed at another step (the
    kill lands where it lands) has rows only one side has, but no step with two values."""
    rows, header, others = {}, "", 0
    for line in lines:
        words = line.split()
        if words[:1] == ["Step"]:
            header = line
        elif words and all(NUMBER.match(word) for word in words):
            rows[(header, words[0])] = line
        else:
            rows[("", str(others))] = line
            others += 1
    return rows


def collect(pytest_dir: Path, outputs: Path) -> int:
    """Copy the normalised outputs under pytest_dir to outputs/ (same relative paths)."""
    if outputs.exists():
        shutil.rmtree(outputs)
    count = 0
    for path in sorted(pytest_dir.rglob("*")):
        if not path.is_file() or path.is_symlink():
            continue
        relative = path.relative_to(pytest_dir)
        if LOGS.search(path.name):
            lines = thermo_and_fix_lines(path)
        elif KEPT.match(path.name):
            lines = [line for line in path.read_text(errors="replace").splitlines()
                     if not VARYING.match(line)]
        else:
            continue
        target = outputs / relative
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text("\n".join(lines) + "\n")
        count += 1
    return count


def capture(folder: Path, tests: list[str]) -> int:
    pytest_dir = folder / "pytest"
    folder.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--basetemp",
           str(pytest_dir), *tests]
    proc = subprocess.run(cmd, cwd=REPO)
    count = collect(pytest_dir, folder / "outputs")
    print(f"{count} output files in {folder / 'outputs'} (pytest exit {proc.returncode})")
    return proc.returncode


def frozen_deck(bed_data: Path, dimension: int, ustar: float, fluid: str, drag: str,
                plugin: str) -> str:
    """The packed bed read, nothing integrated, contacts off: 25 steps of the fix's forces, a
    fluid step every 5 (rans), turbulence redrawn every 10, dumped at steps 0, 12 and 25."""
    boundary = "p f p" if dimension == 2 else "p p f"
    profile = ("fix prof all ave/time 25 1 25 f_flow[1] f_flow[2] f_flow[3] f_flow[4] f_flow[5] "
               "mode vector file prof.txt format \" %.17g\"\n") if fluid == "rans" else ""
    return f"""units si
dimension {dimension}
atom_style sphere
atom_modify map array
boundary {boundary}
read_data {bed_data}
plugin load {plugin}
comm_modify vel yes
group mobile type 1:99
group bottom type 100
group mobile subtract all bottom
pair_style zero 0.01
pair_coeff * *
fix flow mobile mbs_flow ustar {ustar!r} depth 0.2 turbulence yes turbulence_interval 10 seed 5 fluid {fluid} drag {drag} coupling_every 5
timestep 1.0e-5
dump d mobile custom 12 dump.txt id x y z radius f_flow[1] f_flow[2] f_flow[3] f_flow[4]
dump_modify d sort id format float %.17g
{profile}thermo_style custom step f_flow[1] f_flow[2] f_flow[3] f_flow[4] f_flow[5] f_flow[6] f_flow[7] f_flow[8]
thermo_modify format float %.17g
thermo 5
run 25
"""


def frozen(folder: Path) -> int:
    """The frozen-bed forces of both beds, modes and rules, into folder/frozen/<dim>d_<fluid>_<drag>."""
    sys.path.insert(0, str(HERE))
    from bed_cache import cached_pack
    from mbs import installation
    from mbs.io.datafile import read_data_atoms
    from mbs.workflow import config as cfg

    out = folder / "frozen"
    for dimension, config_path in FROZEN_BEDS.items():
        config = cfg.load(config_path)
        pack_dir = cached_pack(config, str(config_path), say=lambda text: None)
        bed = pack_dir / "bed.data"
        atoms = read_data_atoms(bed)
        bottom_type = int(atoms["type"].max())
        d_m = float(np.mean(atoms["diameter"][atoms["type"] != bottom_type]))
        # about tau* 0.3 on the number-mean diameter
        ustar = float(np.sqrt(0.3 * 1.65 * 9.81 * d_m))
        for fluid in ("loglaw", "rans"):
            for drag in ("frontal", "centre", "volume"):
                workdir = out / f"{dimension}d_{fluid}_{drag}"
                workdir.mkdir(parents=True, exist_ok=True)
                deck = frozen_deck(bed, dimension, ustar, fluid, drag, str(installation.plugin_path()))
                deck = deck.replace("type 100", f"type {bottom_type}")
                (workdir / "in.deck").write_text(deck)
                proc = subprocess.run([str(installation.lmp_path()), "-in", "in.deck", "-log",
                                       "log.lammps", "-nocite", "-screen", "none"], cwd=workdir,
                                      env=installation.run_env())
                if proc.returncode != 0:
                    print(f"{workdir}: lmp failed ({proc.returncode})")
                    return 1
                (workdir / "thermo.txt").write_text("\n".join(thermo_and_fix_lines(workdir / "log.lammps")) + "\n")
                print(f"{workdir.name}: {len(atoms)} atoms, u* {ustar:.4g} m/s")
    return 0


def numeric_departure(before: Path, after: Path) -> float:
    """The largest |after - before| of a numeric column over that column's largest |before|,
    over the columns of two files of the same layout (a dump, a profile, a thermo block); inf
    if their layouts differ (a line with other words or another count of numbers)."""
    old, new = before.read_text().splitlines(), after.read_text().splitlines()
    if len(old) != len(new):
        return float("inf")
    scale: dict[tuple[int, int], float] = {}
    departure: dict[tuple[int, int], float] = {}
    for line_old, line_new in zip(old, new):
        a, b = line_old.split(), line_new.split()
        if len(a) != len(b):
            return float("inf")
        for k, (x, y) in enumerate(zip(a, b)):
            try:
                u, v = float(x), float(y)
            except ValueError:
                if x != y:
                    return float("inf")
                continue
            key = (len(a), k)        # a column of the lines with this many words
            scale[key] = max(scale.get(key, 0.0), abs(u))
            departure[key] = max(departure.get(key, 0.0), abs(v - u))
    return max((d / scale[key] if scale[key] > 0 else (0.0 if d == 0 else float("inf")))
               for key, d in departure.items()) if departure else 0.0


def compared_files(root: Path, kind: str) -> set[Path]:
    """The files under root to compare; the frozen runs' raw logs hold their timings (their
    thermo.txt is compared), their decks are the inputs."""
    if not root.exists():
        return set()
    return {p.relative_to(root) for p in root.rglob("*")
            if p.is_file() and not (kind == "frozen" and (LOGS.search(p.name) or p.name == "in.deck"))}


def compare(before: Path, after: Path, tolerance: float) -> int:
    status = 0
    for kind in ("outputs", "frozen"):
        old_root, new_root = before / kind, after / kind
        if not old_root.exists():
            continue
        old, new = compared_files(old_root, kind), compared_files(new_root, kind)
        for missing in sorted(old ^ new):
            print(f"{kind}/{missing}: only {'before' if missing in old else 'after'}")
            status = 1
        same = differ = killed = 0
        for relative in sorted(old & new):
            a, b = (old_root / relative).read_bytes(), (new_root / relative).read_bytes()
            if a == b:
                same += 1
                continue
            if kind == "frozen":
                worst = numeric_departure(old_root / relative, new_root / relative)
                verdict = worst <= tolerance
                print(f"{kind}/{relative}: differs by at most {worst:.2e} of a column's largest "
                      f"value ({'within' if verdict else 'BEYOND'} {tolerance:g})")
                differ += 0 if verdict else 1
                status = status if verdict else 1
                continue
            lines_a, lines_b = a.decode(errors="replace").splitlines(), b.decode(errors="replace").splitlines()
            if LOGS.search(relative.name):
                rows_a, rows_b = log_rows(lines_a), log_rows(lines_b)
                common = rows_a.keys() & rows_b.keys()
                if all(rows_a[key] == rows_b[key] for key in common):
                    print(f"{kind}/{relative}: the {len(common)} rows both have are identical "
                          f"({len(rows_a) - len(common)} before only, {len(rows_b) - len(common)} "
                          "after only: a run killed at another point)")
                    killed += 1
                    continue
            first = next((k for k, (x, y) in enumerate(zip(lines_a, lines_b)) if x != y),
                         min(len(lines_a), len(lines_b)))
            print(f"{kind}/{relative}: DIFFERS from line {first + 1} "
                  f"({len(lines_a)} lines before, {len(lines_b)} after)")
            differ += 1
            status = 1
        print(f"{kind}: {same} files identical, {killed} logs of killed runs identical where both "
              f"have a row, {differ} differ, {len(old ^ new)} on one side only")
    return status


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("capture")
    p.add_argument("folder", type=Path)
    p.add_argument("tests", nargs="*", default=TESTS)
    p = sub.add_parser("collect", help="normalise DIR/pytest into DIR/outputs again")
    p.add_argument("folder", type=Path)
    p = sub.add_parser("frozen")
    p.add_argument("folder", type=Path)
    p = sub.add_parser("compare")
    p.add_argument("before", type=Path)
    p.add_argument("after", type=Path)
    p.add_argument("--frozen-tolerance", type=float, default=FROZEN_TOLERANCE)
    args = parser.parse_args(argv)
    if "MBS_CACHE" not in os.environ:
        print("note: MBS_CACHE is not set; the engines of ~/.cache/mbs are used")
    if args.command == "capture":
        return capture(args.folder.resolve(), args.tests)
    if args.command == "collect":
        folder = args.folder.resolve()
        print(f"{collect(folder / 'pytest', folder / 'outputs')} output files in {folder / 'outputs'}")
        for log in sorted((folder / "frozen").glob("*/log.lammps")):
            (log.parent / "thermo.txt").write_text("\n".join(thermo_and_fix_lines(log)) + "\n")
        return 0
    if args.command == "frozen":
        return frozen(args.folder.resolve())
    return compare(args.before, args.after, args.frozen_tolerance)


if __name__ == "__main__":
    sys.exit(main())
