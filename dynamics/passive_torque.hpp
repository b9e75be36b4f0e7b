#pragma once
/// @file passive_torque.hpp
/// Passive joint torques: a torque on one joint as a smooth law of its angle and velocity, e.g. the
/// resistance of clothing fitted to a garment simulation (problems/cloth, "clothing in predictive
/// dynamics"). With passive torques the equations of motion read
///   M(q) q̈ + h(q, q̇) = τ_m + τ_p(q, q̇) + Σ Jᵀ F
/// so the torque the muscles must produce is τ_m = Eq. 1 − Σ Jᵀ F − τ_p.

#include <string>
#include <vector>

#include "dynamics/model.hpp"

namespace predyn {

/// τ_p(θ, θ̇) = P(clamp(θ)) + P′(edge)·(θ − clamp(θ)) + b θ̇, with P(θ) = Σ_i a_i (θ − θ₀)^i on the
/// fitted range [θ_lo, θ_hi] and linear beyond it (C¹: the polynomial is not extrapolated), in the
/// joint's own sign convention (positive along its axis).
struct PassiveJointTorque {
  int joint = -1;
  std::string joint_name;
  double reference_angle = 0.0;              ///< θ₀ (rad)
  std::vector<double> angle_coefficients;    ///< a_0, a_1, … (N m / rad^i)
  double damping = 0.0;                      ///< b (N m s / rad)
  double angle_min = -1e9, angle_max = 1e9;  ///< the fitted range (rad)

  /// Value and partial derivatives at (θ, θ̇).
  double value(double angle, double velocity) const;
  double d_angle(double angle) const;
  double d_velocity() const { return damping; }
};

/// Checks a set of laws against a model: joint indices in range, actuated joints only, at most one
/// law per joint, a non-empty range. Throws std::invalid_argument naming the law.
void validate_passive_torques(const Model& model, const std::vector<PassiveJointTorque>& laws);

/// τ += τ_p(q, q̇) for every law (allocation-free).
void add_passive_torques(const std::vector<PassiveJointTorque>& laws, const VecX& q, const VecX& qd, VecX& tau);

}  // namespace predyn
