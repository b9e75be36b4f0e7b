#include "ocp/terms.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace predyn::ocp {

LinearTerm::LinearTerm(MatX A, VecX b, std::vector<std::string> names)
    : A_(std::move(A)), b_(std::move(b)), names_(std::move(names)) {
  if (b_.size() != A_.rows())
    throw std::invalid_argument(fmt::format("linear term: A has {} rows but b has {} entries", A_.rows(), b_.size()));
}

std::string LinearTerm::output_name(int r) const {
  return r < static_cast<int>(names_.size()) ? names_[r] : std::to_string(r);
}

std::shared_ptr<LinearTerm> LinearTerm::difference(int n, const std::vector<int>& components, const VecX& offset,
                                                   std::vector<std::string> names) {
  const int m = static_cast<int>(components.size());
  if (offset.size() != m)
    throw std::invalid_argument(fmt::format("difference term: {} components but {} offsets", m, offset.size()));
  MatX A = MatX::Zero(m, 2 * n);
  for (int i = 0; i < m; ++i) {
    if (components[i] < 0 || components[i] >= n)
      throw std::invalid_argument(fmt::format("difference term: component {} out of range [0, {})", components[i], n));
    A(i, components[i]) = 1.0;
    A(i, n + components[i]) = -1.0;
  }
  return std::make_shared<LinearTerm>(A, -offset, std::move(names));
}

std::shared_ptr<LinearTerm> LinearTerm::identity(int n, std::vector<std::string> names) {
  return std::make_shared<LinearTerm>(MatX::Identity(n, n), VecX::Zero(n), std::move(names));
}

WeightedSquaresTerm::WeightedSquaresTerm(VecX weights, VecX reference) : w_(std::move(weights)), r_(std::move(reference)) {
  if (r_.size() == 0) r_ = VecX::Zero(w_.size());
  if (r_.size() != w_.size()) throw std::invalid_argument("weighted squares term: weights and reference sizes differ");
}

void WeightedSquaresTerm::evaluate(ConstVec in, OutVec out) {
  out[0] = (w_.array() * (in - r_).array().square()).sum();
}

void WeightedSquaresTerm::jacobian(ConstVec in, OutVec out, OutMat J) {
  evaluate(in, out);
  J.row(0) = (2.0 * w_.array() * (in - r_).array()).matrix().transpose();
}

AffineOfTerm::AffineOfTerm(std::shared_ptr<Term> inner, MatX A, VecX b, std::vector<std::string> names)
    : inner_(std::move(inner)), A_(std::move(A)), b_(std::move(b)), names_(std::move(names)) {
  if (A_.cols() != inner_->num_outputs() || b_.size() != A_.rows())
    throw std::invalid_argument(fmt::format("affine map of '{}': A is {}x{} and b has {} entries for {} inner outputs",
                                            inner_->type(), A_.rows(), A_.cols(), b_.size(), inner_->num_outputs()));
  f_ = VecX::Zero(inner_->num_outputs());
  J_ = MatX::Zero(inner_->num_outputs(), inner_->num_inputs());
}

void AffineOfTerm::evaluate(ConstVec in, OutVec out) {
  inner_->evaluate(in, f_);
  out = b_;
  out.noalias() += A_ * f_;
}

void AffineOfTerm::jacobian(ConstVec in, OutVec out, OutMat J) {
  J_.setZero();
  inner_->jacobian(in, f_, J_);
  out = b_;
  out.noalias() += A_ * f_;
  J.noalias() = A_ * J_;
}

Pattern AffineOfTerm::pattern() const {
  const Pattern ip = inner_->pattern();
  Pattern p = Pattern::Constant(A_.rows(), ip.cols(), false);
  for (int r = 0; r < A_.rows(); ++r)
    for (int k = 0; k < A_.cols(); ++k)
      if (A_(r, k) != 0.0) p.row(r) = p.row(r).array() || ip.row(k).array();
  return p;
}

std::string AffineOfTerm::output_name(int r) const {
  return r < static_cast<int>(names_.size()) ? names_[r] : std::to_string(r);
}

