// Minimal stand-in for the header Pinocchio's CMake generates (jrl-cmakemodules' warning.hpp).
// Written for predyn; it contains no Pinocchio code.
#ifndef PINOCCHIO_WARNING_HPP
#define PINOCCHIO_WARNING_HPP

#define PINOCCHIO_WARNING_TOSTRING_(x) #x
#define PINOCCHIO_WARNING_TOSTRING(x) PINOCCHIO_WARNING_TOSTRING_(x)
#define PINOCCHIO_WARNING(msg) _Pragma(PINOCCHIO_WARNING_TOSTRING(GCC warning msg))

#endif  // PINOCCHIO_WARNING_HPP
