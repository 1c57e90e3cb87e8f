"""Throughput of the workflow's transport deck in LIGGGHTS 3.8 against LAMMPS, same config, same
packed bed: grain-steps per second of the quick bed and of the Table-1 bed at tau* = 0.3.

    rows = throughput_rows(workdir)        # list of dicts, one per (bed, engine)

Each run is the deck `mbs run --engine E` renders (segments, dumps and restart files included,
as a user runs it), one rank, started as a plain subprocess of the engine's binary (the wheel's
lmp with the plugin; the liggghts binary of `make liggghts`) from the same LAMMPS-packed bed
(bed_cache). Two rates per row: grain-steps per second of LAMMPS's/LIGGGHTS's own "Loop time"
(wall clock of the time steps, setup excluded) and per CPU second of the process (user + sys,
setup included), which a busy shared machine disturbs less. The fastest of `repeats` runs
counts. Without a LIGGGHTS build the LIGGGHTS rows say so in "error".
"""

from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path

from mbs import engines, installation
from mbs.io.rundir import LOG_FILES, RunDir
from mbs.workflow import config as cfg
from mbs.workflow import render
from mbs.workflow.runner import prepare_run

from bed_cache import cached_pack

INPUTS = render.INPUTS_DIR
# (name, config, overrides): spin-up long enough to set the bed moving, a window of whole dumps
BEDS = (
    ("quick", INPUTS / "quick.toml",
     ("run.spinup_time=0.2", "run.run_time=0.4", "run.dump_time=0.01", "run.restart_time=0.2")),
    ("paper_table1", INPUTS / "paper_table1.toml",
     ("run.spinup_time=0.01", "run.run_time=0.03", "run.dump_time=0.005", "run.restart_time=0.01")),
)
LOOP_TIME = re.compile(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps", re.M)


def _command(engine_name: str) -> tuple[list[str], dict, str]:
    """(command line, environment, log file) of one rank of an engine on in.run."""
    log = LOG_FILES[engine_name]
    if engine_name == "lammps":
        env = installation.run_env()
        env.pop("LAMMPS_PLUGIN_PATH", None)          # the deck loads the plugin by path
        return ([str(installation.lmp_path()), "-in", RunDir.DECK, "-var", "resume", "0",
                 "-log", log, "-screen", "none", "-nocite"], env, log)
    from mbs.engines import liggghts
    return liggghts.command(RunDir.DECK, 1, {"resume": 0}, log), liggghts.environment(), log


def run_once(run_dir: Path, engine_name: str) -> dict:
    """Run the prepared run_dir's deck once; {"steps", "loop_time", "cpu_time", "engine_version"}."""
    cmd, env, log = _command(engine_name)
    for stale in [*run_dir.glob(RunDir.RESTARTS), run_dir / RunDir.DUMP]:
        stale.unlink(missing_ok=True)
    proc = subprocess.Popen(cmd, cwd=run_dir, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    text = (run_dir / log).read_text(errors="replace")
    loops = LOOP_TIME.findall(text)
    if proc.returncode != 0 or "ERROR" in text or not loops:
        error = next((l for l in text.splitlines() if "ERROR" in l), f"exit {proc.returncode}")
        raise RuntimeError(f"{engine_name} in {run_dir}: {error.strip()}")
    version = re.search(r"^LIGGGHTS \((Version [^)]*)\)", text, re.M)
    return {"steps": sum(int(n) for _, _, n in loops),
            "loop_time": sum(float(t) for t, _, _ in loops),
            "cpu_time": usage.ru_utime + usage.ru_stime,
            "engine_version": f"LIGGGHTS {version.group(1)}" if version
            else f"LAMMPS {installation.lammps_version()}"}


def measure_bed(name: str, config_path: Path, overrides, workdir: Path, tau_star: float,
                repeats: int) -> list[dict]:
    """The LAMMPS and the LIGGGHTS row of one bed."""
    config = cfg.load(config_path, list(overrides))
    pack_dir = cached_pack(cfg.load(config_path), str(config_path), say=lambda text: None)
    grains = sum(c["n"] for c in config["bed"]["classes"])
    rows = []
    for engine_name in engines.ENGINES:
        row = {"bed": name, "engine": engine_name, "grains": grains, "tau_star": tau_star,
               "dt": config["contacts"]["dt"], "error": None}
        rows.append(row)
        if engine_name == "liggghts" and installation.liggghts_path() is None:
            row["error"] = "LIGGGHTS not built (make liggghts)"
            continue
        run_dir = workdir / f"{name}_{engine_name}"
        prepare_run(config, run_dir, tau_star, pack_dir, str(config_path), engine_name=engine_name)
        try:
            best = min((run_once(run_dir, engine_name) for _ in range(max(1, repeats))),
                       key=lambda r: r["loop_time"])
        except RuntimeError as exc:
            row["error"] = str(exc)
            continue
        row.update(best, grain_steps_per_s=grains * best["steps"] / best["loop_time"],
                   grain_steps_per_cpu_s=grains * best["steps"] / best["cpu_time"])
    base = rows[0].get("grain_steps_per_s")
    for row in rows:
        if base and row.get("grain_steps_per_s"):
            row["relative_to_lammps"] = row["grain_steps_per_s"] / base
    return rows


def throughput_rows(workdir: Path, tau_star: float = 0.3, repeats: int = 2,
                    beds=BEDS) -> list[dict]:
    """Rows {bed, engine, grains, tau_star, dt, steps, loop_time, cpu_time, grain_steps_per_s,
    grain_steps_per_cpu_s, relative_to_lammps, engine_version, error} for every bed in `beds`
    ((name, config path, --set overrides)) in LAMMPS and in LIGGGHTS."""
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    rows = []
    for name, path, overrides in beds:
        rows += measure_bed(name, path, overrides, workdir, tau_star, repeats)
    return rows


if __name__ == "__main__":
    import sys
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        for r in throughput_rows(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tmp)):
            rate = (f"{r['grain_steps_per_s']:.3g} grain-steps/s ({r['grain_steps_per_cpu_s']:.3g} "
                    f"per CPU s), x{r.get('relative_to_lammps', 1):.2f}") if not r["error"] else r["error"]
            print(f"{r['bed']:>13} {r['engine']:>9}: {rate}")
