#pragma once
/// @file points.hpp
/// Kinematics of points fixed to the body (named points: foot contacts, markers) and external
/// point forces mapped to generalized forces, τ_ext = Σ_k J_kᵀ F_k, with their derivatives.
/// All functions read a Data filled by forward_kinematics (the motion overload for velocities and
/// accelerations) and write into caller-owned, preallocated outputs.

#include "dynamics/data.hpp"

namespace predyn {

using Mat3X = Eigen::Matrix<double, 3, Eigen::Dynamic>;

struct PointState {
  Vec3 position, velocity, acceleration;
};

/// Jacobians of a body point x = A_j r̄ (r̄ its position in frame j, homogeneous):
///   ∂x/∂q_k = Z_k x;   ∂ẋ/∂q_k = Ż_k x + Z_k ẋ;   ∂ẍ/∂q_k = Z̈_k x + 2 Ż_k ẋ + Z_k ẍ;
///   ∂ẍ/∂q̇_k = 2 (Ż_k x + Z_k ẋ);   ∂ẋ/∂q̇_k = ∂ẍ/∂q̈_k = ∂x/∂q_k      (k an ancestor-or-self of j; else 0).
struct PointJacobians {
  explicit PointJacobians(int nq) : pos_q(3, nq), vel_q(3, nq), acc_q(3, nq), acc_qd(3, nq) {}
  Mat3X pos_q;  ///< also ∂ẋ/∂q̇ and ∂ẍ/∂q̈
  Mat3X vel_q, acc_q, acc_qd;
};

/// World position of a point given in joint `joint`'s frame (needs positions).
Vec3 point_position(const Data& data, int joint, const Vec3& local);
/// Position, velocity and acceleration (needs the motion pass of forward_kinematics).
PointState point_state(const Data& data, int joint, const Vec3& local);
/// Jacobians; `with_motion` false fills pos_q only (then only positions are needed).
void point_jacobians(const Model& model, const Data& data, int joint, const Vec3& local, PointJacobians& out,
                     bool with_motion = true);

/// Adds the generalized force of a force `force` (world frame, N) applied at the body point and a
/// free moment `moment` (world frame, N m) on joint's segment: tau_ext += J_pᵀ F + J_ωᵀ n, where
/// (J_p)_k = (Z_k x) and (J_ω)_k = ω_k for revolute k (0 for prismatic).
void add_external_force(const Model& model, const Data& data, int joint, const Vec3& local, const Vec3& force,
                        const Vec3& moment, VecX& tau_ext);

/// Adds ∂(J_pᵀ F + J_ωᵀ n)/∂q at fixed F and n: for i, k ancestors-or-self of joint, with a the
/// ancestor and b the descendant of the pair, ∂τ_i/∂q_k = Fᵀ (Z_a Z_b x) + nᵀ vee_ω([Z_k, Z_i]) (k < i).
/// ∂/∂F is J_pᵀ (point_jacobians().pos_q transposed) and ∂/∂n is J_ωᵀ.
void add_external_force_derivative(const Model& model, const Data& data, int joint, const Vec3& local,
                                   const Vec3& force, const Vec3& moment, Eigen::Ref<MatX> dtau_dq);

}  // namespace predyn
