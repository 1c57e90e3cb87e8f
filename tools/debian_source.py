"""What the engine builds under tools/ share: apt-get as root, Debian source packages, the build
cache ($MBS_CACHE, default ~/.cache/mbs) and the record each build leaves there.

Only the Python standard library is used: the builds run before (and without) the project's venv.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
# every file of fixes/src: the fix and the LAMMPS-free parts it is built from, the one folder a
# user copies into LAMMPS or LIGGGHTS
FIX_FILES = sorted(p for p in (REPO / "fixes" / "src").iterdir() if p.suffix in (".h", ".cpp"))

_tag = "build"


def set_tag(tag: str) -> None:
    """Name the build in every line this module prints ([liggghts], [lammps])."""
    global _tag
    _tag = tag


def log(msg: str) -> None:
    print(f"[{_tag}] {msg}", flush=True)


def die(msg: str) -> None:
    print(f"[{_tag}] ERROR: {msg}", file=sys.stderr, flush=True)
    sys.exit(1)


def cache_dir() -> Path:
    return Path(os.environ.get("MBS_CACHE") or Path.home() / ".cache" / "mbs").expanduser()


def run(cmd: list[str], **kw) -> subprocess.CompletedProcess:
    log("$ " + " ".join(cmd))
    return subprocess.run(cmd, check=True, **kw)


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def source_identity(variable: str, package: str, version: str) -> tuple[str, str | None]:
    """(identity for the build key, the tarball or directory the environment variable names, or
    None for Debian's source package)."""
    user = os.environ.get(variable)
    if user:
        p = Path(user).expanduser().resolve()
        if p.is_file():
            return "tarball:" + sha256_file(p), str(p)
        if p.is_dir():
            return "dir:" + str(p), str(p)
        die(f"{variable}={user}: no such file or directory")
    return f"debian:{package}_{version}", None


def hash_fix_sources(h) -> None:
    """Feed the fix sources into the hash `h`: a changed fix gives a new build key."""
    for f in FIX_FILES:
        if not f.is_file():
            die(f"missing fix source {f}")
        h.update(f.name.encode() + b"\0" + f.read_bytes() + b"\0")


def install_fix(dest_dir: Path) -> None:
    """Copy the fix sources into dest_dir, touching them only when the content changed (make)."""
    for f in FIX_FILES:
        dest = dest_dir / f.name
        data = f.read_bytes()
        if not dest.is_file() or dest.read_bytes() != data:
            dest.write_bytes(data)
            log(f"installed {f.relative_to(REPO)} -> {dest}")


def safe_extract(tarball: Path, dest: Path) -> None:
    with tarfile.open(tarball) as tar:
        members = [m for m in tar.getmembers() if not (m.name.startswith("/") or ".." in m.name)]
        tar.extractall(dest, members=members)


def write_record(path: Path, record: dict) -> None:
    """Write the build record atomically, leaving the file untouched when nothing changed."""
    try:
        if json.loads(path.read_text()) == record:
            return
    except (OSError, ValueError):
        pass
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(record, indent=2) + "\n")
    os.replace(tmp, path)


def read_record(path: Path) -> dict:
    try:
        record = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    return record if isinstance(record, dict) else {}


def build_arguments(description: str, binary: str) -> argparse.ArgumentParser:
    """The options both build scripts take: --force, --print-path, --check."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--force", action="store_true", help="rebuild even if the key is unchanged")
    ap.add_argument("--print-path", action="store_true", help=f"print the {binary} path and exit")
    ap.add_argument("--check", action="store_true",
                    help="exit 0 if the recorded build matches the current fix sources, else 1")
    return ap


def print_built_path(record_path: Path) -> None:
    """--print-path: the recorded binary's path, or exit 1 if there is none."""
    path = read_record(record_path).get("path")
    if not path or not Path(path).is_file():
        sys.exit(1)
    print(path)


def check_built(record_path: Path, key: str, binary: Path, remedy: str) -> None:
    """--check: exit 0 if the recorded build has this key and its binary exists, else 1."""
    if not record_path.is_file():
        print("not built")
        sys.exit(1)
    record = read_record(record_path)
    if record.get("key") == key and binary.is_file():
        print(f"up to date: {binary}")
        sys.exit(0)
    print(f"stale: built {record.get('key')}, current sources {key}: {remedy}")
    sys.exit(1)


# ---------------------------------------------------------------------- apt

class Apt:
    """apt-get as root (or via sudo), with a single `apt-get update` per invocation."""

    def __init__(self) -> None:
        self.updated = False
        if os.geteuid() == 0:
            self.prefix: list[str] | None = []
        elif shutil.which("sudo"):
            self.prefix = ["sudo", "-n"]
        else:
            self.prefix = None

    def require(self, what: str) -> list[str]:
        if self.prefix is None:
            die(f"{what} needs apt-get as root (no root, no sudo); install it yourself and re-run")
        return self.prefix

    def update(self) -> None:
        if not self.updated:
            run(self.require("apt-get update")
                + ["apt-get", "-o", "DPkg::Lock::Timeout=600", "update", "-q"])
            self.updated = True

    def install(self, packages: list[str]) -> None:
        self.update()
        env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
        run(self.require("installing " + " ".join(packages))
            + ["apt-get", "-o", "DPkg::Lock::Timeout=600", "install", "-y", "-q",
               "--no-install-recommends"] + packages, env=env)


