#pragma once
// The shipped 25-DOF hand for the hand tests of every layer: its files, joint and contact look-ups
// that fail the test on an unknown name, postures, and the message of an expected InputError.
#include <gtest/gtest.h>

#include <cmath>
#include <exception>
#include <functional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "dynamics/hand/hand.hpp"
#include "dynamics/hand/hand_io.hpp"
#include "dynamics/input_error.hpp"

namespace predyn::test_hand {

inline const std::string kSource = PREDYN_SOURCE_DIR;
inline const std::string kHandFile = std::string(PREDYN_MODELS_DIR) + "/hand_25dof_contacts.yaml";
inline const std::string kGraspPosture = kSource + "/problems/hand/power_grasp_posture.yaml";

inline const hand::HandModel& shipped_hand() {
  static const auto h = hand::load_hand(kHandFile);
  return *h;
}

inline int joint(const hand::HandModel& h, const std::string& name) {
  const int j = h.model().joint_index(name);
  EXPECT_GE(j, 0) << name;
  return j;
}

inline int contact(const hand::HandModel& h, const std::string& name) {
  const int c = h.contact_index(name);
  EXPECT_GE(c, 0) << name;
  return c;
}

/// A posture uniformly inside the joint limits.
inline VecX random_posture(const hand::HandModel& h, std::mt19937& rng) {
  VecX q(h.nq());
  for (int j = 0; j < h.nq(); ++j) {
    std::uniform_real_distribution<double> u(h.model().joints[j].q_min, h.model().joints[j].q_max);
    q[j] = u(rng);
  }
  return q;
}

/// The posture with the named joints at the given angles in degrees, every other joint at 0.
inline VecX deg_posture(const hand::HandModel& h, const std::vector<std::pair<std::string, double>>& angles) {
  VecX q = VecX::Zero(h.nq());
  for (const auto& [n, a] : angles) q[joint(h, n)] = a * M_PI / 180.0;
  return q;
}

/// The message of the InputError that `f` throws, "no error" when it throws none.
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not an InputError: ") + e.what();
  }
  return "no error";
}

}  // namespace predyn::test_hand
