"""A real single-node Slurm for the tests: Debian's slurmctld + slurmd + munged, configured in a
temporary directory, started once per session and stopped after.

Needs root (the daemons and apt-get); Slurm and munge are installed with apt-get when missing.
The tests skip only where that is impossible (not root, or no apt-get).
"""

from __future__ import annotations

import os
import random
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

PACKAGES = ["slurm-wlm", "munge"]
DAEMONS = ("munged", "slurmctld", "slurmd")
NODE = "mbs-node"
PARTITION = "mbs"
START_TIMEOUT = 60.0


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def ensure_slurm_installed() -> None:
    """Install Slurm and munge with apt-get if a daemon is missing; skip where that cannot be."""
    if all(shutil.which(d) or Path("/usr/sbin", d).exists() for d in DAEMONS):
        return
    if os.geteuid() != 0:
        pytest.skip("Slurm is not installed and installing it needs root")
    if not shutil.which("apt-get"):
        pytest.skip("Slurm is not installed and there is no apt-get to install it")
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    apt = ["apt-get", "-o", "DPkg::Lock::Timeout=600"]
    subprocess.run(apt + ["update", "-q"], check=True, env=env, capture_output=True)
    subprocess.run(apt + ["install", "-y", "-q", "--no-install-recommends", *PACKAGES],
                   check=True, env=env, capture_output=True)


def _sbin(name: str) -> str:
    return shutil.which(name) or str(Path("/usr/sbin", name))


class SlurmCluster:
    """One node, one partition; `env` points Slurm's client commands at this cluster."""

    def __init__(self, root: Path, cpus: int):
        self.root = root
        self.cpus = cpus
        self.conf = root / "slurm.conf"
        self.socket = root / "munge" / "munge.socket"
        self.partition = PARTITION
        self.procs: dict[str, subprocess.Popen] = {}
        self.env = dict(os.environ, SLURM_CONF=str(self.conf))

    # ------------------------------------------------------------ configuration

    def write_config(self) -> None:
        for sub in ("munge", "state", "spool", "log"):
            (self.root / sub).mkdir(parents=True, exist_ok=True)
        # munged refuses a key readable by others; clients of any user must reach the socket,
        # so every folder on its path is x for group and others (munged checks both)
        key = self.root / "munge" / "munge.key"
        key.write_bytes(os.urandom(1024))
        key.chmod(0o600)
        for folder in [self.socket.parent, *self.socket.parent.parents]:
            mode = folder.stat().st_mode
            if mode & 0o011 != 0o011:
                folder.chmod(mode | 0o011)
        r = self.root
        lines = {
            "ClusterName": "mbs",
            "SlurmctldHost": "localhost",
            "SlurmctldPort": _free_port(),
            "SlurmdPort": _free_port(),
            "SlurmUser": "root",
            "SlurmdUser": "root",
            "AuthType": "auth/munge",
            "CredType": "cred/munge",
            "AuthInfo": f"socket={self.socket}",
            "StateSaveLocation": r / "state",
            "SlurmdSpoolDir": r / "spool",
            "SlurmctldPidFile": r / "slurmctld.pid",
            "SlurmdPidFile": r / "slurmd.pid",
            "SlurmctldLogFile": r / "log" / "slurmctld.log",
            "SlurmdLogFile": r / "log" / "slurmd.log",
            "ProctrackType": "proctrack/linuxproc",
            "TaskPlugin": "task/none",
            "MpiDefault": "pmi2",
            "JobAcctGatherType": "jobacct_gather/none",
            "AccountingStorageType": "accounting_storage/none",
            "JobCompType": "jobcomp/none",
            "SchedulerType": "sched/backfill",
            "SelectType": "select/cons_tres",
            "SelectTypeParameters": "CR_Core",
            "ReturnToService": 2,
            "SlurmdParameters": "config_overrides",
            "MinJobAge": 300,
            "SlurmctldTimeout": 30,
            "SlurmdTimeout": 30,
            # MPICH names its shared-memory segments after the PMI job id: two test clusters on
            # one machine (parallel CI jobs) both starting at job 1 cross-talk in MPI_Init
            "FirstJobId": random.randint(10_000, 50_000_000),
        }
        text = "".join(f"{k}={v}\n" for k, v in lines.items())
        text += (f"NodeName={NODE} NodeAddr=127.0.0.1 CPUs={self.cpus} RealMemory=1000 "
                 "State=UNKNOWN\n"
                 f"PartitionName={PARTITION} Nodes={NODE} Default=YES MaxTime=INFINITE State=UP\n")
        self.conf.write_text(text)

    # ------------------------------------------------------------ daemons

    def _start(self, name: str, cmd: list[str]) -> None:
        out = open(self.root / "log" / f"{name}.out", "wb")
        self.procs[name] = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT,
                                            env=self.env, start_new_session=True)
        out.close()

    def start(self) -> None:
        m = self.root / "munge"
        self._start("munged", [_sbin("munged"), "--foreground", "--force",
                               f"--socket={self.socket}", f"--key-file={m / 'munge.key'}",
                               f"--pid-file={m / 'munged.pid'}", f"--log-file={m / 'munged.log'}",
                               f"--seed-file={m / 'munged.seed'}"])
        self._wait(lambda: self.socket.exists(), "munged socket")
        self._start("slurmctld", [_sbin("slurmctld"), "-D", "-c", "-f", str(self.conf)])
        self._wait(lambda: self.slurm(["scontrol", "ping"], check=False).returncode == 0,
                   "slurmctld")
        self._start("slurmd", [_sbin("slurmd"), "-D", "-N", NODE, "-f", str(self.conf)])
        self._wait(lambda: self.node_state() == "idle", f"node {NODE} idle")

    def _wait(self, ready, what: str) -> None:
        deadline = time.monotonic() + START_TIMEOUT
        while time.monotonic() < deadline:
            for name, proc in self.procs.items():
                if proc.poll() is not None:
                    raise RuntimeError(f"{name} exited ({proc.returncode}) while waiting for "
                                       f"{what}:\n{self.logs()}")
            if ready():
                return
            time.sleep(0.5)
        raise RuntimeError(f"timed out waiting for {what}:\n{self.logs()}")

    def stop(self) -> None:
        """Cancel what is left, then stop the daemons by the PIDs we started them with (their
        pid files may already be gone)."""
        if "slurmctld" in self.procs and self.procs["slurmctld"].poll() is None:
            self.slurm(["scancel", "--full", f"--partition={PARTITION}"], check=False)
            deadline = time.monotonic() + 30
            while time.monotonic() < deadline and self.queue():
                time.sleep(0.5)
        for name in reversed(DAEMONS):
            proc = self.procs.get(name)
            if proc is None or proc.poll() is not None:
                continue
            proc.terminate()
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()

    def logs(self) -> str:
        parts = []
        for f in sorted((self.root / "log").glob("*")) + sorted((self.root / "munge").glob("*.log")):
            text = f.read_text(errors="replace")[-1500:]
            parts.append(f"--- {f.name}\n{text}")
        return "\n".join(parts)

    # ------------------------------------------------------------ client commands

    def slurm(self, cmd: list[str], check: bool = True, **kw) -> subprocess.CompletedProcess:
        r = subprocess.run(cmd, env=kw.pop("env", self.env), capture_output=True, text=True,
                           timeout=kw.pop("timeout", 60), **kw)
        if check and r.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} failed ({r.returncode}): {r.stderr}\n{self.logs()}")
        return r

    def node_state(self) -> str:
        r = self.slurm(["sinfo", "-h", "-N", "-n", NODE, "-o", "%T"], check=False)
        return r.stdout.strip().rstrip("*") if r.returncode == 0 else ""

    def queue(self) -> list[str]:
        r = self.slurm(["squeue", "-h", "-o", "%i %T"], check=False)
        return r.stdout.split("\n") if r.returncode == 0 and r.stdout.strip() else []

    def wait_jobs(self, job_ids: list[str], timeout: float = 600.0) -> dict[str, str]:
        """Wait until no job in job_ids (array tasks included) is pending or running; return
        {job id: final state} from `scontrol show job`."""
        deadline = time.monotonic() + timeout
        while True:
            states = {}
            for job in job_ids:
                r = self.slurm(["scontrol", "show", "job", "-o", job], check=False)
                for line in r.stdout.splitlines():
                    fields = dict(f.split("=", 1) for f in line.split() if "=" in f)
                    jid = fields.get("JobId", job)
                    if fields.get("ArrayTaskId"):
                        jid = f"{fields.get('ArrayJobId')}_{fields['ArrayTaskId']}"
                    states[jid] = fields.get("JobState", "UNKNOWN")
            active = [j for j, s in states.items() if s in ("PENDING", "RUNNING", "CONFIGURING",
                                                           "COMPLETING")]
            if states and not active:
                return states
            if time.monotonic() > deadline:
                raise TimeoutError(f"jobs still active after {timeout} s: {active}\n{self.logs()}")
            time.sleep(1.0)


