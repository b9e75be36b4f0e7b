#pragma once
/// @file lagrangian.hpp
/// Kinematics and the recursive Lagrangian inverse dynamics of the Santos paper (Eq. 1), extended
/// from a chain to a tree, with exact analytic derivatives by recursive sensitivity equations.
///
/// Eq. 1:  τ_i = tr[∂A_i/∂q_i D_i] − gᵀ ∂A_i/∂q_i E_i,  D_i = J_i C_iᵀ + Σ_c T_c D_c,  E_i = m_i r̄_i + Σ_c T_c E_c
/// (children c of i). With ∂A_i/∂q_i = Z_i A_i and the world-frame sums G_i = A_i D_i, e_i = A_i E_i
/// this is  τ_i = tr[Z_i G_i] − gᵀ Z_i e_i,  G_i = A_i J_i C_iᵀ + Σ_c G_c,  e_i = m_i A_i r̄_i + Σ_c e_c,
/// which needs no 4x4 product per child. The derivatives follow from ∂A_m/∂q_k = Z_k A_m,
/// ∂Z_i/∂q_k = [Z_k, Z_i] (k a strict ancestor of i), and ∂Ä/∂q_k = d²/dt²(∂A/∂q_k),
/// ∂Ä/∂q̇_k = 2 d/dt(∂A/∂q_k), ∂Ä/∂q̈_k = ∂A/∂q_k — see the .cpp for each case.

#include "dynamics/data.hpp"

namespace predyn {

/// The constant transform of joint j at joint value qj (origin · DH).
Mat4 joint_transform(const Joint& joint, double qj);

/// Positions: A_j and Z_j for every joint.
void forward_kinematics(const Model& model, Data& data, const VecX& q);
/// Positions, velocities, accelerations: also V, V̇, Ż, Z̈.
void forward_kinematics(const Model& model, Data& data, const VecX& q, const VecX& qd, const VecX& qdd);

/// First partial derivative of a frame: ∂A_m/∂q_k = Z_k A_m when k is an ancestor-or-self of m,
/// else 0 (needs positions).
Mat4 frame_derivative(const Model& model, const Data& data, int m, int k);
/// Second partial derivative: ∂²A_m/∂q_k∂q_l = Z_a Z_b A_m with a the ancestor and b the descendant
/// of the pair (k, l), both ancestors-or-self of m, else 0 (from ∂Z_b/∂q_a = [Z_a, Z_b]).
Mat4 frame_second_derivative(const Model& model, const Data& data, int m, int k, int l);

/// Joint torques τ(q, q̇, q̈) by Eq. 1 (gravity from the model). Also fills H, K, G, e and totals.
const VecX& inverse_dynamics(const Model& model, Data& data, const VecX& q, const VecX& qd, const VecX& qdd);

/// τ and its exact derivatives: data.tau, data.dtau_dq, data.dtau_dqd, data.M (= ∂τ/∂q̈), and the
/// whole-body sensitivities data.dG_* and data.de_dq.
void inverse_dynamics_derivatives(const Model& model, Data& data, const VecX& q, const VecX& qd, const VecX& qdd);

/// τ (as inverse_dynamics) and only the whole-body sensitivities data.dG_dq, dG_dqd, dG_dqdd and
/// data.de_dq: what the ZMP (Eq. 6), CoM and momentum derivatives need, without the O(n²) pair loops
/// of the joint-torque derivatives (data.dtau_*, data.M are left untouched).
void whole_body_sum_derivatives(const Model& model, Data& data, const VecX& q, const VecX& qd, const VecX& qdd);

/// Joint-space mass matrix M(q) (symmetric, positive definite) into data.M.
const MatX& mass_matrix(const Model& model, Data& data, const VecX& q);

/// Bias h(q, q̇) = τ(q, q̇, 0): Coriolis, centrifugal and gravity terms, so M q̈ + h = τ.
void bias_forces(const Model& model, Data& data, const VecX& q, const VecX& qd, VecX& h);

}  // namespace predyn
