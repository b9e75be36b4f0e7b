// `predyn solve` and `predyn check-gradients`: every shipped example passes the whole-NLP
// derivative check, solution files written by the command as initial guesses, solution.csv of two
// phases, exit codes and atomic outputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "problems/cli/solve_command.hpp"
#include "problems/common/problem_file.hpp"
#include "solvers/solver.hpp"
#include "support/example_problems.hpp"
#include "support/sanitizers.hpp"

using namespace predyn;
using namespace predyn::test_problems;
namespace fs = std::filesystem;

namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

/// A fresh empty directory under the system temp dir.
fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("predyn_test_problem_files_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// A CSV text's header and numeric rows.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<int>(it - header.begin());
  }
};

CsvTable parse_csv(const std::string& text) {
  CsvTable t;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string f;
    std::vector<std::string> fields;
    while (std::getline(ss, f, ',')) fields.push_back(f);
    if (t.header.empty()) {
      t.header = fields;
      continue;
    }
    std::vector<double> row;
    for (const std::string& v : fields) row.push_back(std::stod(v));
    t.rows.push_back(row);
  }
  return t;
}

/// solution.csv as predyn solve wrote it before the `node` column: time, phase, then the phases'
/// columns at `outputs.samples` uniform τ per phase only (one-phase problems).
std::string solution_csv_without_nodes(const LoadedProblem& lp, const ocp::VecX& x) {
  std::string text = "time,phase";
  for (const std::string& c : solution_columns(lp, 0)) text += "," + c;
  text += "\n";
  const int S = lp.outputs.samples;
  const double T = lp.problem->duration_value(lp.phases[0].id, x);
  for (int s = 0; s < S; ++s) {
    const double tau = static_cast<double>(s) / (S - 1);
    char cell[64];
    std::snprintf(cell, sizeof cell, "%.17g,0", tau * T);
    text += cell;
    const ocp::VecX v = solution_values(lp, 0, tau, x);
    for (int i = 0; i < v.size(); ++i) {
      std::snprintf(cell, sizeof cell, ",%.17g", v[i]);
      text += cell;
    }
    text += "\n";
  }
  return text;
}

int count_entries(const fs::path& dir) {
  if (!fs::exists(dir)) return 0;
  return static_cast<int>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Every example: loads and passes `predyn check-gradients`.

TEST(ProblemFileExamples, EveryExampleLoadsAndPassesTheWholeNlpDerivativeCheck) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(kExamples)) {
    if (entry.path().extension() != ".yaml") continue;
    ++count;
    const std::string path = entry.path().string();
    std::ostringstream out;
    // initial guess + 3 random points near it, random multipliers: the CLI's check (the sanitizer
    // build, which looks for memory errors, checks the initial guess only: 302 s for four points)
    EXPECT_EQ(run_check_problem_gradients(path, PREDYN_UNDER_ASAN ? 1 : 4, 7, out), 0) << path << "\n"
                                                                                       << out.str();
    const LoadedProblem lp = load_problem_file(path);
    EXPECT_TRUE(lp.problem->finalized());
    EXPECT_EQ(lp.fnv1a64.size(), 16u);
    EXPECT_EQ(lp.fnv1a64, fnv1a64_hex(read_text(path)));
  }
  EXPECT_EQ(count, 10) << "problems/examples/ should hold the ten validation problems";
}

// ---------------------------------------------------------------------------------------------
// Solution files: as initial guesses, and the phases of solution.csv.

