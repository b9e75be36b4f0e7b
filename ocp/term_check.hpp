#pragma once
/// @file term_check.hpp
/// Every Term type is checked the same way: value against its Jacobian by the library's
/// finite-difference checker, its declared pattern, and allocation-free evaluation. Term types are
/// listed once (problems/common/term_samples.cpp and problems/tasks.cpp) with a way to make valid inputs.

#include <functional>
#include <memory>
#include <random>
#include <vector>

#include "ocp/derivative_checker.hpp"
#include "ocp/term.hpp"

namespace predyn::ocp {

/// The term as a DifferentiableFunction (for check_derivatives); keeps the term alive.
DifferentiableFunction as_function(std::shared_ptr<Term> term, const std::string& name);

/// A term instance with a generator of valid input points.
struct TermSample {
  std::string name;
  std::shared_ptr<Term> term;
  std::function<VecX(std::mt19937&)> random_input;
};

}  // namespace predyn::ocp
