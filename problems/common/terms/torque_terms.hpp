#pragma once
/// @file torque_terms.hpp
/// The torque constraints of the body-term vocabulary (docs/body-terms.md), on phases that carry the
/// model's state [q; q̇; q̈]:
///   joint_torque_bounds   τ_min,j ≤ τ_j(q, q̇, q̈) ≤ τ_max,j   (the model's limits, or given ones)
///   passive_joints        τ_j(q, q̇, q̈) = 0                    (joints no actuator drives)
/// with τ by the recursive Lagrangian equations of motion (the paper's Eq. 1, JointTorqueTerm), at the
/// nodes of `where` and, on B-spline phases, `between_nodes` points inside each interval.

#include <vector>

#include "dynamics/model.hpp"
#include "ocp/term_check.hpp"
#include "problems/common/term_registry.hpp"

namespace predyn {

/// What the torque terms attach to the loaded problem (TermContext::attach), for the checks of a
/// solution between its nodes and its forward-dynamics replay (body_verification.hpp): the phase
/// (index in the file), the joints and, for joint_torque_bounds, their bounds (empty for
/// passive_joints, whose joints carry zero net generalized force).
struct TorqueConstraintSet {
  int phase = -1;
  std::vector<int> joints;
  Eigen::VectorXd lower, upper;
  bool passive() const { return lower.size() == 0; }
};

/// Registers joint_torque_bounds and passive_joints.
void add_torque_terms(TermRegistry& registry);
/// None: both reuse JointTorqueTerm, whose sample term_samples() already holds.
void add_torque_term_samples(const Model& model, std::vector<ocp::TermSample>& samples);

}  // namespace predyn
