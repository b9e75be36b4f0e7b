cmake_minimum_required(VERSION 3.25)
project(predyn VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PREDYN_NATIVE "Optimize for this machine's CPU (-march=native)" ON)
option(PREDYN_BUILD_TESTS "Build the test suite" ON)
option(PREDYN_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
if(PREDYN_NATIVE)
  # AVX-512 code paths of Eigen 3.4 trigger false -Warray-bounds/-Wmaybe-uninitialized under g++ 12,
  # and measured no faster here for 4x4 blocks: native ISA up to AVX2.
  add_compile_options(-march=native -mno-avx512f)
endif()

# ---- dependencies: all from Debian's packages (scripts/setup installs them) ----
include(cmake/PredynDependencies.cmake)
include(cmake/PredynPrecompiledHeaders.cmake)

# ---- libraries ----
add_subdirectory(dynamics)
add_subdirectory(ocp)
add_subdirectory(solvers)
add_subdirectory(problems)

if(PREDYN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PREDYN_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
