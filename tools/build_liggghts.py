#!/usr/bin/env python3
"""Build LIGGGHTS 3.8.0 with fix mbs_flow compiled in (`make liggghts`).

LIGGGHTS has no plugin mechanism, so the fix is compiled into LIGGGHTS's src/, as LIGGGHTS users
do with their own fixes. This script

  1. obtains the upstream 3.8.0 source: LIGGGHTS_SOURCE=<tarball or directory> if given, else
     Debian's source package (`apt-get source --download-only liggghts`; a deb-src entry is added
     under /etc/apt/sources.list.d/ if none exists). Only the orig tarball is used: the Debian
     patch tarball is not needed (and not always served);
  2. applies the compile fixes g++ >= 11 needs (PATCHES below) and leaves out dump_mesh_vtk.*;
  3. copies the files of fixes/src (fix_mbs_flow.{h,cpp} and the mbs_flow_* parts it uses) into
     src/;
  4. installs missing build dependencies with apt-get (cmake, g++, make, mpi-default-dev =
     Open MPI), running `apt-get update` once first;
  5. builds the `liggghts` binary with cmake + make -j2 (LIGGGHTS_JOBS to change);
  6. installs the binary into $MBS_CACHE/liggghts-3.8.0-<key>/bin/ and records it in
     $MBS_CACHE/liggghts.json ({"path", "mpirun", ...}) for mbs.installation.liggghts_path().

MBS_CACHE defaults to ~/.cache/mbs: the build lives outside the clone, so a fresh clone or CI
with a cached MBS_CACHE does not rebuild. <key> hashes the fix sources, the patches, the build
flags and the source identity: re-running with nothing changed is a no-op; changing the fix
recompiles one file in the persistent work tree $MBS_CACHE/liggghts-3.8.0/ and relinks.

Usage: python3 tools/build_liggghts.py [--force] [--print-path] [--check]
Only the Python standard library is used: this runs before (and without) the project's venv.
"""

from __future__ import annotations

import datetime
import fcntl
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import debian_source as ds  # noqa: E402
from debian_source import FIX_FILES, REPO, die, log  # noqa: E402

VERSION = "3.8.0"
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


ds.set_tag("liggghts")


def ensure_build_deps(apt: ds.Apt) -> None:
    ds.ensure_packages(apt, APT_PACKAGES, ("cmake", "make", "g++", "mpicxx"))


# ---------------------------------------------------------------------- source tree

def find_src(root: Path) -> Path:
    """The LIGGGHTS src/ directory under an extracted tree or a user-named directory."""
    for cand in [root, root / "src"] + sorted(root.glob("*/src")):
        if (cand / "CMakeLists.txt").is_file() and (cand / "version_liggghts.txt").is_file():
            return cand
    die(f"no LIGGGHTS src/ (with CMakeLists.txt and version_liggghts.txt) under {root}")
    raise AssertionError


def extract(tarball: Path, dest: Path) -> Path:
    ds.safe_extract(tarball, dest)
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


# ---------------------------------------------------------------------- main

def build_key(identity: str) -> tuple[str, str]:
    """(tree key: source + patches + recipe, full key: tree key + fix sources + flags)."""
    h = hashlib.sha256()
    h.update(json.dumps([RECIPE, VERSION, identity, PATCHES, REMOVE]).encode())
    tree = h.hexdigest()[:12]
    ds.hash_fix_sources(h)
    h.update(CMAKE_CXX_FLAGS.encode())
    return tree, h.hexdigest()[:12]


def main() -> None:
    args = ds.build_arguments(__doc__.split("\n\n")[0], "liggghts binary").parse_args()

    cache = ds.cache_dir()
    record_path = cache / "liggghts.json"
    if args.print_path:
        ds.print_built_path(record_path)
        return

    for f in FIX_FILES:
        if not f.is_file():
            die(f"missing fix source {f}")
    identity, user_source = ds.source_identity("LIGGGHTS_SOURCE", "liggghts", VERSION)
    tree_key, key = build_key(identity)
    install_dir = cache / f"liggghts-{VERSION}-{key}"
    binary = install_dir / "bin" / "liggghts"
    if args.check:
        ds.check_built(record_path, key, binary, "run make liggghts")

    cache.mkdir(parents=True, exist_ok=True)
    with open(cache / ".liggghts.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)      # one build at a time per cache
        if binary.is_file() and not args.force:
            write_record(record_path, binary, key, identity, tree_key)
            log(f"up to date: {binary} (key {key})")
            return

        t0 = datetime.datetime.now()
        apt = ds.Apt()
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
                tarball = (Path(user_source) if user_source
                           else ds.debian_orig_tarball("liggghts", VERSION, apt, cache / "downloads"))
                log(f"extracting {tarball}")
                src = extract(tarball, work / "source")
            apply_patches(src)
            (work / "src-path").write_text(str(src))
            stamp.write_text(tree_key + "\n")
        src = Path((work / "src-path").read_text().strip())
        ds.install_fix(src)

        bdir = work / "build"
        bdir.mkdir(exist_ok=True)
        jobs = os.environ.get("LIGGGHTS_JOBS", "2")
        # configure every time: CMakeLists globs *.cpp at configure time
        ds.run(["cmake", "-S", str(src), "-B", str(bdir), "-DCMAKE_BUILD_TYPE=Release",
             f"-DCMAKE_CXX_FLAGS={CMAKE_CXX_FLAGS}", "-DCMAKE_CXX_COMPILER=mpicxx",
             "-DCMAKE_C_COMPILER=mpicc", "-DCMAKE_DISABLE_FIND_PACKAGE_VTK=ON",
             "-DCMAKE_DISABLE_FIND_PACKAGE_JPEG=ON"], stdout=subprocess.DEVNULL)
        try:
            ds.run(["cmake", "--build", str(bdir), "--target", "liggghts_bin", "--", f"-j{jobs}"])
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
            "fix f all mbs_flow ustar 0 fluid loglaw turbulence no\nrun 0\n")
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
    ds.write_record(path, {"path": str(binary), "mpirun": MPIRUN, "version": VERSION, "key": key,
                           "tree_key": tree_key, "source": identity,
                           "fix_sources": [str(f.relative_to(REPO)) for f in FIX_FILES]})


if __name__ == "__main__":
    main()
