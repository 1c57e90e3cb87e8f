"""`mbs sweep --slurm --submit` against the real single-node Slurm of conftest.py when sbatch
refuses: the job array is tried with `sbatch --test-only` before any bed is packed, so a partition
that does not exist, more ranks a run than its node has or an array beyond its MaxArraySize is one
line with sbatch's own message, exit 1, and nothing written; a submission refused after the
beds are packed is one line too, saying what is prepared."""

from __future__ import annotations

import pytest

from mbs.workflow import slurm

from mbs_cli import QUICK, run_mbs

SHORT = ("--set", "run.spinup_time=0.01", "--set", "run.run_time=0.02")

# (arguments, sbatch's own words): the test cluster has one node, partition mbs and Slurm's
# default MaxArraySize of 1001
REFUSED = {
    "no such partition": (["--tau-star", "0.1", "--partition", "nosuch"],
                          "invalid partition specified: nosuch"),
    "more ranks than the node has": (["--tau-star", "0.1", "--np", "64", "--ranks-per-run",
                                      "64"], "Requested node configuration is not available"),
    "array beyond MaxArraySize": (["--tau-star", "0.01:1:501", "--replicates", "2"],
                                  "Invalid job array specification"),
}


@pytest.mark.parametrize("case", REFUSED)
def test_a_job_sbatch_refuses_is_refused_before_packing(slurm_cluster, tmp_path, case):
    args, said = REFUSED[case]
    out = tmp_path / "sweep"
    proc = run_mbs("sweep", QUICK, *args, *SHORT, "-o", out, "--slurm", "--submit",
                   cwd=tmp_path, env=slurm_cluster.env, check=False, timeout=120)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    errors = proc.stderr.splitlines()
    assert len(errors) == 1 and errors[0].startswith(
        "mbs sweep: error: sbatch refuses the job array (sbatch --test-only), nothing packed: "
        ), proc.stderr
    assert said in errors[0] and "Traceback" not in proc.stderr
    assert not out.exists()


def test_a_submission_refused_after_preparing_says_what_is_prepared(slurm_cluster, tmp_path,
                                                                   monkeypatch):
    """Scripts written without --submit for a partition the cluster lacks, then submitted:
    sbatch's own message in one line, the runs left prepared, no jobs.json."""
    out = tmp_path / "sweep"
    run_mbs("sweep", QUICK, "--tau-star", "0.1", *SHORT, "-o", out, "--slurm", "--partition",
            "nosuch", cwd=tmp_path, timeout=120)
    paths = {"array": out / "slurm" / slurm.ARRAY_SCRIPT, "report": out / "slurm" /
             slurm.REPORT_SCRIPT}
    for name, value in slurm_cluster.env.items():
        monkeypatch.setenv(name, value)
    with pytest.raises(slurm.SubmissionFailed) as err:
        slurm.submit(paths)
    text = str(err.value)
    assert "\n" not in text and "Invalid partition name specified" in text, text
    assert text.endswith(f"the runs are prepared and the scripts in {out / 'slurm'}: run the "
                         "same command again, or submit them by hand")
    assert not (out / "slurm" / slurm.JOBS_JSON).exists()
    status = run_mbs("status", out, cwd=tmp_path)
    assert status.stdout.strip().endswith("0 done, 0 running, 0 failed, 1 pending")
