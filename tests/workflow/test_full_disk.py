"""A run that fills its disk says "No space left on device", is marked failed in run.json (in
the space the run keeps for its record) and leaves no temporary file behind. Needs a small
tmpfs, so root."""

import json

import pytest

from mbs_cli import QUICK, run_mbs


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_full_disk_marks_the_run_failed_and_says_so(quick_bed, small_disk, command):
    out = small_disk / "out"
    # few dump frames (the dump estimate passes before the run), a restart file every 0.05 s:
    # the restart files fill the disk
    proc = run_mbs(command, QUICK, "--tau-star", "0.1", "--set", "run.run_time=3",
                   "--set", "run.dump_time=0.5", "--set", "run.restart_time=0.05",
                   "--bed", quick_bed, "-o", out, check=False, timeout=120)
    assert proc.returncode == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    run_dir = out if command == "run" else out / "tau_0.1000"
    record = json.loads((run_dir / "run.json").read_text())
    assert record["status"] == "failed"
    assert "No space left on device" in record["error"]
    assert "No space left on device" in proc.stdout
    leftovers = [p.name for p in small_disk.rglob(".*") if ".tmp" in p.name
                 or p.name == ".mbs.reserve"]
    assert leftovers == []
    if command == "sweep":
        shown = run_mbs("status", out, check=False)
        assert shown.returncode == 1
        assert shown.stdout.splitlines()[0].split()[:2] == ["tau_0.1000", "failed"]
