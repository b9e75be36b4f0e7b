#include "dynamics/nonnegative_least_squares.hpp"

#include <algorithm>
#include <cassert>

namespace predyn {

NonnegativeLeastSquares::NonnegativeLeastSquares(int n)
    : reduced_(Eigen::MatrixXd::Zero(n, n)),
      gradient_(Eigen::VectorXd::Zero(n)),
      z_(Eigen::VectorXd::Zero(n)),
      rhs_(Eigen::VectorXd::Zero(n)),
      passive_(Eigen::Matrix<bool, Eigen::Dynamic, 1>::Constant(n, false)),
      ldlt_(n) {}

NonnegativeLeastSquares::Result NonnegativeLeastSquares::solve(const Eigen::MatrixXd& gram, const Eigen::VectorXd& g,
                                                               Eigen::VectorXd& x, int max_iterations) {
  const int m = size();
  assert(gram.rows() == m && gram.cols() == m && g.size() == m && x.size() == m);
  const double scale = std::max({1.0, gram.diagonal().maxCoeff(), g.cwiseAbs().maxCoeff()});
  const double tol = 1e-13 * scale * m;
  Result res;
  x.setZero();
  passive_.setConstant(false);
  for (int it = 0; it < max_iterations; ++it) {
    res.iterations = it + 1;
    gradient_.noalias() = g - gram * x;
    int t = -1;
    double best = tol;
    for (int i = 0; i < m; ++i)
      if (!passive_[i] && gradient_[i] > best) {
        best = gradient_[i];
        t = i;
      }
    if (t < 0) {
      res.converged = true;
      break;
    }
    passive_[t] = true;
    for (int inner = 0; inner <= m; ++inner) {
      for (int i = 0; i < m; ++i)
        for (int k = 0; k < m; ++k) reduced_(i, k) = (passive_[i] && passive_[k]) ? gram(i, k) : (i == k ? 1.0 : 0.0);
      for (int i = 0; i < m; ++i) rhs_[i] = passive_[i] ? g[i] : 0.0;
      ldlt_.compute(reduced_);
      z_ = ldlt_.solve(rhs_);
      bool feasible = true;
      for (int i = 0; i < m; ++i) feasible = feasible && (!passive_[i] || z_[i] > 0.0);
      if (feasible) {
        x = z_;
        break;
      }
      double alpha = 1.0;
      for (int i = 0; i < m; ++i)
        if (passive_[i] && z_[i] <= 0.0) alpha = std::min(alpha, x[i] / (x[i] - z_[i]));
      for (int i = 0; i < m; ++i) {
        x[i] += alpha * (z_[i] - x[i]);
        if (passive_[i] && x[i] <= 1e-15 * scale) {
          passive_[i] = false;
          x[i] = 0.0;
        }
      }
    }
  }
  return res;
}

}  // namespace predyn
