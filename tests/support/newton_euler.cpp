/// @file newton_euler.cpp
/// Recursive Newton–Euler inverse dynamics over a `predyn::Model` kinematic tree — a test oracle
/// deliberately independent of the library's Lagrangian (4x4 pseudo-inertia) implementation.
///
/// Notation (all vectors and tensors in WORLD coordinates unless said otherwise):
///   p(j)        parent joint of j (−1: the world, with R = I, p = 0, ω = ω̇ = 0, a = 0)
///   R_j, p_j    rotation and origin of frame j (A_j = A_{p(j)} T_j)
///   o_j, z_j    a point on and the unit direction of joint j's axis: the origin and z axis of the
///               "axis frame" A_{p(j)} F_j (F_j = joint.origin)
///   ω_j, ω̇_j    angular velocity / acceleration of body j
///   a_j         linear acceleration of the origin p_j of frame j (a point fixed to body j)
///   c_j, a_c,j  centre of mass of body j and its acceleration
///   m_j, I_j    mass and inertia about c_j (I_j = R_j I_local R_jᵀ)
///   f_j, n_j    force and moment (about o_j) exerted ON body j BY its parent through joint j
///   g           gravity, model.gravity.head<3>()

#include "tests/support/newton_euler.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

namespace predyn::oracle {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::VectorXd;

Matrix3d rot_z(double angle) { return Eigen::AngleAxisd(angle, Vector3d::UnitZ()).toRotationMatrix(); }
Matrix3d rot_x(double angle) { return Eigen::AngleAxisd(angle, Vector3d::UnitX()).toRotationMatrix(); }

/// World pose of one body and of its joint axis.
struct BodyPose {
  Matrix3d R = Matrix3d::Identity();  ///< R_j
  Vector3d p = Vector3d::Zero();      ///< p_j
  Vector3d o = Vector3d::Zero();      ///< o_j, point on the joint axis (origin of A_{p(j)} F_j)
  Vector3d z = Vector3d::UnitZ();     ///< z_j, joint axis direction
};

void check_model(const predyn::Model& model) {
  const int n = static_cast<int>(model.joints.size());
  for (int j = 0; j < n; ++j) {
    const int parent = model.joints[static_cast<std::size_t>(j)].parent;
    if (parent < -1 || parent >= j)
      throw std::invalid_argument("oracle: joint " + std::to_string(j) + " has invalid parent " +
                                  std::to_string(parent) + " (need -1 <= parent < own index)");
  }
}

void check_size(const char* what, const VectorXd& v, std::size_t n) {
  if (static_cast<std::size_t>(v.size()) != n)
    throw std::invalid_argument(std::string("oracle: ") + what + " has size " +
                                std::to_string(v.size()) + ", model has " + std::to_string(n) +
                                " joints");
}

/// Forward kinematics with 3-vectors and rotations only.
///
/// Axis frame of joint j (F_j = [R_F t_F; 0 1]):
///   R^A_j = R_{p(j)} R_F,   o_j = p_{p(j)} + R_{p(j)} t_F,   z_j = R^A_j e_z.
/// With φ = θ_j + q_j, δ = d_j (revolute) or φ = θ_j, δ = d_j + q_j (prismatic), the DH part
/// Rot_z(φ) Trans_z(δ) Trans_x(a_j) Rot_x(α_j) gives
///   R_j = R^A_j Rz(φ) Rx(α_j),   p_j = o_j + R^A_j (δ e_z + Rz(φ) a_j e_x).
std::vector<BodyPose> forward_poses(const predyn::Model& model, const VectorXd& q) {
  const std::size_t n = model.joints.size();
  std::vector<BodyPose> pose(n);
  for (std::size_t j = 0; j < n; ++j) {
    const predyn::Joint& joint = model.joints[j];
    const BodyPose world{};  // the world frame, used as the parent of root joints
    const BodyPose& parent = joint.parent < 0 ? world : pose[static_cast<std::size_t>(joint.parent)];

    const Matrix3d R_F = joint.origin.block<3, 3>(0, 0);
    const Vector3d t_F = joint.origin.block<3, 1>(0, 3);
    const Matrix3d R_A = parent.R * R_F;

    const bool revolute = joint.type == predyn::JointType::Revolute;
    const double phi = revolute ? joint.theta + q[static_cast<Eigen::Index>(j)] : joint.theta;
    const double delta = revolute ? joint.d : joint.d + q[static_cast<Eigen::Index>(j)];

    BodyPose& b = pose[j];
    b.o = parent.p + parent.R * t_F;
    b.z = R_A * Vector3d::UnitZ();
    b.R = R_A * rot_z(phi) * rot_x(joint.alpha);
    b.p = b.o + R_A * (delta * Vector3d::UnitZ() + rot_z(phi) * (joint.a * Vector3d::UnitX()));
  }
  return pose;
}

}  // namespace

