#include "dynamics/contact_force_distribution.hpp"

#include <fmt/format.h>

#include <cassert>
#include <cmath>
#include <stdexcept>

namespace predyn {

namespace {
std::vector<int> unactuated_joints(const Model& model) {
  std::vector<int> u;
  for (int j = 0; j < model.nq; ++j)
    if (!model.joints[j].actuated) u.push_back(j);
  return u;
}
}  // namespace

ContactForceDistribution::ContactForceDistribution(const Model& model, std::vector<Contact> contacts, double friction,
                                                   double regularization)
    : model_(model),
      contacts_(std::move(contacts)),
      unactuated_(unactuated_joints(model)),
      eps_(regularization),
      pj_(model.nq),
      nnls_(4 * static_cast<int>(contacts_.size())) {
  if (!(friction > 0.0)) throw std::invalid_argument(fmt::format("contact force distribution: friction {} ≤ 0", friction));
  if (!(regularization > 0.0))
    throw std::invalid_argument(fmt::format("contact force distribution: regularization {} ≤ 0", regularization));
  for (const Contact& c : contacts_)
    if (c.joint < 0 || c.joint >= model.nq)
      throw std::invalid_argument(
          fmt::format("contact force distribution: contact on joint index {} (model '{}' has {})", c.joint, model.name,
                      model.nq));
  const double mu = friction;
  edges_ << mu, mu, -mu, -mu, mu, -mu, mu, -mu, 1, 1, 1, 1;
  const int nc = num_contacts(), nu = static_cast<int>(unactuated_.size());
  B_ = MatX::Zero(nu + 3 * nc, 4 * nc);
  gram_ = MatX::Zero(4 * nc, 4 * nc);
  y_ = VecX::Zero(nu + 3 * nc);
  g_ = beta_ = VecX::Zero(4 * nc);
}

ContactForceDistribution::Result ContactForceDistribution::solve(const Data& data, const VecX& tau,
                                                                 const std::vector<bool>& loaded, const VecX& f_ref,
                                                                 VecX& f) {
  const int nc = num_contacts(), nu = static_cast<int>(unactuated_.size());
  assert(static_cast<int>(loaded.size()) == nc && f_ref.size() == 3 * nc && f.size() == 3 * nc);
  B_.setZero();
  y_.setZero();
  for (int i = 0; i < nu; ++i) y_[i] = tau[unactuated_[i]];
  for (int c = 0; c < nc; ++c) {
    if (!loaded[c]) continue;
    point_jacobians(model_, data, contacts_[c].joint, contacts_[c].local, pj_, false);
    // row i of A for contact c is column u_i of its position Jacobian: (J_cᵀ F)_u = J_c(:, u)·F
    for (int i = 0; i < nu; ++i) B_.block<1, 4>(i, 4 * c) = pj_.pos_q.col(unactuated_[i]).transpose() * edges_;
    B_.block<3, 4>(nu + 3 * c, 4 * c) = eps_ * edges_;
    y_.segment<3>(nu + 3 * c) = eps_ * f_ref.segment<3>(3 * c);
  }
  gram_.noalias() = B_.transpose() * B_;
  g_.noalias() = B_.transpose() * y_;
  Result r;
  r.converged = nnls_.solve(gram_, g_, beta_).converged;
  for (int c = 0; c < nc; ++c) f.segment<3>(3 * c) = edges_ * beta_.segment<4>(4 * c);
  for (int i = 0; i < nu; ++i) {
    double af = 0.0;
    for (int c = 0; c < nc; ++c) af += B_.block<1, 4>(i, 4 * c).dot(beta_.segment<4>(4 * c));
    const double rem = std::abs(y_[i] - af);
    if (rem > r.unbalanced) {
      r.unbalanced = rem;
      r.worst_row = unactuated_[i];
    }
  }
  return r;
}

}  // namespace predyn
