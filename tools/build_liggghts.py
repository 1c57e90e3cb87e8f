#!/usr/bin/env python3
"""Build LIGGGHTS 3.8.0 with fix mbs_flow compiled in (`make liggghts`).

LIGGGHTS has no plugin mechanism, so the fix is compiled into LIGGGHTS's src/, as LIGGGHTS users
do with their own fixes. This script

  1. obtains the upstream 3.8.0 source: LIGGGHTS_SOURCE=<tarball or directory> if given, else
     Debian's source package (`apt-get source --download-only liggghts`; a deb-src entry is added
     under /etc/apt/sources.list.d/ if none exists). Only the orig tarball is used: the Debian
     patch tarball is not needed (and not always served);
  2. applies the compile fixes g++ >= 11 needs (PATCHES below) and leaves out dump_mesh_vtk.*;
  3. copies fixes/src/fix_mbs_flow.{h,cpp} into src/;
  4. installs missing build dependencies with apt-get (cmake, g++, make, mpi-default-dev =
     Open MPI), running `apt-get update` once first;
  5. builds the `liggghts` binary with cmake + make -j2 (LIGGGHTS_JOBS to change);
  6. installs the binary into $MBS_CACHE/liggghts-3.8.0-<key>/bin/ and records it in
     $MBS_CACHE/liggghts.json ({"path", "mpirun", ...}) for mbs.engine.liggghts_path().

MBS_CACHE defaults to ~/.cache/mbs: the build lives outside the clone, so a fresh clone or CI
with a cached MBS_CACHE does not rebuild. <key> hashes the fix sources, the patches, the build
flags and the source identity: re-running with nothing changed is a no-op; changing the fix
recompiles one file in the persistent work tree $MBS_CACHE/liggghts-3.8.0/ and relinks.

Usage: python3 tools/build_liggghts.py [--force] [--print-path] [--check]
Only the Python standard library is used: this runs before (and without) the project's venv.
"""

from __future__ import annotations

import argparse
import datetime
import fcntl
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

VERSION = "3.8.0"
REPO = Path(__file__).resolve().parents[1]
FIX_FILES = [REPO / "fixes" / "src" / "fix_mbs_flow.h", REPO / "fixes" / "src" / "fix_mbs_flow.cpp"]
MPIRUN = "/usr/bin/mpirun"      # Debian's Open MPI: the one LIGGGHTS is linked against
APT_PACKAGES = ["cmake", "g++", "make", "mpi-default-dev", "mpi-default-bin", "xz-utils"]
RECIPE = "3"                     # bump when the build steps change in a way the key cannot see

# Compile fixes for upstream 3.8.0 with g++ 12 (file, old text, new text).
PATCHES = [
    # C++11 and later: `std::ostringstream() << x` yields an rvalue reference (libstdc++'s
    # rvalue-stream operator<< returns the stream type by &&), which static_cast cannot turn into
    # a non-const lvalue reference -> "invalid static_cast". A named stream does the same job.
    ("utils.h",
     "return static_cast< std::ostringstream & >(( std::ostringstream() << std::dec << a ) ).str();",
     "std::ostringstream oss; oss << std::dec << a; return oss.str();"),
    # Ordered comparison of a pointer with the integer 0 is ill-formed in C++ (g++ >= 11 rejects
    # it); the intent is "the neighbour-count array exists".
    ("finish.cpp",
     "if (neighbor->lists[m]->numneigh > 0) {",
     "if (neighbor->lists[m]->numneigh != NULL) {"),
]
# dump_mesh_vtk.* is the one VTK-dependent source without an #ifdef LAMMPS_VTK guard: without
# VTK installed it does not compile, so it is left out (dump mesh/vtk is then unavailable).
REMOVE = ["dump_mesh_vtk.cpp", "dump_mesh_vtk.h"]
CMAKE_CXX_FLAGS = ("-O2 -funroll-loops -fstrict-aliasing -Wall -Wno-uninitialized -std=c++11 "
                   "-Wno-literal-suffix -fPIC")


def log(msg: str) -> None:
    print(f"[liggghts] {msg}", flush=True)


def die(msg: str) -> None:
    print(f"[liggghts] ERROR: {msg}", file=sys.stderr, flush=True)
    sys.exit(1)


def cache_dir() -> Path:
    return Path(os.environ.get("MBS_CACHE") or Path.home() / ".cache" / "mbs").expanduser()


