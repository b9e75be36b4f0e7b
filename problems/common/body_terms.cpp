#include "problems/common/body_terms.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "dynamics/lagrangian.hpp"
#include "dynamics/whole_body.hpp"

namespace predyn {

namespace {
/// For each output row (joint rows[r]) the index of its passive law, or −1.
std::vector<int> passive_rows(const Model& model, const std::vector<int>& rows,
                              const std::vector<PassiveJointTorque>& passive) {
  validate_passive_torques(model, passive);
  std::vector<int> of(rows.size(), -1);
  for (size_t r = 0; r < rows.size(); ++r)
    for (size_t i = 0; i < passive.size(); ++i)
      if (passive[i].joint == rows[r]) of[r] = static_cast<int>(i);
  return of;
}
}  // namespace

JointTorqueTerm::JointTorqueTerm(const Model& model, std::vector<int> joints, std::vector<PassiveJointTorque> passive)
    : model_(model), joints_(std::move(joints)), passive_(std::move(passive)), data_(model) {
  if (joints_.empty())
    for (int j = 0; j < model.nq; ++j)
      if (model.joints[j].actuated) joints_.push_back(j);
  for (int j : joints_)
    if (j < 0 || j >= model.nq)
      throw std::invalid_argument(fmt::format("joint torque term: joint index {} out of range [0, {})", j, model.nq));
  passive_of_output_ = passive_rows(model, joints_, passive_);
  q_ = qd_ = qdd_ = VecX::Zero(model.nq);
}

void JointTorqueTerm::unpack(ocp::ConstVec in) {
  const int n = model_.nq;
  q_ = in.segment(0, n);
  qd_ = in.segment(n, n);
  qdd_ = in.segment(2 * n, n);
}

void JointTorqueTerm::evaluate(ocp::ConstVec in, ocp::OutVec out) {
  unpack(in);
  const VecX& tau = inverse_dynamics(model_, data_, q_, qd_, qdd_);
  for (size_t r = 0; r < joints_.size(); ++r) {
    const int j = joints_[r], l = passive_of_output_[r];
    out[r] = tau[j] - (l >= 0 ? passive_[l].value(q_[j], qd_[j]) : 0.0);
  }
}

void JointTorqueTerm::jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) {
  unpack(in);
  inverse_dynamics_derivatives(model_, data_, q_, qd_, qdd_);
  const int n = model_.nq;
  for (size_t r = 0; r < joints_.size(); ++r) {
    const int j = joints_[r];
    out[r] = data_.tau[j];
    J.block(r, 0, 1, n) = data_.dtau_dq.row(j);
    J.block(r, n, 1, n) = data_.dtau_dqd.row(j);
    J.block(r, 2 * n, 1, n) = data_.M.row(j);
    if (const int l = passive_of_output_[r]; l >= 0) {
      out[r] -= passive_[l].value(q_[j], qd_[j]);
      J(r, j) -= passive_[l].d_angle(q_[j]);
      J(r, n + j) -= passive_[l].d_velocity();
    }
  }
}

ocp::Pattern JointTorqueTerm::pattern() const {
  const int n = model_.nq;
  ocp::Pattern p = ocp::Pattern::Constant(num_outputs(), 3 * n, false);
  for (size_t r = 0; r < joints_.size(); ++r)
    for (int b = 0; b < 3; ++b)
      for (int k = 0; k < n; ++k) p(r, b * n + k) = model_.path(joints_[r], k) != 0;
  return p;
}

std::string JointTorqueTerm::output_name(int r) const { return "tau " + model_.joints[joints_[r]].name; }

namespace {
/// Columns of q that move a point on `joint`: its ancestors-or-self.
std::vector<bool> moving_columns(const Model& m, int joint) {
  std::vector<bool> v(m.nq, false);
  for (int k = joint; k >= 0; k = m.joints[k].parent) v[k] = true;
  return v;
}
}  // namespace

PointPositionTerm::PointPositionTerm(const Model& model, int joint, const Vec3& local, std::string name)
    : model_(model), joint_(joint), local_(local), name_(std::move(name)), data_(model), q_(VecX::Zero(model.nq)) {
  if (joint < 0 || joint >= model.nq)
    throw std::invalid_argument(fmt::format("point '{}': joint index {} out of range", name_, joint));
}

