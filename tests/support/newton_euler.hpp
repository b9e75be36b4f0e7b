#pragma once
/// @file newton_euler.hpp
/// Test oracle: inverse dynamics of a `predyn::Model` by the classical recursive Newton–Euler
/// algorithm, written independently of the library's (Lagrangian, 4x4-matrix) implementation.
///
/// Only the data structures of dynamics/model.hpp are used; in particular none of the members
/// derived by `Model::finalize()` (nq, children, pseudo_inertia, ...) is read, so the oracle also
/// works on a hand-built model that was never finalized. The number of joints is `joints.size()`.
///
/// Formulation (everything in world coordinates, 3-vectors and 3x3 rotations only):
///   * outward recursion: pose (R_j, p_j), angular velocity ω_j, angular acceleration ω̇_j and
///     linear acceleration of the frame origin a_j of every body, from its parent's;
///   * Newton and Euler per body about its centre of mass: f = m a_c, n = I ω̇ + ω × I ω;
///   * inward recursion: force/moment exerted by the parent on each body, summed from children;
///   * projection of that moment (revolute) or force (prismatic) onto the joint axis.
/// See newton_euler.cpp for the equations.

#include <Eigen/Core>
#include <vector>

#include "dynamics/model.hpp"

namespace predyn::oracle {

/// τ such that the equations of motion hold: τ = M(q) q̈ + h(q, q̇), with gravity
/// `model.gravity.head<3>()`. Entry j is the generalized force of joint j: torque about the
/// joint axis for a revolute joint, force along the axis for a prismatic joint.
/// Joints without a segment (`has_segment == false`) carry no mass.
/// @throws std::invalid_argument on size mismatch or an invalid parent index.
Eigen::VectorXd newton_euler_torques(const predyn::Model& model, const Eigen::VectorXd& q,
                                     const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd);

/// An external point force acting ON the body of joint `joint`, applied at `point_local`
/// (coordinates in that joint's frame); `force_world` is in world coordinates.
struct ExternalPointForce {
  int joint;
  Eigen::Vector3d point_local;
  Eigen::Vector3d force_world;
};

/// Same as above with extra external point forces: returns
///   τ_needed = ID(q, q̇, q̈) − Σ_k J_kᵀ F_k,
/// J_k being the (3 x n) translational Jacobian of the application point of force k.
/// @throws std::invalid_argument also for an out-of-range `joint` index.
Eigen::VectorXd newton_euler_torques(const predyn::Model& model, const Eigen::VectorXd& q,
                                     const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                                     const std::vector<ExternalPointForce>& forces);

/// Closed-form textbook torques of a planar 2-link arm moving in a vertical plane (Spong,
/// Hutchinson & Vidyasagar, "Robot Modeling and Control", §7.4.2 / Eq. 7.87 ff.).
/// Joint angles are measured from the horizontal +x axis toward +z (q1 absolute angle of link 1,
/// q2 angle of link 2 relative to link 1), gravity of magnitude g along −z; link-1 length l1,
/// masses m1, m2, com distances lc1, lc2 from each link's proximal joint along the link, and
/// inertias I1, I2 about each com for rotation in the plane. With c2 = cos q2, s2 = sin q2:
///   d11 = m1 lc1² + m2 (l1² + lc2² + 2 l1 lc2 c2) + I1 + I2
///   d12 = d21 = m2 (lc2² + l1 lc2 c2) + I2,        d22 = m2 lc2² + I2
///   h   = −m2 l1 lc2 s2
///   φ1  = (m1 lc1 + m2 l1) g cos q1 + m2 lc2 g cos(q1 + q2),   φ2 = m2 lc2 g cos(q1 + q2)
///   τ1  = d11 q̈1 + d12 q̈2 + h (2 q̇1 q̇2 + q̇2²) + φ1
///   τ2  = d21 q̈1 + d22 q̈2 − h q̇1² + φ2
Eigen::Vector2d planar_two_link_torques(double l1, double lc1, double lc2, double m1, double m2,
                                        double I1, double I2, double g,
                                        const Eigen::Vector2d& q, const Eigen::Vector2d& qd,
                                        const Eigen::Vector2d& qdd);

/// Whole-body centre of mass in the world at q: Σ m_j c_j / Σ m_j over the joints with a segment.
/// Returns the zero vector for a massless model.
Eigen::Vector3d center_of_mass(const predyn::Model& model, const Eigen::VectorXd& q);

}  // namespace predyn::oracle