def installed(package: str) -> bool:
    r = subprocess.run(["dpkg-query", "-W", "-f=${Status}", package], capture_output=True, text=True)
    return r.returncode == 0 and "install ok installed" in r.stdout


def ensure_packages(apt: Apt, packages: list[str], tools: tuple[str, ...]) -> None:
    """Install the missing Debian `packages`; then every program in `tools` must be on PATH."""
    missing = [p for p in packages if not installed(p)] if shutil.which("dpkg-query") else []
    if missing:
        log("installing build dependencies: " + " ".join(missing))
        apt.install(missing)
    for tool in tools:
        if not shutil.which(tool):
            die(f"{tool} not found after installing {packages}")


def codename() -> str:
    try:
        text = Path("/etc/os-release").read_text()
    except OSError:
        return "bookworm"
    m = re.search(r"^VERSION_CODENAME=\"?([a-z]+)", text, re.M)
    return m.group(1) if m else "bookworm"


def has_deb_src(suite: str) -> bool:
    """Is there an enabled deb-src entry for `suite`, one-line (.list) or deb822 (.sources)?"""
    files = [Path("/etc/apt/sources.list")]
    d = Path("/etc/apt/sources.list.d")
    if d.is_dir():
        files += sorted(d.glob("*.list")) + sorted(d.glob("*.sources"))
    for f in files:
        try:
            text = f.read_text()
        except OSError:
            continue
        if f.suffix == ".sources":
            for stanza in re.split(r"\n\s*\n", text):
                fields = {}
                for line in stanza.splitlines():
                    if line.strip().startswith("#") or ":" not in line:
                        continue
                    k, v = line.split(":", 1)
                    fields[k.strip().lower()] = v.split()
                if ("deb-src" in fields.get("types", []) and suite in fields.get("suites", [])
                        and fields.get("enabled", ["yes"])[0].lower() != "no"):
                    return True
        else:
            for line in text.splitlines():
                parts = line.split("#", 1)[0].split()
                if len(parts) >= 3 and parts[0] == "deb-src":
                    rest = [p for p in parts[1:] if not p.startswith("[")]
                    if len(rest) >= 2 and rest[1] == suite:
                        return True
    return False


def add_deb_src(suite: str, apt: Apt) -> None:
    """Add a deb-src entry for the main Debian archive, in the format the system uses."""
    prefix = apt.require("adding a deb-src entry")
    uri, signed_by = "http://deb.debian.org/debian", "/usr/share/keyrings/debian-archive-keyring.gpg"
    deb822 = Path("/etc/apt/sources.list.d/debian.sources")
    if deb822.is_file():      # reuse the mirror and key of the system's own entry
        first = re.split(r"\n\s*\n", deb822.read_text())[0]
        m = re.search(r"^URIs:\s*(\S+)", first, re.M)
        uri = m.group(1) if m else uri
        m = re.search(r"^Signed-By:\s*(\S+)", first, re.M)
        signed_by = m.group(1) if m else signed_by
        target = Path("/etc/apt/sources.list.d/mbs-src.sources")
        text = ("# added by movable-bed-simulator tools/: Debian source packages\n"
                f"Types: deb-src\nURIs: {uri}\nSuites: {suite}\nComponents: main\n"
                f"Signed-By: {signed_by}\n")
    else:
        target = Path("/etc/apt/sources.list.d/mbs-src.list")
        text = ("# added by movable-bed-simulator tools/: Debian source packages\n"
                f"deb-src {uri} {suite} main\n")
    log(f"adding {target} (deb-src {uri} {suite} main)")
    with tempfile.NamedTemporaryFile("w", delete=False, suffix=target.suffix) as tmp:
        tmp.write(text)
    run(prefix + ["install", "-m", "0644", tmp.name, str(target)])
    os.unlink(tmp.name)
    apt.updated = False    # the new entry needs an update


def debian_orig_tarball(package: str, version: str, apt: Apt, downloads: Path) -> Path:
    """The upstream orig tarball of Debian's source package `package` (cached in downloads/).

    --download-only needs no dpkg-source; only the orig tarball is used, so a Debian patch
    tarball that fails to download (apt then exits 100) does not stop the build.
    """
    pattern = f"{package}_{version}*.orig.tar.*"
    downloads.mkdir(parents=True, exist_ok=True)
    found = sorted(downloads.glob(pattern))
    if found:
        return found[-1]
    if not shutil.which("apt-get"):
        die(f"no apt-get: download the {package} {version} source yourself and name it in the "
            "build's *_SOURCE variable")
    suite = codename()
    if not has_deb_src(suite):
        add_deb_src(suite, apt)
    apt.update()
    cmd = ["apt-get", "source", "--download-only", "-q", package]
    log("$ " + " ".join(cmd) + f"   (in {downloads})")
    r = subprocess.run(cmd, cwd=downloads)
    found = sorted(downloads.glob(pattern))
    if not found:
        die(f"apt-get source {package} (exit {r.returncode}) gave no {pattern}")
    if r.returncode != 0:
        log(f"apt-get source failed for a part of the package; the orig tarball {found[-1].name} "
            "is all this build uses")
    return found[-1]