void PointPositionTerm::evaluate(ocp::ConstVec in, ocp::OutVec out) {
  q_ = in;
  forward_kinematics(model_, data_, q_);
  out.noalias() = (data_.A[joint_].topLeftCorner<3, 3>() * local_ + data_.A[joint_].topRightCorner<3, 1>());
}

void PointPositionTerm::jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) {
  q_ = in;
  forward_kinematics(model_, data_, q_);
  const Vec4 x = data_.A[joint_] * Vec4(local_.x(), local_.y(), local_.z(), 1.0);
  out = x.head<3>();
  for (int k = joint_; k >= 0; k = model_.joints[k].parent) J.col(k).noalias() = data_.Z[k].topRows<3>() * x;
}

ocp::Pattern PointPositionTerm::pattern() const {
  ocp::Pattern p = ocp::Pattern::Constant(3, model_.nq, false);
  const auto cols = moving_columns(model_, joint_);
  for (int k = 0; k < model_.nq; ++k) p.col(k).setConstant(cols[k]);
  return p;
}

std::string PointPositionTerm::output_name(int r) const { return fmt::format("{} {}", name_, "xyz"[r]); }

ZmpTerm::ZmpTerm(const Model& model) : model_(model), data_(model), zmp_(model.nq) { q_ = qd_ = qdd_ = VecX::Zero(model.nq); }

void ZmpTerm::evaluate(ocp::ConstVec in, ocp::OutVec out) {
  const int n = model_.nq;
  q_ = in.segment(0, n);
  qd_ = in.segment(n, n);
  qdd_ = in.segment(2 * n, n);
  inverse_dynamics(model_, data_, q_, qd_, qdd_);
  const Eigen::Vector2d p = zmp(model_, data_);
  out[0] = p.x();
  out[1] = p.y();
}

void ZmpTerm::jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) {
  const int n = model_.nq;
  q_ = in.segment(0, n);
  qd_ = in.segment(n, n);
  qdd_ = in.segment(2 * n, n);
  whole_body_sum_derivatives(model_, data_, q_, qd_, qdd_);  // the ZMP needs no joint-torque derivatives
  zmp_derivatives(model_, data_, zmp_);
  out[0] = zmp_.position.x();
  out[1] = zmp_.position.y();
  J.leftCols(n) = zmp_.dq;
  J.middleCols(n, n) = zmp_.dqd;
  J.rightCols(n) = zmp_.dqdd;
}

ZmpMomentsTerm::ZmpMomentsTerm(const Model& model, double scale)
    : model_(model), scale_(scale), data_(model), moments_(model.nq) {
  if (!(scale > 0.0)) throw std::invalid_argument(fmt::format("zmp moments term: scale {} must be positive", scale));
  q_ = qd_ = qdd_ = VecX::Zero(model.nq);
}

void ZmpMomentsTerm::evaluate(ocp::ConstVec in, ocp::OutVec out) {
  const int n = model_.nq;
  q_ = in.segment(0, n);
  qd_ = in.segment(n, n);
  qdd_ = in.segment(2 * n, n);
  inverse_dynamics(model_, data_, q_, qd_, qdd_);
  const Vec3 m = zmp_moments(model_, data_);
  for (int r = 0; r < 3; ++r) out[r] = m[r] / scale_;
}

void ZmpMomentsTerm::jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) {
  const int n = model_.nq;
  q_ = in.segment(0, n);
  qd_ = in.segment(n, n);
  qdd_ = in.segment(2 * n, n);
  whole_body_sum_derivatives(model_, data_, q_, qd_, qdd_);
  zmp_moments_derivatives(model_, data_, moments_);
  for (int r = 0; r < 3; ++r) out[r] = moments_.value[r] / scale_;
  J.leftCols(n) = moments_.dq / scale_;
  J.middleCols(n, n) = moments_.dqd / scale_;
  J.rightCols(n) = moments_.dqdd / scale_;
}

