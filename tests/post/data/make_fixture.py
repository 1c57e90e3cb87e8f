"""Make the real-dump fixture of tests/post/test_real_fixture.py from the project's own quick deck.

    .venv/bin/python tests/post/data/make_fixture.py          (from any directory but the repo root)
    .venv/bin/python tests/post/data/make_fixture.py --expected-only


Runs `mbs run inputs/quick.toml --tau-star 0.3` (real LAMMPS with the fix plugin: 170 grains, three
classes, packed then 0.1 s spin-up and a 0.3 s window, a dump frame every 0.01 s: 31 frames) in a
temporary directory and keeps what `mbs post` reads: run.json (absolute paths made relative),
log.lammps (gzipped) and dump.lammpstrj (gzipped, every frame and column as LAMMPS wrote them).
Then it runs `mbs post` on the copy and stores the numbers the regression test compares with in
expected.json. Regenerate only on purpose (a new deck or fix changes the data; a change of the
post-processing that changes expected.json must be explained in its commit); --expected-only
keeps the stored run and only recomputes expected.json with the installed post-processing.
"""

from __future__ import annotations

import gzip
import json
import shutil
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[2]
CONFIG = REPO / "inputs" / "quick.toml"
TAU_STAR = 0.3
SETTINGS = ["run.spinup_time=0.1", "run.run_time=0.3", "run.dump_time=0.01"]


def expected_numbers(summary: dict) -> dict:
    """The numbers test_real_fixture.py compares (a subset of summary.json)."""
    keys = ("q", "q_se", "q_star", "q_star_se", "n_grains", "tau_star_i")
    return {"classes": [{k: row[k] for k in keys} for row in summary["classes"]],
            "total": summary["total"],
            "window": {k: summary["window"][k] for k in ("t_start", "t_end", "i_start", "i_end",
                                                          "steady")},
            "bed": {k: summary["bed"][k] for k in ("y_b0", "y_b_final", "y_b_rise_window_over_dm")},
            "surface": {k: summary["surface"][k] for k in ("y_b_window_mean", "k_s_window_mean",
                                                           "composition_window_mean")},
            "profiles": {k: summary["profiles"][k] for k in ("z_over_dm", "velocity",
                                                             "concentration", "velocity_all")},
            "exchange_layer": {k: summary["exchange_layer"][k] for k in (
                "thickness_over_dm", "status", "z_motion_stops_over_dm", "cutoff_velocity")},
            "n_frames": summary["n_frames"]}


def unpack(dest: Path) -> Path:
    """The fixture as a run directory under dest (what the test analyses)."""
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copy(HERE / "run.json", dest / "run.json")
    for name in ("log.lammps", "dump.lammpstrj"):
        with gzip.open(HERE / f"{name}.gz", "rb") as src, open(dest / name, "wb") as out:
            shutil.copyfileobj(src, out)
    return dest


def main(argv: list[str]) -> int:
    if "--expected-only" not in argv and make_run() != 0:
        return 1
    from mbs.post import post_run
    from mbs.post.tables import jsonable
    with tempfile.TemporaryDirectory() as tmp:
        summary = post_run(unpack(Path(tmp) / "run"), reader="numpy", write=False)
    (HERE / "expected.json").write_text(
        json.dumps(expected_numbers(jsonable(summary)), indent=1, allow_nan=False) + "\n")
    size = sum((HERE / n).stat().st_size for n in ("run.json", "log.lammps.gz",
                                                   "dump.lammpstrj.gz", "expected.json"))
    print(f"wrote {HERE} ({size / 1e3:.0f} kB): {summary['n_frames']} frames, "
          f"exchange layer {summary['exchange_layer']['status']}")
    return 0


def make_run() -> int:
    """Run the quick deck and store run.json, log.lammps.gz and dump.lammpstrj.gz here."""
    from mbs.cli import main as mbs
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(tmp) / "tau_0.3"
        args = ["run", str(CONFIG), "--tau-star", str(TAU_STAR), "-o", str(run_dir)]
        for s in SETTINGS:
            args += ["--set", s]
        if mbs(args) != 0:
            print("make_fixture: mbs run failed", file=sys.stderr)
            return 1
        info = json.loads((run_dir / "run.json").read_text())
        text = json.dumps(info, indent=1)
        for prefix, name in ((str(run_dir), "."), (str(REPO), "<repo>")):
            text = text.replace(prefix, name)
        (HERE / "run.json").write_text(text + "\n")
        for name in ("log.lammps", "dump.lammpstrj"):
            with open(run_dir / name, "rb") as src, \
                    gzip.GzipFile(HERE / f"{name}.gz", "wb", mtime=0) as out:
                shutil.copyfileobj(src, out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
