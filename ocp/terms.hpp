#pragma once
/// @file terms.hpp
/// Generic terms of the optimal-control layer (no humans here): affine maps, weighted sums of
/// squares, the min-max epigraph wrapper, collocation defects and the second-order kinematic ODE.

#include <memory>
#include <vector>

#include "ocp/term.hpp"

namespace predyn::ocp {

/// out = A in + b. Covers identities, differences with offsets (continuity, periodicity with
/// exceptions: leave the excepted rows out of A), selections and boundary values.
class LinearTerm final : public Term {
 public:
  LinearTerm(MatX A, VecX b, std::vector<std::string> row_names = {});
  std::string type() const override { return "linear"; }
  std::shared_ptr<Term> clone() const override { return std::make_shared<LinearTerm>(*this); }
  int num_inputs() const override { return static_cast<int>(A_.cols()); }
  int num_outputs() const override { return static_cast<int>(A_.rows()); }
  void evaluate(ConstVec in, OutVec out) override {
    out = b_;
    out.noalias() += A_ * in;  // (A in + b in one expression would evaluate A in into a temporary)
  }
  void jacobian(ConstVec in, OutVec out, OutMat J) override {
    evaluate(in, out);
    J = A_;
  }
  Pattern pattern() const override { return A_.array() != 0.0; }
  bool is_affine() const override { return true; }
  std::string output_name(int r) const override;

  /// a − b − offset over the selected components of two n-vectors (inputs [a; b]).
  static std::shared_ptr<LinearTerm> difference(int n, const std::vector<int>& components, const VecX& offset,
                                                std::vector<std::string> names = {});
  /// out = in (n values).
  static std::shared_ptr<LinearTerm> identity(int n, std::vector<std::string> names = {});

 private:
  MatX A_;
  VecX b_;
  std::vector<std::string> names_;
};

/// out = Σ_i w_i (in_i − r_i)²  (scalar; e.g. ∫ uᵀu dt with w = 1, r = 0).
class WeightedSquaresTerm final : public Term {
 public:
  explicit WeightedSquaresTerm(VecX weights, VecX reference = VecX());
  std::string type() const override { return "weighted_squares"; }
  std::shared_ptr<Term> clone() const override { return std::make_shared<WeightedSquaresTerm>(*this); }
  int num_inputs() const override { return static_cast<int>(w_.size()); }
  int num_outputs() const override { return 1; }
  void evaluate(ConstVec in, OutVec out) override;
  void jacobian(ConstVec in, OutVec out, OutMat J) override;

 private:
  VecX w_, r_;
};

/// out = A f(in) + b of an inner term f (e.g. a point inside a convex polygon: the polygon's
/// half-planes A z ≤ −b applied to the ZMP term).
class AffineOfTerm final : public Term {
 public:
  AffineOfTerm(std::shared_ptr<Term> inner, MatX A, VecX b, std::vector<std::string> row_names = {});
  std::string type() const override { return "affine(" + inner_->type() + ")"; }
  std::shared_ptr<Term> clone() const override;  ///< with a clone of the inner term (null if it has none)
  int num_inputs() const override { return inner_->num_inputs(); }
  int num_outputs() const override { return static_cast<int>(A_.rows()); }
  void evaluate(ConstVec in, OutVec out) override;
  void jacobian(ConstVec in, OutVec out, OutMat J) override;
  Pattern pattern() const override;
  bool is_affine() const override { return inner_->is_affine(); }
  std::string output_name(int r) const override;
  std::vector<bool> linear_inputs() const override { return inner_->linear_inputs(); }

 private:
  std::shared_ptr<Term> inner_;
  MatX A_;
  VecX b_, f_;
  MatX J_;
  std::vector<std::string> names_;
};

/// Half-planes of the convex hull of 2D points: rows (a_i, c_i) with a_i · p ≤ c_i inside.
/// Throws std::invalid_argument when the hull is degenerate (fewer than 3 non-collinear points).
void convex_hull_halfplanes(const std::vector<Eigen::Vector2d>& points, MatX& A, VecX& c);

/// out = Σ_i w_i f_i(in)² of an inner term f (e.g. ∫ τᵀτ dt with f = joint torques).
class SumOfSquaresTerm final : public Term {
 public:
  SumOfSquaresTerm(std::shared_ptr<Term> inner, VecX weights);
  std::string type() const override { return "sum_of_squares(" + inner_->type() + ")"; }
  std::shared_ptr<Term> clone() const override;  ///< with a clone of the inner term (null if it has none)
  int num_inputs() const override { return inner_->num_inputs(); }
  int num_outputs() const override { return 1; }
  void evaluate(ConstVec in, OutVec out) override;
  void jacobian(ConstVec in, OutVec out, OutMat J) override;