def run(cmd: list[str], **kw) -> subprocess.CompletedProcess:
    log("$ " + " ".join(cmd))
    return subprocess.run(cmd, check=True, **kw)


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
            die(f"{what} needs apt-get as root (no root, no sudo); install it yourself or "
                "set LIGGGHTS_SOURCE / install the build deps and re-run")
        return self.prefix

    def update(self) -> None:
        if not self.updated:
            run(self.require("apt-get update") + ["apt-get", "update", "-q"])
            self.updated = True

    def install(self, packages: list[str]) -> None:
        self.update()
        env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
        run(self.require("installing " + " ".join(packages))
            + ["apt-get", "install", "-y", "-q", "--no-install-recommends"] + packages, env=env)


def installed(package: str) -> bool:
    r = subprocess.run(["dpkg-query", "-W", "-f=${Status}", package], capture_output=True, text=True)
    return r.returncode == 0 and "install ok installed" in r.stdout


def ensure_build_deps(apt: Apt) -> None:
    missing = [p for p in APT_PACKAGES if not installed(p)] if shutil.which("dpkg-query") else []
    if missing:
        log("installing build dependencies: " + " ".join(missing))
        apt.install(missing)
    for tool in ("cmake", "make", "g++", "mpicxx"):
        if not shutil.which(tool):
            die(f"{tool} not found after installing {APT_PACKAGES}")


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
        target = Path("/etc/apt/sources.list.d/mbs-liggghts-src.sources")
        text = ("# added by movable-bed-simulator tools/build_liggghts.py: Debian source packages\n"
                f"Types: deb-src\nURIs: {uri}\nSuites: {suite}\nComponents: main\n"
                f"Signed-By: {signed_by}\n")
    else:
        target = Path("/etc/apt/sources.list.d/mbs-liggghts-src.list")
        text = ("# added by movable-bed-simulator tools/build_liggghts.py\n"
                f"deb-src {uri} {suite} main\n")
    log(f"adding {target} (deb-src {uri} {suite} main)")
    with tempfile.NamedTemporaryFile("w", delete=False, suffix=target.suffix) as tmp:
        tmp.write(text)
    run(prefix + ["install", "-m", "0644", tmp.name, str(target)])
    os.unlink(tmp.name)
    apt.updated = False    # the new entry needs an update


def debian_tarball(apt: Apt, downloads: Path) -> Path:
    """The upstream orig tarball from Debian's liggghts source package (cached in downloads/)."""
    downloads.mkdir(parents=True, exist_ok=True)
    found = sorted(downloads.glob(f"liggghts_{VERSION}*.orig.tar.*"))
    if found:
        return found[-1]
    if not shutil.which("apt-get"):
        die("no apt-get: download LIGGGHTS 3.8.0 yourself and set LIGGGHTS_SOURCE=<tarball or dir>")
    suite = codename()
    if not has_deb_src(suite):
        add_deb_src(suite, apt)
    apt.update()
    # --download-only: no dpkg-source needed; the Debian diff tarball may 404 (apt then exits 100)
    # but the orig tarball, all we use, is already there
    cmd = ["apt-get", "source", "--download-only", "-q", "liggghts"]
    log("$ " + " ".join(cmd) + f"   (in {downloads})")
    r = subprocess.run(cmd, cwd=downloads)
    found = sorted(downloads.glob(f"liggghts_{VERSION}*.orig.tar.*"))
    if not found:
        die(f"apt-get source liggghts (exit {r.returncode}) gave no liggghts_{VERSION}*.orig.tar.*; "
            "set LIGGGHTS_SOURCE=<tarball or directory of LIGGGHTS-PUBLIC 3.8.0>")
    if r.returncode != 0:
        log("apt-get source failed for a part of the package (the Debian patch tarball); "
            f"the orig tarball {found[-1].name} is all this build uses")
    return found[-1]


# ---------------------------------------------------------------------- source tree

def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def find_src(root: Path) -> Path:
    """The LIGGGHTS src/ directory under an extracted tree or a user-named directory."""
    for cand in [root, root / "src"] + sorted(root.glob("*/src")):
        if (cand / "CMakeLists.txt").is_file() and (cand / "version_liggghts.txt").is_file():
            return cand
    die(f"no LIGGGHTS src/ (with CMakeLists.txt and version_liggghts.txt) under {root}")
    raise AssertionError


