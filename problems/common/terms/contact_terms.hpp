#pragma once
/// @file contact_terms.hpp
/// Contact in problem files (docs/body-terms.md, "Contact"): ground reaction forces as unknowns, the
/// Newton–Euler balance they make possible, carried loads, and the zero-moment point inside the
/// support polygon (the Santos paper's Eq. 6).
///
/// Forces and loads are declared on a phase (its `contact:` and `loads:` keys), not as a term: they
/// change what every torque term of that phase means — the actuators supply the net generalized
/// force τ(q, q̇, q̈) − Σ_c J_cᵀ F_c − Σ_l J_lᵀ F_l, not τ — so they must be known before any term
/// of the phase is built, whatever the order of the file's `terms`. The loader reads them with the
/// phase (load_phase_contact), PhaseInfo::contact carries them, and the torque terms ask
/// TermContext::torque_term / torque_inputs for the right Term and its inputs.
///
/// The term type registered here is `zmp_in_support` (the seed formulation, without force variables).

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "dynamics/data.hpp"
#include "dynamics/model.hpp"
#include "dynamics/passive_torque.hpp"
#include "dynamics/points.hpp"
#include "dynamics/whole_body.hpp"
#include "ocp/term.hpp"
#include "ocp/term_check.hpp"
#include "problems/common/body_terms.hpp"
#include "problems/common/term_registry.hpp"

namespace predyn {

/// The contact forces and external loads of a phase (its `contact:` and `loads:` keys).
struct PhaseContact {
  enum class Friction { Pyramid,
                        Cone };
  /// A body point: a named point of the model (its joint and its position in that joint's frame).
  struct Point {
    std::string name;
    int joint = -1;
    Vec3 local = Vec3::Zero();
  };
  /// A carried load at a point: a point mass (mass > 0: F = m (g − ẍ_p), its weight and inertia)
  /// or a constant world-frame force (mass = 0).
  struct Load {
    Point point;
    double mass = 0.0;
    Vec3 force = Vec3::Zero();
  };
  std::vector<Point> points;  ///< contact points (empty: loads only)
  double window_begin = 0.0, window_end = 1.0;
  double force_scale = 1.0;  ///< N per unit of the force variables (default m g: of order one)
  Friction friction = Friction::Pyramid;
  double friction_coefficient = 0.8;
  bool zero_at_ends = false;
  /// Per node of the phase: whether the contact forces may be non-zero there (inside the window,
  /// and not a window end held at zero; with per-point `windows`: at some point).
  std::vector<bool> loaded;
  /// Per node and point: in contact (inside one of the point's windows, or the phase's window), and
  /// loaded (in contact, and not a node held at zero: a window end, or a contact switch).
  std::vector<std::vector<bool>> in_contact, point_loaded;
  /// `normal_force: [min, max]` (units of force_scale): F_z bounds of a loaded point; with a finite
  /// max also |F_x|, |F_y| <= μ max (the pyramid's box).
  double min_normal_force = 0.0, max_normal_force = std::numeric_limits<double>::infinity();
  /// The friction rows use (1 − margin) μ; `rows: terms` leaves them to a contact_friction term.
  double friction_margin = 0.0;
  bool friction_rows_in_terms = false;
  bool per_point_windows = false;
  mutable bool friction_rows_added = false;  ///< by the phase or its contact_friction term (once)  ///< `windows` given (the initial guess shares among the points in contact)
  /// Force samples inside each node interval (B-spline phases, `samples_between_nodes`): their τ
  /// per interval, and one more node variable holding them (on the interval's first node; B × 3·C).
  int samples = 0;
  std::vector<std::vector<double>> sample_tau;
  ocp::VariableId forces_between{-1};
  /// A point carries force at the samples of interval k when it is in contact at both of its ends.
  bool loaded_inside(int k, int c) const { return in_contact[k][c] && in_contact[k + 1][c]; }
  ocp::VariableId forces;  ///< per node 3·C scaled forces F_c / force_scale (index −1 without points)
  std::vector<Load> loads;
  /// Passive joint torques τ_p(q, q̇) (the phase's `passive_torques`, e.g. a garment's): the
  /// actuators supply τ − τ_p − Σ Jᵀ F (passive_torque.hpp).
  std::vector<PassiveJointTorque> passive;
  bool has_forces() const { return !points.empty(); }
};

/// The phase's `contact:`, `loads:` and `passive_torques:` (each may be absent; null when all are;
/// a `passive_torques` file is relative to `base_dir`): checks them,
/// adds the force node variables (zero outside the window and at zero ends, F_z ≥ 0), their friction
/// rows, and returns the declaration for PhaseInfo::contact. InputError at the offending node.
std::shared_ptr<const PhaseContact> load_phase_contact(const YamlReader& reader, const YAML::Node& phase_node,
                                                       const PhaseInfo& phase, const Model* model,
                                                       ocp::OcpProblem& problem, const std::string& base_dir = "");

/// The phase's contact points and carried loads as ContactTorqueTerm takes them.
std::vector<ContactTorqueTerm::Contact> torque_contacts(const PhaseContact& contact);
std::vector<ContactTorqueTerm::Load> torque_loads(const PhaseContact& contact);

/// The net generalized force at `joints` on a phase with `contact` (null: no contact, no loads):
/// JointTorqueTerm without forces or loads, else ContactTorqueTerm (forces, loads and the phase's
/// passive torques).
std::shared_ptr<ocp::Term> net_torque_term(const Model& model, const PhaseContact* contact,
                                           const std::vector<int>& joints);

/// The friction cone of one contact force: μ² F_z² − F_x² − F_y² (≥ 0 with F_z ≥ 0), inputs F (3).
class FrictionConeTerm final : public ocp::Term {
 public:
  explicit FrictionConeTerm(double mu, std::string point) : mu_(mu), point_(std::move(point)) {}
  std::string type() const override { return "friction_cone"; }
  std::shared_ptr<ocp::Term> clone() const override { return std::make_shared<FrictionConeTerm>(*this); }
  int num_inputs() const override { return 3; }
  int num_outputs() const override { return 1; }
  void evaluate(ocp::ConstVec in, ocp::OutVec out) override;
  void jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) override;
  std::string output_name(int) const override { return point_ + " friction cone"; }