 private:
  std::shared_ptr<Term> inner_;
  VecX w_, f_, wf_;
  MatX J_;
};

/// Wraps f (m outputs) with the epigraph bound z (last input): outputs [w⁺∘f − z; w⁻∘f + z], bounded
/// by the layer as (−∞, 0] and [0, ∞), i.e. −z ≤ w⁻_i f_i and w⁺_i f_i ≤ z. Equal weights give
/// |w_i f_i| ≤ z; different ones normalize asymmetric limits (w⁺ = 1/τ_max, w⁻ = 1/|τ_min|).
/// With `constraint_rows` = c > 0 the first c outputs of f are passed through unchanged, ahead of
/// the epigraph rows of the other m − c (outputs [f_1..c; w⁺∘f_c+1..m − z; w⁻∘f_c+1..m + z]): a
/// constraint computed with the same evaluation, e.g. the unactuated rows of the equations of
/// motion next to the actuated rows' torques, so the dynamics are evaluated once for both.
class EpigraphTerm final : public Term {
 public:
  EpigraphTerm(std::shared_ptr<Term> inner, VecX weights, VecX lower_weights = VecX(), int constraint_rows = 0);
  std::string type() const override { return "epigraph(" + inner_->type() + ")"; }
  std::shared_ptr<Term> clone() const override;  ///< with a clone of the inner term (null if it has none)
  int num_inputs() const override { return inner_->num_inputs() + 1; }
  int num_outputs() const override { return c_ + 2 * (inner_->num_outputs() - c_); }
  void evaluate(ConstVec in, OutVec out) override;
  void jacobian(ConstVec in, OutVec out, OutMat J) override;
  Pattern pattern() const override;
  std::string output_name(int r) const override;
  std::vector<bool> linear_inputs() const override;

 private:
  std::shared_ptr<Term> inner_;
  int c_ = 0;
  VecX w_, wl_, f_;
  MatX J_;
};

/// Collocation defects of one interval for ẋ = f(x, u), step h = T / N.
///  trapezoidal (inputs x_k, u_k, x_k+1, u_k+1 [, T]):  x_k+1 − x_k − h/2 (f_k + f_k+1)
///  Hermite–Simpson, separated form (inputs x_k, u_k, x_m, u_m, x_k+1, u_k+1 [, T]):
///     x_m − (x_k + x_k+1)/2 − h/8 (f_k − f_k+1)   and   x_k+1 − x_k − h/6 (f_k + 4 f_m + f_k+1)
/// `fixed_duration` < 0 means T is the last input.
class CollocationDefect final : public Term {
 public:
  CollocationDefect(std::shared_ptr<Term> ode, int nx, int nu, int intervals, bool hermite_simpson,
                    double fixed_duration);
  std::string type() const override { return hs_ ? "hermite_simpson_defect" : "trapezoidal_defect"; }
  std::shared_ptr<Term> clone() const override;  ///< with a clone of the inner term (null if it has none)
  int num_inputs() const override { return points_ * (nx_ + nu_) + (fixed_T_ < 0 ? 1 : 0); }
  int num_outputs() const override { return hs_ ? 2 * nx_ : nx_; }
  void evaluate(ConstVec in, OutVec out) override;
  void jacobian(ConstVec in, OutVec out, OutMat J) override;
  bool is_affine() const override { return ode_->is_affine() && fixed_T_ > 0; }
  std::string output_name(int r) const override;

 private:
  std::shared_ptr<Term> ode_;
  int nx_, nu_, N_, points_;
  bool hs_;
  double fixed_T_;
  std::vector<VecX> f_;
  std::vector<MatX> Jf_;
};

/// The brachistochrone: a bead sliding without friction, x = (x, y, v), u = θ measured from the
/// downward vertical: ẋ = v sin θ, ẏ = −v cos θ, v̇ = g cos θ.
class BrachistochroneOde final : public Term {
 public:
  explicit BrachistochroneOde(double g) : g_(g) {}
  std::string type() const override { return "brachistochrone"; }
  std::shared_ptr<Term> clone() const override { return std::make_shared<BrachistochroneOde>(*this); }
  int num_inputs() const override { return 4; }
  int num_outputs() const override { return 3; }
  void evaluate(ConstVec in, OutVec out) override;
  void jacobian(ConstVec in, OutVec out, OutMat J) override;
  Pattern pattern() const override;

 private:
  double g_;
};

/// ẋ = f(x, u) of the second-order kinematic chain: x = (q, v), u = a  →  (v, a).
class DoubleIntegratorOde final : public Term {
 public:
  explicit DoubleIntegratorOde(int n) : n_(n) {}
  std::string type() const override { return "double_integrator"; }
  std::shared_ptr<Term> clone() const override { return std::make_shared<DoubleIntegratorOde>(*this); }
  int num_inputs() const override { return 3 * n_; }
  int num_outputs() const override { return 2 * n_; }
  void evaluate(ConstVec in, OutVec out) override { out = in.tail(2 * n_); }
  void jacobian(ConstVec in, OutVec out, OutMat J) override;
  Pattern pattern() const override;
  bool is_affine() const override { return true; }

 private:
  int n_;
};

}  // namespace predyn::ocp
