"""The installed `mbs` command, readers of its outputs and short decks run by hand, shared by the
workflow and LIGGGHTS tests."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from mbs import installation
from mbs.io.dump import read_columns
from mbs.io.thermo import thermo_rows
from mbs.workflow import config, stability
from mbs.workflow.render import INPUTS_DIR

MBS = Path(sys.prefix) / "bin" / "mbs"
QUICK = INPUTS_DIR / "quick.toml"
SHIPPED = sorted(INPUTS_DIR.glob("*.toml"))
# a legal directory name full of shell syntax: each part creates a PWNED* file if a generated
# script ever runs it as shell
HOSTILE_NAME = "we ird 'q' \"dq\" $(touch PWNED1) `touch PWNED2` ;touch PWNED3 &touch PWNED4 #c %j"


def short_config(path, mode):
    """The config in `mode`, at a stable dt, with a 10-step run."""
    cfg = config.load(path, [f'contacts.mode="{mode}"', 'contacts.dt_policy="shorten"'])
    stable, _ = stability.with_stable_dt(cfg)
    dt = stable["contacts"]["dt"]
    return config.load(path, [f'contacts.mode="{mode}"', 'contacts.dt_policy="shorten"',
                              "run.spinup_time=0", f"run.run_time={10 * dt!r}",
                              f"run.dump_time={5 * dt!r}", f"run.restart_time={10 * dt!r}"])


def lmp_by_hand(deck, cwd):
    """`lmp -in deck` in cwd, as a user runs a rendered deck."""
    return subprocess.run([str(installation.lmp_path()), "-in", deck, "-log", "log.lammps", "-nocite"],
                          cwd=cwd, env=installation.run_env(), capture_output=True, text=True,
                          timeout=120)


def run_mbs(*args, cwd: Path | None = None, timeout: float = 300, check: bool = True,
            env: dict | None = None) -> subprocess.CompletedProcess:
    """Run the installed mbs command (in `env`, default ours); fail the test with its output if
    check and it fails."""
    env = dict(os.environ if env is None else env)
    proc = subprocess.run([str(MBS), *map(str, args)], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=timeout)
    if check and proc.returncode != 0:
        raise AssertionError(f"mbs {' '.join(map(str, args))} -> {proc.returncode}\n"
                             f"{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return proc


def cli_in_process(capsys, *args) -> tuple[int, str]:
    """(exit code, stderr) of `mbs ARGS` run in this process (argparse's exits included)."""
    from mbs import cli
    try:
        code = cli.main([str(a) for a in args])
    except SystemExit as exc:
        code = exc.code
    return code, capsys.readouterr().err


def read_dump(path: Path) -> dict[int, dict]:
    """Frames of a text dump: step -> {"columns": [...], "data": array}."""
    import numpy as np
    return {step: {"columns": list(frame), "data": np.column_stack(list(frame.values()))}
            for step, frame in read_columns(path).items()}


def read_thermo(path: Path) -> list[dict]:
    """Thermo rows of a LAMMPS log as dicts keyed by the column names."""
    return thermo_rows(path)
