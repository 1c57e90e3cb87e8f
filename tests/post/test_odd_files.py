"""Full disks and odd files: `mbs keys` and `mbs info` into a full disk say so in one line
(exit 1); `mbs post` and `mbs movie` on a full disk leave the tables and the movie they had (no
empty transport.csv or movie.gif, no temporary file); `mbs status` never waits on a FIFO where
a record or a log should be. The full-disk cases need a small tmpfs (root)."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

from mbs.cli import main
from mbs.post.synthetic import make_run

from mbs_cli import MBS
from mounts import small_tmpfs

FULL = Path("/dev/full")


@pytest.mark.parametrize("command", [["keys"], ["info"], ["info", "--json"]])
def test_output_into_a_full_disk(command):
    if not FULL.exists():
        pytest.skip("no /dev/full on this machine")
    with open(FULL, "w") as full:
        proc = subprocess.run([str(MBS), *command], stdout=full, stderr=subprocess.PIPE,
                              text=True, timeout=60)
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr == (f"mbs {command[0]}: error: cannot write its output: No space left "
                           "on device\n"), proc.stderr


def _fill(disk: Path) -> None:
    """Fill the file system of `disk` to its last byte (unbuffered writes, smaller and smaller)."""
    fd = os.open(disk / "filler", os.O_WRONLY | os.O_CREAT)
    try:
        for size in (1 << 16, 1 << 10, 1):
            try:
                while True:
                    os.write(fd, bytes(size))
            except OSError:
                pass
    finally:
        os.close(fd)


def _files(folder: Path) -> dict:
    return {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}


def test_post_and_movie_on_a_full_disk_keep_their_old_files(tmp_path, capsys):
    with small_tmpfs(tmp_path / "disk", "4m") as disk:
        run = make_run(disk / "run")
        assert main(["post", str(run)]) == 0
        assert main(["movie", str(run), "--max-frames", "3"]) == 0
        before = _files(run)
        assert before["transport.csv"] and before["movie.gif"]
        _fill(disk)
        capsys.readouterr()
        assert main(["post", str(run)]) == 1
        err = capsys.readouterr().err
        assert "No space left on device" in err and err.count("\n") <= 2, err
        assert main(["movie", str(run), "--max-frames", "3"]) == 1
        err = capsys.readouterr().err
        assert f"{run / 'movie.gif'}: No space left on device" in err, err
        after = _files(run)
        assert after == before                  # the tables and the movie as they were
        assert not [p.name for p in run.iterdir() if ".tmp" in p.name]


def _sweep(where: Path, n: int = 3) -> Path:
    sweep = where / "sweep"
    runs = [{"tau_star": 0.1 * k, "replicate": 1, "dir": f"tau_{0.1 * k:.4f}",
             "status": "running"} for k in range(1, n + 1)]
    sweep.mkdir()
    (sweep / "sweep.json").write_text(json.dumps({"tau_star": [r["tau_star"] for r in runs],
                                                  "runs": runs}))
    for r in runs:
        (sweep / r["dir"]).mkdir()
        (sweep / r["dir"] / "run.json").write_text(json.dumps(
            {"status": "running", "started": True, "total_steps": 100, "dt": 1e-5,
             "log_file": "log.lammps"}))
        (sweep / r["dir"] / "log.lammps").write_text("Step Time\n50 0.0005\n")
    return sweep


def test_status_does_not_wait_on_a_fifo(tmp_path):
    sweep = _sweep(tmp_path)
    (sweep / "tau_0.2000" / "run.json").unlink()
    os.mkfifo(sweep / "tau_0.2000" / "run.json")
    (sweep / "tau_0.3000" / "log.lammps").unlink()
    os.mkfifo(sweep / "tau_0.3000" / "log.lammps")
    proc = subprocess.run([str(MBS), "status", str(sweep)], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 1, proc.stderr
    rows = proc.stdout.splitlines()
    assert rows[0].split()[:3] == ["tau_0.1000", "running", "50"]
    assert rows[1].split()[:2] == ["tau_0.2000", "corrupt"] and "not a regular file" in rows[1]
    assert rows[2].split()[:2] == ["tau_0.3000", "corrupt"] and "not a regular file" in rows[2]


def test_status_of_a_fifo_sweep_json(tmp_path):
    folder = tmp_path / "sweep"
    folder.mkdir()
    os.mkfifo(folder / "sweep.json")
    proc = subprocess.run([str(MBS), "status", str(folder)], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2 and "sweep.json: not a regular file" in proc.stderr, proc.stderr
