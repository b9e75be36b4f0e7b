#pragma once
/// @file solve_command.hpp
/// `predyn solve FILE` and `predyn check-gradients FILE`: problem files (docs/problem-format.md)
/// solved, written out and checked.

#include <ostream>
#include <string>

#include "problems/common/problem_file.hpp"
#include "solvers/solver.hpp"

namespace predyn {

/// The solution of a problem as CSV text: columns `time`, `phase` (index in the file's phase list),
/// then the union, by name, of every phase's solution_columns(); `outputs.samples` rows per phase
/// (uniform in τ, both ends), phases concatenated in time (so the junction time appears twice, once
/// per phase); a column a phase does not have is `nan` in that phase's rows.
std::string solution_csv(const LoadedProblem& problem, const Eigen::VectorXd& x);

/// summary.json text (see docs/problem-format.md, "Outputs").
std::string summary_json(const LoadedProblem& problem, const solvers::SolverOptions& options,
                         const solvers::SolveResult& result);

/// Runs `predyn solve`.
///
/// Loads the problem file, applies the overrides (empty string: keep the file's `solver` section),
/// solves, and writes `out_dir/solution.csv` and `out_dir/summary.json` (out_dir is created if
/// needed; empty means `results/<file stem>`), each atomically (write_file_atomically).
/// @param quiet  no solver progress and no result line (a failure line is still printed).
/// @param err    progress (from the solver), the result line, and on bad input exactly one line
///               `predyn: error: file:line:col: message`.
/// @return 0 when the solver converged; 1 when it did not (both files are still written, summary
///         "status": "failed", with the worst constraint named); 2 on bad input (unreadable or
///         invalid file, unknown solver or Hessian mode, a solver option the solver rejects,
///         unwritable output directory) — nothing is written then.
int run_solve(const std::string& path, const std::string& solver_override, const std::string& hessian_override,
              const std::string& out_dir, bool quiet, std::ostream& err);

/// Runs `predyn check-gradients FILE`: ocp::check_nlp_derivatives (constraint Jacobian, objective
/// gradient, Hessian of the Lagrangian, and their declared sparsity) at the initial guess and at
/// `states − 1` random points near it (relative perturbation 10 %, clipped to the variable bounds),
/// each with random multipliers λ ∈ [−1, 1] (seeded by `seed`). Prints the worst report per block
/// (format_reports) and a verdict line to `out`.
/// @return 0 when every block passes, 1 otherwise. Throws InputError on a bad file.
int run_check_problem_gradients(const std::string& path, int states, unsigned seed, std::ostream& out);

}  // namespace predyn