TEST(ProblemFileFeatures, SolutionFileAsInitialGuessReproducesTheSolution) {
  const fs::path dir = temp_dir("guess");
  {
    ASSERT_EQ(run_solve(example_path("planar_arm_point_to_point"), "", "", dir.string(), true, std::cerr), 0);
  }
  LoadedProblem solved = load_problem_file(example_path("planar_arm_point_to_point"));
  const auto r = solve(solved);
  LoadedProblem lp = load_variant("planar_arm_point_to_point",
                                  {{"q: {from: [-1.2, 0.3], to: [0.6, 1.2]}", "solution: " + (dir / "solution.csv").string()}});
  ocp::VecX x0(lp.problem->num_variables());
  lp.problem->initial_guess(x0);
  // the control points are a least-squares fit to 101 samples of the same spline: exact up to round-off
  EXPECT_LE((x0 - r.x).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_NEAR(lp.problem->objective(x0), r.objective, 1e-8 * r.objective);

  // free duration: the guess takes the solution's phase duration
  const fs::path dir2 = temp_dir("guess_time");
  ASSERT_EQ(run_solve(example_path("minimum_time"), "", "", dir2.string(), true, std::cerr), 0);
  LoadedProblem mt = load_variant("minimum_time", {{"x: {from: [0, 0.5], to: [1, 0.5]}",
                                                    "solution: " + (dir2 / "solution.csv").string()}});
  ocp::VecX y0(mt.problem->num_variables());
  mt.problem->initial_guess(y0);
  EXPECT_NEAR(mt.problem->duration_value(mt.phases[0].id, y0), 2.0, 1e-6);
  const auto rt = solve(mt);
  ASSERT_TRUE(solvers::succeeded(rt.status)) << describe(rt);
  EXPECT_NEAR(rt.objective, 2.0, 5e-8);
  fs::remove_all(dir);
  fs::remove_all(dir2);
}

TEST(ProblemFileFeatures, TwoPhasesWithContinuityEqualOnePhase) {
  // The rest-to-rest double integrator split at t = 1 into two B-spline phases linked by continuity
  // of q and qd (Eq. 7): each phase is one cubic (4 control points, no interior knot, so Simpson
  // is exact), the optimal cubic is representable piecewise, and the optimum stays 1.5.
  const std::string text = R"(phases:
  - name: first
    duration: 1.0
    dimension: 1
    parametrization: {type: bspline, control_points: 4, nodes: 11}
    initial_guess: {q: {from: 0, to: 0.5}}
  - name: second
    duration: 1.0
    dimension: 1
    parametrization: {type: bspline, control_points: 4, nodes: 11}
    initial_guess: {q: {from: 0.5, to: 1}}
terms:
  - {type: boundary, phase: first, where: start, parameters: {channel: q, value: 0}}
  - {type: boundary, phase: first, where: start, parameters: {channel: qd, value: 0}}
  - {type: boundary, phase: second, where: end, parameters: {channel: q, value: 1}}
  - {type: boundary, phase: second, where: end, parameters: {channel: qd, value: 0}}
  - {name: q link, type: continuity, phase: first, parameters: {channel: q, to: second}}
  - {name: qd link, type: continuity, phase: first, parameters: {channel: qd, to: second}}
  - {type: integral_squares, phase: first, parameters: {channel: qdd}}
  - {type: integral_squares, phase: second, parameters: {channel: qdd}}
outputs: {samples: 5}
)";
  LoadedProblem lp = load_problem_from_string(text, "two_phases.yaml");
  EXPECT_EQ(lp.phase_names, (std::vector<std::string>{"first", "second"}));
  const auto r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  EXPECT_NEAR(r.objective, 1.5, 1.5e-6);
  // solution.csv: phases concatenated in time, the junction once per phase; in each phase the 5
  // uniform samples merged with the 11 nodes (τ = 0, 0.5 and 1 are both: one row each)
  const CsvTable t = parse_csv(solution_csv(lp, r.x));
  EXPECT_EQ(t.header, (std::vector<std::string>{"time", "phase", "node", "q_0", "qd_0", "qdd_0"}));
  const std::vector<double> phase_times{0, 0.1, 0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.7, 0.75, 0.8, 0.9, 1};
  const std::vector<double> phase_nodes{0, 1, 2, -1, 3, 4, 5, 6, 7, -1, 8, 9, 10};
  ASSERT_EQ(t.rows.size(), 2 * phase_times.size());
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const size_t p = i / phase_times.size(), j = i % phase_times.size();
    EXPECT_NEAR(t.rows[i][0], static_cast<double>(p) + phase_times[j], 1e-15) << "row " << i;
    EXPECT_EQ(t.rows[i][1], static_cast<double>(p)) << "row " << i;
    EXPECT_EQ(t.rows[i][2], phase_nodes[j]) << "row " << i;
  }
}

