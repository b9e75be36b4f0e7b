// Passive joint torques (a garment's fitted resistance): the law's closed form, its linear
// continuation beyond the fitted range, and the checks on a set of laws. Their derivatives inside
// the torque terms are checked with every other term (test_terms: "joint_torque(passive)",
// "contact_torque(passive)").
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "dynamics/input_error.hpp"
#include "dynamics/passive_torque.hpp"
#include "problems/common/passive_torque_file.hpp"
#include "support/shipped_models.hpp"

namespace predyn {
namespace {

PassiveJointTorque cubic_law(int joint) {
  // τ = 1 + 2 x − 3 x² + 0.5 x³ with x = θ − 0.1, on θ ∈ [−0.5, 1.5]; damping 0.4
  return {joint, "law", 0.1, {1.0, 2.0, -3.0, 0.5}, 0.4, -0.5, 1.5};
}

TEST(PassiveJointTorque, PolynomialInsideTheRangeAndDamping) {
  const PassiveJointTorque l = cubic_law(0);
  for (const double th : {-0.4, 0.1, 0.7, 1.4}) {
    const double x = th - 0.1;
    EXPECT_NEAR(l.value(th, 0.0), 1 + 2 * x - 3 * x * x + 0.5 * x * x * x, 1e-14);
    EXPECT_NEAR(l.d_angle(th), 2 - 6 * x + 1.5 * x * x, 1e-14);
    EXPECT_NEAR(l.value(th, 2.0) - l.value(th, 0.0), 0.8, 1e-14);
  }
  EXPECT_EQ(l.d_velocity(), 0.4);
}

TEST(PassiveJointTorque, LinearBeyondTheFittedRange) {
  const PassiveJointTorque l = cubic_law(0);
  for (const double edge : {-0.5, 1.5}) {
    const double v = l.value(edge, 0.0), s = l.d_angle(edge);
    const double out = edge < 0 ? edge - 0.3 : edge + 0.3;
    EXPECT_NEAR(l.value(out, 0.0), v + s * (out - edge), 1e-13);
    EXPECT_NEAR(l.d_angle(out), s, 1e-14);
  }
}

TEST(PassiveJointTorque, ValidationNamesTheLaw) {
  const Model model = load_shipped_or_random("lower_body_18dof.yaml");
  const int knee = model.joint_index("right_knee_flexion"), tx = model.joint_index("pelvis_tx");
  ASSERT_GE(knee, 0);
  EXPECT_NO_THROW(validate_passive_torques(model, {cubic_law(knee)}));
  auto message = [&](const std::vector<PassiveJointTorque>& laws) {
    try {
      validate_passive_torques(model, laws);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({cubic_law(tx)}).find("not actuated"), std::string::npos);
  EXPECT_NE(message({cubic_law(99)}).find("out of range"), std::string::npos);
  EXPECT_NE(message({cubic_law(knee), cubic_law(knee)}).find("already has"), std::string::npos);
  PassiveJointTorque empty = cubic_law(knee);
  empty.angle_max = empty.angle_min;
  EXPECT_NE(message({empty}).find("empty angle range"), std::string::npos);
}

TEST(PassiveJointTorque, AddsToTheSelectedJointsOnly) {
  const PassiveJointTorque l = cubic_law(2);
  VecX q = VecX::Zero(4), qd = VecX::Zero(4), tau = VecX::Ones(4);
  q[2] = 0.3;
  qd[2] = -1.0;
  add_passive_torques({l}, q, qd, tau);
  EXPECT_EQ(tau[0], 1.0);
  EXPECT_EQ(tau[3], 1.0);
  EXPECT_NEAR(tau[2], 1.0 + l.value(0.3, -1.0), 1e-15);
}

/// Loads `text` as a passive-torque file; the error message, or "" when it loads.
std::string load_error(const std::string& text, const Model& model, std::vector<PassiveJointTorque>* laws = nullptr) {
  const auto path = std::filesystem::temp_directory_path() / ("predyn_passive_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << text;
  std::string message;
  try {
    auto l = load_passive_torques(path.string(), model);
    if (laws) *laws = l;
  } catch (const InputError& e) {
    message = e.what();
  }
  std::filesystem::remove(path);
  return message;
}

TEST(PassiveTorqueFile, ReadsTheLawsAndNamesTheLineOfABadOne) {
  const Model model = load_shipped_or_random("lower_body_18dof.yaml");
  std::vector<PassiveJointTorque> laws;
  EXPECT_EQ(load_error("name: pants\nlaws:\n  - joint: right_knee_flexion\n    reference_angle: 10 deg\n"
                       "    angle_coefficients: [0.1, -0.5, 0.2]\n    damping: -0.01\n    angle_range: [0, 1.2]\n",
                       model, &laws),
            "");
  ASSERT_EQ(laws.size(), 1u);
  EXPECT_EQ(laws[0].joint, model.joint_index("right_knee_flexion"));
  EXPECT_NEAR(laws[0].reference_angle, 10 * M_PI / 180, 1e-12);
  EXPECT_EQ(laws[0].angle_coefficients.size(), 3u);
  EXPECT_EQ(laws[0].damping, -0.01);
  EXPECT_EQ(laws[0].angle_max, 1.2);
  const std::string unknown = load_error("laws:\n  - joint: elbow\n    angle_coefficients: [1]\n", model);
  EXPECT_NE(unknown.find(":2:"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("no joint 'elbow'"), std::string::npos) << unknown;
  const std::string virt = load_error("laws:\n  - joint: pelvis_tx\n    angle_coefficients: [1]\n", model);
  EXPECT_NE(virt.find("not actuated"), std::string::npos) << virt;
  const std::string range =
      load_error("laws:\n  - joint: right_knee_flexion\n    angle_coefficients: [1]\n    angle_range: [1, 0]\n", model);
  EXPECT_NE(range.find(":4:"), std::string::npos) << range;
  const std::string typo = load_error("laws:\n  - joint: right_knee_flexion\n    angle_coeffs: [1]\n", model);
  EXPECT_NE(typo.find("angle_coeffs"), std::string::npos) << typo;
}

}  // namespace
}  // namespace predyn