ContactTorqueTerm::ContactTorqueTerm(const Model& model, std::vector<Contact> contacts, std::vector<int> rows,
                                     double force_scale, std::vector<PassiveJointTorque> passive, std::vector<Load> loads)
    : model_(model),
      contacts_(std::move(contacts)),
      rows_(std::move(rows)),
      scale_(force_scale),
      passive_(std::move(passive)),
      loads_(std::move(loads)),
      data_(model),
      pj_(model.nq) {
  for (int r : rows_)
    if (r < 0 || r >= model.nq) throw std::invalid_argument(fmt::format("contact torque term: row {} out of range", r));
  for (const Contact& c : contacts_)
    if (c.joint < 0 || c.joint >= model.nq)
      throw std::invalid_argument(fmt::format("contact torque term: contact joint {} out of range", c.joint));
  for (const Load& l : loads_)
    if (l.joint < 0 || l.joint >= model.nq || !(l.mass >= 0.0) || !l.force.allFinite())
      throw std::invalid_argument(
          fmt::format("contact torque term: load at joint {} with mass {} invalid", l.joint, l.mass));
  passive_of_output_ = passive_rows(model, rows_, passive_);
  q_ = qd_ = qdd_ = ext_ = VecX::Zero(model.nq);
  dext_ = MatX::Zero(model.nq, model.nq);
}

void ContactTorqueTerm::unpack(ocp::ConstVec in) {
  const int n = model_.nq;
  q_ = in.segment(0, n);
  qd_ = in.segment(n, n);
  qdd_ = in.segment(2 * n, n);
}

Vec3 ContactTorqueTerm::load_force(const Load& l) const {
  if (l.mass <= 0.0) return l.force;
  const Vec3 acc = point_state(data_, l.joint, l.local).acceleration;
  return l.mass * (model_.gravity.head<3>() - acc);  // weight and d'Alembert force of a point mass
}

void ContactTorqueTerm::add_external_forces(ocp::ConstVec in, bool derivative) {
  const int n = model_.nq;
  ext_.setZero();
  if (derivative) dext_.setZero();
  auto add = [&](int joint, const Vec3& local, const Vec3& F) {
    add_external_force(model_, data_, joint, local, F, Vec3::Zero(), ext_);
    if (derivative) add_external_force_derivative(model_, data_, joint, local, F, Vec3::Zero(), dext_);
  };
  for (size_t c = 0; c < contacts_.size(); ++c)
    add(contacts_[c].joint, contacts_[c].local, scale_ * in.segment<3>(3 * n + 3 * c));
  for (const Load& l : loads_) add(l.joint, l.local, load_force(l));
}

void ContactTorqueTerm::evaluate(ocp::ConstVec in, ocp::OutVec out) {
  unpack(in);
  const VecX& tau = inverse_dynamics(model_, data_, q_, qd_, qdd_);  // and the motion pass the loads use
  add_external_forces(in, false);
  for (size_t r = 0; r < rows_.size(); ++r) {
    const int j = rows_[r], l = passive_of_output_[r];
    out[r] = tau[j] - ext_[j] - (l >= 0 ? passive_[l].value(q_[j], qd_[j]) : 0.0);
  }
}

void ContactTorqueTerm::jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) {
  unpack(in);
  const int n = model_.nq;
  inverse_dynamics_derivatives(model_, data_, q_, qd_, qdd_);
  add_external_forces(in, true);
  for (size_t r = 0; r < rows_.size(); ++r) {
    const int j = rows_[r];
    out[r] = data_.tau[j] - ext_[j];
    J.block(r, 0, 1, n) = data_.dtau_dq.row(j) - dext_.row(j);
    J.block(r, n, 1, n) = data_.dtau_dqd.row(j);
    J.block(r, 2 * n, 1, n) = data_.M.row(j);
    if (const int l = passive_of_output_[r]; l >= 0) {
      out[r] -= passive_[l].value(q_[j], qd_[j]);
      J(r, j) -= passive_[l].d_angle(q_[j]);
      J(r, n + j) -= passive_[l].d_velocity();
    }
  }
  // a point mass: −J_lᵀ ∂F/∂(q, q̇, q̈) = m J_lᵀ ∂ẍ_p/∂(q, q̇, q̈), with ∂ẍ/∂q̈ = ∂x/∂q (points.hpp)
  for (const Load& l : loads_) {
    if (l.mass <= 0.0) continue;
    point_jacobians(model_, data_, l.joint, l.local, pj_, true);
    for (size_t r = 0; r < rows_.size(); ++r) {
      const int j = rows_[r];
      for (int k = 0; k < n; ++k) {
        J(r, k) += l.mass * pj_.pos_q.col(j).dot(pj_.acc_q.col(k));
        J(r, n + k) += l.mass * pj_.pos_q.col(j).dot(pj_.acc_qd.col(k));
        J(r, 2 * n + k) += l.mass * pj_.pos_q.col(j).dot(pj_.pos_q.col(k));
      }
    }
  }
  // ∂r/∂F_c = −s J_cᵀ rows: J_c = ∂x_c/∂q
  for (size_t c = 0; c < contacts_.size(); ++c) {
    point_jacobians(model_, data_, contacts_[c].joint, contacts_[c].local, pj_, false);
    for (size_t r = 0; r < rows_.size(); ++r)
      J.block<1, 3>(r, 3 * n + 3 * c) = -scale_ * pj_.pos_q.col(rows_[r]).transpose();
  }
}

