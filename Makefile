# Two commands on a fresh Debian machine (python3, cmake, g++, make):
#   make demo    set up .venv, build and install the fix plugin, run a short bed under flow
#   make test    the same setup, the linter (ruff, as the pre-commit hook), the C++ unit tests of
#                the fix's units (ctest), every bench script for a few steps (bench-smoke), then
#                the test suite on real LAMMPS
# Other targets: make install (setup only), make fix-tests, make bench, make bench-smoke, make clean.

PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
PIP    := $(PY) -m pip --disable-pip-version-check
STAMP  := $(VENV)/.mbs-installed
DEMO_DIR ?= runs/demo
# the plugin is compiled against the wheel's headers, so the build needs the wheel first (same pin
# as pyproject.toml, read from there)
LAMMPS_WHEEL := $(shell grep -o '"lammps\[mpi\]==[^"]*"' pyproject.toml | head -1)

# everything that goes into the installed package: reinstall when any of it changes
SOURCES := pyproject.toml CMakeLists.txt $(shell find src workflow post studies inputs fixes -type f \
             -not -name '*.pyc' -not -path '*/__pycache__/*' 2>/dev/null)

# C++ sources checked against LAMMPS's own style (fixes/.clang-format, from the LAMMPS source)
CXX_SOURCES  := $(wildcard fixes/src/*.h fixes/src/*.cpp fixes/plugin/*.cpp fixes/tests/*.h fixes/tests/*.cpp)
CLANG_FORMAT := 23.1.5
# root and apt-get: this machine can build LIGGGHTS and the in-tree LAMMPS, so a failure is real
CAN_APT := [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null

.PHONY: install demo test lint bench bench-smoke clean liggghts lammps-in-tree fix-tests

install: $(STAMP)

$(PY):
	$(PYTHON) -m venv $(VENV)

$(VENV)/.build-deps: | $(PY)
	$(PIP) install -q "scikit-build-core>=0.10" "pytest>=7" "ruff>=0.5" "clang-format==$(CLANG_FORMAT)" $(LAMMPS_WHEEL)
	touch $@

$(STAMP): $(VENV)/.build-deps $(SOURCES)
	$(PIP) install -q --no-build-isolation .
	$(VENV)/bin/mbs info
	touch $@

demo: $(STAMP)
	$(VENV)/bin/mbs demo -o $(DEMO_DIR)

# LIGGGHTS is built first when the machine allows it (apt-get, a compiler, Open MPI; ~4 min the
# first time, a no-op once cached in $MBS_CACHE); if it cannot be built, tests/liggghts skip
# with the reason only where the machine cannot build it (no root or no apt-get): where it can, a
# failed build fails make test. MBS_NO_LIGGGHTS=1 skips the attempt. Then the LAMMPS of Debian's source
# package with fix mbs_flow in-tree, on the venv's MPICH (tools/build_lammps.py; ~10 min on 2
# quiet cores the first time, cached in $MBS_CACHE) for tests/cluster, which also start a
# single-node Slurm (apt-get install slurm-wlm munge as root). MBS_NO_LAMMPS_BUILD=1 skips it.
test: $(STAMP) lint
	@if [ -z "$(MBS_NO_LIGGGHTS)" ]; then \
	  if $(PYTHON) tools/build_liggghts.py > $(VENV)/liggghts-build.log 2>&1; then \
	    echo "LIGGGHTS with fix mbs_flow: $$($(PYTHON) tools/build_liggghts.py --print-path)"; \
	  elif $(CAN_APT); then \
	    echo "LIGGGHTS build failed on a machine that can build it:"; tail -20 $(VENV)/liggghts-build.log; exit 1; \
	  else echo "LIGGGHTS not built (no root or apt; see $(VENV)/liggghts-build.log): tests/liggghts will skip"; fi; \
	fi
	@if [ -z "$(MBS_NO_LAMMPS_BUILD)" ]; then \
	  if MBS_VENV=$(VENV) $(PYTHON) tools/build_lammps.py > $(VENV)/lammps-build.log 2>&1; then \
	    echo "LAMMPS with fix mbs_flow in-tree: $$($(PYTHON) tools/build_lammps.py --print-path)"; \
	  elif $(CAN_APT); then \
	    echo "in-tree LAMMPS build failed on a machine that can build it:"; tail -20 $(VENV)/lammps-build.log; exit 1; \
	  else echo "in-tree LAMMPS not built (no root or apt; see $(VENV)/lammps-build.log): tests/cluster skip"; fi; \
	fi
	$(MAKE) fix-tests
	$(MAKE) bench-smoke
	$(VENV)/bin/pytest -ra tests

# C++ unit tests of the fix's LAMMPS-free units (fluid column, drag geometry, keyword table, bed
# level, log law, solved flow, turbulence), built alone by fixes/tests/CMakeLists.txt (no LAMMPS,
# no MPI) and run by ctest
fix-tests:
	cmake -S fixes/tests -B build/fix-tests -DCMAKE_BUILD_TYPE=Release > /dev/null
	cmake --build build/fix-tests > /dev/null
	ctest --test-dir build/fix-tests --output-on-failure

# the pre-commit hook's check (.pre-commit-config.yaml), from the venv; a venv made before ruff
# was a build dependency gets it here
lint: $(VENV)/.build-deps
	@test -x $(VENV)/bin/ruff || $(PIP) install -q "ruff>=0.5"
	@test -x $(VENV)/bin/clang-format || $(PIP) install -q "clang-format==$(CLANG_FORMAT)"
	$(VENV)/bin/ruff check
	$(VENV)/bin/clang-format --dry-run --Werror --style=file:fixes/.clang-format $(CXX_SOURCES)

# LIGGGHTS 3.8.0 with fix mbs_flow compiled in, cached in $MBS_CACHE (default ~/.cache/mbs, outside
# the clone; a no-op when the fix and patches are unchanged). LIGGGHTS_SOURCE=<tarball or dir>
# builds from that instead of Debian's source package. See docs/liggghts.md.
liggghts:
	$(PYTHON) tools/build_liggghts.py

# LAMMPS 29 Sep 2021 (Debian bookworm's lammps source package) with fix mbs_flow compiled into
# src/GRANULAR, MPI from the venv's MPICH; cached in $MBS_CACHE. Use it with MBS_LMP=in-tree.
lammps-in-tree: $(STAMP)
	MBS_VENV=$(VENV) $(PYTHON) tools/build_lammps.py

bench: $(STAMP)
	$(PY) bench/run.py

# every bench script on its smallest bed for a few steps (about a minute once the bench's beds
# are packed into $MBS_CACHE/bench): a broken bench fails make test
bench-smoke: $(STAMP)
	$(PY) bench/smoke.py

clean:
	rm -rf build runs .pytest_cache
