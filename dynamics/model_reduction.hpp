#pragma once
/// @file model_reduction.hpp
/// A model with some joints locked at given values (like Pinocchio's buildReducedModel): the rigid
/// composite of the locked segments rides on the nearest unlocked ancestor. Used e.g. to walk with a
/// whole-body model whose upper body is held: the optimizer then sees only the joints that move.

#include <vector>

#include "dynamics/model.hpp"

namespace predyn {

struct ReducedModel {
  Model model;            ///< finalized; joint order = the kept joints in the full model's order
  std::vector<int> kept;  ///< full-model index of each reduced joint
};

/// Locks the joints `locked` (full-model indices) at q_full's values. Each locked joint's segment is
/// merged into its nearest unlocked ancestor's segment (mass added, centre of mass averaged, inertia
/// by the parallel-axis theorem, I = Σ_i [R_i I_i R_iᵀ + m_i (|d_i|² 1 − d_i d_iᵀ)] about the new
/// centre of mass, d_i the offset of segment i's centre from it); each unlocked child of a locked
/// joint is re-attached to that ancestor with the locked transforms folded into its constant origin
/// F (the model's T_j = F_j Rot_z Trans_z Trans_x Rot_x); each named point on a locked joint is
/// re-expressed in the ancestor's frame. With the locked joints' q̇ = q̈ = 0, the reduced model's
/// kinematics and Eq. 1 torques equal the full model's on the kept joints.
/// Throws std::invalid_argument for an index out of range, q_full of the wrong size, all joints
/// locked, or a locked joint with a segment or a point but no unlocked ancestor (it would be welded
/// to the world).
ReducedModel lock_joints(const Model& full, const std::vector<int>& locked, const VecX& q_full);

}  // namespace predyn
