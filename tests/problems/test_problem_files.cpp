// Declarative problem files (docs/problem-format.md): every shipped example solves to its known
// answer; discretization orders; agreement of solvers on the 2-link arm; the file and the C++ API
// (tests/support/ocp_examples.hpp) build the same NLP; bad files fail with line and column; file
// features (custom terms, windows, periodicity, collocation).
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ocp/terms.hpp"
#include "problems/common/problem_file.hpp"
#include "problems/common/term_registry.hpp"
#include "solvers/solver.hpp"
#include "support/example_problems.hpp"
#include "support/ocp_examples.hpp"

using namespace predyn;
using namespace predyn::test_problems;
namespace ex = predyn::ocp::examples;

namespace {

/// Least-squares slope of log(error) against log(N): the observed order of convergence.
double fitted_order(const std::vector<int>& N, const std::vector<double>& err) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(N.size());
  for (size_t i = 0; i < N.size(); ++i) {
    const double x = std::log(static_cast<double>(N[i])), y = std::log(err[i]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  return -(n * sxy - sx * sy) / (n * sxx - sx * sx);
}

/// The InputError of loading `text` (fails the test if it loads).
InputError load_error(const std::string& text, const std::string& file = "bad.yaml") {
  try {
    load_problem_from_string(text, file);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "expected an InputError for:\n"
                << text;
  return InputError(file, 0, 0, "no error");
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Every example: known answers.

TEST(ProblemFileExamples, DoubleIntegratorBSplineReachesTwelveDSquaredOverTCubed) {
  LoadedProblem lp = load_problem_file(example_path("double_integrator_bspline"));
  const auto r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  // cubic B-spline ⊇ the optimal cubic, Simpson exact for q̈²: only the solver's tolerance remains
  EXPECT_NEAR(r.objective, 1.5, 1.5e-6) << describe(r);
  std::printf("[double_integrator_bspline] objective %.12g (optimum 1.5), %d iterations, %.4f s\n", r.objective,
              r.iterations, r.wall_time);
}

TEST(ProblemFileExamples, DoubleIntegratorHermiteSimpsonIsExact) {
  LoadedProblem lp = load_problem_file(example_path("double_integrator_collocation_hermite_simpson"));
  const auto r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  // cubic state, linear control: represented exactly by Hermite–Simpson
  EXPECT_NEAR(r.objective, 1.5, 1.5e-6) << describe(r);
  std::printf("[hermite_simpson] objective %.12g (optimum 1.5), %d iterations, %.4f s\n", r.objective, r.iterations,
              r.wall_time);
}

TEST(ProblemFileExamples, DoubleIntegratorTrapezoidalWithinItsDiscretizationError) {
  LoadedProblem lp = load_problem_file(example_path("double_integrator_collocation_trapezoidal"));
  const auto r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  // Observed: J_N − 1.5 = c/N² with c = 5.90, 5.76, 5.83, 5.90, 5.95 for N = 5, 10, 20, 40, 80
  // (→ 6/N²), always from above. At N = 20: J − 1.5 within [5.7, 6.0]/N².
  const double N = 20, e = r.objective - 1.5;
  EXPECT_GT(e, 5.7 / (N * N)) << describe(r);
  EXPECT_LT(e, 6.0 / (N * N)) << describe(r);
  std::printf("[trapezoidal] objective %.12g (optimum 1.5, N = 20: error %.3g = %.3f/N^2), %d iterations, %.4f s\n",
              r.objective, e, e * N * N, r.iterations, r.wall_time);
}

TEST(ProblemFileExamples, MinMaxReachesTheBangBangPeak) {
  LoadedProblem lp = load_problem_file(example_path("double_integrator_minmax"));
  const auto r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  // Observed with trapezoidal collocation and an even N: J_N = N²/(N² − 2) = 1 + 2/N² + O(N⁻⁴), to
  // the solver's tolerance (1e-8) at N = 10, 20, 40, 80 (odd N: N²/(N² − 1)).
  const double N = 20;
  EXPECT_NEAR(r.objective, N * N / (N * N - 2.0), 1e-7) << describe(r);
  EXPECT_GT(r.objective, 1.0);
  std::printf("[minmax] objective %.12g (optimum 1.0; N^2/(N^2 - 2) = %.12g), %d iterations, %.4f s\n", r.objective,
              N * N / (N * N - 2.0), r.iterations, r.wall_time);
}

TEST(ProblemFileExamples, MinimumTimeIsTwoSqrtD) {
  LoadedProblem lp = load_problem_file(example_path("minimum_time"));
  const auto r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  // Hermite–Simpson with an even N puts the switch on the middle node: the discrete optimum is T = 2
  // exactly. Observed T − 2 = −9.6e-9: Ipopt relaxes the bounds |u| ≤ 1 by ~1e-8 (bound_relax_factor).
  EXPECT_NEAR(r.objective, 2.0, 5e-8) << describe(r);
  std::printf("[minimum_time] T = %.12g (optimum 2), %d iterations, %.4f s\n", r.objective, r.iterations, r.wall_time);
}

TEST(ProblemFileExamples, BrachistochroneMatchesTheCycloid) {
  LoadedProblem lp = load_problem_file(example_path("brachistochrone"));
  const auto r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  const double exact = ex::cycloid_time(1.0, -0.6);
  // Observed error with Hermite–Simpson at N = 20: 1.1e-8 (fourth order, see the test below).
  EXPECT_NEAR(r.objective, exact, 3e-8) << describe(r);
  std::printf("[brachistochrone] T = %.12g (cycloid %.12g, error %.2g), %d iterations, %.4f s\n", r.objective, exact,
              r.objective - exact, r.iterations, r.wall_time);
}

TEST(ProblemFileExamples, BrachistochroneConvergesAtSecondAndFourthOrder) {
  const double exact = ex::cycloid_time(1.0, -0.6);
  const std::vector<int> N{10, 20, 40};
  for (const std::string scheme : {"trapezoidal", "hermite_simpson"}) {
    std::vector<double> err;
    for (int n : N) {
      LoadedProblem lp = load_variant("brachistochrone", {{"scheme: hermite_simpson", "scheme: " + scheme},
                                                          {"intervals: 20", "intervals: " + std::to_string(n)}});
      const auto r = solve(lp, "ipopt", solvers::HessianMode::Exact, 1e-13);
      ASSERT_TRUE(solvers::succeeded(r.status)) << scheme << " N = " << n << ": " << describe(r);
      err.push_back(std::abs(r.objective - exact));
      std::printf("[brachistochrone %s] N = %d: T = %.14g, error %.3e\n", scheme.c_str(), n, r.objective, err.back());
    }
    const double order = fitted_order(N, err);
    std::printf("[brachistochrone %s] fitted order %.3f\n", scheme.c_str(), order);
    if (scheme == "trapezoidal") {
      EXPECT_GT(order, 1.8);
      EXPECT_LT(order, 2.3);
    } else {
      EXPECT_GT(order, 3.5);
      EXPECT_LT(order, 4.5);
    }
  }
}

TEST(ProblemFileExamples, PlanarArmSameOptimumFromIpoptExactIpoptLbfgsAndNlopt) {
  struct Run {
    std::string solver;
    solvers::HessianMode hessian;
  };
  const std::vector<Run> runs{{"ipopt", solvers::HessianMode::Exact},
                              {"ipopt", solvers::HessianMode::Lbfgs},
                              {"nlopt-slsqp", solvers::HessianMode::Exact}};
  std::vector<double> objectives;
  for (const Run& run : runs) {
    LoadedProblem lp = load_problem_file(example_path("planar_arm_point_to_point"));
    ASSERT_NE(lp.model, nullptr);
    const auto r = solve(lp, run.solver, run.hessian);
    ASSERT_TRUE(solvers::succeeded(r.status)) << run.solver << ": " << describe(r);
    EXPECT_LT(r.max_violation, 1e-6) << run.solver << ": " << describe(r);
    objectives.push_back(r.objective);
    std::printf("[planar_arm %s %s] objective %.12g, %d iterations, %.4f s\n", run.solver.c_str(),
                run.hessian == solvers::HessianMode::Exact ? "exact" : "lbfgs", r.objective, r.iterations,
                r.wall_time);
  }
  for (size_t i = 1; i < objectives.size(); ++i)
    EXPECT_NEAR(objectives[i], objectives[0], 1e-4 * objectives[0]) << runs[i].solver;
}

// ---------------------------------------------------------------------------------------------
// The file and the C++ API build the same NLP.

namespace {

void expect_same_nlp(ocp::OcpProblem& file, ocp::OcpProblem& api, bool same_guess, bool same_structure) {
  ASSERT_EQ(file.num_variables(), api.num_variables());
  ASSERT_EQ(file.num_constraints(), api.num_constraints());
  const int n = file.num_variables(), m = file.num_constraints();
  if (same_structure) {
    EXPECT_EQ(file.jacobian_structure().size(), api.jacobian_structure().size());
    EXPECT_EQ(file.hessian_structure().size(), api.hessian_structure().size());
  }
  ocp::VecX xl1(n), xu1(n), gl1(m), gu1(m), xl2(n), xu2(n), gl2(m), gu2(m);
  file.bounds(xl1, xu1, gl1, gu1);
  api.bounds(xl2, xu2, gl2, gu2);
  EXPECT_TRUE((xl1.array() == xl2.array()).all() && (xu1.array() == xu2.array()).all()) << "variable bounds differ";
  EXPECT_TRUE((gl1.array() == gl2.array()).all() && (gu1.array() == gu2.array()).all()) << "constraint bounds differ";
  ocp::VecX x1(n), x2(n);
  file.initial_guess(x1);
  api.initial_guess(x2);
  if (same_guess) {
    EXPECT_LE((x1 - x2).cwiseAbs().maxCoeff(), 1e-15) << "initial guesses differ";
  }
  EXPECT_NEAR(file.objective(x1), api.objective(x2), 1e-12 * (1 + std::abs(api.objective(x2))))
      << "objective at the initial guess";
  // and the same functions: objective, constraints and Jacobian at both initial guesses
  for (const ocp::VecX& x : {x1, x2}) {
    EXPECT_NEAR(file.objective(x), api.objective(x), 1e-12 * (1 + std::abs(api.objective(x))));
    ocp::VecX g1(m), g2(m);
    file.constraints(x, g1);
    api.constraints(x, g2);
    EXPECT_LE((g1 - g2).cwiseAbs().maxCoeff(), 1e-12);
    ocp::VecX v1(file.jacobian_structure().size()), v2(api.jacobian_structure().size());
    file.jacobian_values(x, v1);
    api.jacobian_values(x, v2);
    ocp::MatX J1 = ocp::MatX::Zero(m, n), J2 = ocp::MatX::Zero(m, n);
    for (int e = 0; e < v1.size(); ++e) J1(file.jacobian_structure().rows[e], file.jacobian_structure().cols[e]) += v1[e];
    for (int e = 0; e < v2.size(); ++e) J2(api.jacobian_structure().rows[e], api.jacobian_structure().cols[e]) += v2[e];
    EXPECT_LE((J1 - J2).cwiseAbs().maxCoeff(), 1e-12);
  }
}

}  // namespace

TEST(ProblemFileVersusApi, SameNlpForEveryValidationProblem) {
  using ocp::CollocationScheme;
  {
    SCOPED_TRACE("double_integrator_bspline");
    LoadedProblem lp = load_problem_file(example_path("double_integrator_bspline"));
    auto api = ex::double_integrator_bspline(1.0, 2.0, 3, 8, false);
    expect_same_nlp(*lp.problem, *api, true, true);
  }
  {
    SCOPED_TRACE("trapezoidal");
    LoadedProblem lp = load_problem_file(example_path("double_integrator_collocation_trapezoidal"));
    auto api = ex::double_integrator_collocation(1.0, 2.0, 20, CollocationScheme::Trapezoidal, false);
    expect_same_nlp(*lp.problem, *api, true, true);
  }
  {
    SCOPED_TRACE("hermite_simpson");
    LoadedProblem lp = load_problem_file(example_path("double_integrator_collocation_hermite_simpson"));
    auto api = ex::double_integrator_collocation(1.0, 2.0, 10, CollocationScheme::HermiteSimpson, false);
    expect_same_nlp(*lp.problem, *api, true, true);
  }
  {
    SCOPED_TRACE("minmax");
    LoadedProblem lp = load_problem_file(example_path("double_integrator_minmax"));
    auto api = ex::double_integrator_minmax(1.0, 2.0, 20);
    expect_same_nlp(*lp.problem, *api, true, true);
  }
  {
    SCOPED_TRACE("minimum_time");
    LoadedProblem lp = load_problem_file(example_path("minimum_time"));
    auto api = ex::double_integrator_minimum_time(1.0, 20, CollocationScheme::HermiteSimpson);
    expect_same_nlp(*lp.problem, *api, true, true);
  }
  {
    // The registry's brachistochrone ODE declares its sparsity (the test's is dense), and the file's
    // velocity guess is linear (the API's is √(2 g |y|)): same sizes, bounds, objective and functions.
    SCOPED_TRACE("brachistochrone");
    LoadedProblem lp = load_problem_file(example_path("brachistochrone"));
    auto api = ex::brachistochrone(1.0, -0.6, 20, CollocationScheme::HermiteSimpson);
    expect_same_nlp(*lp.problem, *api, false, false);
  }
}

// ---------------------------------------------------------------------------------------------
// Bad files: InputError with line and column.

TEST(ProblemFileErrors, UnknownTermTypeListsTheValidTypes) {
  const InputError e = load_error(std::string(kMinimal) + "  - name: effort\n    type: integral_cubes\n");
  EXPECT_EQ(e.line(), 8);
  EXPECT_EQ(e.column(), 11);
  EXPECT_NE(std::string(e.what()).find("unknown term type 'integral_cubes'"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("integral_squares"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("joint_torque_minmax"), std::string::npos) << e.what();
}

TEST(ProblemFileErrors, WrongParameterTypeNamesLineColumnAndExpectation) {
  {
    const InputError e = load_error(std::string(kMinimal) +
                                    "  - {name: effort, type: integral_squares, phase: move, parameters: {channel: qdd, "
                                    "weights: heavy}}\n");
    EXPECT_EQ(e.line(), 7);
    EXPECT_EQ(e.column(), 93);
    EXPECT_NE(std::string(e.what()).find("expected a number, got 'heavy'"), std::string::npos) << e.what();
  }
  {  // wrong size
    const InputError e = load_error(std::string(kMinimal) +
                                    "  - {type: boundary, phase: move, where: end, parameters: {channel: q, value: [1, 2]}}\n");
    EXPECT_EQ(e.line(), 7);
    EXPECT_EQ(e.column(), 79);
    EXPECT_NE(std::string(e.what()).find("expected a list of 1 number"), std::string::npos) << e.what();
  }
  {  // wrong type in a phase
    const InputError e = load_error(
        "phases:\n  - name: move\n    duration: 2.0\n    dimension: 1\n"
        "    parametrization: {type: bspline, control_points: eight, nodes: 21}\n");
    EXPECT_EQ(e.line(), 5);
    EXPECT_EQ(e.column(), 54);
    EXPECT_NE(std::string(e.what()).find("expected an integer, got 'eight'"), std::string::npos) << e.what();
  }
  {  // unknown parameter
    const InputError e = load_error(std::string(kMinimal) +
                                    "  - {type: integral_squares, phase: move, parameters: {channel: q, wieghts: 1}}\n");
    EXPECT_EQ(e.line(), 7);
    EXPECT_NE(std::string(e.what()).find("unknown parameter 'wieghts'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("weights"), std::string::npos) << e.what();
  }
  {  // a constraint with a weight
    const InputError e = load_error(std::string(kMinimal) +
                                    "  - {type: boundary, phase: move, where: end, weight: 3, parameters: {channel: q, "
                                    "value: 1}}\n");
    EXPECT_EQ(e.line(), 7);
    EXPECT_EQ(e.column(), 55);
    EXPECT_NE(std::string(e.what()).find("does not take 'weight'"), std::string::npos) << e.what();
  }
}

TEST(ProblemFileErrors, UnknownPhaseChannelAndComponent) {
  {
    const InputError e = load_error(std::string(kMinimal) +
                                    "  - type: integral_squares\n    phase: mvoe\n"
                                    "    parameters: {channel: qdd}\n");
    EXPECT_EQ(e.line(), 8);
    EXPECT_EQ(e.column(), 12);
    EXPECT_NE(std::string(e.what()).find("unknown phase 'mvoe' (phases: move)"), std::string::npos) << e.what();
  }
  {
    const InputError e = load_error(std::string(kMinimal) +
                                    "  - type: integral_squares\n    phase: move\n"
                                    "    parameters: {channel: qddd}\n");
    EXPECT_EQ(e.line(), 9);
    EXPECT_EQ(e.column(), 27);
    EXPECT_NE(std::string(e.what()).find("no channel 'qddd' (valid: q, qd, qdd)"), std::string::npos) << e.what();
  }
  {
    const InputError e = load_error(std::string(kMinimal) +
                                    "  - type: integral_squares\n    phase: move\n"
                                    "    parameters: {channel: q, components: [3]}\n");
    EXPECT_EQ(e.line(), 9);
    EXPECT_EQ(e.column(), 43);
    EXPECT_NE(std::string(e.what()).find("component 3 out of range"), std::string::npos) << e.what();
  }
}

TEST(ProblemFileErrors, BodyTermWithoutAModel) {
  const InputError e = load_error(std::string(kMinimal) + "  - {type: joint_torque_squares, phase: move}\n");
  EXPECT_EQ(e.line(), 7);
  EXPECT_EQ(e.column(), 12);
  EXPECT_NE(std::string(e.what()).find("needs a body model"), std::string::npos) << e.what();
  // from_model without a model
  const InputError f = load_error(
      "phases:\n  - name: move\n    duration: 2.0\n    from_model: true\n"
      "    parametrization: {type: bspline, control_points: 8, nodes: 21}\n");
  EXPECT_EQ(f.line(), 4);
  EXPECT_EQ(f.column(), 17);
  EXPECT_NE(std::string(f.what()).find("needs a body model"), std::string::npos) << f.what();
  // a model file that does not exist
  const InputError g = load_error("model: no_such_model.yaml\n" + std::string(kMinimal));
  EXPECT_EQ(g.line(), 1);
  EXPECT_EQ(g.column(), 8);
  EXPECT_NE(std::string(g.what()).find("not found"), std::string::npos) << g.what();
}

TEST(ProblemFileErrors, YamlSyntaxError) {
  const InputError e = load_error("phases:\n  - name: move\n    duration: [2.0\n    dimension: 1\n");
  EXPECT_GT(e.line(), 0);
  EXPECT_GT(e.column(), 0);
  EXPECT_EQ(e.file(), "bad.yaml");
  EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos) << e.what();
  std::printf("syntax error reported as: %s\n", e.what());
}

TEST(ProblemFileErrors, OtherSemanticErrors) {
  // Simpson needs an odd number of nodes
  InputError e = load_error(
      "phases:\n  - name: move\n    duration: 2.0\n    dimension: 1\n"
      "    parametrization: {type: bspline, control_points: 8, nodes: 20}\n");
  EXPECT_EQ(e.line(), 5);
  EXPECT_NE(std::string(e.what()).find("odd number of nodes"), std::string::npos) << e.what();
  // minimum time on a fixed duration
  e = load_error(std::string(kMinimal) + "  - {type: minimum_time, phase: move}\n");
  EXPECT_EQ(e.line(), 7);
  EXPECT_NE(std::string(e.what()).find("fixed duration"), std::string::npos) << e.what();
  // unknown key in a phase
  e = load_error("phases:\n  - name: move\n    duraton: 2.0\n");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.column(), 5);
  EXPECT_NE(std::string(e.what()).find("unknown key 'duraton'"), std::string::npos) << e.what();
  // unknown dynamics
  e = load_error(
      "phases:\n  - name: move\n    duration: 2.0\n    dimension: 1\n"
      "    parametrization: {type: collocation, scheme: trapezoidal, intervals: 4, dynamics: pendulum}\n");
  EXPECT_EQ(e.line(), 5);
  EXPECT_NE(std::string(e.what()).find("registered: brachistochrone, double_integrator"), std::string::npos) << e.what();
  // collocation: tau must be a node
  e = load_error(
      "phases:\n  - name: move\n    duration: 2.0\n    dimension: 1\n"
      "    parametrization: {type: collocation, scheme: trapezoidal, intervals: 4, dynamics: double_integrator}\n"
      "terms:\n  - {type: boundary, phase: move, where: {tau: 0.3}, parameters: {channel: x, value: 0}}\n");
  EXPECT_EQ(e.line(), 7);
  EXPECT_NE(std::string(e.what()).find("must be a node"), std::string::npos) << e.what();
  // unknown solver
  e = load_error(std::string(kMinimal) + "solver: {name: snopt}\n");
  EXPECT_EQ(e.line(), 7);
  EXPECT_EQ(e.column(), 16);
  EXPECT_NE(std::string(e.what()).find("nlopt-slsqp"), std::string::npos) << e.what();
  // duplicate keys (yaml-cpp would silently use the first)
  e = load_error("phases:\n  - name: move\n    name: again\n");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.column(), 5);
  EXPECT_NE(std::string(e.what()).find("duplicate key 'name'"), std::string::npos) << e.what();
  // qd bounds on a B-spline phase
  e = load_error(
      "phases:\n  - name: move\n    duration: 2.0\n    dimension: 1\n"
      "    parametrization: {type: bspline, control_points: 8, nodes: 21}\n    bounds: {qd: {upper: 1}}\n");
  EXPECT_EQ(e.line(), 6);
  EXPECT_NE(std::string(e.what()).find("path_bounds"), std::string::npos) << e.what();
}

// ---------------------------------------------------------------------------------------------
// Features: custom terms, joint names, windows, periodicity, collocation.

TEST(ProblemFileFeatures, ACustomTermIsOneFunctionAndOneRegistrationLine) {
  TermRegistry registry = TermRegistry::builtin();
  // the squared end velocity, as a cost: what a user-defined term looks like
  registry.add("end_velocity_squared", [](const TermContext& c) {
    c.parameters({});
    const PhaseInfo& ph = c.phase();
    const int K = c.problem().num_nodes(ph.id);
    c.problem().add_cost(c.name(), std::make_shared<ocp::WeightedSquaresTerm>(ocp::VecX::Ones(1)),
                         {c.problem().channel_at(ph.id, 1, K - 1)}, c.weight(), -1, ph.id.index, K - 1);
  });
  EXPECT_THROW(registry.add("boundary", [](const TermContext&) {}), std::invalid_argument);
  const std::string text = std::string(kMinimal) +
                           "  - {type: boundary, phase: move, where: start, parameters: {channel: q, value: 0}}\n"
                           "  - {type: boundary, phase: move, where: start, parameters: {channel: qd, value: 0}}\n"
                           "  - {type: boundary, phase: move, where: end, parameters: {channel: q, value: 1}}\n"
                           "  - {type: integral_squares, phase: move, parameters: {channel: qdd}}\n"
                           "  - {type: end_velocity_squared, phase: move, weight: 100}\n";
  LoadedProblem lp = load_problem_from_string(text, "custom.yaml", registry);
  const auto r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  // a heavy end-velocity penalty: close to the rest-to-rest optimum 1.5 from below
  EXPECT_GT(r.objective, 1.0);
  EXPECT_LT(r.objective, 1.5);
  // the built-in registry does not know it
  EXPECT_THROW(load_problem_from_string(text, "custom.yaml"), InputError);
}

TEST(ProblemFileFeatures, JointNamesWindowsAndPathBoundsOnTheArm) {
  // Elbow velocity bounded on the middle of the motion: the optimum gets worse, the bound is active.
  LoadedProblem free_lp = load_problem_file(example_path("planar_arm_point_to_point"));
  const auto free_r = solve(free_lp);
  ASSERT_TRUE(solvers::succeeded(free_r.status));
  LoadedProblem lp = load_variant(
      "planar_arm_point_to_point",
      {{"  - name: effort\n",
        "  - {name: elbow speed, type: path_bounds, phase: reach, where: {window: [0.25, 0.75]},"
        " parameters: {channel: qd, components: [elbow], lower: -1.0, upper: 1.0}}\n"
        "  - name: effort\n"}});
  const auto r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  EXPECT_GT(r.objective, free_r.objective * (1 + 1e-4));
  const int elbow_col = [&] {
    const auto cols = solution_columns(lp, 0);
    return static_cast<int>(std::find(cols.begin(), cols.end(), "qd_elbow") - cols.begin());
  }();
  double peak = 0;
  for (double tau = 0.25; tau <= 0.75 + 1e-12; tau += 0.025)
    peak = std::max(peak, std::abs(solution_values(lp, 0, tau, r.x)[elbow_col]));
  EXPECT_NEAR(peak, 1.0, 1e-3);  // active at (or near) a node; bounded on the nodes only
}

TEST(ProblemFileFeatures, PeriodicityWithExceptionsAndAPointBetweenNodes) {
  // Two channels; q_0 must advance by 1 over the phase (offset), q_1's offset is excepted (99 is
  // ignored), qd is periodic; q_0 ≤ 0.2 at τ = 0.37, between B-spline nodes (active: the free cubic
  // is at 0.309 there).
  const std::string text = R"(phases:
  - name: move
    duration: 2.0
    dimension: 2
    parametrization: {type: bspline, control_points: 10, nodes: 21}
terms:
  - {type: boundary, phase: move, where: start, parameters: {channel: q, value: [0, 0]}}
  - {type: boundary, phase: move, where: start, parameters: {channel: qd, value: [0, 0]}}
  - {name: advance, type: periodicity, phase: move, parameters: {channel: q, except: [1], offset: [1, 99]}}
  - {name: periodic qd, type: periodicity, phase: move, parameters: {channel: qd}}
  - {name: slow start, type: boundary, phase: move, where: {tau: 0.37}, parameters: {channel: q, components: [0], upper: 0.2}}
  - {type: integral_squares, phase: move, parameters: {channel: qdd}}
)";
  LoadedProblem lp = load_problem_from_string(text, "periodic.yaml");
  EXPECT_EQ(lp.problem->num_constraints(), 2 + 2 + 1 + 2 + 1);
  const auto r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  const ocp::PhaseId ph = lp.phases[0].id;
  const ocp::VecX q0 = lp.problem->sample(ph, 0, 0.0, r.x), q1 = lp.problem->sample(ph, 0, 1.0, r.x);
  EXPECT_NEAR(q1[0] - q0[0], 1.0, 1e-8);
  EXPECT_NEAR(q1[1], 0.0, 1e-8);  // free, and left at rest by the effort
  EXPECT_NEAR(lp.problem->sample(ph, 1, 1.0, r.x).norm(), 0.0, 1e-8);
  EXPECT_NEAR(lp.problem->sample(ph, 0, 0.37, r.x)[0], 0.2, 1e-7);  // active bound between nodes
  EXPECT_GT(r.objective, 1.5);                                      // costlier than the free cubic
}

TEST(ProblemFileFeatures, ArmByCollocationWithTorqueEpigraph) {
  // The arm by Hermite–Simpson collocation on the double integrator (x = (q, q̇), u = q̈ with joint
  // names), minimizing the peak normalized torque max_j |τ_j| / L_j at the nodes.
  const std::string text = "model: " + std::string(PREDYN_MODELS_DIR) + "/planar_arm_2link.yaml\n" + R"(phases:
  - name: reach
    duration: 1.0
    from_model: true
    parametrization: {type: collocation, scheme: hermite_simpson, intervals: 10, dynamics: double_integrator}
    bounds: {joint_limits: true}
    initial_guess: {x: {from: [-1.2, 0.3, 0, 0], to: [0.6, 1.2, 0, 0]}}
terms:
  - {type: boundary, phase: reach, where: start, parameters: {channel: x, value: [-1.2, 0.3, 0, 0]}}
  - {type: boundary, phase: reach, where: end, parameters: {channel: x, components: [shoulder, elbow], value: [0.6, 1.2]}}
  - {type: boundary, phase: reach, where: end, parameters: {channel: x, components: [shoulder_dot, elbow_dot], value: 0}}
  - {name: peak torque, type: joint_torque_minmax, phase: reach, parameters: {normalize: true}}
)";
  LoadedProblem lp = load_problem_from_string(text, "arm_minmax.yaml");
  std::ostringstream unused;
  const auto r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  const auto cols = solution_columns(lp, 0);
  const auto shoulder = std::find(cols.begin(), cols.end(), "tau_shoulder") - cols.begin();
  ASSERT_LT(shoulder + 1, static_cast<long>(cols.size()));
  ASSERT_EQ(cols[shoulder + 1], "tau_elbow");
  // the objective is the peak of |τ_j| / L_j over the nodes (L = 100, 60 N m)
  double peak = 0;
  const int K = lp.problem->num_nodes(lp.phases[0].id);
  for (int k = 0; k < K; ++k) {
    const ocp::VecX v = solution_values(lp, 0, lp.problem->node_tau(lp.phases[0].id, k), r.x);
    peak = std::max({peak, std::abs(v[shoulder]) / 100.0, std::abs(v[shoulder + 1]) / 60.0});
  }
  EXPECT_NEAR(r.objective, peak, 1e-6);
  std::printf("[arm minmax] peak normalized torque %.6f, %d iterations\n", r.objective, r.iterations);
}

// ---------------------------------------------------------------------------------------------
// Angles in degrees: "X deg" wherever a number is an angle or an angular rate of a revolute joint.

namespace {

/// The cart-pole by a B-spline phase and a double-integrator collocation phase, every angle of the
/// pole written as `a(degrees)`: the same file with a = "X deg" or a = X·π/180 in radians.
std::string cart_pole_problem(const std::function<std::string(double)>& a) {
  // a cart on a rail (prismatic) carrying a pole (revolute)
  static const std::string model = std::string(PREDYN_SOURCE_DIR) + "/dynamics/models/cart_pole.yaml";
  return "model: " + model + "\n" +
         fmt::format(R"(phases:
  - name: swing
    duration: 1.0
    from_model: true
    parametrization: {{type: bspline, control_points: 8, nodes: 21}}
    bounds: {{q: {{lower: [-1, {0}], upper: [1, {1}]}}}}
    initial_guess: {{q: {{from: [0, {2}], to: [0.5, {3}]}}}}
  - name: settle
    duration: 1.0
    from_model: true
    parametrization: {{type: collocation, scheme: hermite_simpson, intervals: 4, dynamics: double_integrator}}
    bounds: {{x: {{lower: [-1, {0}, -2, {4}], upper: [1, {1}, 2, {5}]}}, u: {{lower: [-3, {6}], upper: .inf}}}}
    initial_guess: {{x: [0.5, {3}, 0, {7}], u: {{from: [0, {7}], to: [0, {8}]}}}}
terms:
  - {{type: boundary, phase: swing, where: start, parameters: {{channel: q, value: [0, {2}]}}}}
  - {{type: boundary, phase: swing, where: end, parameters: {{channel: qd, components: [pole], lower: {4}, upper: {5}}}}}
  - {{type: path_bounds, phase: swing, parameters: {{channel: qdd, components: [pole], lower: {6}}}}}
  - {{type: periodicity, phase: swing, parameters: {{channel: q, offset: [0.5, {3}]}}}}
  - {{type: integral_squares, phase: swing, parameters: {{channel: q, components: [pole], reference: {9}}}}}
  - {{type: boundary, phase: settle, where: end, parameters: {{channel: x, components: [pole, pole_dot], value: [{9}, {7}]}}}}
  - {{type: path_bounds, phase: settle, parameters: {{channel: u, components: [pole], upper: {8}}}}}
)",
                     a(-170), a(170), a(10), a(90), a(-200), a(200), a(-1000), a(5), a(-5), a(180));
}

/// Bounds, initial guess and constraint bounds of a loaded problem, side by side.
ocp::VecX nlp_numbers(ocp::OcpProblem& p) {
  const int n = p.num_variables(), m = p.num_constraints();
  ocp::VecX all(4 * n + 2 * m);
  ocp::VecX xl(n), xu(n), gl(m), gu(m), x0(n);
  p.bounds(xl, xu, gl, gu);
  p.initial_guess(x0);
  all << xl, xu, x0, x0, gl, gu;
  return all;
}

}  // namespace

TEST(ProblemFileAngles, DegreesAreRadiansWhereverTheNumberIsAnAngleOrAnAngularRate) {
  LoadedProblem degrees = load_problem_from_string(
      cart_pole_problem([](double d) { return fmt::format("{} deg", d); }), "degrees.yaml");
  LoadedProblem radians = load_problem_from_string(
      cart_pole_problem([](double d) { return fmt::format("{:.17g}", d * M_PI / 180.0); }), "radians.yaml");
  const ocp::VecX a = nlp_numbers(*degrees.problem), b = nlp_numbers(*radians.problem);
  ASSERT_EQ(a.size(), b.size());
  for (int i = 0; i < a.size(); ++i)
    if (std::isfinite(b[i])) {
      EXPECT_NEAR(a[i], b[i], 1e-15 * std::max(1.0, std::abs(b[i]))) << i;
    } else {
      EXPECT_EQ(a[i], b[i]) << i;
    }
  // the integral_squares reference and a degree written without a blank ("180deg", as model files)
  EXPECT_NEAR(degrees.problem->objective(ocp::VecX::Zero(degrees.problem->num_variables())),
              radians.problem->objective(ocp::VecX::Zero(radians.problem->num_variables())), 1e-13);
  LoadedProblem compact = load_problem_from_string(
      cart_pole_problem([](double d) { return fmt::format("{}deg", d); }), "compact.yaml");
  EXPECT_TRUE((nlp_numbers(*compact.problem).array() == a.array()).all());
  // the brachistochrone's theta is an angle too
  LoadedProblem b1 =
      load_variant("brachistochrone",
                   {{"u: [1.0303768265243125]", "u: 45 deg"}, {"upper: 3.141592653589793", "upper: 180 deg"}});
  ocp::VecX x0(b1.problem->num_variables()), xl(x0.size()), xu(x0.size()), gl(b1.problem->num_constraints()),
      gu(gl.size());
  b1.problem->initial_guess(x0);
  b1.problem->bounds(xl, xu, gl, gu);
  const int u0 = b1.problem->variable_offset(b1.problem->trajectory_variable(b1.phases[0].id, 1));
  EXPECT_NEAR(x0[u0], M_PI / 4, 1e-15);
  EXPECT_NEAR(xu[u0], M_PI, 1e-15);
}

TEST(ProblemFileAngles, DegreesOnALengthOrANonAngleNumberAreErrorsSayingWhy) {
  const std::string ok = cart_pole_problem([](double d) { return fmt::format("{} deg", d); });
  struct Case {
    std::string from, to, message;
    int line, column;
  };
  const std::vector<Case> cases = {
      // the cart is prismatic: metres
      {"value: [0, 10 deg]", "value: [0 deg, 10 deg]",
       "term 'boundary' (boundary): value: '0 deg' is in degrees, but component 'cart' is a prismatic joint, in "
       "metres (m/s, m/s^2 for its rates): write a number",
       16, 83},
      {"lower: [-1, -170 deg], upper", "lower: -170 deg, upper",
       "phase 'swing' bounds.q.lower: '-170 deg' is in degrees, but component 'cart' is a prismatic joint", 7, 25},
      {"x: [0.5, 90 deg, 0, 5 deg]", "x: [0.5, 90 deg, 0 deg, 5 deg]",
       "phase 'settle' initial_guess.x (a constant, or {from, to}): '0 deg' is in degrees, but component 'cart_dot' "
       "is a prismatic joint",
       14, 38},
      // not an angle at all
      {"duration: 1.0\n    from_model: true\n    parametrization: {type: bspline",
       "duration: 1 deg\n    from_model: true\n    parametrization: {type: bspline",
       "phase 'swing' duration: '1 deg' is in degrees, but this number is not an angle", 4, 15},
      {"{type: integral_squares, phase: swing,", "{type: integral_squares, phase: swing, weight: 2 deg,",
       "term 'integral_squares' (integral_squares): weight: '2 deg' is in degrees, but this number is not an angle", 20,
       52},
  };
  for (const Case& c : cases) {
    std::string text = ok;
    const auto pos = text.find(c.from);
    ASSERT_NE(pos, std::string::npos) << c.from;
    text.replace(pos, c.from.size(), c.to);
    const InputError e = load_error(text);
    EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_EQ(e.column(), c.column) << e.what();
  }
  // a phase without a model has no angles; a torque is not one
  InputError e = load_error(std::string(kMinimal) +
                            "  - {type: boundary, phase: move, where: end, parameters: {channel: q, value: 90 deg}}\n");
  EXPECT_NE(std::string(e.what()).find("'90 deg' is in degrees, but component '0' is not an angle"), std::string::npos)
      << e.what();
  EXPECT_EQ(e.line(), 7);
  e = load_error(ok +
                 "  - {type: joint_torque_squares, phase: swing,"
                 " parameters: {joints: [cart], weights: [1 deg]}}\n");
  EXPECT_NE(std::string(e.what()).find("weights: '1 deg' is in degrees, but this number is not an angle"),
            std::string::npos)
      << e.what();
  EXPECT_EQ(e.line(), 23);
}