 private:
  double mu_;
  std::string point_;
};

/// The ZMP inside the support polygon whose vertices are body points v_1 … v_E (counter-clockwise
/// seen from above, projected on z = 0), in the pole-free form of Eq. 6: with the ZMP moments
/// m = [h f_x − n_y, n_x + h f_y, f_z] (ZmpMoments, whole_body.hpp; ZMP = (m_x, m_y)/m_z), edge e from
/// a = v_e to b = v_e+1 with unit direction u = (b − a)/|b − a| gives the row
///   r_e = [u × (m_xy − a m_z) − margin m_z] / scale   (≥ 0: the ZMP at least `margin` inside the edge)
/// and the last row is m_z / scale (bounded below: the feet are loaded). The vertices move with q.
/// Inputs [q; q̇; q̈]; outputs E + 1.
class ZmpSupportTerm final : public ocp::Term {
 public:
  ZmpSupportTerm(const Model& model, std::vector<PhaseContact::Point> vertices, double scale, double margin);
  std::string type() const override { return "zmp_support"; }
  std::shared_ptr<ocp::Term> clone() const override { return std::make_shared<ZmpSupportTerm>(*this); }
  int num_inputs() const override { return 3 * model_.nq; }
  int num_outputs() const override { return static_cast<int>(vertices_.size()) + 1; }
  void evaluate(ocp::ConstVec in, ocp::OutVec out) override;
  void jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) override;
  std::vector<bool> linear_inputs() const override;  ///< q̈
  std::string output_name(int r) const override;

 private:
  void unpack(ocp::ConstVec in);
  const Model& model_;
  std::vector<PhaseContact::Point> vertices_;
  double scale_, margin_;
  Data data_;
  ZmpMoments moments_;
  std::vector<PointJacobians> pj_;
  VecX q_, qd_, qdd_;
};

/// The indices of `points` (x, y) on their convex hull, counter-clockwise (collinear points dropped).
std::vector<int> convex_hull_order(const std::vector<Eigen::Vector2d>& points);

/// The friction rows of a phase's contact points, `rows` the pyramid (4 linear rows, (1 − margin) μ)
/// or the cone, at every loaded node of a point and every sample where it is loaded inside,
/// node-major (node k, then its interval's samples): what the phase adds itself, or a
/// contact_friction term with `friction: {rows: terms}`.
/// Rows are named "<name> <point>" (" between nodes" at the samples).
void add_friction_rows(const PhaseContact& pc, const PhaseInfo& ph, ocp::OcpProblem& P,
                       const std::string& name = "friction");

/// Registers zmp_in_support and contact_friction.
void add_contact_terms(TermRegistry& registry);
/// Samples of ContactTorqueTerm with loads, FrictionConeTerm and ZmpSupportTerm.
void add_contact_term_samples(const Model& model, std::vector<ocp::TermSample>& samples);

}  // namespace predyn
