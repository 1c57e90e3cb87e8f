"""Killing only `mbs` leaves no <defunct> entry behind it but its one direct child: every other
process it started (mpirun's proxy, the worker ranks) is reaped by the process that started it.
The direct child, like `mbs` itself, is reaped by whoever adopts it; here a subreaper stands
for the process that started `mbs` and reports what it adopted."""

import json
import subprocess
import sys

import pytest

from mbs_cli import MBS, QUICK

LONG = ["--set", "run.spinup_time=0", "--set", "run.run_time=100", "--set", "run.dump_time=1"]

# run as a subreaper: start mbs, kill it alone once its runs have started, and report the
# zombies adopted once everything it started is dead (then reap them)
SUBREAPER = r"""
import ctypes, json, os, signal, subprocess, sys, time
from pathlib import Path
ctypes.CDLL(None).prctl(36, 1)                      # PR_SET_CHILD_SUBREAPER
cmd, run_json = json.loads(sys.argv[1]), Path(sys.argv[2])

def stat(pid):
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    name, rest = text[text.index("(") + 1:text.rindex(")")], text.rsplit(")", 1)[1].split()
    return name, rest[0], int(rest[1])             # comm, state, ppid

def descendants(root):
    tree = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit() and (s := stat(entry.name)):
            tree.setdefault(s[2], []).append(int(entry.name))
    found, todo = {}, [root]
    while todo:
        for child in tree.get(todo.pop(), []):
            found[child] = stat(child)[0]
            todo.append(child)
    return found

mbs = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
deadline = time.time() + 120
while time.time() < deadline and not (run_json.exists() and '"started": true' in run_json.read_text()):
    time.sleep(0.1)
time.sleep(1.0)
started = descendants(mbs.pid)
direct = [p for p in started if stat(p) and stat(p)[2] == mbs.pid]
os.kill(mbs.pid, signal.SIGKILL)
mbs.wait()
deadline = time.time() + 20
while time.time() < deadline and any(stat(p) and stat(p)[1] != "Z" for p in started):
    time.sleep(0.1)
time.sleep(1.0)                                      # parents reap what they see die
adopted = [p for p in started if stat(p) and stat(p)[1] == "Z" and stat(p)[2] == os.getpid()]
alive = [p for p in started if stat(p) and stat(p)[1] != "Z"]
print(json.dumps({"started": started, "direct": direct, "adopted": adopted, "alive": alive}))
for p in started:
    try:
        os.waitpid(p, os.WNOHANG)
    except ChildProcessError:
        pass
"""


@pytest.mark.parametrize("ranks", ["1", "2"])
def test_only_the_direct_child_is_left_to_its_adopter(quick_bed, tmp_path, ranks):
    sweep = tmp_path / "S"
    cmd = [str(MBS), "sweep", str(QUICK), *LONG, "--tau-star", "0.1,0.2", "--np", ranks,
           "--bed", str(quick_bed), "-o", str(sweep)]
    proc = subprocess.run([sys.executable, "-c", SUBREAPER, json.dumps(cmd),
                           str(sweep / "tau_0.1000" / "run.json")], capture_output=True,
                          text=True, timeout=180)
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout)
    assert len(report["started"]) == (1 if ranks == "1" else 4), report   # mpirun, proxy, 2 ranks
    assert report["alive"] == [], report
    assert len(report["direct"]) == 1 and report["adopted"] == report["direct"], report
