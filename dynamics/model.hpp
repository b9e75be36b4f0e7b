#pragma once
/// @file model.hpp
/// Immutable kinematic-tree body model (Santos-style Denavit–Hartenberg joints).
///
/// Frame convention. Every joint j owns a frame; its pose in the world is the 4x4 homogeneous
/// transform A_j = A_{p(j)} T_j, with p(j) the parent joint (A_{-1} = identity, the world) and
///   T_j = F_j · Rot_z(θ_j) · Trans_z(d_j) · Trans_x(a_j) · Rot_x(α_j)          (standard DH)
/// where F_j is an optional constant "origin" transform (needed because four DH numbers cannot
/// place two branches — e.g. both hips — on one parent). A revolute joint's variable is
/// θ_j = q_j + θ-offset, a prismatic joint's is d_j = q_j + d-offset; either way the joint moves
/// along/about the z axis of the frame A_{p(j)} F_j. The child segment (mass, centre of mass,
/// inertia) and the named points of joint j are expressed in frame j.
///
/// World: z up, gravity (0, 0, −9.81) m/s² unless the file says otherwise. SI units throughout.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <string>
#include <vector>

namespace predyn {

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;

enum class JointType { Revolute,
                       Prismatic };

/// The rigid segment carried by a joint (its "child link").
struct Segment {
  double mass = 0.0;            ///< kg, > 0
  Vec3 com = Vec3::Zero();      ///< centre of mass in the joint frame, m
  Mat3 inertia = Mat3::Zero();  ///< inertia tensor about the centre of mass, joint-frame axes, kg m²
};

struct Joint {
  std::string name;
  int parent = -1;  ///< index of the parent joint, −1 for the world
  JointType type = JointType::Revolute;
  double a = 0.0, alpha = 0.0, d = 0.0, theta = 0.0;  ///< DH numbers (θ or d is the offset of q)
  Mat4 origin = Mat4::Identity();                     ///< constant pre-transform F_j
  double q_min = -std::numeric_limits<double>::infinity();
  double q_max = std::numeric_limits<double>::infinity();
  double qd_max = std::numeric_limits<double>::infinity();    ///< |q̇| limit, infinity when absent
  double tau_min = -std::numeric_limits<double>::infinity();  ///< N m (or N for prismatic)
  double tau_max = std::numeric_limits<double>::infinity();
  bool actuated = true;  ///< false for Santos' global virtual joints
  bool has_segment = false;
  Segment segment;
};

/// A named point fixed to a joint's frame (foot contact points, markers).
struct NamedPoint {
  std::string name;
  int joint = -1;
  Vec3 position = Vec3::Zero();
  std::string kind;  ///< free text, e.g. "contact" or "marker"
};

/// Immutable after construction by `Model::finalize` (done by the loader).
class Model {
 public:
  std::string name;
  std::string source_file;
  Vec4 gravity{0.0, 0.0, -9.81, 0.0};  ///< homogeneous direction vector (last entry 0)
  std::vector<Joint> joints;           ///< topologically ordered: parent index < own index
  std::vector<NamedPoint> points;

  // ---- derived, filled by finalize() ----
  int nq = 0;
  double total_mass = 0.0;
  std::vector<std::vector<int>> children;
  std::vector<Mat4> pseudo_inertia;  ///< J_j = ∫ r̄ r̄ᵀ dm in frame j (Eq. 1's J_i)
  std::vector<int> depth;            ///< number of ancestors
  /// path(i,k) != 0 iff joints i and k lie on one root-to-leaf path (i ancestor-or-self of k or
  /// vice versa): the structural sparsity of ∂τ/∂q, ∂τ/∂q̇ and M.
  Eigen::Matrix<signed char, Eigen::Dynamic, Eigen::Dynamic> path;

  /// Sorts nothing; validates indices and computes the derived members. Throws std::invalid_argument.
  void finalize();

  bool is_ancestor_or_self(int k, int j) const { return k <= j && path(k, j) != 0; }
  int joint_index(const std::string& joint_name) const;  ///< −1 when absent (setup use only)
  int point_index(const std::string& point_name) const;  ///< −1 when absent (setup use only)
};

}  // namespace predyn
