// Minimal stand-in for the header Pinocchio's CMake generates (jrl-cmakemodules' config.hpp), so
// that Pinocchio's headers can be used header-only (no template instantiation library) by
// bench_vs_pinocchio. Written for predyn; it contains no Pinocchio code.
#ifndef PINOCCHIO_CONFIG_HPP
#define PINOCCHIO_CONFIG_HPP

#define PINOCCHIO_VERSION "3.7.0"
#define PINOCCHIO_MAJOR_VERSION 3
#define PINOCCHIO_MINOR_VERSION 7
#define PINOCCHIO_PATCH_VERSION 0

// Header-only: nothing is imported from or exported by a shared library.
#define PINOCCHIO_DLLIMPORT
#define PINOCCHIO_DLLEXPORT
#define PINOCCHIO_DLLLOCAL
#define PINOCCHIO_DLLAPI
#define PINOCCHIO_LOCAL
#define PINOCCHIO_EXPLICIT_INSTANTIATION_DECLARATION_DLLAPI
#define PINOCCHIO_EXPLICIT_INSTANTIATION_DEFINITION_DLLAPI

// No precompiled instantiations: every algorithm is compiled in the including program.
#ifndef PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
#define PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION 0
#endif

#endif  // PINOCCHIO_CONFIG_HPP
