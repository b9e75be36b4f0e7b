# Finds every dependency; a missing one stops configuration with the Debian package that provides it.

macro(predyn_require found what package)
  if(NOT ${found})
    message(FATAL_ERROR "predyn: ${what} not found. Install the Debian package '${package}' "
                        "(or run scripts/setup, which installs everything predyn needs).")
  endif()
endmacro()

find_package(Eigen3 3.4 QUIET NO_MODULE)
predyn_require(Eigen3_FOUND "Eigen 3.4" libeigen3-dev)

find_package(yaml-cpp QUIET)
predyn_require(yaml-cpp_FOUND "yaml-cpp" libyaml-cpp-dev)

find_package(fmt QUIET)
predyn_require(fmt_FOUND "fmt" libfmt-dev)

find_package(CLI11 QUIET)
predyn_require(CLI11_FOUND "CLI11" libcli11-dev)

find_package(nlohmann_json 3 QUIET)
predyn_require(nlohmann_json_FOUND "nlohmann-json" nlohmann-json3-dev)

find_package(NLopt QUIET)
predyn_require(NLopt_FOUND "NLopt" libnlopt-cxx-dev)

find_package(SUNDIALS QUIET COMPONENTS cvodes nvecserial)
predyn_require(SUNDIALS_FOUND "SUNDIALS (CVODES)" libsundials-dev)

find_package(PkgConfig QUIET)
predyn_require(PKG_CONFIG_FOUND "pkg-config" pkg-config)
pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt)
predyn_require(IPOPT_FOUND "Ipopt" coinor-libipopt-dev)

# SuiteSparse 5 (Debian 12) ships no CMake package: find CHOLMOD's header and library directly.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY cholmod)
if(CHOLMOD_INCLUDE_DIR AND CHOLMOD_LIBRARY)
  set(CHOLMOD_FOUND TRUE)
endif()
predyn_require(CHOLMOD_FOUND "SuiteSparse CHOLMOD" libsuitesparse-dev)
# Exported with predyn's targets (predyn::cholmod): the static cloth library needs it at link time.
add_library(predyn_cholmod INTERFACE)
set_target_properties(predyn_cholmod PROPERTIES EXPORT_NAME cholmod)
target_include_directories(predyn_cholmod SYSTEM INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(predyn_cholmod INTERFACE ${CHOLMOD_LIBRARY})

if(PREDYN_BUILD_TESTS)
  find_package(GTest QUIET)
  predyn_require(GTest_FOUND "GoogleTest" "libgtest-dev libgmock-dev")
endif()
if(PREDYN_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  predyn_require(benchmark_FOUND "Google Benchmark" libbenchmark-dev)
endif()
