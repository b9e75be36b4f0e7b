#pragma once
/// @file hand_grasp.hpp
/// Grasp prediction on the optimal-control layer (beyond the paper): one static posture q
/// and the contact forces F_c (world frame, the force the hand applies to the object) that hold an
/// object, with the paper's injury indicator τ_i/τ_max,i as objective ("predict hand injury by
/// monitoring the joint torques"). Terms (each an ocp::Term with analytic Jacobians):
///  * GraspContactTerm  — contact c on the object's surface (φ(x_c) = 0), its outward normal n_c opposed
///    to the object's normal ν (n_c·ν ≤ −cos θ_max), inside the friction cone
///    μ f_n − √(|F_t|² + δ²) + δ ≥ 0 with f_n = −F·ν ≥ 0 and F_t = (I − ννᵀ) F, and within the surface's extent.
///  * ObjectEquilibriumTerm — Σ_c F_c + m g + f_task = 0, Σ_c (x_c − p) × F_c + n_task = 0 (the object's statics).
///  * HandTorqueTerm    — τ = Σ_c J_cᵀ F_c (the paper's Eq. 11) for the torque limits and the objective.
///  * ClearanceTerm     — φ(x_p) ≥ 0 for the other links' points (no penetration).
/// The `hand_grasp` problem-file term (docs/hand.md) adds them all to one node of a phase.

#include <memory>
#include <string>
#include <vector>

#include "dynamics/hand/hand.hpp"
#include "dynamics/points.hpp"
#include "ocp/term.hpp"
#include "ocp/term_check.hpp"
#include "problems/common/problem_file.hpp"
#include "problems/common/term_registry.hpp"

namespace predyn::hand {

/// A rigid object: sphere (radius), cylinder (radius, length, axis = z of `rotation`) or box (half
/// sizes along the columns of `rotation`), centred at `position`.
///
/// Box contacts. A box's signed distance is only piecewise smooth (max over its faces), so a contact
/// on a box is *assigned a face* in the problem file: its constraints are then the face's plane
/// φ_f(x) = n_f·(x − p) − h_f = 0, two linear bounds |e_a·(x − p)| ≤ h_a keeping it on the face, and the
/// face's constant normal — all smooth (affine in x), which is what Ipopt needs. The solver cannot move
/// a contact to another face; the file chooses the faces (as a person chooses where to put the fingers).
/// Clearance of the other links uses a conservative smooth signed distance,
///   φ̃(x) = s·log Σ_f exp(φ_f(x)/s) − s·log 6 ≤ max_f φ_f(x)   (s = `smoothing`, 1 mm),
/// so φ̃ ≥ 0 implies the point is outside (by at most s·log 6 ≈ 1.8 mm of lost clearance).
struct GraspObject {
  enum class Shape { Sphere,
                     Cylinder,
                     Box };
  Shape shape = Shape::Sphere;
  Vec3 position = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
  double radius = 0.02, length = 0.0, mass = 0.0;
  Vec3 half_size = Vec3::Zero();  ///< box: half edge lengths along rotation's columns, m
  double smoothing = 1e-3;        ///< box: width s of the smooth maximum in φ̃, m

