"""`mbs sweep --slurm` packs its beds here before it writes the job scripts: it prints what that
costs first, and refuses (exit 2, nothing written) a plan whose packing would take more than an
hour here or whose directories would not fit on the disk. Each case runs under a 60 s timeout,
so a regression cannot pack for hours here."""

from mbs_cli import QUICK, run_mbs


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