def extract(tarball: Path, dest: Path) -> Path:
    with tarfile.open(tarball) as tar:
        members = [m for m in tar.getmembers() if not (m.name.startswith("/") or ".." in m.name)]
        tar.extractall(dest, members=members)
    return find_src(dest)


def apply_patches(src: Path) -> None:
    for name, old, new in PATCHES:
        path = src / name
        text = path.read_text(errors="surrogateescape")
        if old in text:
            path.write_text(text.replace(old, new), errors="surrogateescape")
            log(f"patched {name}")
        elif new in text:
            log(f"{name}: already patched")
        else:
            log(f"WARNING: {name}: the text to patch was not found (a different LIGGGHTS source?); "
                "building anyway")
    for name in REMOVE:
        if (src / name).exists():
            (src / name).unlink()
            log(f"removed {name}")


def install_fix(src: Path) -> None:
    """Copy the fix sources into src/, touching them only when the content changed (make)."""
    for f in FIX_FILES:
        dest = src / f.name
        data = f.read_bytes()
        if not dest.is_file() or dest.read_bytes() != data:
            dest.write_bytes(data)
            log(f"installed {f.relative_to(REPO)} -> {dest}")


# ---------------------------------------------------------------------- main

def source_identity() -> tuple[str, str | None]:
    """(identity for the key, tarball-or-dir named by the user or None for Debian)."""
    user = os.environ.get("LIGGGHTS_SOURCE")
    if user:
        p = Path(user).expanduser().resolve()
        if p.is_file():
            return "tarball:" + sha256_file(p), str(p)
        if p.is_dir():
            return "dir:" + str(p), str(p)
        die(f"LIGGGHTS_SOURCE={user}: no such file or directory")
    return "debian:liggghts_" + VERSION, None