  /// Signed distance φ(x) (m, > 0 outside), outward normal ν(x) = ∇φ and its derivative ∂ν/∂x
  /// (sphere (I − ννᵀ)/ρ; cylinder (P − ννᵀ)/ρ with P the projector across the axis; box: φ̃ above, whose
  /// gradient Σ_f w_f n_f (softmax weights w) is not of unit length and ∂ν/∂x = (Σ w_f n_f n_fᵀ − ννᵀ)/s).
  double distance(const Vec3& x, Vec3& normal, Mat3& dnormal_dx) const;
  /// Box face f (0..5 = +x, −x, +y, −y, +z, −z of the box frame): its plane's signed distance and outward normal.
  double face_distance(int face, const Vec3& x, Vec3& normal) const;
  /// φ of a contact: the face plane when `face` ≥ 0, the signed distance otherwise.
  double contact_distance(int face, const Vec3& x, Vec3& normal) const;
  /// The extent coordinates a contact must keep within ±extent_limit(face, i): the axial position on a
  /// cylinder (1), the two in-face coordinates on a box face (2), none on a sphere. Returns how many;
  /// `values` and `gradients` (∂/∂x, constant) are filled up to that count.
  int extent(int face, const Vec3& x, double values[2], Vec3 gradients[2]) const;
  double extent_limit(int face, int i) const;
  int num_extents() const { return shape == Shape::Sphere ? 0 : (shape == Shape::Cylinder ? 1 : 2); }
  /// The length that turns moments into forces in the grasp-quality measures: radius, or the box's
  /// largest half size.
  double torque_scale() const { return shape == Shape::Box ? half_size.maxCoeff() : radius; }
  Vec3 axis() const { return rotation.col(2); }
  const char* shape_name() const;
};

/// Box face names "+x", "-x", "+y", "-y", "+z", "-z" ↔ 0..5 (−1 when unknown).
int box_face_index(const std::string& name);
const char* box_face_name(int face);

using HandPtr = std::shared_ptr<const HandModel>;

/// Per contact c: inputs [q (nq); F_c (3)], outputs [φ, n_c·ν, cone, f_n] followed by the object's
/// extent coordinates (cylinder: axial position; box: the two in-face coordinates of the assigned face).
class GraspContactTerm final : public ocp::Term {
 public:
  /// `face`: the box face the contact is assigned to (required for a box, −1 otherwise).
  GraspContactTerm(HandPtr hand, int contact, GraspObject object, double friction, double smoothing = 1e-4,
                   int face = -1);
  std::string type() const override { return "hand_grasp_contact"; }
  int num_inputs() const override { return nq_ + 3; }
  int num_outputs() const override { return 4 + object_.num_extents(); }
  void evaluate(ocp::ConstVec in, ocp::OutVec out) override;
  void jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) override;
  ocp::Pattern pattern() const override;
  std::string output_name(int r) const override;

 private:
  void compute(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat* J);
  HandPtr hand_;
  int contact_, nq_;
  GraspObject object_;
  double mu_, delta_;
  int face_;
  Data data_;
  VecX q_;
  PointJacobians pj_;
};

/// Inputs [q; F_1; …; F_C], outputs the object's net force (3) and moment about its centre (3).
class ObjectEquilibriumTerm final : public ocp::Term {
 public:
  ObjectEquilibriumTerm(HandPtr hand, std::vector<int> contacts, GraspObject object, Vec3 gravity,
                        Eigen::Matrix<double, 6, 1> task_wrench);
  std::string type() const override { return "hand_object_equilibrium"; }
  int num_inputs() const override { return nq_ + 3 * static_cast<int>(contacts_.size()); }
  int num_outputs() const override { return 6; }
  void evaluate(ocp::ConstVec in, ocp::OutVec out) override;
  void jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) override;
  ocp::Pattern pattern() const override;
  std::string output_name(int r) const override;

 private:
  void compute(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat* J);
  HandPtr hand_;
  std::vector<int> contacts_;
  int nq_;
  GraspObject object_;
  Vec3 weight_;
  Eigen::Matrix<double, 6, 1> task_;
  Data data_;
  VecX q_;
  PointJacobians pj_;
};

/// Inputs [q; F_1; …; F_C], outputs τ = Σ_c J_cᵀ F_c (every joint; Eq. 11).
class HandTorqueTerm final : public ocp::Term {
 public:
  HandTorqueTerm(HandPtr hand, std::vector<int> contacts);
  std::string type() const override { return "hand_contact_torque"; }
  int num_inputs() const override { return nq_ + 3 * static_cast<int>(contacts_.size()); }
  int num_outputs() const override { return nq_; }
  void evaluate(ocp::ConstVec in, ocp::OutVec out) override;
  void jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) override;
  ocp::Pattern pattern() const override;
  std::string output_name(int r) const override;
  std::vector<bool> linear_inputs() const override;

 private:
  HandPtr hand_;
  std::vector<int> contacts_;
  int nq_;
  Data data_;
  VecX q_, tau_;
  MatX dtau_;
  PointJacobians pj_;
};

