# predyn_library(name ALIAS alias SOURCES ...): a static library of one layer or task, built with
# the project's flags, exported as predyn::<alias>, and including headers as "layer/file.hpp" from
# the source tree (build) or include/predyn (install).
#
# predyn::arch carries -march=native when PREDYN_NATIVE is on. It is part of every library's public
# interface: Eigen's fixed-size types must be compiled for the same instruction set in the library
# and in a program that uses its headers, so a downstream project inherits it with the targets.

add_library(predyn_arch INTERFACE)
set_target_properties(predyn_arch PROPERTIES EXPORT_NAME arch)
if(PREDYN_NATIVE)
  # AVX-512 code paths of Eigen 3.4 trigger false -Warray-bounds/-Wmaybe-uninitialized under g++ 12,
  # and measured no faster here for 4x4 blocks: native ISA up to AVX2.
  target_compile_options(predyn_arch INTERFACE -march=native -mno-avx512f)
endif()
add_library(predyn::arch ALIAS predyn_arch)

set(PREDYN_EXPORTED_TARGETS predyn_arch CACHE INTERNAL "")

function(predyn_library name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "ALIAS" "SOURCES")
  add_library(${name} STATIC ${arg_SOURCES})
  add_library(predyn::${arg_ALIAS} ALIAS ${name})
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${arg_ALIAS})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/predyn>)
  target_link_libraries(${name} PUBLIC predyn_arch)
  predyn_use_pch(${name})
  set(PREDYN_EXPORTED_TARGETS ${PREDYN_EXPORTED_TARGETS} ${name} CACHE INTERNAL "")
endfunction()
