#pragma once
/// @file data.hpp
/// The preallocated workspace of one body model (Pinocchio-style Model/Data split): create it once
/// per model and thread, then every evaluation writes into it without allocating.

#include <Eigen/Cholesky>
#include <vector>

#include "dynamics/model.hpp"

namespace predyn {

/// Notation (world frame, 4x4 homogeneous matrices; "se(3)" matrices have a zero bottom row):
///  A_j      pose of joint frame j                                   A_j = A_{p(j)} T_j
///  Z_j      joint screw of j, ∂A_m/∂q_j = Z_j A_m for every m in the subtree of j
///  V_j      spatial velocity of frame j, Ȧ_j = V_j A_j,  V_j = V_{p(j)} + Z_j q̇_j
///  Vd_j     V̇_j;  Ä_j = (V̇_j + V_j²) A_j
///  Zd_j,Zdd_j  time derivatives of Z_j:  Ż_j = [V_p, Z_j],  Z̈_j = [V̇_p, Z_j] + [V_p, Ż_j]
///  H_j, K_j, G_j   subtree sums Σ_{m∈sub(j)} A_m J_m A_mᵀ, A_m J_m Ȧ_mᵀ, A_m J_m Ä_mᵀ
///  e_j      subtree sum Σ m_m A_m r̄_m = [mass-weighted centre of mass; mass]
/// The paper's D_i and E_i (Eq. 1) are the same subtree sums in frame i: G_i = A_i D_i, e_i = A_i E_i.
struct Data {
  explicit Data(const Model& model);

  std::vector<Mat4> A, Z, V, Vd, Zd, Zdd;
  std::vector<Mat4> H, K, G;
  std::vector<Vec4> e;
  /// Whole-body sums (all roots): H, K, G and e of the entire tree.
  Mat4 H_total, K_total, G_total;
  Vec4 e_total;

  VecX tau;       ///< joint torques (Eq. 1)
  MatX dtau_dq;   ///< ∂τ/∂q
  MatX dtau_dqd;  ///< ∂τ/∂q̇
  MatX M;         ///< mass matrix = ∂τ/∂q̈

  /// Filled by inverse_dynamics_derivatives: derivatives of the whole-body sums with respect to q_k,
  /// q̇_k and q̈_k (only joint k's subtree moves), used by CoM, ZMP and momentum derivatives.
  std::vector<Mat4> dG_dq, dG_dqd, dG_dqdd;
  std::vector<Vec4> de_dq;

  VecX zero;  ///< nq zeros (bias_forces evaluates τ at q̈ = 0 without allocating)

  // workspace of forward_dynamics (forward_dynamics.hpp)
  Eigen::LLT<MatX> llt;  ///< Cholesky factor of M(q), preallocated for nq
  VecX fd_rhs;           ///< τ + Jᵀ F − h, solved in place for q̈

  // scratch of the derivative pass: 6-vector coordinates (see lagrangian.cpp)
  using Vec18 = Eigen::Matrix<double, 18, 1>;
  std::vector<Vec18> screws;    ///< [ζ(Z_k); ζ(Ż_k); ζ(Z̈_k)]
  std::vector<Vec18> anc_row;   ///< [ξ(P+Pᵀ−g sᵀ); ξ(2Q); ξ(R)] of row i
  std::vector<Vec18> desc_col;  ///< ξ of the subtree derivatives of column k (q, q̇, q̈)
};

}  // namespace predyn
