// Solver comparison: every problem file given (default: every problem under problems/) with every
// solver and Hessian mode; writes a Markdown table and a CSV (median wall time of 3 runs).
//   solver_comparison [--out DIR] [--repeats N] [FILE|DIR ...]
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "problems/common/atomic_file.hpp"
#include "problems/common/problem_file.hpp"
#include "problems/tasks.hpp"
#include "solvers/solver.hpp"

namespace fs = std::filesystem;
using namespace predyn;

namespace {

struct Row {
  std::string problem, solver, hessian, status;
  int iterations = 0, variables = 0, constraints = 0;
  double seconds = 0.0, objective = 0.0, violation = 0.0;
};

/// A YAML file is a problem file when it has top-level `phases:` (model files have `joints:`).
bool is_problem_file(const fs::path& p) {
  if (p.extension() != ".yaml") return false;
  std::ifstream in(p);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("phases:", 0) == 0) return true;
  return false;
}

std::vector<fs::path> collect(const std::vector<std::string>& args) {
  std::vector<fs::path> files;
  for (const auto& a : args) {
    if (fs::is_directory(a)) {
      for (const auto& e : fs::recursive_directory_iterator(a))
        if (e.is_regular_file() && is_problem_file(e.path())) files.push_back(e.path());
    } else {
      files.emplace_back(a);
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_dir = "results";
  int repeats = 3;
  std::vector<std::string> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) out_dir = argv[++i];
    else if (a == "--repeats" && i + 1 < argc) repeats = std::max(1, std::stoi(argv[++i]));
    else if (a == "--help" || a == "-h") {
      std::cout << "usage: solver_comparison [--out DIR] [--repeats N] [FILE|DIR ...]\n";
      return 0;
    } else inputs.push_back(a);
  }
  if (inputs.empty()) inputs.push_back(PREDYN_PROBLEMS_DIR);

  struct Config {
    std::string solver;
    solvers::HessianMode hessian;
  };
  const std::vector<Config> configs = {{"ipopt", solvers::HessianMode::Exact},
                                       {"ipopt", solvers::HessianMode::Lbfgs},
                                       {"nlopt-slsqp", solvers::HessianMode::Lbfgs},
                                       {"nlopt-auglag", solvers::HessianMode::Lbfgs},
                                       {"nlopt-mma", solvers::HessianMode::Lbfgs},
                                       {"nlopt-ccsaq", solvers::HessianMode::Lbfgs}};
  std::vector<Row> rows;
  for (const fs::path& file : collect(inputs)) {
    for (const Config& c : configs) {
      Row row;
      row.problem = file.stem().string();
      row.solver = c.solver;
      row.hessian = c.solver == "ipopt" ? (c.hessian == solvers::HessianMode::Exact ? "exact" : "lbfgs") : "-";
      std::vector<double> times;
      try {
        for (int r = 0; r < repeats; ++r) {
          LoadedProblem lp = load_problem_file(file.string(), task_terms());
          solvers::SolverOptions opt = lp.solver;
          opt.solver = c.solver;
          opt.hessian = c.hessian;
          opt.quiet = true;
          const solvers::SolveResult res = solvers::solve(*lp.problem, opt);
          times.push_back(res.wall_time);
          row.status = solvers::to_string(res.status);
          row.iterations = res.iterations;
          row.objective = res.objective;
          row.violation = res.max_violation;
          row.variables = lp.problem->num_variables();
          row.constraints = lp.problem->num_constraints();
          if (res.status == solvers::SolveStatus::Unsupported) break;  // deterministic: no need to repeat
        }
      } catch (const std::exception& e) {
        row.status = std::string("error: ") + e.what();
      }
      if (!times.empty()) {
        std::sort(times.begin(), times.end());
        row.seconds = times[times.size() / 2];
      }
      std::cerr << fmt::format("{:<44} {:<13} {:<6} {:<20} {:>6} {:>10.4f} s\n", row.problem, row.solver, row.hessian,
                               row.status, row.iterations, row.seconds);
      rows.push_back(row);
    }
  }

  std::string md = fmt::format(
      "| problem | n | m | solver | Hessian | status | iterations | wall time (median of {}) | objective | max violation |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n",
      repeats);
  std::string csv = "problem,variables,constraints,solver,hessian,status,iterations,wall_time_s,objective,max_violation\n";
  for (const Row& r : rows) {
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {:.4f} s | {:.8g} | {:.1e} |\n", r.problem, r.variables,
                      r.constraints, r.solver, r.hessian, r.status, r.iterations, r.seconds, r.objective, r.violation);
    csv += fmt::format("{},{},{},{},{},\"{}\",{},{:.6f},{:.17g},{:.3e}\n", r.problem, r.variables, r.constraints,
                       r.solver, r.hessian, r.status, r.iterations, r.seconds, r.objective, r.violation);
  }
  fs::create_directories(out_dir);
  write_file_atomically((fs::path(out_dir) / "solver_comparison.md").string(), md);
  write_file_atomically((fs::path(out_dir) / "solver_comparison.csv").string(), csv);
  std::cout << md;
  return 0;
}