void convex_hull_halfplanes(const std::vector<Eigen::Vector2d>& pts, MatX& A, VecX& c) {
  if (pts.size() < 3) throw std::invalid_argument(fmt::format("convex hull of {} points is degenerate", pts.size()));
  // Andrew's monotone chain, counter-clockwise hull; an edge p→q has its interior on the left.
  std::vector<Eigen::Vector2d> p = pts;
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 1e-12) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 1e-12) --k;
    h[k++] = p[i];
  }
  h.resize(k > 0 ? k - 1 : 0);
  if (h.size() < 3) throw std::invalid_argument(fmt::format("convex hull of {} points is degenerate", pts.size()));
  A.resize(static_cast<int>(h.size()), 2);
  c.resize(static_cast<int>(h.size()));
  for (size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d e = h[(i + 1) % h.size()] - h[i];
    const Eigen::Vector2d outward(e.y(), -e.x());  // right of the edge: outside a counter-clockwise hull
    A.row(static_cast<int>(i)) = outward.normalized().transpose();
    c[static_cast<int>(i)] = A.row(static_cast<int>(i)).dot(h[i]);
  }
}

SumOfSquaresTerm::SumOfSquaresTerm(std::shared_ptr<Term> inner, VecX weights)
    : inner_(std::move(inner)), w_(std::move(weights)) {
  const int m = inner_->num_outputs();
  if (w_.size() == 1 && m > 1) w_ = VecX::Constant(m, w_[0]);
  if (w_.size() != m)
    throw std::invalid_argument(fmt::format("sum of squares of '{}': {} weights for {} outputs", inner_->type(),
                                            w_.size(), m));
  f_ = wf_ = VecX::Zero(m);
  J_ = MatX::Zero(m, inner_->num_inputs());
}

void SumOfSquaresTerm::evaluate(ConstVec in, OutVec out) {
  inner_->evaluate(in, f_);
  out[0] = (w_.array() * f_.array().square()).sum();
}

void SumOfSquaresTerm::jacobian(ConstVec in, OutVec out, OutMat J) {
  J_.setZero();
  inner_->jacobian(in, f_, J_);
  out[0] = (w_.array() * f_.array().square()).sum();
  wf_ = 2.0 * w_.cwiseProduct(f_);  // a plain vector, so the product below needs no temporary
  J.row(0).noalias() = wf_.transpose() * J_;
}

EpigraphTerm::EpigraphTerm(std::shared_ptr<Term> inner, VecX weights, VecX lower_weights, int constraint_rows)
    : inner_(std::move(inner)), c_(constraint_rows), w_(std::move(weights)), wl_(std::move(lower_weights)) {
  if (c_ < 0 || c_ >= inner_->num_outputs())
    throw std::invalid_argument(fmt::format("epigraph of '{}': {} constraint rows of {} outputs", inner_->type(), c_,
                                            inner_->num_outputs()));
  const int m = inner_->num_outputs() - c_;
  if (w_.size() == 1 && m > 1) w_ = VecX::Constant(m, w_[0]);
  if (wl_.size() == 0) wl_ = w_;
  if (wl_.size() == 1 && m > 1) wl_ = VecX::Constant(m, wl_[0]);
  if (w_.size() != m || wl_.size() != m)
    throw std::invalid_argument(fmt::format("epigraph of '{}': {} and {} weights for {} outputs", inner_->type(),
                                            w_.size(), wl_.size(), m));
  f_ = VecX::Zero(inner_->num_outputs());
  J_ = MatX::Zero(inner_->num_outputs(), inner_->num_inputs());
}

void EpigraphTerm::evaluate(ConstVec in, OutVec out) {
  const int n = inner_->num_inputs(), m = inner_->num_outputs() - c_;
  inner_->evaluate(in.head(n), f_);
  const double z = in[n];
  out.head(c_) = f_.head(c_);
  out.segment(c_, m) = w_.cwiseProduct(f_.tail(m)).array() - z;
  out.tail(m) = wl_.cwiseProduct(f_.tail(m)).array() + z;
}

