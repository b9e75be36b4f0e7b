// Minimal stand-in for the header Pinocchio's CMake generates (jrl-cmakemodules' deprecated.hpp).
// Written for predyn; it contains no Pinocchio code.
#ifndef PINOCCHIO_DEPRECATED_HPP
#define PINOCCHIO_DEPRECATED_HPP

#define PINOCCHIO_DEPRECATED __attribute__((deprecated))
#define PINOCCHIO_DEPRECATED_MESSAGE(message) __attribute__((deprecated(message)))

#endif  // PINOCCHIO_DEPRECATED_HPP