// Every node of a collocation phase is a row of solution.csv, marked by its index and holding the
// NLP's node values; the uniform samples between nodes are marked -1.
TEST(ProblemFileFeatures, SolutionCsvMarksEveryNodeRow) {
  LoadedProblem lp =
      load_variant("double_integrator_collocation_hermite_simpson", {{"solver:", "outputs: {samples: 7}\nsolver:"}});
  const auto r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  const CsvTable t = parse_csv(solution_csv(lp, r.x));
  const ocp::PhaseId ph = lp.phases[0].id;
  const int K = lp.problem->num_nodes(ph);  // 21 nodes at k/20; samples at s/6 meet them at 0, 1/2, 1
  ASSERT_EQ(static_cast<int>(t.rows.size()), K + 7 - 3);
  const int node = t.column("node"), q = t.column("x_0"), v = t.column("x_1"), u = t.column("u_0");
  const int xo = lp.problem->variable_offset(lp.problem->trajectory_variable(ph, 0));
  const int uo = lp.problem->variable_offset(lp.problem->trajectory_variable(ph, 1));
  int next = 0, between = 0;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const std::vector<double>& row = t.rows[i];
    if (i > 0) {
      EXPECT_GT(row[0], t.rows[i - 1][0]) << "time increases within the phase";
    }
    if (row[node] < 0) {
      EXPECT_EQ(row[node], -1.0);
      ++between;
      continue;
    }
    ASSERT_EQ(row[node], next) << "row " << i;
    EXPECT_NEAR(row[0], 2.0 * lp.problem->node_tau(ph, next), 1e-15);
    EXPECT_EQ(row[q], r.x[xo + 2 * next]);
    EXPECT_EQ(row[v], r.x[xo + 2 * next + 1]);
    EXPECT_EQ(row[u], r.x[uo + next]);
    ++next;
  }
  EXPECT_EQ(next, K);
  EXPECT_EQ(between, 7 - 3);
}

// An initial guess from a solution.csv without the `node` column (written before it existed) still
// loads; one with it gives a collocation phase on the same grid its node values exactly.
TEST(ProblemFileFeatures, SolutionFileGuessReadsFilesWithAndWithoutTheNodeColumn) {
  LoadedProblem solved = load_problem_file(example_path("minimum_time"));
  const auto r = solve(solved);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  const fs::path dir = temp_dir("guess_node_column");
  write_text((dir / "new.csv").string(), solution_csv(solved, r.x));
  write_text((dir / "old.csv").string(), solution_csv_without_nodes(solved, r.x));
  ASSERT_EQ(parse_csv(read_text((dir / "old.csv").string())).header.at(2), "x_0");
  const std::string from = "x: {from: [0, 0.5], to: [1, 0.5]}";
  const ocp::VariableId states = solved.problem->trajectory_variable(solved.phases[0].id, 0);
  const int xo = solved.problem->variable_offset(states), nx = solved.problem->variable_size(states);
  for (const char* file : {"new.csv", "old.csv"}) {
    LoadedProblem lp = load_variant("minimum_time", {{from, "solution: " + (dir / file).string()}});
    ocp::VecX x0(lp.problem->num_variables());
    lp.problem->initial_guess(x0);
    EXPECT_NEAR(lp.problem->duration_value(lp.phases[0].id, x0), 2.0, 1e-6) << file;
    const double state_error = (x0 - r.x).segment(xo, nx).cwiseAbs().maxCoeff();
    if (std::string(file) == "new.csv") {
      EXPECT_LE((x0 - r.x).cwiseAbs().maxCoeff(), 1e-12) << "every node is a row of the file";
    } else {  // the 101 samples miss the odd nodes (tau = 1/40, 3/40, ...): linear in between
      EXPECT_LE(state_error, 1e-3);
      EXPECT_GT(state_error, 1e-9);
    }
  }
  fs::remove_all(dir);
}
// ---------------------------------------------------------------------------------------------
// `predyn solve`: exit codes and atomic outputs.

