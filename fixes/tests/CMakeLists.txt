# Unit tests of the LAMMPS-free units of fix mbs_flow, one program per unit, each with known
# answers: the fluid column with the drag geometry and the keyword table, the bed level, the log
# law, the solved flow, the turbulence draw. No LAMMPS, no MPI, C++11 as LIGGGHTS builds them.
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
# the units, every .cpp of fixes/src but the LAMMPS adapter
add_library(mbs_flow_units STATIC
  "${FIX_SRC}/mbs_flow_bed.cpp" "${FIX_SRC}/mbs_flow_column.cpp" "${FIX_SRC}/mbs_flow_keywords.cpp"
  "${FIX_SRC}/mbs_flow_loglaw.cpp" "${FIX_SRC}/mbs_flow_solved.cpp")
target_include_directories(mbs_flow_units PUBLIC "${FIX_SRC}")
target_compile_options(mbs_flow_units PRIVATE -Wall -Wextra -Werror -O2)

enable_testing()
foreach(unit column bed loglaw solved turbulence)
  add_executable(mbs_flow_${unit}_test mbs_flow_${unit}_test.cpp)
  target_link_libraries(mbs_flow_${unit}_test PRIVATE mbs_flow_units)
  target_compile_options(mbs_flow_${unit}_test PRIVATE -Wall -Wextra -Werror -O2)
  add_test(NAME mbs_flow_${unit}_test COMMAND mbs_flow_${unit}_test)
endforeach()
