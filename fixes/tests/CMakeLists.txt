# Unit tests of the LAMMPS-free parts of fix mbs_flow (the fluid column, the drag geometry, the
# keyword table) with known answers; no LAMMPS, no MPI, C++11 as LIGGGHTS builds them.
#
#   cmake -S fixes/tests -B build/fix-tests && cmake --build build/fix-tests && ctest --test-dir build/fix-tests
cmake_minimum_required(VERSION 3.18)
project(mbs_flow_tests LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 11)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(FIX_SRC "${CMAKE_CURRENT_SOURCE_DIR}/../src")
add_executable(mbs_flow_column_test mbs_flow_column_test.cpp
  "${FIX_SRC}/mbs_flow_column.cpp" "${FIX_SRC}/mbs_flow_keywords.cpp")
target_include_directories(mbs_flow_column_test PRIVATE "${FIX_SRC}")
target_compile_options(mbs_flow_column_test PRIVATE -Wall -Wextra -Werror -O2)

enable_testing()
add_test(NAME mbs_flow_column_test COMMAND mbs_flow_column_test)