void EpigraphTerm::jacobian(ConstVec in, OutVec out, OutMat J) {
  const int n = inner_->num_inputs(), m = inner_->num_outputs() - c_;
  J_.setZero();
  inner_->jacobian(in.head(n), f_, J_);
  const double z = in[n];
  out.head(c_) = f_.head(c_);
  out.segment(c_, m) = w_.cwiseProduct(f_.tail(m)).array() - z;
  out.tail(m) = wl_.cwiseProduct(f_.tail(m)).array() + z;
  J.topLeftCorner(c_, n) = J_.topRows(c_);
  J.col(n).head(c_).setZero();
  J.block(c_, 0, m, n) = w_.asDiagonal() * J_.bottomRows(m);
  J.bottomLeftCorner(m, n) = wl_.asDiagonal() * J_.bottomRows(m);
  J.col(n).segment(c_, m).setConstant(-1.0);
  J.col(n).tail(m).setConstant(1.0);
}

Pattern EpigraphTerm::pattern() const {
  const int n = inner_->num_inputs(), m = inner_->num_outputs() - c_;
  Pattern p = Pattern::Constant(c_ + 2 * m, n + 1, true);
  const Pattern ip = inner_->pattern();
  p.topLeftCorner(c_, n) = ip.topRows(c_);
  p.col(n).head(c_).setConstant(false);
  p.block(c_, 0, m, n) = ip.bottomRows(m);
  p.bottomLeftCorner(m, n) = ip.bottomRows(m);
  return p;
}

std::vector<bool> EpigraphTerm::linear_inputs() const {
  std::vector<bool> lin = inner_->linear_inputs();
  lin.resize(inner_->num_inputs(), false);
  lin.push_back(true);  // the bound z enters linearly
  return lin;
}

std::string EpigraphTerm::output_name(int r) const {
  if (r < c_) return inner_->output_name(r);
  const int m = inner_->num_outputs() - c_, e = r - c_;
  return fmt::format("{} {}", inner_->output_name(c_ + e % m), e < m ? "upper" : "lower");
}

CollocationDefect::CollocationDefect(std::shared_ptr<Term> ode, int nx, int nu, int intervals, bool hs,
                                     double fixed_duration)
    : ode_(std::move(ode)), nx_(nx), nu_(nu), N_(intervals), points_(hs ? 3 : 2), hs_(hs), fixed_T_(fixed_duration) {
  for (int i = 0; i < points_; ++i) {
    f_.push_back(VecX::Zero(nx));
    Jf_.push_back(MatX::Zero(nx, nx + nu));
  }
}

void CollocationDefect::evaluate(ConstVec in, OutVec out) {
  const int s = nx_ + nu_;
  for (int i = 0; i < points_; ++i) ode_->evaluate(in.segment(i * s, s), f_[i]);
  const double h = (fixed_T_ > 0 ? fixed_T_ : in[points_ * s]) / N_;
  const auto xk = in.segment(0, nx_);
  if (!hs_) {
    const auto x1 = in.segment(s, nx_);
    out = x1 - xk - 0.5 * h * (f_[0] + f_[1]);
    return;
  }
  const auto xm = in.segment(s, nx_), x1 = in.segment(2 * s, nx_);
  out.head(nx_) = xm - 0.5 * (xk + x1) - h / 8.0 * (f_[0] - f_[2]);
  out.tail(nx_) = x1 - xk - h / 6.0 * (f_[0] + 4.0 * f_[1] + f_[2]);
}

