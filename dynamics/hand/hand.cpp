#include "dynamics/hand/hand.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "dynamics/lagrangian.hpp"
#include "dynamics/points.hpp"

namespace predyn::hand {
namespace {
inline Vec4 homogeneous(const Vec3& p) { return Vec4(p.x(), p.y(), p.z(), 1.0); }
/// Angular part ω of an se(3) matrix [ω̂ v; 0 0].
inline Vec3 omega_of(const Mat4& X) { return Vec3(X(2, 1), X(0, 2), X(1, 0)); }
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Index and value of the largest |r_i|.
std::pair<int, double> worst_entry(const VecX& r) {
  int worst = -1;
  double m = -1.0;
  for (int i = 0; i < r.size(); ++i)
    if (!(std::abs(r[i]) <= m)) {  // also picks NaN
      m = std::abs(r[i]);
      worst = i;
      if (std::isnan(r[i])) break;
    }
  return {worst, m};
}
}  // namespace

// ------------------------------------------------------------------------------------------------
HandModel::HandModel(Model model, std::vector<std::string> finger_names, std::vector<int> joint_finger,
                     std::vector<Contact> contacts)
    : model_(std::move(model)), finger_names_(std::move(finger_names)), joint_finger_(std::move(joint_finger)), contacts_(std::move(contacts)) {
  if (static_cast<int>(joint_finger_.size()) != model_.nq)
    throw std::invalid_argument(fmt::format("hand: {} finger assignments for {} joints", joint_finger_.size(), model_.nq));
  const int nf = static_cast<int>(finger_names_.size());
  for (int j = 0; j < model_.nq; ++j)
    if (joint_finger_[j] < 0 || joint_finger_[j] >= nf)
      throw std::invalid_argument(fmt::format("hand: joint '{}' belongs to no finger", model_.joints[j].name));
  std::vector<int> seen(model_.nq, 0);
  for (auto& c : contacts_) {
    if (c.joint < 0 || c.joint >= model_.nq)
      throw std::invalid_argument(fmt::format("hand: contact '{}' on joint index {} (model has {})", c.name, c.joint, model_.nq));
    const double len = c.normal.norm();
    if (!std::isfinite(len) || std::abs(len - 1.0) > 1e-6)
      throw std::invalid_argument(fmt::format("hand: contact '{}': normal must be a unit vector (length {})", c.name, len));
    c.normal /= len;
    if (++seen[c.joint] > 1) one_per_link_ = false;
  }
  distal_to_proximal_.resize(contacts_.size());
  for (size_t i = 0; i < contacts_.size(); ++i) distal_to_proximal_[i] = static_cast<int>(i);
  std::stable_sort(distal_to_proximal_.begin(), distal_to_proximal_.end(),
                   [&](int a, int b) { return contacts_[a].joint > contacts_[b].joint; });
}

int HandModel::contact_index(const std::string& name) const {
  for (size_t i = 0; i < contacts_.size(); ++i)
    if (contacts_[i].name == name) return static_cast<int>(i);
  return -1;
}

int HandModel::finger_index(const std::string& name) const {
  for (size_t i = 0; i < finger_names_.size(); ++i)
    if (finger_names_[i] == name) return static_cast<int>(i);
  return -1;
}

// ------------------------------------------------------------------------------------------------
HandStatics::HandStatics(const HandModel& hand, StaticsOptions options)
    : hand_(hand), options_(options), data_(hand.model()), q_(VecX::Zero(hand.nq())), normal_map_(MatX::Zero(hand.nq(), hand.num_contacts())), residual_(hand.nq()) {
  set_posture(q_);
}

void HandStatics::set_posture(const VecX& q) {
  assert(q.size() == hand_.nq());
  q_ = q;
  const Model& model = hand_.model();
  forward_kinematics(model, data_, q_);
  // Column c of B: (J_cᵀ n_c)_k = n_cᵀ (Z_k x_c) for k an ancestor-or-self of the contact's link.
  for (int c = 0; c < hand_.num_contacts(); ++c) {
    const Contact& ct = hand_.contacts()[c];
    const Vec4 x = data_.A[ct.joint] * homogeneous(ct.local);
    const Vec3 n = data_.A[ct.joint].topLeftCorner<3, 3>() * ct.normal;
    for (int k = ct.joint; k >= 0; k = model.joints[k].parent) normal_map_(k, c) = n.dot(data_.Z[k].topRows<3>() * x);
  }
}

Vec3 HandStatics::contact_position(int c) const {
  const Contact& ct = hand_.contacts()[c];
  return point_position(data_, ct.joint, ct.local);
}

Vec3 HandStatics::contact_normal(int c) const {
  const Contact& ct = hand_.contacts()[c];
  return data_.A[ct.joint].topLeftCorner<3, 3>() * ct.normal;
}

void HandStatics::torques(const std::vector<Load>& loads, VecX& tau) const {
  assert(tau.size() == hand_.nq());
  tau.setZero();
  for (const Load& l : loads) add_external_force(hand_.model(), data_, l.joint, l.local, l.force, l.moment, tau);
}

void HandStatics::torques_of_normal_forces(const VecX& f, VecX& tau) const {
  assert(f.size() == hand_.num_contacts() && tau.size() == hand_.nq());
  tau.noalias() = normal_map_ * f;
}

RecursionReport HandStatics::normal_forces_from_torques(const VecX& tau, VecX& f) {
  assert(hand_.one_contact_per_link() && f.size() == hand_.num_contacts() && tau.size() == hand_.nq());
  const Model& model = hand_.model();
  const auto& contacts = hand_.contacts();
  RecursionReport rep;
  rep.smallest_pivot = std::numeric_limits<double>::infinity();
  const auto& order = hand_.distal_to_proximal();
  // Eq. 15–16: f_c = (τ_{j_c} − Σ_{d distal} B_{j_c d} f_d) / B_{j_c c}, fingertips first.
  for (size_t i = 0; i < order.size(); ++i) {
    const int c = order[i];
    const int j = contacts[c].joint;
    double rhs = tau[j];
    for (size_t k = 0; k < i; ++k) {
      const int d = order[k];
      if (model.is_ancestor_or_self(j, contacts[d].joint)) rhs -= normal_map_(j, d) * f[d];
    }
    const double pivot = normal_map_(j, c);
    rep.smallest_pivot = std::min(rep.smallest_pivot, std::abs(pivot));
    if (!(std::abs(pivot) >= options_.lever_tolerance)) {
      f[c] = kNaN;  // never divided through: the torque of joint j does not see this contact
      if (!rep.singular) rep.singular_contact = c;
      rep.singular = true;
      continue;
    }
    f[c] = rhs / pivot;
  }
  residual_.noalias() = tau - normal_map_ * f;
  const auto [worst, value] = worst_entry(residual_);
  rep.worst_joint = worst;
  rep.residual_norm = rep.singular ? kNaN : residual_.norm();
  rep.reproducible = !rep.singular && rep.residual_norm <= options_.residual_tolerance * std::max(1.0, tau.norm());
  (void)value;
  return rep;
}

// ------------------------------------------------------------------------------------------------
namespace {
int width_of(ContactModel m) { return m == ContactModel::Normal ? 1 : (m == ContactModel::Force ? 3 : 6); }
int count_unknowns(const std::vector<RecoveryContact>& contacts) {
  int n = 0;
  for (const auto& c : contacts) n += width_of(c.model);
  return n;
}
}  // namespace

ForceRecovery::ForceRecovery(const HandModel& hand, std::vector<RecoveryContact> contacts, RecoveryOptions options)
    : hand_(hand), contacts_(std::move(contacts)), options_(options), num_unknowns_(count_unknowns(contacts_)), svd_(hand.nq(), std::max(1, num_unknowns_), Eigen::ComputeThinU | Eigen::ComputeThinV), nnls_(options.nonnegative ? num_unknowns_ : 0) {
  for (const auto& c : contacts_) {
    if (c.joint < 0 || c.joint >= hand.nq())
      throw std::invalid_argument(fmt::format("force recovery: contact '{}' on joint index {} (model has {})", c.name,
                                              c.joint, hand.nq()));
    if (options_.nonnegative && c.model != ContactModel::Normal)
      throw std::invalid_argument(fmt::format(
          "force recovery: contact '{}': non-negative forces need normal contacts only", c.name));
    offsets_.push_back(offsets_.empty() ? 0 : offsets_.back() + width_of(contacts_[offsets_.size() - 1].model));
  }
  if (num_unknowns_ == 0) throw std::invalid_argument("force recovery: no contacts");
  const int n = hand.nq(), m = num_unknowns_;
  map_ = MatX::Zero(n, m);
  utb_ = VecX::Zero(std::min(n, m));
  x_tmp_ = VecX::Zero(m);
  residual_ = VecX::Zero(n);
  tau_used_ = VecX::Zero(n);
  row_mask_ = VecX::Constant(n, options_.joints.empty() ? 1.0 : 0.0);
  for (int j : options_.joints) {
    if (j < 0 || j >= n) throw std::invalid_argument(fmt::format("force recovery: joint index {} out of range", j));
    row_mask_[j] = 1.0;
  }
  setup_blocks();
  if (options_.nonnegative) {
    gram_ = MatX::Zero(m, m);
    btb_ = VecX::Zero(m);
  }
}

const MatX& ForceRecovery::contact_map(const HandStatics& st) {
  const Model& model = hand_.model();
  const Data& d = st.data();
  for (size_t i = 0; i < contacts_.size(); ++i) {
    const RecoveryContact& c = contacts_[i];
    const int o = offsets_[i];
    const Vec4 x = d.A[c.joint] * homogeneous(c.local);
    const Vec3 n = d.A[c.joint].topLeftCorner<3, 3>() * c.normal;
    for (int k = c.joint; k >= 0; k = model.joints[k].parent) {
      if (row_mask_[k] == 0.0) continue;       // torque not matched: the row stays zero
      const Vec3 v = d.Z[k].topRows<3>() * x;  // ∂x/∂q_k
      switch (c.model) {
        case ContactModel::Normal: map_(k, o) = n.dot(v); break;
        case ContactModel::Force: map_.block<1, 3>(k, o) = v.transpose(); break;
        case ContactModel::Wrench:
          map_.block<1, 3>(k, o) = v.transpose();
          if (model.joints[k].type == JointType::Revolute) map_.block<1, 3>(k, o + 3) = omega_of(d.Z[k]).transpose();
          break;
      }
    }
  }
  return map_;
}

void ForceRecovery::setup_blocks() {
  // The block path needs: a root group (the finger of the root joint, e.g. the wrist) of ≤ kMaxRootRows
  // joints; every contact's ancestors in its own finger or the root group; blocks within the fixed sizes.
  const Model& model = hand_.model();
  const int root_finger = hand_.finger_of_joint(0);
  blocked_ = options_.finger_blocks && !options_.nonnegative;
  std::vector<int> block_of_finger(hand_.finger_names().size(), -1);
  for (int j = 0; j < model.nq; ++j)
    if (hand_.finger_of_joint(j) == root_finger) root_rows_.push_back(j);
  if (static_cast<int>(root_rows_.size()) > kMaxRootRows) blocked_ = false;
  for (size_t i = 0; i < contacts_.size() && blocked_; ++i) {
    const int f = hand_.finger_of_joint(contacts_[i].joint);
    for (int k = contacts_[i].joint; k >= 0; k = model.joints[k].parent)
      if (hand_.finger_of_joint(k) != f && hand_.finger_of_joint(k) != root_finger) blocked_ = false;
    const int w = width_of(contacts_[i].model);
    if (f == root_finger) {
      for (int c = 0; c < w; ++c) root_cols_.push_back(offsets_[i] + c);
      continue;
    }
    if (block_of_finger[f] < 0) {
      block_of_finger[f] = static_cast<int>(blocks_.size());
      blocks_.emplace_back();
      for (int j = 0; j < model.nq; ++j)
        if (hand_.finger_of_joint(j) == f) blocks_.back().rows.push_back(j);
    }
    for (int c = 0; c < w; ++c) blocks_[block_of_finger[f]].cols.push_back(offsets_[i] + c);
  }
  for (const FingerBlock& b : blocks_)
    if (static_cast<int>(b.rows.size()) > kMaxBlockRows || static_cast<int>(b.cols.size()) > kMaxBlockCols) blocked_ = false;
  if (!blocked_) {
    blocks_.clear();
    root_cols_.clear();
    return;
  }
  const int nw = static_cast<int>(root_rows_.size()), m = num_unknowns_;
  for (FingerBlock& b : blocks_) {
    b.B = MatX::Zero(static_cast<int>(b.rows.size()), static_cast<int>(b.cols.size()));
    b.svd.compute(b.B, Eigen::ComputeThinU | Eigen::ComputeFullV);  // sizes its workspace once
  }
  Cr_ = MatX::Zero(nw, m);
  C0_ = MatX::Zero(nw, m);
  sr_ = cr_ = br_ = yr_ = y0_ = VecX::Zero(m);
  gram0_ = woodbury_ = MatX::Identity(nw, nw);
  gram0_svd_.compute(gram0_, Eigen::ComputeFullU);  // size the decompositions' workspaces once
  ldlt0_.compute(woodbury_);
  tw_ = e_ = t_ = VecX::Zero(nw);
}

RecoveryReport ForceRecovery::solve(const HandStatics& st, const VecX& tau, VecX& x) {
  assert(tau.size() == hand_.nq() && x.size() == num_unknowns_);
  contact_map(st);
  tau_used_ = tau.cwiseProduct(row_mask_);
  RecoveryReport rep;
  rep.unknowns = num_unknowns_;
  if (options_.nonnegative) {
    solve_svd(tau_used_, x, rep);  // the rank and σ of the map, then NNLS
    solve_nnls(tau_used_, x, rep);
  } else if (blocked_) {
    solve_blocks(tau_used_, x, rep);
    if (options_.exact_singular_values) exact_sigmas(rep);
  } else {
    solve_svd(tau_used_, x, rep);
  }
  rep.determined = rep.rank == num_unknowns_;
  residual_.noalias() = tau_used_ - map_ * x;
  rep.worst_joint = worst_entry(residual_).first;
  rep.residual_norm = residual_.norm();
  rep.reproducible = rep.residual_norm <= options_.residual_tolerance * std::max(1.0, tau_used_.norm());
  return rep;
}

void ForceRecovery::exact_sigmas(RecoveryReport& rep) {
  svd_.compute(map_, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& s = svd_.singularValues();
  rep.sigma_max = s.size() ? s[0] : 0.0;
  rep.sigma_min = num_unknowns_ > s.size() ? 0.0 : s[s.size() - 1];
  rep.sigma_exact = true;
}

void ForceRecovery::solve_svd(const VecX& tau, VecX& x, RecoveryReport& rep) {
  exact_sigmas(rep);
  const auto& s = svd_.singularValues();
  const double cut = options_.rank_tolerance * rep.sigma_max;
  rep.rank = 0;
  for (int i = 0; i < s.size(); ++i) rep.rank += s[i] > cut && s[i] > 0.0 ? 1 : 0;
  // Minimum-norm least squares x = V_r Σ_r⁻¹ U_rᵀ τ: directions with σ ≈ 0 are left out, not divided by.
  utb_.noalias() = svd_.matrixU().transpose() * tau;
  for (int i = 0; i < utb_.size(); ++i) utb_[i] = i < rep.rank ? utb_[i] / s[i] : 0.0;
  x.noalias() = svd_.matrixV() * utb_;
}

void ForceRecovery::solve_blocks(const VecX& tau, VecX& x, RecoveryReport& rep) {
  // Notation of the class comment. Columns of C_r / C_0 and entries of s, c, y_r / y_0 are packed block
  // after block (then the palm's), in the order of blocks_.
  const int nw = static_cast<int>(root_rows_.size());
  double smax = 0.0;
  for (FingerBlock& b : blocks_) {
    for (int j = 0; j < b.B.cols(); ++j)
      for (int i = 0; i < b.B.rows(); ++i) b.B(i, j) = map_(b.rows[i], b.cols[j]);
    b.svd.compute(b.B, Eigen::ComputeThinU | Eigen::ComputeFullV);
    if (b.svd.singularValues().size()) smax = std::max(smax, b.svd.singularValues()[0]);
  }
  for (int c : root_cols_) {
    double n2 = 0.0;
    for (int r : root_rows_) n2 += map_(r, c) * map_(r, c);
    smax = std::max(smax, std::sqrt(n2));
  }
  const double cut = options_.rank_tolerance * smax;
  int nr = 0, n0 = 0;
  for (FingerBlock& b : blocks_) {
    const auto& sv = b.svd.singularValues();
    b.rank = 0;
    for (int i = 0; i < sv.size(); ++i) b.rank += sv[i] > cut && sv[i] > 0.0 ? 1 : 0;
    // columns beyond the rank (the null space of B_f) are left to the wrist rows below
    const auto& U = b.svd.matrixU();
    const auto& V = b.svd.matrixV();
    for (int i = 0; i < b.rank; ++i) {
      double ci = 0.0;
      for (int r = 0; r < b.B.rows(); ++r) ci += U(r, i) * tau[b.rows[r]];
      sr_[nr] = sv[i];
      cr_[nr] = ci;
      for (int w = 0; w < nw; ++w) {
        double v = 0.0;
        for (int j = 0; j < b.B.cols(); ++j) v += map_(root_rows_[w], b.cols[j]) * V(j, i);
        Cr_(w, nr) = v;
      }
      ++nr;
    }
    for (int i = b.rank; i < b.B.cols(); ++i, ++n0)
      for (int w = 0; w < nw; ++w) {
        double v = 0.0;
        for (int j = 0; j < b.B.cols(); ++j) v += map_(root_rows_[w], b.cols[j]) * V(j, i);
        C0_(w, n0) = v;
      }
  }
  for (int c : root_cols_) {
    for (int w = 0; w < nw; ++w) C0_(w, n0) = map_(root_rows_[w], c);
    ++n0;
  }
  for (int w = 0; w < nw; ++w) tw_[w] = tau[root_rows_[w]];
  // C_0 = P Λ Qᵀ through the eigen-decomposition of C_0 C_0ᵀ (nw × nw); rank d_0 by the same cut
  int d0 = 0;
  gram0_.noalias() = C0_.leftCols(n0) * C0_.leftCols(n0).transpose();
  gram0_svd_.compute(gram0_, Eigen::ComputeFullU);
  const auto& lam2 = gram0_svd_.singularValues();
  const auto& P = gram0_svd_.matrixU();
  for (int i = 0; i < nw; ++i) {
    const double l = std::sqrt(std::max(0.0, lam2[i]));
    if (l > cut && l > 0.0) ++d0;
    smax = std::max(smax, l);
  }
  // the kept directions are the first d0 (σ descending); P_D = I − P_r P_rᵀ applied as v − P_r (P_rᵀ v)
  auto project_out = [&](auto&& v) {
    for (int i = 0; i < d0; ++i) v -= P.col(i) * P.col(i).dot(v);
  };
  // (S² + C̃ᵀC̃) y_r = b with b = S c + C̃ᵀ τ̃ (C̃ = P_D C_r); Woodbury around the diagonal M = S²
  for (int j = 0; j < nr; ++j) project_out(Cr_.col(j));  // C̃ in place (C_r is not needed again)
  t_ = tw_;
  project_out(t_);
  for (int j = 0; j < nr; ++j) br_[j] = sr_[j] * cr_[j] + Cr_.col(j).dot(t_);
  woodbury_.setIdentity();
  t_.setZero();
  for (int j = 0; j < nr; ++j) {
    const double inv_m = 1.0 / (sr_[j] * sr_[j]);
    woodbury_.noalias() += inv_m * Cr_.col(j) * Cr_.col(j).transpose();
    t_.noalias() += (inv_m * br_[j]) * Cr_.col(j);
  }
  ldlt0_.compute(woodbury_);
  e_ = ldlt0_.solve(t_);  // (I + C̃ M⁻¹ C̃ᵀ)⁻¹ C̃ M⁻¹ b
  for (int j = 0; j < nr; ++j) yr_[j] = (br_[j] - Cr_.col(j).dot(e_)) / (sr_[j] * sr_[j]);
  // y_0 = C_0⁺ e = C_0ᵀ P_r Λ_r⁻² P_rᵀ e with e = τ_w − C_r y_r (C_r itself: C̃ was overwritten, so its
  // columns are recomputed from the blocks — nw·k_f multiply-adds each).
  e_ = tw_;
  {
    int k = 0;
    for (FingerBlock& b : blocks_) {
      const auto& V = b.svd.matrixV();
      for (int i = 0; i < b.rank; ++i, ++k)
        for (int w = 0; w < nw; ++w) {
          double v = 0.0;
          for (int j = 0; j < b.B.cols(); ++j) v += map_(root_rows_[w], b.cols[j]) * V(j, i);
          e_[w] -= v * yr_[k];
        }
    }
  }
  t_.setZero();
  for (int i = 0; i < d0; ++i) t_ += P.col(i) * (P.col(i).dot(e_) / lam2[i]);
  for (int j = 0; j < n0; ++j) y0_[j] = C0_.col(j).dot(t_);
  // back to the unknowns: x_f = V_r y_r + V_0 y_0 per finger, the palm's directly
  int kr = 0, k0 = 0;
  for (FingerBlock& b : blocks_) {
    const auto& V = b.svd.matrixV();
    for (int j = 0; j < b.B.cols(); ++j) {
      double v = 0.0;
      for (int i = 0; i < b.rank; ++i) v += V(j, i) * yr_[kr + i];
      for (int i = b.rank; i < b.B.cols(); ++i) v += V(j, i) * y0_[k0 + i - b.rank];
      x[b.cols[j]] = v;
    }
    kr += b.rank;
    k0 += static_cast<int>(b.B.cols()) - b.rank;
  }
  for (int c : root_cols_) x[c] = y0_[k0++];
  rep.rank = nr + d0;
  rep.sigma_max = smax;
  // σ_min: the smallest kept value when the map has full column rank; otherwise the smallest dropped one,
  // or 0 when fewer values were dropped than directions are missing
  double kept_min = std::numeric_limits<double>::infinity(), dropped_min = kept_min;
  int dropped = 0;
  for (const FingerBlock& b : blocks_) {
    const auto& sv = b.svd.singularValues();
    for (int i = 0; i < sv.size(); ++i) {
      if (i < b.rank) kept_min = std::min(kept_min, sv[i]);
      else dropped_min = std::min(dropped_min, sv[i]), ++dropped;
    }
  }
  for (int i = 0; i < nw; ++i) {
    const double l = std::sqrt(std::max(0.0, lam2[i]));
    if (i < d0) kept_min = std::min(kept_min, l);  // σ descending; past min(nw, n0) they are zero by rank
    else if (i < std::min(nw, n0)) dropped_min = std::min(dropped_min, l), ++dropped;
  }
  const int missing = num_unknowns_ - rep.rank;
  rep.sigma_min = missing == 0 ? (std::isfinite(kept_min) ? kept_min : 0.0) : (dropped >= missing ? dropped_min : 0.0);
  rep.sigma_exact = false;
}

void ForceRecovery::solve_nnls(const VecX& tau, VecX& x, RecoveryReport& rep) {
  rep.nonnegative = true;
  gram_.noalias() = map_.transpose() * map_;
  btb_.noalias() = map_.transpose() * tau;
  const NonnegativeLeastSquares::Result r = nnls_.solve(gram_, btb_, x, options_.max_nnls_iterations);
  rep.nnls_iterations = r.iterations;
  rep.nnls_converged = r.converged;
}

}  // namespace predyn::hand
