#!/usr/bin/env bash
# Checks the in-tree route: fix_mbs_flow.{h,cpp} dropped into a LAMMPS source tree's src/GRANULAR
# compile with LAMMPS's own CMake build, and the resulting lmp runs fix mbs_flow without a plugin.
#
#   fixes/check_in_tree.sh [LAMMPS_SOURCE_DIR]
#
# Without an argument it takes Debian's lammps source package (needs a deb-src entry; as root it
# adds one for bookworm) into ${MBS_CACHE:-~/.cache/mbs}. Serial build (MPI stubs), GRANULAR only.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
cache="${MBS_CACHE:-$HOME/.cache/mbs}/lammps-in-tree"
mkdir -p "$cache"

src="${1:-}"
if [ -z "$src" ]; then
  src="$(find "$cache" -mindepth 1 -maxdepth 1 -type d -name 'lammps-*' | head -n 1)"
  if [ -z "$src" ]; then
    if ! apt-cache showsrc lammps >/dev/null 2>&1 || [ -z "$(apt-cache showsrc lammps 2>/dev/null)" ]; then
      [ "$(id -u)" = 0 ] || { echo "need a deb-src entry for lammps (or pass a source dir)" >&2; exit 2; }
      printf 'Types: deb-src\nURIs: http://deb.debian.org/debian\nSuites: bookworm\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
        > /etc/apt/sources.list.d/mbs-lammps-src.sources
      apt-get update -qq
    fi
    (cd "$cache" && apt-get source --download-only -qq lammps && tar xf lammps_*.orig.tar.xz)
    src="$(find "$cache" -mindepth 1 -maxdepth 1 -type d -name 'lammps-*' | head -n 1)"
  fi
fi
[ -f "$src/cmake/CMakeLists.txt" ] || { echo "not a LAMMPS source tree: $src" >&2; exit 2; }

cp "$here/src/fix_mbs_flow.h" "$here/src/fix_mbs_flow.cpp" "$src/src/GRANULAR/"
build="$cache/build"
cmake -S "$src/cmake" -B "$build" -DCMAKE_BUILD_TYPE=Release -DBUILD_MPI=off -DBUILD_OMP=off \
  -DPKG_GRANULAR=on -DLAMMPS_EXCEPTIONS=on >"$cache/cmake.log"
cmake --build "$build" -j "${JOBS:-2}" >"$cache/build.log"

work="$(mktemp -d)"
cat >"$work/in.settle" <<'DECK'
units si
dimension 2
atom_style sphere
atom_modify map array
boundary p p p
region box block 0 0.05 0 0.5 -0.001 0.001
create_box 1 box
create_atoms 1 single 0.025 0.45 0 units box
set atom 1 diameter 0.005 density 3150
fix flow all mbs_flow ustar 0 turbulence no
fix move all nve/sphere
fix plane all enforce2d
pair_style zero 0.01
pair_coeff * *
timestep 1e-4
variable vy equal vy[1]
thermo_style custom step v_vy f_flow[1]
run 10000
DECK
(cd "$work" && "$build/lmp" -in in.settle -log none) | tee "$cache/run.log" | tail -n 3
echo "in-tree build of fix mbs_flow: OK ($build/lmp; LAMMPS $(basename "$src"))"
