"""The generated batch scripts under the real sbatch of conftest.py: a sweep whose -o and whose
submission directory are named with shell syntax (quotes, $( ), backticks, ;, &, #, %) runs its
array task and its report job to completion, writes the logs where the scripts say, and runs
none of that syntax (no PWNED* file anywhere)."""

from __future__ import annotations

import re

from mbs_cli import HOSTILE_NAME, QUICK, run_mbs

SHORT = ("--set", "run.spinup_time=0.01", "--set", "run.run_time=0.02")


def test_sbatch_runs_scripts_of_hostile_paths_and_nothing_planted(slurm_cluster, tmp_path):
    here = tmp_path / f"cwd {HOSTILE_NAME}"
    here.mkdir()
    out = here / HOSTILE_NAME
    proc = run_mbs("sweep", QUICK, "--tau-star", "0.1", *SHORT, "-o", HOSTILE_NAME, "--slurm",
                   "--submit", "--partition", slurm_cluster.partition, "--time", "0:10:00",
                   "--nodes", "1", cwd=here, env=slurm_cluster.env, timeout=300)
    ids = re.search(r"job array (\d+) \(1 tasks\), report job (\d+)", proc.stdout)
    assert ids, proc.stdout
    array, report = ids.groups()
    states = slurm_cluster.wait_jobs([array, report], timeout=600)
    assert states == {f"{array}_0": "COMPLETED", report: "COMPLETED"}, \
        (states, slurm_cluster.logs())
    assert "tau_0.1000: finished" in (out / "slurm" / "task_0.out").read_text()
    assert (out / "report" / "report.md").is_file(), (out / "slurm" / "report.out").read_text()
    assert not list(tmp_path.rglob("PWNED*"))
