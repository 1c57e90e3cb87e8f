# Builds fixes/src (fix mbs_flow) into a LAMMPS plugin, mbsflowplugin.so, against the LAMMPS of
# the PyPI wheel lammps[mpi]. The wheel's LAMMPSConfig.cmake points at a missing lmp, so we do
# not use find_package(LAMMPS): the headers and liblammps are located through the Python module,
# and MPI through the MPICH wheel that the same environment holds.
#
#   pip install .                      (scikit-build-core runs this and installs the plugin into mbs/lib)
#   cmake -S . -B build && cmake --build build   (standalone; needs `import lammps` to work)
cmake_minimum_required(VERSION 3.18)
project(mbs_flow LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python COMPONENTS Interpreter REQUIRED)

# LAMMPS headers and library from the wheel (override with -DLAMMPS_PYTHON_DIR=...).
if(NOT LAMMPS_PYTHON_DIR)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -c "import os, lammps; print(os.path.dirname(lammps.__file__))"
    OUTPUT_VARIABLE LAMMPS_PYTHON_DIR OUTPUT_STRIP_TRAILING_WHITESPACE
    RESULT_VARIABLE _lammps_found)
  if(NOT _lammps_found EQUAL 0)
    message(FATAL_ERROR "cannot import the lammps Python module with ${Python_EXECUTABLE}: "
                        "pip install 'lammps[mpi]==2025.7.22.4.0' first")
  endif()
endif()
set(LAMMPS_INCLUDE_DIR "${LAMMPS_PYTHON_DIR}/include/lammps")
find_library(LAMMPS_LIBRARY NAMES lammps PATHS "${LAMMPS_PYTHON_DIR}" NO_DEFAULT_PATH REQUIRED)
if(NOT EXISTS "${LAMMPS_INCLUDE_DIR}/fix.h")
  message(FATAL_ERROR "LAMMPS headers not found in ${LAMMPS_INCLUDE_DIR}")
endif()

# MPI from the same environment (the wheel's MPICH), never a system MPI.
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c "import sys; print(sys.prefix)"
  OUTPUT_VARIABLE PY_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE)
find_path(MPI_INCLUDE_DIR mpi.h PATHS "${PY_PREFIX}/include" NO_DEFAULT_PATH REQUIRED)
find_library(MPI_LIBRARY NAMES mpi PATHS "${PY_PREFIX}/lib" NO_DEFAULT_PATH REQUIRED)

# every source of fixes/src, the folder a user copies into LAMMPS or LIGGGHTS
file(GLOB MBS_FLOW_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/fixes/src/*.cpp")
add_library(mbsflowplugin MODULE fixes/plugin/mbs_flow_plugin.cpp ${MBS_FLOW_SOURCES})
target_include_directories(mbsflowplugin PRIVATE fixes/src "${LAMMPS_INCLUDE_DIR}" "${MPI_INCLUDE_DIR}")
target_compile_definitions(mbsflowplugin PRIVATE LAMMPS_SMALLBIG)
target_compile_options(mbsflowplugin PRIVATE -Wall -Wextra -O2)
target_link_libraries(mbsflowplugin PRIVATE "${LAMMPS_LIBRARY}" "${MPI_LIBRARY}")
# plain name mbsflowplugin.so (LAMMPS auto-loads *plugin.so); find libs next to the wheel's
set_target_properties(mbsflowplugin PROPERTIES
  PREFIX "" OUTPUT_NAME mbsflowplugin
  BUILD_RPATH "${LAMMPS_PYTHON_DIR};${PY_PREFIX}/lib"
  INSTALL_RPATH "${LAMMPS_PYTHON_DIR};${PY_PREFIX}/lib")

if(SKBUILD)
  install(TARGETS mbsflowplugin LIBRARY DESTINATION mbs/lib)
else()
  install(TARGETS mbsflowplugin LIBRARY DESTINATION lib)
endif()
