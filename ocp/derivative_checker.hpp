#pragma once
/// @file derivative_checker.hpp
/// The library's one finite-difference checker (in the spirit of Crocoddyl's numdiff): compares an
/// analytic Jacobian with central differences and checks the declared sparsity pattern. Every
/// derivative in predyn is registered as a `DifferentiableFunction` and checked by this code — in the
/// tests, in `predyn check-gradients`, and for whole NLPs.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

namespace predyn {

using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;
using Pattern = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>;

/// f: R^nx → R^nf with its analytic Jacobian. `value` and `jacobian` write into caller-owned,
/// correctly sized outputs (no allocation when the implementation is allocation-free).
struct DifferentiableFunction {
  std::string name;
  int nx = 0, nf = 0;
  std::function<void(const VecX& x, VecX& f)> value;
  std::function<void(const VecX& x, MatX& J)> jacobian;
  /// Structural non-zeros (nf × nx); empty means dense. An analytic entry outside the pattern must
  /// be exactly zero and a numeric entry outside it must be below the noise level.
  Pattern pattern;
  /// Names and widths of column blocks (e.g. {"q", n}, {"qd", n}, {"qdd", n}); empty = one block "x".
  std::vector<std::pair<std::string, int>> column_blocks;
};

struct DerivativeCheckOptions {
  double rel_tol = 1e-6;  ///< relative tolerance on each entry
  double abs_tol = 1e-6;  ///< absolute floor, scaled by max(1, largest |J| entry of the block)
  /// Step h_j = step_factor · ∛ε · max(1, |x_j|): balances truncation (∝ h²) and round-off (∝ ε/h).
  double step_factor = 1.0;
};

/// One column block of one function: the worst entry and the first sparsity violation.
struct BlockReport {
  std::string function, block;
  int rows = 0, cols = 0;
  double worst_ratio = 0.0;  ///< max |a − n| / (rel_tol · max(|a|,|n|) + abs floor); ≤ 1 passes
  double worst_abs_error = 0.0;
  int worst_row = -1, worst_col = -1;
  double worst_analytic = 0.0, worst_numeric = 0.0;
  int sparsity_violations = 0;
  int sparsity_row = -1, sparsity_col = -1;
  double sparsity_value = 0.0;
  bool passed() const { return worst_ratio <= 1.0 && sparsity_violations == 0; }
};

/// Checks f's Jacobian at x. Returns one report per column block.
std::vector<BlockReport> check_derivatives(const DifferentiableFunction& f, const VecX& x,
                                           const DerivativeCheckOptions& options = {});

/// Central-difference Jacobian (nf × nx) of f at x, with the checker's step rule.
MatX finite_difference_jacobian(const DifferentiableFunction& f, const VecX& x, double step_factor = 1.0);

/// A fixed-width table of reports, one line per block (for the CLI and test failure messages).
std::string format_reports(const std::vector<BlockReport>& reports);

}  // namespace predyn
