# One precompiled header, built once per build tree and reused by every predyn target: the standard,
# Eigen and fmt headers that nearly every file includes. Measured on the 2-core machine:
# walk_command.cpp 18.2 s without, 13.1 s with; the whole release build 6% less CPU (most files are
# dominated by template instantiation and optimization, not parsing).
# Reuse needs the same compile flags as the header's own target; extra -D/-I of a target are harmless
# (its macros do not appear in these headers), and g++ reports an unusable header (-Winvalid-pch).
option(PREDYN_PRECOMPILED_HEADERS "Reuse one precompiled header of the common system headers" ON)

set(PREDYN_PCH_HEADERS
  <algorithm> <array> <chrono> <cmath> <filesystem> <fstream> <functional> <limits> <map> <memory>
  <numbers> <optional> <random> <sstream> <stdexcept> <string> <vector>
  <Eigen/Core> <Eigen/Geometry> <fmt/format.h>)

if(PREDYN_PRECOMPILED_HEADERS)
  add_library(predyn_pch OBJECT ${PROJECT_SOURCE_DIR}/cmake/pch.cpp)
  target_link_libraries(predyn_pch PRIVATE Eigen3::Eigen fmt::fmt predyn_arch)
  target_precompile_headers(predyn_pch PRIVATE ${PREDYN_PCH_HEADERS})
  if(PREDYN_BUILD_TESTS)
    # the tests' own: the same headers plus GoogleTest
    add_library(predyn_test_pch OBJECT ${PROJECT_SOURCE_DIR}/cmake/pch.cpp)
    target_link_libraries(predyn_test_pch PRIVATE Eigen3::Eigen fmt::fmt GTest::gtest predyn_arch)
    target_precompile_headers(predyn_test_pch PRIVATE ${PREDYN_PCH_HEADERS} <gtest/gtest.h>)
  endif()
endif()

# predyn_use_pch(target [TESTS]): reuse the common (or the tests') precompiled header.
function(predyn_use_pch target)
  if(NOT PREDYN_PRECOMPILED_HEADERS)
    return()
  endif()
  if("TESTS" IN_LIST ARGN)
    target_precompile_headers(${target} REUSE_FROM predyn_test_pch)
  else()
    target_precompile_headers(${target} REUSE_FROM predyn_pch)
  endif()
endfunction()