/// Recursive Newton–Euler.
///
/// **Outward recursion** (j = 0 … n−1, parents first). With P = p(j):
///
/// Revolute joint (body j turns about the axis (o_j, z_j) relative to its parent):
///   ω_j  = ω_P + q̇_j z_j
///   ω̇_j  = ω̇_P + q̈_j z_j + q̇_j ω_P × z_j                 (ż_j = ω_P × z_j)
///   a_o  = a_P + ω̇_P × (o_j − p_P) + ω_P × (ω_P × (o_j − p_P))   (o_j is fixed to both bodies)
///   a_j  = a_o + ω̇_j × (p_j − o_j) + ω_j × (ω_j × (p_j − o_j))
///
/// Prismatic joint (body j slides along z_j relative to its parent; Coriolis theorem):
///   ω_j  = ω_P,   ω̇_j = ω̇_P,   r = p_j − p_P
///   a_j  = a_P + ω̇_P × r + ω_P × (ω_P × r) + 2 q̇_j ω_P × z_j + q̈_j z_j
///
/// Centre of mass of body j (c_j = p_j + R_j com_local):
///   a_c,j = a_j + ω̇_j × (c_j − p_j) + ω_j × (ω_j × (c_j − p_j))
///
/// **Newton and Euler** per body, about its centre of mass, gravity included as a body force:
///   F_j = m_j (a_c,j − g)                       (net force minus gravity, = f_j − Σ_c f_c + Σ_k F_k)
///   N_j = I_j ω̇_j + ω_j × (I_j ω_j),   I_j = R_j I_local R_jᵀ
///
/// **Inward recursion** (j = n−1 … 0, children first), forces ON body j by its parent, moments
/// about the joint-axis point o_j; C(j) are the children of j, x_k = p_j + R_j point_local,k the
/// application points of the external forces F_k acting on body j:
///   f_j = F_j + Σ_{c∈C(j)} f_c − Σ_k F_k
///   n_j = N_j + (c_j − o_j) × F_j + Σ_{c∈C(j)} [ n_c + (o_c − o_j) × f_c ] − Σ_k (x_k − o_j) × F_k
///
/// **Projection onto the joint axis**:
///   τ_j = z_j · n_j   (revolute),      τ_j = z_j · f_j   (prismatic).
///
/// The external forces enter exactly as −Σ_k J_kᵀ F_k (virtual work), so the result is
/// ID(q, q̇, q̈) − Σ_k J_kᵀ F_k.
Eigen::VectorXd newton_euler_torques(const predyn::Model& model, const Eigen::VectorXd& q,
                                     const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                                     const std::vector<ExternalPointForce>& forces) {
  check_model(model);
  const std::size_t n = model.joints.size();
  check_size("q", q, n);
  check_size("qd", qd, n);
  check_size("qdd", qdd, n);
  for (const ExternalPointForce& ef : forces)
    if (ef.joint < 0 || static_cast<std::size_t>(ef.joint) >= n)
      throw std::invalid_argument("oracle: external force on invalid joint " +
                                  std::to_string(ef.joint));

  const Vector3d g = model.gravity.head<3>();
  const std::vector<BodyPose> pose = forward_poses(model, q);

  // ---- outward recursion: ω, ω̇, a of every body ----
  std::vector<Vector3d> w(n), wd(n), acc(n);
  for (std::size_t j = 0; j < n; ++j) {
    const predyn::Joint& joint = model.joints[j];
    const auto jj = static_cast<Eigen::Index>(j);
    Vector3d w_P = Vector3d::Zero(), wd_P = Vector3d::Zero(), a_P = Vector3d::Zero(),
             p_P = Vector3d::Zero();
    if (joint.parent >= 0) {
      const auto P = static_cast<std::size_t>(joint.parent);
      w_P = w[P];
      wd_P = wd[P];
      a_P = acc[P];
      p_P = pose[P].p;
    }
    const BodyPose& b = pose[j];
    if (joint.type == predyn::JointType::Revolute) {
      w[j] = w_P + qd[jj] * b.z;
      wd[j] = wd_P + qdd[jj] * b.z + qd[jj] * w_P.cross(b.z);
      const Vector3d r_Po = b.o - p_P;
      const Vector3d a_o = a_P + wd_P.cross(r_Po) + w_P.cross(w_P.cross(r_Po));
      const Vector3d r_oj = b.p - b.o;
      acc[j] = a_o + wd[j].cross(r_oj) + w[j].cross(w[j].cross(r_oj));
    } else {
      w[j] = w_P;
      wd[j] = wd_P;
      const Vector3d r = b.p - p_P;
      acc[j] = a_P + wd_P.cross(r) + w_P.cross(w_P.cross(r)) + 2.0 * qd[jj] * w_P.cross(b.z) +
               qdd[jj] * b.z;
    }
  }

  // ---- inward recursion: f_j, n_j; children's contributions accumulated into the parent ----
  std::vector<Vector3d> f_children(n, Vector3d::Zero());  // Σ_c f_c
  std::vector<Vector3d> n_children(n, Vector3d::Zero());  // Σ_c [n_c + (o_c − o_j) × f_c]
  VectorXd tau = VectorXd::Zero(static_cast<Eigen::Index>(n));
  for (std::size_t jr = n; jr-- > 0;) {
    const std::size_t j = jr;
    const predyn::Joint& joint = model.joints[j];
    const BodyPose& b = pose[j];

    // Newton and Euler for the body itself.
    Vector3d F = Vector3d::Zero(), N = Vector3d::Zero(), c = b.p;
    if (joint.has_segment) {
      const predyn::Segment& s = joint.segment;
      c = b.p + b.R * s.com;
      const Vector3d r_pc = c - b.p;
      const Vector3d a_c = acc[j] + wd[j].cross(r_pc) + w[j].cross(w[j].cross(r_pc));
      const Matrix3d I = b.R * s.inertia * b.R.transpose();
      F = s.mass * (a_c - g);
      N = I * wd[j] + w[j].cross(I * w[j]);
    }

    Vector3d f = F + f_children[j];
    Vector3d m = N + (c - b.o).cross(F) + n_children[j];
    for (const ExternalPointForce& ef : forces) {
      if (static_cast<std::size_t>(ef.joint) != j) continue;
      const Vector3d x = b.p + b.R * ef.point_local;
      f -= ef.force_world;
      m -= (x - b.o).cross(ef.force_world);
    }

    tau[static_cast<Eigen::Index>(j)] =
        joint.type == predyn::JointType::Revolute ? b.z.dot(m) : b.z.dot(f);

    if (joint.parent >= 0) {
      const auto P = static_cast<std::size_t>(joint.parent);
      f_children[P] += f;
      n_children[P] += m + (b.o - pose[P].o).cross(f);
    }
  }
  return tau;
}