ocp::Pattern ContactTorqueTerm::pattern() const {
  const int n = model_.nq;
  ocp::Pattern p = ocp::Pattern::Constant(num_outputs(), num_inputs(), false);
  for (size_t r = 0; r < rows_.size(); ++r) {
    const int j = rows_[r];
    for (int b = 0; b < 3; ++b)
      for (int k = 0; k < n; ++k) p(r, b * n + k) = model_.path(j, k) != 0;
    for (size_t c = 0; c < contacts_.size(); ++c)
      if (model_.is_ancestor_or_self(j, contacts_[c].joint)) p.block(r, 3 * n + 3 * c, 1, 3).setConstant(true);
    // a load's force reaches the joints above its point; a point mass's through its q, q̇ and q̈
    for (const Load& l : loads_)
      if (model_.is_ancestor_or_self(j, l.joint))
        for (int k = l.joint; k >= 0; k = model_.joints[k].parent)
          for (int b = 0; b < (l.mass > 0.0 ? 3 : 1); ++b) p(r, b * n + k) = true;
  }
  return p;
}

namespace {
/// Inputs [q; q̇; q̈; …]: everything from q̈ on is linear. τ = M(q) q̈ + h(q, q̇) − J(q)ᵀ F is affine
/// in q̈ and in F with no q̈·q̈, q̈·F or F·F products.
///
/// With `translations`, so are the q and q̇ of the prismatic joints that translate the whole body
/// from the world (the root chain's leading prismatic joints, Santos's global x, y, z): moving
/// the body leaves τ and Jᵀ F unchanged (gravity enters through ∂V/∂q, constant in them), and M
/// does not depend on them while their own block of M is constant (m aᵢ·aⱼ), so the Christoffel
/// symbols that would multiply two of their velocities vanish. This spares the Hessian six of its
/// finite-difference sweeps per sample. Not for the ZMP moments, taken about the world origin, nor
/// for a translation with a passive law (a polynomial in its q; possible if a model marks it
/// actuated).
std::vector<bool> linear_from_accelerations(int num_inputs, const Model& model, bool translations,
                                            const std::vector<PassiveJointTorque>& passive = {}) {
  const int nq = model.nq;
  std::vector<bool> lin(num_inputs, false);
  for (int i = 2 * nq; i < num_inputs; ++i) lin[i] = true;
  if (translations)
    for (int j = 0; j < root_translations(model); ++j)
      if (std::none_of(passive.begin(), passive.end(), [j](const PassiveJointTorque& l) { return l.joint == j; }))
        lin[j] = lin[nq + j] = true;
  return lin;
}
}  // namespace

int root_translations(const Model& model) {
  int j = 0;
  while (j < model.nq && model.joints[j].type == JointType::Prismatic && model.joints[j].parent == j - 1) ++j;
  return j;
}

std::vector<bool> PointPositionTerm::linear_inputs() const {
  std::vector<bool> lin(num_inputs(), false);  // p = t(q_t) + f(other q): affine in the translations
  for (int j = 0; j < root_translations(model_); ++j) lin[j] = true;
  return lin;
}

std::vector<bool> JointTorqueTerm::linear_inputs() const {
  return linear_from_accelerations(num_inputs(), model_, true, passive_);
}

std::vector<bool> ZmpMomentsTerm::linear_inputs() const {
  return linear_from_accelerations(num_inputs(), model_, false);
}

std::vector<bool> ContactTorqueTerm::linear_inputs() const {
  return linear_from_accelerations(num_inputs(), model_, true, passive_);
}

std::string ContactTorqueTerm::output_name(int r) const { return "tau " + model_.joints[rows_[r]].name; }

}  // namespace predyn
