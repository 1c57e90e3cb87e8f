"""`mbs sweep --slurm` packs its beds here before it writes the job scripts: it prints what that
costs first, and refuses (exit 2, nothing written) a plan whose packing would take more than an
hour here or whose directories would not fit on the disk. Each case runs under a 60 s timeout,
so a regression cannot pack for hours here. A local sweep gets the same estimate and cap."""

import resource

from mbs_cli import QUICK, cli_in_process, run_mbs


def test_a_plan_that_would_pack_for_hours_is_refused(tmp_path):
    out = tmp_path / "sweep"
    proc = run_mbs("sweep", QUICK, "--tau-star", "0.1", "--replicates", "100000", "--slurm",
                   "-o", out, check=False, timeout=60)
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout.startswith("[mbs] preparing here: packing 100000 bed(s) of 170 grains ~ "
                                  "7083.3 min on one core, 100000 run directories")
    assert "would take ~ 118.1 h (more than 1 h on this machine); use fewer --replicates" \
        in proc.stderr
    assert not out.exists()


def test_a_plan_larger_than_the_free_disk_is_refused(small_disk):
    out = small_disk / "sweep"
    # few dump frames, so that the runs' dumps fit and the beds and directories do not
    proc = run_mbs("sweep", QUICK, "--tau-star", "0.1,0.2", "--replicates", "10", "--slurm",
                   "--set", "run.dump_time=0.1", "-o", out, check=False, timeout=60)
    assert proc.returncode == 2, proc.stderr
    assert "--slurm: the sweep's beds and run directories need ~ 5 MB, only 2 MB are free" \
        in proc.stderr
    assert list(small_disk.iterdir()) == []


def test_a_local_sweep_has_the_same_estimate_and_cap(tmp_path):
    """Without --slurm the beds pack here before the runs all the same: the same estimate,
    refused at once (no 100 000 pack_r* folders, no 'Too many open files')."""
    out = tmp_path / "sweep"
    proc = run_mbs("sweep", QUICK, "--tau-star", "0.1", "--replicates", "100000", "-o", out,
                   check=False, timeout=60)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr == ("mbs sweep: error: packing 100000 beds here before the runs would "
                           "take ~ 118.1 h (more than 1 h on this machine); use fewer "
                           "--replicates\n")
    assert not out.exists()


def test_a_local_sweep_holding_more_locks_than_open_files_is_refused(tmp_path, capsys):
    """3 tau* x 100 replicates hold 401 locks while they run; with `ulimit -n 256` that is
    refused before anything is packed (packing them would take 7 min, within the cap)."""
    out = tmp_path / "sweep"
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    resource.setrlimit(resource.RLIMIT_NOFILE, (256, hard))
    try:
        code, err = cli_in_process(capsys, "sweep", QUICK, "--tau-star", "0.1,0.2,0.3",
                                   "--replicates", "100", "-o", out)
    finally:
        resource.setrlimit(resource.RLIMIT_NOFILE, (soft, hard))
    assert code == 2
    assert err == ("mbs sweep: error: the sweep's 300 runs and 100 beds would hold 401 locks "
                   "(open files) while it runs, beyond the 256 open files this process may "
                   "have (ulimit -n); run fewer --replicates or tau* at a time, or with "
                   "--slurm\n")
    assert not out.exists()