TEST(SolveCommand, SuccessWritesSolutionAndSummary) {
  const fs::path dir = temp_dir("ok");
  std::ostringstream err;
  ASSERT_EQ(run_solve(example_path("double_integrator_bspline"), "", "", dir.string(), true, err), 0) << err.str();
  EXPECT_EQ(err.str(), "");  // quiet
  EXPECT_EQ(count_entries(dir), 2) << "exactly solution.csv and summary.json, no temporary files";
  const auto j = nlohmann::json::parse(read_text((dir / "summary.json").string()));
  EXPECT_EQ(j["status"], "solved");
  EXPECT_EQ(j["solve_status"], "Success");
  EXPECT_NEAR(j["objective"].get<double>(), 1.5, 1.5e-6);
  EXPECT_EQ(j["solver"], "ipopt");
  EXPECT_EQ(j["hessian"], "exact");
  EXPECT_EQ(j["problem_file_hash"]["algorithm"], "FNV-1a 64-bit");
  EXPECT_EQ(j["problem_file_hash"]["hex"], fnv1a64_hex(read_text(example_path("double_integrator_bspline"))));
  EXPECT_EQ(j["phases"][0]["name"], "move");
  EXPECT_DOUBLE_EQ(j["phases"][0]["duration_s"].get<double>(), 2.0);
  EXPECT_GT(j["evaluations"]["hessian"].get<int>(), 0);
  EXPECT_DOUBLE_EQ(j["options"]["tolerance"].get<double>(), 1e-10);
  // solution.csv: header, 101 samples, q(T) = D, q(T/2) = D/2
  std::istringstream csv(read_text((dir / "solution.csv").string()));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "time,phase,node,q_0,qd_0,qdd_0");
  int rows = 0;
  std::vector<double> last;
  while (std::getline(csv, line)) {
    ++rows;
    std::stringstream ss(line);
    std::string f;
    last.clear();
    while (std::getline(ss, f, ',')) last.push_back(std::stod(f));
    if (rows == 51) {
      EXPECT_NEAR(last[0], 1.0, 1e-15);
      EXPECT_EQ(last[2], 10.0);  // the middle node
      EXPECT_NEAR(last[3], 0.5, 1e-7);
    }
  }
  EXPECT_EQ(rows, 101) << "the 21 nodes fall on the 101 samples";
  EXPECT_NEAR(last[0], 2.0, 1e-15);
  EXPECT_EQ(last[2], 20.0);
  EXPECT_NEAR(last[3], 1.0, 1e-9);
  // overrides: L-BFGS is recorded
  std::ostringstream err2;
  ASSERT_EQ(run_solve(example_path("double_integrator_bspline"), "ipopt", "lbfgs", dir.string(), true, err2), 0);
  EXPECT_EQ(nlohmann::json::parse(read_text((dir / "summary.json").string()))["hessian"], "lbfgs");
  fs::remove_all(dir);
}

