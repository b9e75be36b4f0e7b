#pragma once
/// @file nonnegative_least_squares.hpp
/// Non-negative least squares, min ‖B x − y‖² subject to x ≥ 0, by the Lawson–Hanson active-set
/// method, in Gram form (G = BᵀB, g = Bᵀy), with all workspace allocated once. Used where contact
/// forces must push: the hand's normal magnitudes (hand.hpp) and the walk's ground forces as
/// non-negative combinations of friction-pyramid edges (problems/walking/walk.cpp).

#include <Eigen/Dense>

namespace predyn {

class NonnegativeLeastSquares {
 public:
  struct Result {
    int iterations = 0;
    bool converged = false;  ///< the KKT conditions hold: no zero variable has a positive gradient
  };

  /// Workspace for n unknowns.
  explicit NonnegativeLeastSquares(int n);
  int size() const { return static_cast<int>(gradient_.size()); }

  /// Solves for x (size n) from the Gram matrix G (n × n, symmetric positive semi-definite) and
  /// g = Bᵀy. A variable whose row and column of G and entry of g are zero stays zero, so a caller
  /// with fewer unknowns pads to the workspace size. Allocation-free.
  ///
  /// Lawson–Hanson: x = 0, P = ∅; while some i ∉ P has w_i = (g − G x)_i > 0, move the largest into
  /// P and solve G_PP z_P = g_P (z = 0 off P); while z is not positive on P, step x toward z until a
  /// variable of P reaches zero and drop it from P. The subproblem is solved at full size with
  /// identity rows for the variables off P, so nothing is resized.
  Result solve(const Eigen::MatrixXd& gram, const Eigen::VectorXd& g, Eigen::VectorXd& x, int max_iterations = 200);

 private:
  Eigen::MatrixXd reduced_;
  Eigen::VectorXd gradient_, z_, rhs_;
  Eigen::Matrix<bool, Eigen::Dynamic, 1> passive_;
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
};

}  // namespace predyn
