// The checks of a body problem's solution between its nodes and its forward-dynamics replay
// (problems/common/body_verification.hpp), and the vocabulary that the jump and the box lift added:
// a Mayer cost on the centre of mass, one point's displacement from another, components by pattern.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dynamics/data.hpp"
#include "dynamics/input_error.hpp"
#include "dynamics/whole_body.hpp"
#include "problems/common/body_verification.hpp"
#include "problems/common/problem_file.hpp"
#include "support/example_problems.hpp"

using namespace predyn;
using namespace predyn::test_problems;

namespace {

const std::string kModels = std::string(PREDYN_SOURCE_DIR) + "/dynamics/models/";

/// The pendulum of pendulum_1link.yaml let go at rest from 1 rad with its hinge passive: the only
/// motion left is the free swing, which the collocation grid resolves better the finer it is.
std::string free_pendulum(int intervals, const std::string& guess = "") {
  return "model: " + kModels + "pendulum_1link.yaml\n" +
         "phases:\n"
         "  - name: swing\n"
         "    duration: 1.0\n"
         "    from_model: true\n"
         "    parametrization: {type: collocation, scheme: hermite_simpson, intervals: " +
         std::to_string(intervals) + ", dynamics: double_integrator}\n" + guess +
         "terms:\n"
         "  - {name: let go, type: boundary, phase: swing, where: start, parameters: {channel: x, value: [1, 0]}}\n"
         "  - {name: free, type: passive_joints, phase: swing, parameters: {joints: [hinge]}}\n"
         "  - {name: smooth, type: integral_squares, phase: swing, weight: 1.0e-9, parameters: {channel: u}}\n";
}

BodyPhaseVerification verified(LoadedProblem& lp, const Eigen::VectorXd& x) {
  const std::vector<BodyPhaseVerification> v = verify_body_solution(lp, x);
  EXPECT_EQ(v.size(), 1u);
  return v.empty() ? BodyPhaseVerification{} : v.front();
}

}  // namespace

TEST(BodyVerification, AFreeSwingPassesBetweenItsNodesAndInTheReplayBetterOnAFinerGrid) {
  LoadedProblem coarse = load_problem_from_string(free_pendulum(4), "coarse.yaml");
  LoadedProblem fine = load_problem_from_string(free_pendulum(20), "fine.yaml");
  const solvers::SolveResult rc = solve(coarse), rf = solve(fine);
  ASSERT_TRUE(solvers::succeeded(rc.status)) << describe(rc);
  ASSERT_TRUE(solvers::succeeded(rf.status)) << describe(rf);
  const BodyPhaseVerification c = verified(coarse, rc.x), f = verified(fine, rf.x);
  EXPECT_EQ(f.intervals, 40);  // Hermite–Simpson: the midpoints are nodes
  EXPECT_EQ(f.replay_status, "ok");
  // m g l sin(1) = 8.25 N m drives the swing: between the nodes the fine grid leaves a small part of it
  EXPECT_LT(f.unbalanced, 1e-2) << f.unbalanced_worst;
  EXPECT_LT(f.replay_deviation, 1e-5) << f.replay_worst;
  EXPECT_GT(c.unbalanced, 5.0 * f.unbalanced);
  EXPECT_GT(c.replay_deviation, 5.0 * f.replay_deviation);
  EXPECT_EQ(f.torque_excess, 0.0);  // no torque bound in the file
}

TEST(BodyVerification, APendulumHeldStillWithoutTorqueFailsBothChecks) {
  // the initial guess holds the pendulum at 1 rad, at rest: no motion the passive hinge allows
  LoadedProblem lp = load_problem_from_string(
      free_pendulum(10, "    initial_guess: {x: [1, 0], u: [0]}\n"), "held.yaml");
  Eigen::VectorXd x(lp.problem->num_variables());
  lp.problem->initial_guess(x);
  const BodyPhaseVerification v = verified(lp, x);
  EXPECT_NEAR(v.unbalanced, 9.81 * std::sin(1.0), 1e-6);  // the whole gravity torque, unbalanced
  // each replayed part (1 s / 20 node intervals / 10 parts = 5 ms) falls freely from rest:
  // Δq = ½ (g sin 1 / l) t² = 1.03e-4 rad
  EXPECT_NEAR(v.replay_deviation, 0.5 * 9.81 * std::sin(1.0) * 0.005 * 0.005, 2e-6) << v.replay_worst;
}

TEST(CenterOfMassCost, IsTheSignedWeightedComponentAtItsPoint) {
  const std::string text = "model: " + kModels + "lower_body_18dof.yaml\n" +
                           "phases:\n"
                           "  - name: stand\n"
                           "    duration: 1.0\n"
                           "    from_model: true\n"
                           "    parametrization: {type: collocation, scheme: trapezoidal, intervals: 2, dynamics: double_integrator}\n"
                           "    initial_guess: {x: 0.1, u: 0}\n"
                           "terms:\n"
                           "  - {name: height, type: center_of_mass_cost, phase: stand, weight: 2, parameters: {components: [x, z], weights: [0.5, 1], maximize: true}}\n";
  LoadedProblem lp = load_problem_from_string(text, "com_cost.yaml");
  Eigen::VectorXd x(lp.problem->num_variables());
  lp.problem->initial_guess(x);
  const Model& model = *lp.model;
  Data data(model);
  const Vec3 c = center_of_mass(model, data, Eigen::VectorXd::Constant(model.nq, 0.1));
  double value = 0.0;
  for (const auto& t : lp.problem->term_reports(x))
    if (t.name == "height") value = t.value;
  EXPECT_NEAR(value, -2.0 * (0.5 * c.x() + c.z()), 1e-12);
}

TEST(VocabularyErrors, PatternsAndDisplacementsAreCheckedAtTheirLine) {
  const std::string head = "model: " + kModels + "lower_body_18dof.yaml\n" +
                           "phases:\n"
                           "  - name: stand\n"
                           "    duration: 1.0\n"
                           "    from_model: true\n"
                           "    parametrization: {type: collocation, scheme: trapezoidal, intervals: 2, dynamics: double_integrator}\n"
                           "terms:\n";
  // a pattern selects every matching component, in the channel's order
  LoadedProblem ok = load_problem_from_string(
      head + "  - {type: boundary, phase: stand, where: start, parameters: {channel: x, components: [\"*_dot\"], value: 0}}\n",
      "pattern.yaml");
  EXPECT_EQ(ok.problem->num_constraints(), ok.model->nq + 2 * ok.model->nq * 2);  // nq rows + the defects
  const auto rejected = [&](const std::string& term, const std::string& expected) {
    try {
      load_problem_from_string(head + term, "bad.yaml");
      ADD_FAILURE() << "accepted: " << term;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.yaml:8:"), std::string::npos) << e.what();
    }
  };
  rejected("  - {type: boundary, phase: stand, where: start, parameters: {channel: x, components: [\"*_speed\"], value: 0}}\n",
           "pattern '*_speed' matches no component");
  rejected("  - {type: point_position, phase: stand, parameters: {point: right_heel, relative_to: right_heel, value: 0}}\n",
           "relative_to: 'right_heel' is the point itself");
  rejected("  - {type: point_position, phase: stand, parameters: {point: right_heel, relative_to: nose, value: 0}}\n",
           "nose");
  rejected("  - {type: center_of_mass_cost, phase: stand, parameters: {quantity: speed}}\n",
           "quantity: expected position or velocity");
}