void CollocationDefect::jacobian(ConstVec in, OutVec out, OutMat J) {
  const int s = nx_ + nu_;
  for (int i = 0; i < points_; ++i) {
    Jf_[i].setZero();
    ode_->jacobian(in.segment(i * s, s), f_[i], Jf_[i]);
  }
  const bool freeT = fixed_T_ <= 0;
  const double T = freeT ? in[points_ * s] : fixed_T_, h = T / N_;
  const auto I = MatX::Identity(nx_, nx_);
  J.setZero();
  const auto xk = in.segment(0, nx_);
  if (!hs_) {
    const auto x1 = in.segment(s, nx_);
    out = x1 - xk - 0.5 * h * (f_[0] + f_[1]);
    J.block(0, 0, nx_, s) = -0.5 * h * Jf_[0];
    J.block(0, 0, nx_, nx_) -= I;
    J.block(0, s, nx_, s) = -0.5 * h * Jf_[1];
    J.block(0, s, nx_, nx_) += I;
    if (freeT) J.col(2 * s) = -0.5 / N_ * (f_[0] + f_[1]);
    return;
  }
  const auto xm = in.segment(s, nx_), x1 = in.segment(2 * s, nx_);
  out.head(nx_) = xm - 0.5 * (xk + x1) - h / 8.0 * (f_[0] - f_[2]);
  out.tail(nx_) = x1 - xk - h / 6.0 * (f_[0] + 4.0 * f_[1] + f_[2]);
  // interpolation rows
  J.block(0, 0, nx_, s) = -h / 8.0 * Jf_[0];
  J.block(0, 0, nx_, nx_) -= 0.5 * I;
  J.block(0, s, nx_, nx_) += I;
  J.block(0, 2 * s, nx_, s) = h / 8.0 * Jf_[2];
  J.block(0, 2 * s, nx_, nx_) -= 0.5 * I;
  // Simpson rows
  J.block(nx_, 0, nx_, s) = -h / 6.0 * Jf_[0];
  J.block(nx_, 0, nx_, nx_) -= I;
  J.block(nx_, s, nx_, s) = -4.0 * h / 6.0 * Jf_[1];
  J.block(nx_, 2 * s, nx_, s) = -h / 6.0 * Jf_[2];
  J.block(nx_, 2 * s, nx_, nx_) += I;
  if (freeT) {
    J.col(3 * s).head(nx_) = -1.0 / (8.0 * N_) * (f_[0] - f_[2]);
    J.col(3 * s).tail(nx_) = -1.0 / (6.0 * N_) * (f_[0] + 4.0 * f_[1] + f_[2]);
  }
}

std::string CollocationDefect::output_name(int r) const {
  if (!hs_) return fmt::format("x[{}]", r);
  return fmt::format("{} x[{}]", r < nx_ ? "midpoint" : "simpson", r % nx_);
}

void BrachistochroneOde::evaluate(ConstVec in, OutVec out) {
  const double v = in[2], th = in[3];
  out << v * std::sin(th), -v * std::cos(th), g_ * std::cos(th);
}

void BrachistochroneOde::jacobian(ConstVec in, OutVec out, OutMat J) {
  evaluate(in, out);
  const double v = in[2], th = in[3], s = std::sin(th), c = std::cos(th);
  J.setZero();
  J(0, 2) = s;
  J(0, 3) = v * c;
  J(1, 2) = -c;
  J(1, 3) = v * s;
  J(2, 3) = -g_ * s;
}

Pattern BrachistochroneOde::pattern() const {
  Pattern p = Pattern::Constant(3, 4, false);
  p(0, 2) = p(0, 3) = p(1, 2) = p(1, 3) = p(2, 3) = true;
  return p;
}

void DoubleIntegratorOde::jacobian(ConstVec in, OutVec out, OutMat J) {
  evaluate(in, out);
  J.setZero();
  J.rightCols(2 * n_).setIdentity();
}

Pattern DoubleIntegratorOde::pattern() const {
  Pattern p = Pattern::Constant(2 * n_, 3 * n_, false);
  for (int i = 0; i < 2 * n_; ++i) p(i, n_ + i) = true;
  return p;
}

// ---- clones for the Hessian's second thread: the wrapper copied, its inner term cloned ----
namespace {
template <class Wrapper>
std::shared_ptr<Term> clone_wrapper(const Wrapper& self, std::shared_ptr<Term> Wrapper::*inner) {
  std::shared_ptr<Term> c = (self.*inner)->clone();
  if (!c) return nullptr;
  auto copy = std::make_shared<Wrapper>(self);
  (*copy).*inner = std::move(c);
  return copy;
}
}  // namespace

std::shared_ptr<Term> AffineOfTerm::clone() const { return clone_wrapper(*this, &AffineOfTerm::inner_); }
std::shared_ptr<Term> SumOfSquaresTerm::clone() const { return clone_wrapper(*this, &SumOfSquaresTerm::inner_); }
std::shared_ptr<Term> EpigraphTerm::clone() const { return clone_wrapper(*this, &EpigraphTerm::inner_); }
std::shared_ptr<Term> CollocationDefect::clone() const { return clone_wrapper(*this, &CollocationDefect::ode_); }

}  // namespace predyn::ocp