TEST(SolveCommand, InfeasibleProblemExitsOneWithSummaryMarkedFailed) {
  const fs::path dir = temp_dir("infeasible");
  // |u| ≤ 0.1 cannot move 1 m in 2 s from rest to rest (needs a peak of 4 D/T² = 1)
  const std::string file = (dir / "infeasible.yaml").string();
  std::string text = read_text(example_path("double_integrator_collocation_trapezoidal"));
  text.insert(text.find("    initial_guess:"), "    bounds: {u: {lower: -0.1, upper: 0.1}}\n");
  write_text(file, text);
  const fs::path out = dir / "out";
  std::ostringstream err;
  ASSERT_EQ(run_solve(file, "", "", out.string(), true, err), 1) << err.str();
  EXPECT_NE(err.str().find("FAILED"), std::string::npos) << err.str();  // a failure is reported even when quiet
  EXPECT_EQ(count_entries(out), 2);
  const auto j = nlohmann::json::parse(read_text((out / "summary.json").string()));
  EXPECT_EQ(j["status"], "failed");
  EXPECT_NE(j["solve_status"], "Success");
  ASSERT_TRUE(j["worst_constraint"].is_string()) << j.dump(2);
  EXPECT_NE(j["worst_constraint"].get<std::string>().find("in phase 'move'"), std::string::npos) << j.dump(2);
  EXPECT_GT(j["max_violation"].get<double>(), 1e-3);
  std::printf("infeasible: %s, worst %s (%.3g)\n", j["solver_status"].get<std::string>().c_str(),
              j["worst_constraint"].get<std::string>().c_str(), j["max_violation"].get<double>());
  fs::remove_all(dir);
}

TEST(SolveCommand, BadInputExitsTwoWithOneLineAndWritesNothing) {
  const fs::path dir = temp_dir("bad");
  const fs::path out = dir / "out";
  fs::create_directories(out);
  write_text((out / "solution.csv").string(), "previous\n");
  const std::string file = (dir / "bad.yaml").string();
  write_text(file, std::string(kMinimal) + "  - {type: integral_cubes, phase: move}\n");
  std::ostringstream err;
  EXPECT_EQ(run_solve(file, "", "", out.string(), false, err), 2);
  EXPECT_EQ(err.str(), "predyn: error: " + file +
                           ":7:12: unknown term type 'integral_cubes' (valid types: angular_momentum, boundary, "
                           "center_of_mass, center_of_mass_cost, contact_friction, contact_impulse, continuity, control_point_smoothing, final_value, hand_grasp, integral_linear, integral_squares, "
                           "joint_torque_bounds, joint_torque_minmax, joint_torque_squares, minimum_time, minmax, "
                           "passive_joints, path_bounds, periodicity, plane_distance, point_position, point_velocity, "
                           "segment_axis, zmp_in_support)\n");
  EXPECT_EQ(read_text((out / "solution.csv").string()), "previous\n") << "a previous result stays untouched";
  EXPECT_EQ(count_entries(out), 1);

  // a solver option the solver rejects: points at the option, nothing written
  // (the trapezoidal example ends with its solver section)
  write_text(file, read_text(example_path("double_integrator_collocation_trapezoidal")) +
                       "  options: {no_such_option: 3}\n");
  const fs::path out2 = dir / "out2";
  std::ostringstream err2;
  EXPECT_EQ(run_solve(file, "", "", out2.string(), true, err2), 2);
  EXPECT_EQ(err2.str().rfind("predyn: error: " + file + ":", 0), 0u) << err2.str();
  EXPECT_NE(err2.str().find("no_such_option"), std::string::npos) << err2.str();
  const std::string line2 = err2.str();
  EXPECT_EQ(std::count(line2.begin(), line2.end(), '\n'), 1) << line2;
  EXPECT_EQ(count_entries(out2), 0);

  // a missing file, an unknown solver override
  std::ostringstream err3;
  EXPECT_EQ(run_solve((dir / "missing.yaml").string(), "", "", out2.string(), true, err3), 2);
  EXPECT_NE(err3.str().find("cannot open"), std::string::npos) << err3.str();
  std::ostringstream err4;
  EXPECT_EQ(run_solve(example_path("double_integrator_bspline"), "snopt", "", out2.string(), true, err4), 2);
  EXPECT_NE(err4.str().find("unknown solver 'snopt'"), std::string::npos) << err4.str();
  EXPECT_EQ(count_entries(out2), 0);
  fs::remove_all(dir);
}