Eigen::VectorXd newton_euler_torques(const predyn::Model& model, const Eigen::VectorXd& q,
                                     const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd) {
  return newton_euler_torques(model, q, qd, qdd, {});
}

Eigen::Vector2d planar_two_link_torques(double l1, double lc1, double lc2, double m1, double m2,
                                        double I1, double I2, double g,
                                        const Eigen::Vector2d& q, const Eigen::Vector2d& qd,
                                        const Eigen::Vector2d& qdd) {
  const double c1 = std::cos(q[0]);
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  const double c12 = std::cos(q[0] + q[1]);

  const double d11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + I1 + I2;
  const double d12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + I2;
  const double d22 = m2 * lc2 * lc2 + I2;
  const double h = -m2 * l1 * lc2 * s2;
  const double phi1 = (m1 * lc1 + m2 * l1) * g * c1 + m2 * lc2 * g * c12;
  const double phi2 = m2 * lc2 * g * c12;

  Eigen::Vector2d tau;
  tau[0] = d11 * qdd[0] + d12 * qdd[1] + h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]) + phi1;
  tau[1] = d12 * qdd[0] + d22 * qdd[1] - h * qd[0] * qd[0] + phi2;
  return tau;
}

Eigen::Vector3d center_of_mass(const predyn::Model& model, const Eigen::VectorXd& q) {
  check_model(model);
  check_size("q", q, model.joints.size());
  const std::vector<BodyPose> pose = forward_poses(model, q);
  double mass = 0.0;
  Vector3d moment = Vector3d::Zero();
  for (std::size_t j = 0; j < model.joints.size(); ++j) {
    const predyn::Joint& joint = model.joints[j];
    if (!joint.has_segment) continue;
    mass += joint.segment.mass;
    moment += joint.segment.mass * (pose[j].p + pose[j].R * joint.segment.com);
  }
  if (mass == 0.0) return Vector3d::Zero();
  return moment / mass;
}

}  // namespace predyn::oracle
