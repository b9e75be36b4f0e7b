#pragma once
/// @file body_terms.hpp
/// Terms that bind a body model into the optimal-control layer. Each owns its dynamics Data
/// workspace (created once) and reads the immutable Model.

#include <memory>

#include "dynamics/data.hpp"
#include "dynamics/passive_torque.hpp"
#include "dynamics/points.hpp"
#include "dynamics/whole_body.hpp"
#include "ocp/term.hpp"

namespace predyn {

/// The number of leading joints that translate the whole body from the world: prismatic, each the
/// child of the one before, the first at the world (Santos's global x, y, z: 3; 0 for a fixed base).
int root_translations(const Model& model);

/// Joint torques τ(q, q̇, q̈) by Eq. 1 for the selected joints: inputs [q; q̇; q̈] (3 nq), outputs
/// τ_j for j in `joints` (default: the actuated joints), with ∂τ/∂(q, q̇, q̈) from the analytic pass.
/// With passive torques (e.g. a garment's resistance) the output is what the muscles produce,
/// τ_j − τ_p,j(q_j, q̇_j) (passive_torque.hpp).
class JointTorqueTerm final : public ocp::Term {
 public:
  explicit JointTorqueTerm(const Model& model, std::vector<int> joints = {},
                           std::vector<PassiveJointTorque> passive = {});
  std::string type() const override { return "joint_torque"; }
  std::shared_ptr<ocp::Term> clone() const override { return std::make_shared<JointTorqueTerm>(*this); }
  int num_inputs() const override { return 3 * model_.nq; }
  int num_outputs() const override { return static_cast<int>(joints_.size()); }
  void evaluate(ocp::ConstVec in, ocp::OutVec out) override;
  void jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) override;
  ocp::Pattern pattern() const override;
  std::vector<bool> linear_inputs() const override;  ///< q̈ (τ = M(q) q̈ + h(q, q̇)), root translations' q, q̇
  std::string output_name(int r) const override;
  const std::vector<int>& joints() const { return joints_; }

 private:
  void unpack(ocp::ConstVec in);
  const Model& model_;
  std::vector<int> joints_;
  std::vector<PassiveJointTorque> passive_;
  std::vector<int> passive_of_output_;  ///< index into passive_ or −1
  Data data_;
  VecX q_, qd_, qdd_;
};

/// World position of a body point (a named point, or any point of a joint frame): inputs q (nq),
/// outputs x (3) — for foot contact (Eq. 4: z = 0), clearance (Eq. 3: z ≥ 0) and strike positions (Eq. 5).
class PointPositionTerm final : public ocp::Term {
 public:
  PointPositionTerm(const Model& model, int joint, const Vec3& local, std::string name);
  std::string type() const override { return "point_position"; }
  std::shared_ptr<ocp::Term> clone() const override { return std::make_shared<PointPositionTerm>(*this); }
  int num_inputs() const override { return model_.nq; }
  int num_outputs() const override { return 3; }
  void evaluate(ocp::ConstVec in, ocp::OutVec out) override;
  void jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) override;
  ocp::Pattern pattern() const override;
  std::string output_name(int r) const override;
  std::vector<bool> linear_inputs() const override;  ///< the root translations

 private:
  const Model& model_;
  int joint_;
  Vec3 local_;
  std::string name_;
  Data data_;
  VecX q_;
};

/// Zero-moment point (Eq. 6) on the ground z = 0: inputs [q; q̇; q̈], outputs (x, y).
class ZmpTerm final : public ocp::Term {
 public:
  explicit ZmpTerm(const Model& model);
  std::string type() const override { return "zmp"; }
  std::shared_ptr<ocp::Term> clone() const override { return std::make_shared<ZmpTerm>(*this); }
  int num_inputs() const override { return 3 * model_.nq; }
  int num_outputs() const override { return 2; }
  void evaluate(ocp::ConstVec in, ocp::OutVec out) override;
  void jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) override;
  std::string output_name(int r) const override { return r == 0 ? "zmp x" : "zmp y"; }

 private:
  const Model& model_;
  Data data_;
  Zmp zmp_;
  VecX q_, qd_, qdd_;
};

