#!/usr/bin/env python3
"""Build a LAMMPS with fix mbs_flow compiled in-tree, the way a cluster site builds its own.

A site LAMMPS is built from source with the site's MPI and any extra fix dropped into its source
tree; mbs must be able to drive such a binary, without the plugin. This script makes one to test
against:

  1. obtains the source: LAMMPS_SOURCE=<tarball or directory> if given, else the upstream tarball
     of Debian bookworm's `lammps` source package (20220106 git snapshot = LAMMPS 29 Sep 2021
     Update 2; `apt-get source --download-only lammps`, adding a deb-src entry if none exists);
  2. copies the files of fixes/src (fix_mbs_flow.{h,cpp} and the mbs_flow_* parts it uses) into
     src/GRANULAR/ (the package its pair styles live in), so `fix mbs_flow` is a built-in style;
  3. builds `lmp` with LAMMPS's CMake: GRANULAR on, MPI on, C++ exceptions, everything else off;
  4. installs it into $MBS_CACHE/lammps-<version>-<key>/bin/ and records it in
     $MBS_CACHE/lammps.json ({"path", "mpirun", "srun_mpi", ...}).

The MPI is the MPICH the project's LAMMPS wheel runs on (PyPI `mpich`), copied once from the
project's venv into $MBS_CACHE/mpich-<version>/ so the build does not depend on one venv.
Why MPICH and not Debian's Open MPI: the wheel engine and this one then share one launcher
story -- the venv's `mpirun` locally, `srun --mpi=pmi2` under Slurm (Slurm's PMI-2 plugin serves
MPICH's PMI client; Open MPI would need `--mpi=pmix` and its run-as-root overrides) -- and a
wheel-versus-in-tree comparison changes the LAMMPS build only, not the MPI underneath.

MBS_CACHE defaults to ~/.cache/mbs. <key> hashes the fix sources, the source identity, the MPI and
the CMake options: re-running with nothing changed is a no-op; a changed fix recompiles one file
in the persistent work tree $MBS_CACHE/lammps-<version>/build and relinks.

Usage: python3 tools/build_lammps.py [--force] [--print-path] [--check] [--mpi-prefix DIR]
Only the Python standard library is used (run it with any python3; the venv must exist for the
MPI unless --mpi-prefix names an MPICH prefix).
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

VERSION = "20220106"
RECIPE = "1"                     # bump when the build steps change in a way the key cannot see
APT_PACKAGES = ["cmake", "g++", "make", "xz-utils"]
CMAKE_OPTIONS = ["-DCMAKE_BUILD_TYPE=Release", "-DBUILD_MPI=on", "-DBUILD_OMP=off",
                 "-DBUILD_SHARED_LIBS=off", "-DLAMMPS_EXCEPTIONS=on", "-DPKG_GRANULAR=on",
                 "-DWITH_JPEG=off", "-DWITH_PNG=off", "-DWITH_GZIP=off", "-DWITH_FFMPEG=off",
                 "-DFFT=KISS"]
RECORD = "lammps.json"
SRUN_MPI = "pmi2"                # srun --mpi=... that starts MPICH programs

ds.set_tag("lammps")


# ---------------------------------------------------------------------- MPI

def venv_prefix() -> Path:
    return Path(os.environ.get("MBS_VENV") or ds.REPO / ".venv")


def mpich_version(prefix: Path) -> str:
    r = subprocess.run([str(prefix / "bin" / "mpichversion"), "--version"], capture_output=True,
                       text=True)
    if r.returncode != 0:
        ds.die(f"{prefix}/bin/mpichversion failed: {r.stderr.strip()}")
    return r.stdout.split(":", 1)[-1].strip()


def mpich_files(venv: Path) -> list[tuple[Path, Path]]:
    """(file in the venv, path relative to the prefix) for the PyPI mpich distribution's
    programs, headers and libraries, read from its wheel RECORD."""
    records = sorted(venv.glob("lib/python3*/site-packages/mpich-*.dist-info/RECORD"))
    if not records:
        ds.die(f"no PyPI mpich in {venv}: run `make install` first (or pass --mpi-prefix)")
    site = records[-1].parent.parent
    out = []
    for line in records[-1].read_text().splitlines():
        rel = line.split(",", 1)[0]
        path = (site / rel).resolve()
        try:
            inside = path.relative_to(venv.resolve())
        except ValueError:
            continue
        if inside.parts[0] in ("bin", "include") or (inside.parts[0] == "lib"
                                                     and "site-packages" not in inside.parts):
            out.append((path, inside))
    return out


def private_mpich(cache: Path, venv: Path) -> Path:
    """A copy of the venv's MPICH in the cache (MPICH's wrappers find their prefix from where
    they are), so that the build outlives the venv it came from."""
    version = mpich_version(venv)
    prefix = cache / f"mpich-{version}"
    if (prefix / "bin" / "mpichversion").is_file():
        return prefix
    tmp = Path(tempfile.mkdtemp(prefix=".mpich-", dir=cache))
    for src, rel in mpich_files(venv):
        dest = tmp / rel
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, dest, follow_symlinks=False)
    try:
        os.replace(tmp, prefix)
    except OSError:              # another build copied it first
        shutil.rmtree(tmp, ignore_errors=True)
    ds.log(f"MPICH {version} copied from {venv} to {prefix}")
    return prefix


# ---------------------------------------------------------------------- source

def find_tree(root: Path) -> Path:
    """The LAMMPS source tree (with cmake/CMakeLists.txt and src/GRANULAR/) under root."""
    for cand in [root] + sorted(root.glob("*/")):
        if (cand / "cmake" / "CMakeLists.txt").is_file() and (cand / "src" / "GRANULAR").is_dir():
            return cand
    ds.die(f"no LAMMPS source tree (cmake/CMakeLists.txt, src/GRANULAR) under {root}")
    raise AssertionError


def prepare_tree(work: Path, tree_key: str, user_source: str | None, apt: ds.Apt,
                 cache: Path, force: bool) -> Path:
    stamp = work / "tree-key"
    if force or not (stamp.is_file() and stamp.read_text().strip() == tree_key):
        if work.exists():
            shutil.rmtree(work)
        (work / "source").mkdir(parents=True)
        if user_source and Path(user_source).is_dir():
            tree = find_tree(Path(user_source))
            ds.log(f"copying {tree} (LAMMPS_SOURCE)")
            shutil.copytree(tree, work / "source" / "tree", symlinks=True,
                            ignore=shutil.ignore_patterns(".git", "build*"))
        else:
            tarball = (Path(user_source) if user_source
                       else ds.debian_orig_tarball("lammps", VERSION, apt, cache / "downloads"))
            ds.log(f"extracting {tarball} (~1 min)")
            ds.safe_extract(tarball, work / "source")
        (work / "src-path").write_text(str(find_tree(work / "source")))
        stamp.write_text(tree_key + "\n")
    return Path((work / "src-path").read_text().strip())


# ---------------------------------------------------------------------- build

def build_key(identity: str, mpi: str) -> tuple[str, str]:
    """(tree key: source + recipe, full key: tree key + fix sources + MPI + CMake options)."""
    h = hashlib.sha256()
    h.update(json.dumps([RECIPE, VERSION, identity]).encode())
    tree = h.hexdigest()[:12]
    ds.hash_fix_sources(h)
    h.update(json.dumps([mpi, CMAKE_OPTIONS]).encode())
    return tree, h.hexdigest()[:12]


def configure_and_build(src: Path, bdir: Path, mpi: Path) -> Path:
    bdir.mkdir(parents=True, exist_ok=True)
    jobs = os.environ.get("LAMMPS_JOBS", "2")
    ds.run(["cmake", "-S", str(src / "cmake"), "-B", str(bdir), *CMAKE_OPTIONS,
            f"-DMPI_CXX_COMPILER={mpi / 'bin' / 'mpicxx'}", f"-DMPI_C_COMPILER={mpi / 'bin' / 'mpicc'}",
            f"-DCMAKE_EXE_LINKER_FLAGS=-Wl,-rpath,{mpi / 'lib'}"], stdout=subprocess.DEVNULL)
    try:
        ds.run(["cmake", "--build", str(bdir), "--target", "lmp", "--", f"-j{jobs}"])
    except subprocess.CalledProcessError:
        ds.die(f"the LAMMPS build failed (build tree {bdir}); see the compiler output above")
    built = bdir / "lmp"
    if not built.is_file():
        ds.die(f"build finished but {built} is missing")
    return built


SMOKE_DECK = """\
units si
dimension 2
atom_style sphere
boundary p p p
region box block 0 0.05 0 0.5 -0.001 0.001
create_box 1 box
create_atoms 1 single 0.025 0.45 0 units box
set atom 1 diameter 0.005 density 3150
fix flow all mbs_flow ustar 0 fluid loglaw turbulence no
fix move all nve/sphere
fix plane all enforce2d
pair_style zero 0.01
pair_coeff * *
timestep 1e-4
run 10
"""


def smoke(binary: Path, mpirun: Path) -> None:
    """The binary lists fix mbs_flow among its styles and runs a deck with it on 2 ranks."""
    help_text = subprocess.run([str(binary), "-h"], capture_output=True, text=True,
                               errors="replace", timeout=60).stdout
    if "mbs_flow" not in help_text:
        ds.die(f"{binary} -h does not list fix mbs_flow: the in-tree fix was not compiled in")
    with tempfile.TemporaryDirectory() as d:
        Path(d, "in.smoke").write_text(SMOKE_DECK)
        r = subprocess.run([str(mpirun), "-np", "2", str(binary), "-in", "in.smoke", "-log", "none"],
                           cwd=d, capture_output=True, text=True, errors="replace", timeout=120)
    if r.returncode != 0 or "ERROR" in r.stdout or "on 2 procs for 10 steps" not in r.stdout:
        ds.die(f"smoke run of {binary} on 2 ranks failed ({r.returncode}):\n"
               f"{r.stdout[-2000:]}\n{r.stderr[-1000:]}")
    ds.log("smoke test: fix mbs_flow runs in-tree on 2 MPI ranks")


def prune(cache: Path, keep: Path) -> None:
    for old in cache.glob(f"lammps-{VERSION}-*"):
        if old != keep and old.is_dir():
            shutil.rmtree(old, ignore_errors=True)


def record_for(binary: Path, mpi: Path, key: str, identity: str, tree_key: str,
               src: Path) -> dict:
    version_h = (src / "src" / "version.h").read_text() if (src / "src" / "version.h").is_file() else ""
    lines = [ln.split('"')[1] for ln in version_h.splitlines() if '"' in ln]
    return {"path": str(binary), "mpirun": str(mpi / "bin" / "mpirun"), "srun_mpi": SRUN_MPI,
            "mpi": f"MPICH {mpich_version(mpi)}", "mpi_prefix": str(mpi),
            "lammps_version": " - ".join(lines), "source_package": f"lammps {VERSION}",
            "fix": "in-tree", "key": key, "tree_key": tree_key, "source": identity,
            "fix_sources": [str(f.relative_to(ds.REPO)) for f in ds.FIX_FILES]}


def main() -> None:
    ap = ds.build_arguments(__doc__.split("\n\n")[0], "lmp")
    ap.add_argument("--mpi-prefix", type=Path,
                    help="an MPICH prefix (bin/mpicxx, bin/mpichversion) instead of the venv's")
    args = ap.parse_args()

    cache = ds.cache_dir()
    record_path = cache / RECORD
    if args.print_path:
        ds.print_built_path(record_path)
        return

    identity, user_source = ds.source_identity("LAMMPS_SOURCE", "lammps", VERSION)
    mpi_source = (args.mpi_prefix or venv_prefix()).resolve()
    if not (mpi_source / "bin" / "mpichversion").is_file():
        ds.die(f"no MPICH at {mpi_source} (bin/mpichversion): run `make install` first")
    mpi_id = f"mpich-{mpich_version(mpi_source)}"
    tree_key, key = build_key(identity, mpi_id)
    install_dir = cache / f"lammps-{VERSION}-{key}"
    binary = install_dir / "bin" / "lmp"
    if args.check:
        ds.check_built(record_path, key, binary, "run python3 tools/build_lammps.py")

    cache.mkdir(parents=True, exist_ok=True)
    with open(cache / ".lammps.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)      # one build at a time per cache
        mpi = (args.mpi_prefix.resolve() if args.mpi_prefix
               else private_mpich(cache, mpi_source))
        work = cache / f"lammps-{VERSION}"    # persistent: make rebuilds incrementally
        if binary.is_file() and not args.force:
            src = Path((work / "src-path").read_text().strip())
            ds.write_record(record_path, record_for(binary, mpi, key, identity, tree_key, src))
            ds.log(f"up to date: {binary} (key {key})")
            return

        t0 = datetime.datetime.now()
        apt = ds.Apt()
        ds.ensure_packages(apt, APT_PACKAGES, ("cmake", "make", "g++"))
        src = prepare_tree(work, tree_key, user_source, apt, cache, args.force)
        ds.install_fix(src / "src" / "GRANULAR")
        built = configure_and_build(src, work / "build", mpi)
        smoke(built, mpi / "bin" / "mpirun")

        (install_dir / "bin").mkdir(parents=True, exist_ok=True)
        tmp = binary.with_suffix(".tmp")
        shutil.copy2(built, tmp)
        os.replace(tmp, binary)
        prune(cache, keep=install_dir)
        ds.write_record(record_path, record_for(binary, mpi, key, identity, tree_key, src))
        secs = (datetime.datetime.now() - t0).total_seconds()
        ds.log(f"built {binary} in {secs:.0f} s (key {key}); recorded in {record_path}")


if __name__ == "__main__":
    main()
