"""Every directory a command writes is locked, a bed it reads is locked shared, and a killed
mbs takes its workers (mpirun and every rank) with it."""

import json
import os
import signal
import subprocess
import time
from pathlib import Path

from mbs_cli import MBS, QUICK, run_mbs

LONG = ["--set", "run.spinup_time=0", "--set", "run.run_time=100", "--set", "run.dump_time=1"]


def _children() -> dict[int, list[int]]:
    tree: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            tree.setdefault(ppid, []).append(int(entry.name))
    return tree


def _descendants(pid: int) -> set[int]:
    tree, found, todo = _children(), set(), [pid]
    while todo:
        for child in tree.get(todo.pop(), []):
            found.add(child)
            todo.append(child)
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _wait_started(run_json: Path, proc, timeout=120.0):
    deadline = time.time() + timeout
    while time.time() < deadline:
        assert proc.poll() is None, proc.communicate()
        if run_json.exists() and json.loads(run_json.read_text()).get("started"):
            return
        time.sleep(0.2)
    raise AssertionError(f"{run_json} never started")


def test_locked_directories_and_workers_die_with_mbs(tmp_path, quick_bed):
    sweep = tmp_path / "S"
    proc = subprocess.Popen([str(MBS), "sweep", str(QUICK), *LONG, "--tau-star", "0.1,0.2",
                             "--np", "2", "--bed", str(quick_bed), "-o", str(sweep)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_started(sweep / "tau_0.1000" / "run.json", proc)
        time.sleep(1.0)
        workers = _descendants(proc.pid)
        assert len(workers) >= 3          # mpirun, its proxy, two ranks

        # a run directory of the sweep, driven from a second command
        other = run_mbs("run", QUICK, *LONG, "--tau-star", "0.1", "--bed", quick_bed,
                        "-o", sweep / "tau_0.1000", check=False)
        assert other.returncode == 2 and "in use by another mbs command" in other.stderr
        # the bed the sweep reads, packed again underneath it
        repack = run_mbs("pack", QUICK, "-o", quick_bed, check=False)
        assert repack.returncode == 2 and "in use" in repack.stderr
        # another run reading the same bed is fine: the bed lock is shared
        assert json.loads((sweep / "tau_0.2000" / "run.json").read_text())["tau_star"] == 0.2

        os.kill(proc.pid, signal.SIGKILL)          # the parent alone, not its group
        proc.wait()
        deadline = time.time() + 15.0
        while time.time() < deadline and any(_alive(p) for p in workers):
            time.sleep(0.2)
        assert not [p for p in workers if _alive(p)], "workers outlived mbs"
    finally:
        if proc.poll() is None:
            os.killpg(os.getpgid(proc.pid), signal.SIGKILL)
            proc.wait()
    # the killed sweep's runs are resumable, never finished
    assert json.loads((sweep / "tau_0.1000" / "run.json").read_text())["status"] == "running"


def test_output_in_the_way_or_read_only(tmp_path):
    a_file = tmp_path / "file"
    a_file.write_text("x")
    read_only = tmp_path / "ro"
    read_only.mkdir()
    read_only.chmod(0o500)
    try:
        # root writes into a mode-500 folder anyway: that case only holds for other users
        outs = [a_file, a_file / "under"] + ([read_only, read_only / "sub"] if os.getuid() else [])
        for out in outs:
            proc = run_mbs("pack", QUICK, "-o", out, check=False)
            assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
            assert str(out) in proc.stderr
    finally:
        read_only.chmod(0o700)
