#pragma once
// The shipped validation problems (problems/examples/) for the tests of problem files and of
// `predyn solve`: their paths and texts, edited variants, a quiet solve and its one-line description.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "problems/common/problem_file.hpp"
#include "solvers/solver.hpp"

namespace predyn::test_problems {

inline const std::string kExamples = std::string(PREDYN_SOURCE_DIR) + "/problems/examples/";

inline std::string example_path(const std::string& name) { return kExamples + name + ".yaml"; }

/// A text file's contents (empty when it cannot be read).
inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// An example with textual replacements (e.g. another grid), loaded as if it were the example file
/// (so that its relative paths still resolve).
inline LoadedProblem load_variant(const std::string& name, const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = read_text(example_path(name));
  for (const auto& [from, to] : edits) {
    const auto pos = text.find(from);
    EXPECT_NE(pos, std::string::npos) << "'" << from << "' not in " << name;
    if (pos != std::string::npos) text.replace(pos, from.size(), to);
  }
  return load_problem_from_string(text, example_path(name));
}

/// Solves quietly, by default with Ipopt and the exact Hessian at the file's tolerance.
inline solvers::SolveResult solve(LoadedProblem& lp, const std::string& solver = "ipopt",
                                  solvers::HessianMode hessian = solvers::HessianMode::Exact, double tolerance = -1.0) {
  solvers::SolverOptions o = lp.solver;
  o.solver = solver;
  o.hessian = hessian;
  o.quiet = true;
  if (tolerance > 0) o.tolerance = tolerance;
  return solvers::solve(*lp.problem, o);
}

/// The solve's status, objective and worst constraint, for failure messages.
inline std::string describe(const solvers::SolveResult& r) {
  return std::string(solvers::to_string(r.status)) + " (" + r.solver_status + "), objective " +
         std::to_string(r.objective) + ", violation " + std::to_string(r.max_violation) + " at " +
         r.worst_constraint_name;
}

/// The start of a one-phase problem on a 1-D double integrator; append the terms.
inline constexpr const char* kMinimal = R"(phases:
  - name: move
    duration: 2.0
    dimension: 1
    parametrization: {type: bspline, control_points: 8, nodes: 21}
terms:
)";

}  // namespace predyn::test_problems
