"""A run's dump is estimated before anything runs: above 1 GiB the command says so, above the
free disk space it refuses (exit 2, nothing written). Each command here runs under 60 s, so a
regression cannot dump for hours."""

import pytest

from mbs.workflow.bed import box
from mbs.io.dump import estimated_size, scan_dump
from mbs.workflow import config, runner

from mbs_cli import QUICK, run_mbs

EVERY_STEP = ["run.dump_time=1e-9"]        # rounds up to one step: a frame every step


def test_the_estimate_is_the_frames_of_the_window_times_their_size(tmp_path, quick_bed):
    """A real 0.02 s run of the quick bed, a frame every 0.002 s: 11 frames of 170 grains, and
    the estimate at or above the file by at most 20 % (a value written as 0 is one character:
    grains the water does not reach make the file smaller, and the disk check errs safe)."""
    cfg = config.load(QUICK, ["run.spinup_time=0", "run.run_time=0.02", "run.dump_time=0.002"])
    frames, size = runner.dump_estimate(box.resolve(cfg))
    assert frames == 11 and size == estimated_size(170, 11, 2) == 11 * (300 + 170 * 101)
    out = tmp_path / "run"
    run_mbs("run", QUICK, "--tau-star", "0.1", "--set", "run.spinup_time=0", "--set",
            "run.run_time=0.02", "--set", "run.dump_time=0.002", "--bed", quick_bed, "-o", out,
            timeout=60)
    dump = out / "dump.lammpstrj"
    assert scan_dump(dump).n_frames == 11
    assert dump.stat().st_size <= size <= 1.2 * dump.stat().st_size


def test_warned_above_a_gibibyte_refused_above_the_free_space():
    # every step of a 3 s window at dt 2e-5: 150 001 frames of 170 grains, 2.2 GiB
    cfg = config.load(QUICK, [*EVERY_STEP, "run.run_time=3.0"])
    frames, size = runner.dump_estimate(box.resolve(cfg))
    assert frames == 150_001 and size == 150_001 * (300 + 170 * 101)
    warning = runner.check_dump_volume(box.resolve(cfg), "out", free=10 * size)
    assert warning == "the dump of 150001 frames, 2.44 GiB (run.dump_time = 1e-09 s)"
    with pytest.raises(ValueError, match=r"5 dumps of 150001 frames, 12.2 GiB, would not fit in "
                                         r"the 4.88 GiB free in out"):
        runner.check_dump_volume(box.resolve(cfg), "out", n_runs=5,
                                  free=2 * size)
    small = config.load(QUICK)
    assert runner.check_dump_volume(box.resolve(small), "out", free=10**12) is None


@pytest.mark.parametrize("command", [["run", "--tau-star", "0.1"], ["sweep", "--tau-star", "0.1,0.2"]])
def test_a_dump_larger_than_the_disk_is_refused_before_packing(tmp_path, command):
    """Every step of 1e4 s: 5e8 frames, 7 TB."""
    out = tmp_path / "out"
    proc = run_mbs(command[0], QUICK, *command[1:], "--set", EVERY_STEP[0], "--set",
                   "run.run_time=1e4", "-o", out, check=False, timeout=60)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert "run.dump_time = 1e-09 s" in proc.stderr and "would not fit" in proc.stderr
    assert not out.exists()