def build_key(identity: str) -> tuple[str, str]:
    """(tree key: source + patches + recipe, full key: tree key + fix sources + flags)."""
    h = hashlib.sha256()
    h.update(json.dumps([RECIPE, VERSION, identity, PATCHES, REMOVE]).encode())
    tree = h.hexdigest()[:12]
    for f in FIX_FILES:
        h.update(f.name.encode() + b"\0" + f.read_bytes() + b"\0")
    h.update(CMAKE_CXX_FLAGS.encode())
    return tree, h.hexdigest()[:12]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--force", action="store_true", help="rebuild even if the key is unchanged")
    ap.add_argument("--print-path", action="store_true", help="print the binary path and exit")
    ap.add_argument("--check", action="store_true",
                    help="exit 0 if the recorded build matches the current fix sources, else 1")
    args = ap.parse_args()

    cache = cache_dir()
    record_path = cache / "liggghts.json"
    if args.print_path:
        try:
            print(json.loads(record_path.read_text())["path"])
        except (OSError, ValueError, KeyError):
            sys.exit(1)
        return

    for f in FIX_FILES:
        if not f.is_file():
            die(f"missing fix source {f}")
    identity, user_source = source_identity()
    tree_key, key = build_key(identity)
    install_dir = cache / f"liggghts-{VERSION}-{key}"
    binary = install_dir / "bin" / "liggghts"
    if args.check:
        try:
            record = json.loads(record_path.read_text())
        except (OSError, ValueError):
            print("not built")
            sys.exit(1)
        if record.get("key") == key and binary.is_file():
            print(f"up to date: {binary}")
            return
        print(f"stale: built {record.get('key')}, current sources {key}: run make liggghts")
        sys.exit(1)

    cache.mkdir(parents=True, exist_ok=True)
    with open(cache / ".liggghts.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)      # one build at a time per cache
        if binary.is_file() and not args.force:
            write_record(record_path, binary, key, identity, tree_key)
            log(f"up to date: {binary} (key {key})")
            return

        t0 = datetime.datetime.now()
        apt = Apt()
        ensure_build_deps(apt)

        work = cache / f"liggghts-{VERSION}"          # persistent: make rebuilds incrementally
        stamp = work / "tree-key"
        if not (stamp.is_file() and stamp.read_text().strip() == tree_key) or args.force:
            if work.exists():
                shutil.rmtree(work)
            (work / "source").mkdir(parents=True)
            if user_source and Path(user_source).is_dir():
                src_root = Path(user_source)
                log(f"copying {find_src(src_root).parent} (LIGGGHTS_SOURCE)")
                shutil.copytree(find_src(src_root).parent, work / "source" / "tree", symlinks=True,
                                ignore=shutil.ignore_patterns("*.o", "Obj_*", ".git"))
                src = find_src(work / "source" / "tree")
            else:
                tarball = Path(user_source) if user_source else debian_tarball(apt, cache / "downloads")
                log(f"extracting {tarball}")
                src = extract(tarball, work / "source")
            apply_patches(src)
            (work / "src-path").write_text(str(src))
            stamp.write_text(tree_key + "\n")
        src = Path((work / "src-path").read_text().strip())
        install_fix(src)

        bdir = work / "build"
        bdir.mkdir(exist_ok=True)
        jobs = os.environ.get("LIGGGHTS_JOBS", "2")
        # configure every time: CMakeLists globs *.cpp at configure time
        run(["cmake", "-S", str(src), "-B", str(bdir), "-DCMAKE_BUILD_TYPE=Release",
             f"-DCMAKE_CXX_FLAGS={CMAKE_CXX_FLAGS}", "-DCMAKE_CXX_COMPILER=mpicxx",
             "-DCMAKE_C_COMPILER=mpicc", "-DCMAKE_DISABLE_FIND_PACKAGE_VTK=ON",
             "-DCMAKE_DISABLE_FIND_PACKAGE_JPEG=ON"], stdout=subprocess.DEVNULL)
        try:
            run(["cmake", "--build", str(bdir), "--target", "liggghts_bin", "--", f"-j{jobs}"])
        except subprocess.CalledProcessError:
            die(f"the LIGGGHTS build failed (work tree {work}); see the compiler output above")
        built = bdir / "liggghts"
        if not built.is_file():
            die(f"build finished but {built} is missing")
        smoke(built)

        (install_dir / "bin").mkdir(parents=True, exist_ok=True)
        tmp = binary.with_suffix(".tmp")
        shutil.copy2(built, tmp)
        os.replace(tmp, binary)
        prune(cache, keep=install_dir)
        write_record(record_path, binary, key, identity, tree_key)
        secs = (datetime.datetime.now() - t0).total_seconds()
        log(f"built {binary} in {secs:.0f} s (key {key}); recorded in {record_path}")


def smoke(binary: Path) -> None:
    """The binary starts and knows fix mbs_flow."""
    mass = 3150.0 * 3.141592653589793 / 6.0 * 0.01 ** 3      # sphere mass, not 2-D area mass
    deck = ("units si\natom_style granular\natom_modify map array sort 0 0\ndimension 2\n"
            "boundary p f p\nregion box block 0 1 0 1 -0.5 0.5\ncreate_box 1 box\n"
            "create_atoms 1 single 0.5 0.5 0\n"
            f"set atom 1 diameter 0.01 density 3150\nset atom 1 mass {mass!r}\n"
            "fix f all mbs_flow ustar 0 turbulence no\nrun 0\n")
    with tempfile.TemporaryDirectory() as d:
        Path(d, "in.smoke").write_text(deck)
        r = subprocess.run([str(binary), "-in", "in.smoke", "-log", "none"], cwd=d,
                           capture_output=True, text=True, errors="replace", timeout=120)
    if r.returncode != 0 or "ERROR" in r.stdout:
        die(f"smoke test of {binary} failed ({r.returncode}):\n{r.stdout[-2000:]}\n{r.stderr[-1000:]}")
    log("smoke test: fix mbs_flow runs in LIGGGHTS")


def prune(cache: Path, keep: Path) -> None:
    for old in cache.glob(f"liggghts-{VERSION}-*"):
        if old != keep and old.is_dir():
            shutil.rmtree(old, ignore_errors=True)


def write_record(path: Path, binary: Path, key: str, identity: str, tree_key: str) -> None:
    record = {"path": str(binary), "mpirun": MPIRUN, "version": VERSION, "key": key,
              "tree_key": tree_key, "source": identity,
              "fix_sources": [str(f.relative_to(REPO)) for f in FIX_FILES]}
    try:
        if json.loads(path.read_text()) == record:
            return
    except (OSError, ValueError):
        pass
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(record, indent=2) + "\n")
    os.replace(tmp, path)


if __name__ == "__main__":
    main()