@pytest.fixture(scope="session")
def slurm_cluster():
    """A running single-node Slurm cluster; its client commands need cluster.env (SLURM_CONF)."""
    if os.geteuid() != 0:
        pytest.skip("starting slurmctld/slurmd/munged needs root")
    ensure_slurm_installed()
    root = Path(tempfile.mkdtemp(prefix="mbs-slurm-"))
    cluster = SlurmCluster(root, cpus=os.cpu_count() or 1)
    cluster.write_config()
    try:
        cluster.start()
        yield cluster
    finally:
        cluster.stop()
        shutil.rmtree(root, ignore_errors=True)


@pytest.fixture(scope="session")
def in_tree_lmp() -> Path:
    """The LAMMPS with fix mbs_flow compiled in (tools/build_lammps.py; cached, built here if
    missing: needs apt-get as root for the source package and compilers)."""
    tool = Path(__file__).resolve().parents[2] / "tools" / "build_lammps.py"
    current = subprocess.run([sys.executable, str(tool), "--check"], capture_output=True,
                             text=True)
    if current.returncode != 0:           # not built, or built from other fix sources
        if os.geteuid() != 0 or not shutil.which("apt-get"):
            pytest.skip("no in-tree LAMMPS built, and building one needs apt-get as root")
        build = subprocess.run([sys.executable, str(tool)], capture_output=True, text=True)
        assert build.returncode == 0, build.stdout[-3000:] + build.stderr[-3000:]
    found = subprocess.run([sys.executable, str(tool), "--print-path"], capture_output=True,
                           text=True, check=True)
    return Path(found.stdout.strip())
