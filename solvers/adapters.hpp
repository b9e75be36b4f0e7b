#pragma once
/// @file adapters.hpp
/// Internal to predyn_solvers: what solve() shares with the Ipopt and NLopt adapters. Not installed,
/// not for callers — use solvers/solver.hpp.

#include <chrono>
#include <cmath>
#include <memory>
#include <string>

#include "solvers/solver.hpp"

namespace predyn::solvers::detail {

using Clock = std::chrono::steady_clock;

/// Bounds at or beyond ±1e19 are infinite (Ipopt's convention; also used for NLopt and violations).
inline constexpr double kInfiniteBound = 1e19;
inline bool finite_bound(double b) { return std::abs(b) < kInfiniteBound; }  // false for ±inf, NaN

inline double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Everything solve() reads from the problem once, validated, before an adapter runs.
struct ProblemData {
  int n = 0, m = 0;
  ocp::VecX x_lower, x_upper, g_lower, g_upper, x0;
  Clock::time_point start;  ///< when solve() was entered (progress lines, wall-time limits)
};

/// Worst violation of bounds and constraints at x.
struct Violation {
  double absolute = 0.0;  ///< max over entries of the violation
  /// Max over entries of violation / (1 + |violated bound|): what "feasible" is judged on.
  double relative = 0.0;
  int row = -1;      ///< row of g of the worst entry by absolute value; −1: a bound, or none
  std::string name;  ///< constraint or variable name of that entry; empty when none
};
/// Evaluates g at x (leaves problem.counts unchanged) and measures the violation.
Violation compute_violation(ocp::Nlp& problem, ocp::ConstVecRef x, const ProblemData& data);

/// One configured solver. The factories validate the options (throwing std::invalid_argument),
/// run() never throws for a solver failure: it writes status, text, x, multipliers, objective and
/// iterations into the result (solve() fills the rest).
class Adapter {
 public:
  virtual ~Adapter() = default;
  virtual void run(ocp::Nlp& problem, const ProblemData& data, SolveResult& result) = 0;
};

std::unique_ptr<Adapter> make_ipopt_adapter(const SolverOptions& options);
/// options.solver must be one of the "nlopt-*" names.
std::unique_ptr<Adapter> make_nlopt_adapter(const SolverOptions& options);

}  // namespace predyn::solvers::detail