/// Inputs q, outputs φ(x_p) for the given body points (joint, local).
class ClearanceTerm final : public ocp::Term {
 public:
  struct Point {
    int joint;
    Vec3 local;
    std::string name;
  };
  ClearanceTerm(HandPtr hand, std::vector<Point> points, GraspObject object);
  std::string type() const override { return "hand_clearance"; }
  int num_inputs() const override { return nq_; }
  int num_outputs() const override { return static_cast<int>(points_.size()); }
  void evaluate(ocp::ConstVec in, ocp::OutVec out) override;
  void jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) override;
  ocp::Pattern pattern() const override;
  std::string output_name(int r) const override { return points_[r].name; }

 private:
  HandPtr hand_;
  std::vector<Point> points_;
  int nq_;
  GraspObject object_;
  Data data_;
  VecX q_;
  PointJacobians pj_;
};

/// What a `hand_grasp` term built, for the grasp report (`predyn hand grasp`). The factory attaches it
/// to the loaded problem (TermContext::attach); find it with grasp_setup_of.
struct GraspSetup {
  HandPtr hand;
  GraspObject object;
  std::vector<int> contacts;            ///< hand contact indices in the grasp
  std::vector<int> faces;               ///< per contact: the assigned box face (−1 for a sphere or cylinder)
  std::vector<ocp::VariableId> forces;  ///< one 3-vector block per contact
  double friction = 0.5;
  Eigen::Matrix<double, 6, 1> task_wrench = Eigen::Matrix<double, 6, 1>::Zero();
  int phase = 0, node = 0;
  std::string objective;  ///< "squares" or "minmax"
  std::string term_name;
};

/// The shipped hand description, dynamics/models/hand_25dof_contacts.yaml in predyn's data folder
/// (problems/common/data_paths.hpp).
std::string default_hand_file();

/// The `hand_grasp` term factory.
void hand_grasp_term(const TermContext& c);

/// Registers the hand task's terms (`hand_grasp`) in `registry`.
void add_hand_terms(TermRegistry& registry);

/// The grasps the problem file's `hand_grasp` terms built, in file order (empty when none).
std::vector<std::shared_ptr<const GraspSetup>> grasp_setups_of(const LoadedProblem& problem);

/// Grasp matrix G (6 × 3C) of contact positions about the object centre: [I …; [x_c − p]× …].
Eigen::Matrix<double, 6, Eigen::Dynamic> grasp_matrix(const std::vector<Vec3>& contact_positions, const Vec3& centre);

/// The L1 Ferrari–Canny wrench set: for every contact i (position x_i, unit normal n_i pointing INTO the
/// object, i.e. the direction the hand pushes) the `edges` edges of the friction pyramid inscribed in its
/// cone, f_ij = n_i + μ (cos θ_j t_1 + sin θ_j t_2), as wrenches w_ij = [f_ij; (x_i − c) × f_ij / ρ] (6 × C·edges;
/// ρ = torque scale, so that both halves are forces).
MatX friction_cone_wrenches(const std::vector<Vec3>& positions, const std::vector<Vec3>& inward_normals,
                            const Vec3& centre, double friction, double torque_scale, int edges = 8);

struct EpsilonReport {
  double epsilon = 0.0;  ///< radius of the largest origin-centred ball inside conv{w} (0: no force closure)
  int rank = 0;          ///< rank of the wrench set (< dimension: the hull is flat, ε = 0 exactly)
  bool force_closure = false;
  VecX direction;   ///< unit normal of the closest facet found (the weakest wrench direction)
  int refined = 0;  ///< facet refinements that improved on the sampled directions
};

/// Ferrari–Canny ε of a wrench set W (d × m, columns w_i; any dimension d ≥ 2): the distance from the
/// origin to the boundary of the convex hull, ε = min_{|u|=1} h(u) with h(u) = max_i w_iᵀu the support
/// function (Ferrari & Canny 1992). Computed without a hull code: h on `directions` quasi-uniform unit
/// directions (plus ±e_k), then, from the best ones, a facet snap — the hyperplane through the d wrenches
/// most extreme along u, aᵀw = 1, gives u ← a/|a| — repeated while h decreases. Every value it returns is
/// h of a real direction, so ε is an upper bound that is exact once the closest facet is reached (tests
/// compare with exhaustive facet enumeration). A rank-deficient W or a direction with h ≤ 0 gives ε = 0.
EpsilonReport ferrari_canny_epsilon(const MatX& wrenches, int directions = 4096);

/// One sample of each grasp term on the shipped hand, for the generic term tests (problems/tasks.hpp).
std::vector<ocp::TermSample> grasp_term_samples();

}  // namespace predyn::hand
