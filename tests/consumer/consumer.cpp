// Loads a shipped body model and solves a shipped problem file through the installed package.
#include <cmath>
#include <cstdio>

#include "dynamics/model_io.hpp"
#include "problems/common/problem_file.hpp"
#include "solvers/solver.hpp"

int main() {
  const predyn::Model model = predyn::load_model(PREDYN_DATA "/dynamics/models/lower_body_18dof.yaml");
  predyn::LoadedProblem lp = predyn::load_problem_file(PREDYN_DATA "/problems/examples/double_integrator_bspline.yaml");
  lp.solver.quiet = true;
  const predyn::solvers::SolveResult r = predyn::solvers::solve(*lp.problem, lp.solver);
  std::printf("%s: %d DOF; double_integrator_bspline: objective %.9f\n", model.name.c_str(), model.nq, r.objective);
  return model.nq == 18 && r.status == predyn::solvers::SolveStatus::Success && std::abs(r.objective - 1.5) < 1e-6 ? 0 : 1;
}