/// ZMP moments over the vertical ground force, [h f_x − n_y, n_x + h f_y, f_z] / scale (inputs
/// [q, q̇, q̈]; see zmp_moments_derivatives): the pole-free form of Eq. 6 for support-region rows.
class ZmpMomentsTerm final : public ocp::Term {
 public:
  ZmpMomentsTerm(const Model& model, double scale);
  std::string type() const override { return "zmp_moments"; }
  std::shared_ptr<ocp::Term> clone() const override { return std::make_shared<ZmpMomentsTerm>(*this); }
  int num_inputs() const override { return 3 * model_.nq; }
  int num_outputs() const override { return 3; }
  void evaluate(ocp::ConstVec in, ocp::OutVec out) override;
  void jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) override;
  std::vector<bool> linear_inputs() const override;  ///< q̈ (the moments are linear in it, like τ)
  std::string output_name(int r) const override {
    return r == 0 ? "zmp moment x" : r == 1 ? "zmp moment y"
                                            : "vertical ground force";
  }

 private:
  const Model& model_;
  double scale_;
  Data data_;
  ZmpMoments moments_;
  VecX q_, qd_, qdd_;
};

/// Generalized force balance with contact forces and carried loads:
///   r_j = τ_j(q, q̇, q̈) − Σ_c J_cᵀ (s F_c) − Σ_l J_lᵀ F_l − τ_p,j(q_j, q̇_j)
/// for the selected joints, inputs [q; q̇; q̈; F_1; …; F_C] (F_c the world-frame force at contact
/// point c, scaled by s). For the unactuated (virtual) joints r = 0 is Newton–Euler consistency of
/// the whole body; for the actuated joints r is the joint torque the muscles must produce, less
/// the passive torques τ_p if any (passive_torque.hpp). A load of mass m at point p pulls with
/// F_l = m (g − ẍ_p), its weight and its inertia (a point mass rigidly held); a force load is
/// constant. ∂/∂q of a load's part is ∂(J_lᵀ F)/∂q at fixed F (add_external_force_derivative)
/// plus J_lᵀ ∂F/∂q = −m J_lᵀ ∂ẍ_p/∂q, and likewise in q̇ and q̈.
class ContactTorqueTerm final : public ocp::Term {
 public:
  struct Contact {
    int joint;
    Vec3 local;
  };
  /// A carried load at a body point: a point mass (mass > 0) or a constant world-frame force.
  struct Load {
    int joint;
    Vec3 local;
    double mass = 0.0;
    Vec3 force = Vec3::Zero();
  };
  /// `force_scale` multiplies the force inputs (e.g. body weight, so that the NLP's force variables
  /// are of order one like the joint angles — much better conditioned for the solver).
  ContactTorqueTerm(const Model& model, std::vector<Contact> contacts, std::vector<int> rows, double force_scale = 1.0,
                    std::vector<PassiveJointTorque> passive = {}, std::vector<Load> loads = {});
  std::string type() const override { return "contact_torque"; }
  std::shared_ptr<ocp::Term> clone() const override { return std::make_shared<ContactTorqueTerm>(*this); }
  int num_inputs() const override { return 3 * model_.nq + 3 * static_cast<int>(contacts_.size()); }
  int num_outputs() const override { return static_cast<int>(rows_.size()); }
  void evaluate(ocp::ConstVec in, ocp::OutVec out) override;
  void jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) override;
  ocp::Pattern pattern() const override;
  std::string output_name(int r) const override;
  /// q̈, the forces, the root translations' q, q̇ (a load's F is linear in q̈, and ẍ_p and J_p do
  /// not depend on the root translations)
  std::vector<bool> linear_inputs() const override;

 private:
  void unpack(ocp::ConstVec in);
  Vec3 load_force(const Load& l) const;  ///< after the motion pass
  /// ext_ = Σ_c J_cᵀ (s F_c) + Σ_l J_lᵀ F_l, and with `derivative` dext_ = its ∂/∂q at fixed forces
  void add_external_forces(ocp::ConstVec in, bool derivative);
  const Model& model_;
  std::vector<Contact> contacts_;
  std::vector<int> rows_;
  double scale_;
  std::vector<PassiveJointTorque> passive_;
  std::vector<Load> loads_;
  std::vector<int> passive_of_output_;  ///< index into passive_ or −1
  Data data_;
  VecX q_, qd_, qdd_, ext_;
  MatX dext_;
  PointJacobians pj_;
};

}  // namespace predyn
