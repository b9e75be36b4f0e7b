#pragma once
/// @file solver.hpp
/// One interface to every NLP solver: solve(problem, options) → Result.

#include <chrono>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "ocp/nlp.hpp"

namespace predyn::solvers {

enum class SolveStatus {
  Success,          ///< converged to the requested tolerance
  AcceptableLevel,  ///< converged to the solver's "acceptable" tolerance
  MaxIterations,
  MaxTime,
  LocalInfeasibility,  ///< the solver believes the constraints cannot be satisfied
  NumericalError,      ///< evaluation or linear algebra failure, restoration failed, …
  InvalidProblem,      ///< rejected before iterating (bad sizes, NaN in the initial point, …)
  Unsupported,         ///< the algorithm cannot handle this problem (too large, needs features it lacks)
  Failed,              ///< any other failure
};
/// The enumerator's name ("Success", "MaxIterations", …).
const char* to_string(SolveStatus s);
inline bool succeeded(SolveStatus s) { return s == SolveStatus::Success || s == SolveStatus::AcceptableLevel; }

enum class HessianMode { Exact,
                         Lbfgs };

using OptionValue = std::variant<int, double, std::string>;

struct SolverOptions {
  /// "ipopt", "nlopt-slsqp", "nlopt-auglag" (AUGLAG with an L-BFGS inner solver), "nlopt-mma" (MMA),
  /// "nlopt-ccsaq" (CCSA with quadratic approximations).
  std::string solver = "ipopt";
  /// Exact: use Nlp::hessian_values when the problem has_hessian() (else falls back to L-BFGS).
  /// Ignored by NLopt, whose algorithms are all first-order.
  HessianMode hessian = HessianMode::Exact;
  /// Optimality / constraint tolerance (> 0). Ipopt: `tol` and `constr_viol_tol`. NLopt: xtol_rel,
  /// ftol_rel and the per-row constraint tolerance.
  double tolerance = 1e-8;
  /// ≥ 0. Ipopt: iterations (`max_iter`). NLopt: objective evaluations (`maxeval`); 0 evaluates the
  /// initial point only.
  int max_iterations = 3000;
  double max_wall_time = 600.0;  ///< seconds (> 0), measured on the wall clock
  bool quiet = false;            ///< false: one compact progress line per iteration on stderr
  /// Passed to the solver as is, after (so overriding) the settings above. Ipopt: any Ipopt option
  /// (int → SetIntegerValue, double → SetNumericValue, string → SetStringValue; an int given for a
  /// numeric option is accepted). NLopt: "xtol_rel", "ftol_rel", "maxeval", "inner_maxeval" (the
  /// last for nlopt-auglag's L-BFGS subproblems only). Unknown names throw std::invalid_argument.
  std::map<std::string, OptionValue> passthrough;
};

struct SolveResult {
  SolveStatus status = SolveStatus::Failed;
  std::string solver;                ///< which solver ran
  std::string solver_status;         ///< the solver's own status text (e.g. "Solve_Succeeded")
  ocp::VecX x;                       ///< last iterate (kept on failure too)
  ocp::VecX constraint_multipliers;  ///< λ when the solver provides them (empty otherwise)
  /// ν = z_U − z_L, the bound multipliers, so that ∇f + Jᵀλ + ν = 0 at a KKT point (Ipopt only;
  /// empty otherwise).
  ocp::VecX bound_multipliers;
  double objective = 0.0;
  double max_violation = 0.0;         ///< max over bounds and constraints of the violation at x
  int worst_constraint = -1;          ///< row of g with the largest violation (−1: a bound, or none)
  std::string worst_constraint_name;  ///< its name (from Nlp::constraint_name / variable_name)
  int iterations = 0;                 ///< Ipopt: iterations; NLopt: objective evaluations
  double wall_time = 0.0;             ///< seconds, the whole solve() call
  /// Evaluations made during this solve() call (problem.counts after minus before; the problem
  /// keeps the counters, so a problem that does not count reports zeros).
  ocp::EvaluationCounts counts;
};

/// Runs the solver named in options.solver from problem.initial_guess(). Throws
/// std::invalid_argument for an unknown solver, option name or out-of-range value (the message
/// lists the valid choices); never throws for a solver failure — that is the status, including
/// InvalidProblem for inconsistent bounds, a non-finite initial point or out-of-range sparsity, and
/// NumericalError when an evaluation throws (NLopt also on a non-finite value; Ipopt backtracks
/// from those itself). max_violation and worst_constraint* are always computed at the returned x.
/// NLopt's "converged" codes count as Success only if that x is feasible to
/// max(1e-6, tolerance)·(1 + |bound|); Ipopt returns the point its convergence test saw, within
/// its relaxed bounds (bound_relax_factor): variable bounds may be off by ~1e-8·(1 + |bound|).
SolveResult solve(ocp::Nlp& problem, const SolverOptions& options);

/// Throws std::invalid_argument exactly where solve() would for these options (an unknown solver, a
/// field out of range, a pass-through option the solver does not know or a value it refuses), without
/// a problem: a caller checks every solve's options before the first one starts.
void check_options(const SolverOptions& options);

/// Names accepted by options.solver.
std::vector<std::string> solver_names();

/// Max absolute violation of bounds and constraints at x (a non-finite g or x counts as +∞), the
/// row of the worst constraint (−1 for a bound, or when nothing is violated) and its name
/// (Nlp::constraint_name / variable_name; empty when nothing is violated). Either pointer may be
/// null. Bounds with |b| ≥ 1e19 are infinite. Evaluates g once but leaves problem.counts unchanged
/// (a diagnostic, not a solver evaluation). Throws std::invalid_argument if x has the wrong size.
double max_violation(ocp::Nlp& problem, ocp::ConstVecRef x, int* worst_row, std::string* worst_name);

}  // namespace predyn::solvers
