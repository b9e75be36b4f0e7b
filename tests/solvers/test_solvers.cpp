// solvers/: every adapter on small NLPs with known analytic optima (Hock–Schittkowski 71, an
// equality-constrained QP with a closed-form solution, Rosenbrock with an active bound, a disk
// with inequality constraints in both directions), plus the failure paths: unsupported problems,
// infeasibility, limits, throwing evaluations, option errors, and output suppression.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "ocp/derivative_checker.hpp"
#include "ocp/nlp.hpp"
#include "solvers/solver.hpp"

using namespace predyn;
using ocp::ConstVecRef;
using ocp::VecRef;
using solvers::SolveResult;
using solvers::SolverOptions;
using solvers::SolveStatus;

namespace {

/// Base for the test problems: keeps the sparsity and counts every evaluation.
class TestNlp : public ocp::Nlp {
 public:
  int num_variables() const override { return n_; }
  int num_constraints() const override { return m_; }
  const ocp::Triplets& jacobian_structure() const override { return jac_; }
  const ocp::Triplets& hessian_structure() const override { return hess_; }
  bool has_hessian() const override { return true; }

  double objective(ConstVecRef x) final {
    ++counts.objective;
    return f(x);
  }
  void objective_gradient(ConstVecRef x, VecRef out) final {
    ++counts.gradient;
    grad(x, out);
  }
  void constraints(ConstVecRef x, VecRef out) final {
    ++counts.constraints;
    g(x, out);
  }
  void jacobian_values(ConstVecRef x, VecRef out) final {
    ++counts.jacobian;
    jac(x, out);
  }
  void hessian_values(ConstVecRef x, double sigma, ConstVecRef lambda, VecRef out) final {
    ++counts.hessian;
    hess(x, sigma, lambda, out);
  }

 protected:
  virtual double f(ConstVecRef x) = 0;
  virtual void grad(ConstVecRef x, VecRef out) = 0;
  virtual void g(ConstVecRef, VecRef) {}
  virtual void jac(ConstVecRef, VecRef) {}
  virtual void hess(ConstVecRef x, double sigma, ConstVecRef lambda, VecRef out) = 0;
  void add_jac(int r, int c) { jac_.rows.push_back(r), jac_.cols.push_back(c); }
  void add_hess(int r, int c) { hess_.rows.push_back(r), hess_.cols.push_back(c); }

  int n_ = 0, m_ = 0;
  ocp::Triplets jac_, hess_;
};

/// Hock–Schittkowski 71: min x0 x3 (x0+x1+x2) + x2, x0x1x2x3 ≥ 25, Σx² = 40, 1 ≤ x ≤ 5.
class Hs71 : public TestNlp {
 public:
  static constexpr double kOptimum = 17.0140173;
  static ocp::VecX solution() { return (ocp::VecX(4) << 1.0, 4.74299963, 3.82114998, 1.37940829).finished(); }

  Hs71() {
    n_ = 4, m_ = 2;
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 4; ++c) add_jac(r, c);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c <= r; ++c) add_hess(r, c);
  }
  void bounds(VecRef xl, VecRef xu, VecRef gl, VecRef gu) const override {
    xl.setConstant(1.0), xu.setConstant(5.0);
    gl << 25.0, 40.0;
    gu << INFINITY, 40.0;
  }
  void initial_guess(VecRef x0) const override { x0 << 1.0, 5.0, 5.0, 1.0; }
  std::string constraint_name(int i) const override { return i == 0 ? "product>=25" : "sumsq=40"; }

 protected:
  double f(ConstVecRef x) override { return x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]; }
  void grad(ConstVecRef x, VecRef o) override {
    o << x[3] * (2 * x[0] + x[1] + x[2]), x[0] * x[3], x[0] * x[3] + 1.0, x[0] * (x[0] + x[1] + x[2]);
  }
  void g(ConstVecRef x, VecRef o) override { o << x.prod(), x.squaredNorm(); }
  void jac(ConstVecRef x, VecRef o) override {
    o << x[1] * x[2] * x[3], x[0] * x[2] * x[3], x[0] * x[1] * x[3], x[0] * x[1] * x[2], 2 * x[0], 2 * x[1],
        2 * x[2], 2 * x[3];
  }
  void hess(ConstVecRef x, double s, ConstVecRef l, VecRef o) override {
    o << s * 2 * x[3] + 2 * l[1],                                     // (0,0)
        s * x[3] + l[0] * x[2] * x[3], 2 * l[1],                      // (1,0) (1,1)
        s * x[3] + l[0] * x[1] * x[3], l[0] * x[0] * x[3], 2 * l[1],  // (2,0..2)
        s * (2 * x[0] + x[1] + x[2]) + l[0] * x[1] * x[2], s * x[0] + l[0] * x[0] * x[2],
        s * x[0] + l[0] * x[0] * x[1], 2 * l[1];  // (3,0..3)
  }
};

/// min ½‖x − a‖² s.t. A x = b (A sparse): x* = a − Aᵀ(AAᵀ)⁻¹(Aa − b), λ* = (AAᵀ)⁻¹(Aa − b).
class EqualityQp : public TestNlp {
 public:
  /// A small dense instance (5 variables, 2 rows).
  static EqualityQp small() {
    Eigen::MatrixXd A(2, 5);
    A << 1, 2, 0, -1, 3, 0, 1, 1, 1, -2;
    return EqualityQp(A.sparseView(), (ocp::VecX(5) << 1, -2, 0.5, 3, -1).finished(), ocp::VecX::Ones(2));
  }
  /// A large sparse one with many active bounds: row i is x_{2i} − 2 x_{2i+1} + x_{2i+2} = cos(i)/100,
  /// a_j = 1.5 sin(j), x ≥ −0.75 (2k + 1 variables, k rows).
  static EqualityQp banded(int k) {
    const int n = 2 * k + 1;
    Eigen::SparseMatrix<double, Eigen::RowMajor> A(k, n);
    std::vector<Eigen::Triplet<double>> t;
    ocp::VecX a(n), b(k);
    for (int i = 0; i < k; ++i) {
      t.emplace_back(i, 2 * i, 1.0), t.emplace_back(i, 2 * i + 1, -2.0), t.emplace_back(i, 2 * i + 2, 1.0);
      b[i] = std::cos(i) / 100;
    }
    A.setFromTriplets(t.begin(), t.end());
    for (int j = 0; j < n; ++j) a[j] = 1.5 * std::sin(j);
    EqualityQp qp(A, a, b);
    qp.x_lower_ = -0.75;
    return qp;
  }

  EqualityQp(const Eigen::SparseMatrix<double, Eigen::RowMajor>& A, ocp::VecX a, ocp::VecX b)
      : A_(A), a_(std::move(a)), b_(std::move(b)) {
    n_ = static_cast<int>(A.cols()), m_ = static_cast<int>(A.rows());
    for (int r = 0; r < A_.outerSize(); ++r)
      for (decltype(A_)::InnerIterator it(A_, r); it; ++it) add_jac(r, static_cast<int>(it.col()));
    for (int j = 0; j < n_; ++j) add_hess(j, j);
  }
  std::pair<ocp::VecX, ocp::VecX> solution() const {
    const Eigen::MatrixXd A = A_;
    const ocp::VecX lambda = (A * A.transpose()).ldlt().solve(A * a_ - b_);
    return {a_ - A.transpose() * lambda, lambda};
  }
  const Eigen::SparseMatrix<double, Eigen::RowMajor>& A() const { return A_; }
  const ocp::VecX& a() const { return a_; }
  const ocp::VecX& b() const { return b_; }

  void bounds(VecRef xl, VecRef xu, VecRef gl, VecRef gu) const override {
    xl.setConstant(x_lower_), xu.setConstant(INFINITY);
    gl = b_, gu = b_;
  }
  void initial_guess(VecRef x0) const override { x0.setZero(); }
  std::vector<bool> linear_constraint_rows() const override { return std::vector<bool>(m_, true); }

 protected:
  double f(ConstVecRef x) override { return 0.5 * (x - a_).squaredNorm(); }
  void grad(ConstVecRef x, VecRef o) override { o = x - a_; }
  void g(ConstVecRef x, VecRef o) override { o = A_ * x; }
  void jac(ConstVecRef, VecRef o) override {
    std::copy(A_.valuePtr(), A_.valuePtr() + A_.nonZeros(), o.data());  // row-major = structure order
  }
  void hess(ConstVecRef, double s, ConstVecRef, VecRef o) override { o.setConstant(s); }

  Eigen::SparseMatrix<double, Eigen::RowMajor> A_;
  ocp::VecX a_, b_;
  double x_lower_ = -INFINITY;
};

/// Rosenbrock with x0 ≤ 0.5 active: x* = (0.5, 0.25), f* = 0.25, bound multiplier ν0 = 1.
class BoundedRosenbrock : public TestNlp {
 public:
  BoundedRosenbrock() {
    n_ = 2;
    add_hess(0, 0), add_hess(1, 0), add_hess(1, 1);
  }
  void bounds(VecRef xl, VecRef xu, VecRef, VecRef) const override {
    xl << -2.0, -1.0;
    xu << 0.5, 2.0;
  }
  void initial_guess(VecRef x0) const override { x0 << -1.2, 1.0; }

 protected:
  double f(ConstVecRef x) override { return std::pow(1 - x[0], 2) + 100 * std::pow(x[1] - x[0] * x[0], 2); }
  void grad(ConstVecRef x, VecRef o) override {
    o << -2 * (1 - x[0]) - 400 * x[0] * (x[1] - x[0] * x[0]), 200 * (x[1] - x[0] * x[0]);
  }
  void hess(ConstVecRef x, double s, ConstVecRef, VecRef o) override {
    o << s * (2 - 400 * x[1] + 1200 * x[0] * x[0]), s * (-400 * x[0]), s * 200.0;
  }
};

/// min x0 + x1 on the disk x0² + x1² ≤ 2 (as an upper bound, or as −(x0² + x1²) ≥ −2), with an
/// inactive two-sided row −3 ≤ x0 − 2 x1 ≤ 3: x* = (−1, −1), f* = −2. Inequalities only.
class Disk : public TestNlp {
 public:
  explicit Disk(bool lower_form) : sign_(lower_form ? -1.0 : 1.0) {
    n_ = 2, m_ = 2;
    add_jac(0, 0), add_jac(0, 1), add_jac(1, 0), add_jac(1, 1);
    add_hess(0, 0), add_hess(1, 1);
  }
  void bounds(VecRef xl, VecRef xu, VecRef gl, VecRef gu) const override {
    xl.setConstant(-10.0), xu.setConstant(10.0);
    if (sign_ > 0) gl[0] = -INFINITY, gu[0] = 2.0;
    else gl[0] = -2.0, gu[0] = INFINITY;
    gl[1] = -3.0, gu[1] = 3.0;
  }
  void initial_guess(VecRef x0) const override { x0 << 0.5, 0.2; }

 protected:
  double f(ConstVecRef x) override { return x[0] + x[1]; }
  void grad(ConstVecRef, VecRef o) override { o << 1.0, 1.0; }
  void g(ConstVecRef x, VecRef o) override { o << sign_ * x.squaredNorm(), x[0] - 2 * x[1]; }
  void jac(ConstVecRef x, VecRef o) override { o << sign_ * 2 * x[0], sign_ * 2 * x[1], 1.0, -2.0; }
  void hess(ConstVecRef, double, ConstVecRef l, VecRef o) override { o.setConstant(sign_ * 2 * l[0]); }

  double sign_;
};

/// x ≥ 1 and x ≤ 0, as constraints: no feasible point; the least max violation is 0.5.
class Infeasible : public TestNlp {
 public:
  Infeasible() {
    n_ = 1, m_ = 2;
    add_jac(0, 0), add_jac(1, 0);
    add_hess(0, 0);
  }
  void bounds(VecRef xl, VecRef xu, VecRef gl, VecRef gu) const override {
    xl[0] = -10, xu[0] = 10;
    gl << 1.0, -INFINITY;
    gu << INFINITY, 0.0;
  }
  void initial_guess(VecRef x0) const override { x0 << 3.0; }
  std::string constraint_name(int i) const override { return i == 0 ? "x_at_least_1" : "x_at_most_0"; }
  std::string variable_name(int) const override { return "the_x"; }

 protected:
  double f(ConstVecRef x) override { return x[0] * x[0]; }
  void grad(ConstVecRef x, VecRef o) override { o << 2 * x[0]; }
  void g(ConstVecRef x, VecRef o) override { o << x[0], x[0]; }
  void jac(ConstVecRef, VecRef o) override { o << 1.0, 1.0; }
  void hess(ConstVecRef, double s, ConstVecRef, VecRef o) override { o << 2 * s; }
};

/// Rosenbrock whose objective sleeps (to hit wall-time limits) or throws after `throw_after` calls.
class AwkwardRosenbrock : public BoundedRosenbrock {
 public:
  std::chrono::milliseconds sleep{0};
  long throw_after = -1;

 protected:
  double f(ConstVecRef x) override {
    std::this_thread::sleep_for(sleep);
    if (throw_after >= 0 && counts.objective > throw_after) throw std::runtime_error("model blew up");
    return BoundedRosenbrock::f(x);
  }
};

/// n separable quadratics, no constraints (too big for SLSQP when n > 2000).
class Separable : public TestNlp {
 public:
  explicit Separable(int n) {
    n_ = n;
    for (int j = 0; j < n; ++j) add_hess(j, j);
  }
  void bounds(VecRef xl, VecRef xu, VecRef, VecRef) const override { xl.setConstant(-1), xu.setConstant(1); }
  void initial_guess(VecRef x0) const override { x0.setZero(); }

 protected:
  double f(ConstVecRef x) override { return 0.5 * (x.array() - 0.5).square().sum(); }
  void grad(ConstVecRef x, VecRef o) override { o = x.array() - 0.5; }
  void hess(ConstVecRef, double s, ConstVecRef, VecRef o) override { o.setConstant(s); }
};

SolverOptions quiet(const std::string& solver, solvers::HessianMode hessian = solvers::HessianMode::Exact) {
  SolverOptions o;
  o.solver = solver;
  o.hessian = hessian;
  o.quiet = true;
  return o;
}

std::string describe(const SolveResult& r) {
  std::ostringstream s;
  s << r.solver << ": " << solvers::to_string(r.status) << " (" << r.solver_status << "), f = " << r.objective
    << ", iterations = " << r.iterations << ", violation = " << r.max_violation << " at '"
    << r.worst_constraint_name << "', time = " << r.wall_time << " s, x = " << r.x.transpose();
  return s.str();
}

template <class F>
std::string thrown_message(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected std::invalid_argument";
  return {};
}

const std::vector<std::string> kNloptSolvers = {"nlopt-slsqp", "nlopt-auglag", "nlopt-mma", "nlopt-ccsaq"};

}  // namespace

// ---- the test problems' own derivatives (a wrong Hessian would make every test below moot) ----

TEST(SolverTestProblems, DerivativesMatchFiniteDifferences) {
  Hs71 hs71;
  EqualityQp qp = EqualityQp::small();
  BoundedRosenbrock rosenbrock;
  Disk disk_upper(false), disk_lower(true);
  Infeasible infeasible;
  for (ocp::Nlp* p : std::vector<ocp::Nlp*>{&hs71, &qp, &rosenbrock, &disk_upper, &disk_lower, &infeasible}) {
    const int n = p->num_variables(), m = p->num_constraints();
    ocp::VecX x(n), lambda = ocp::VecX::LinSpaced(m, 0.7, -1.3);
    p->initial_guess(x);
    x.array() += 0.3;
    const double sigma = 0.8;
    const auto dense = [&](const ocp::Triplets& t, const ocp::VecX& v, int rows, bool symmetric) {
      MatX M = MatX::Zero(rows, n);
      for (int k = 0; k < t.size(); ++k) {
        M(t.rows[k], t.cols[k]) += v[k];
        if (symmetric && t.rows[k] != t.cols[k]) M(t.cols[k], t.rows[k]) += v[k];
      }
      return M;
    };
    const auto function = [&](std::string name, int nf, auto value, auto jacobian) {
      DifferentiableFunction fn;
      fn.name = std::move(name);
      fn.nx = n, fn.nf = nf;
      fn.value = value, fn.jacobian = jacobian;
      return fn;
    };
    const auto objective = function(
        "f", 1, [&](const VecX& y, VecX& out) { out[0] = p->objective(y); },
        [&](const VecX& y, MatX& J) {
          VecX gr(n);
          p->objective_gradient(y, gr);
          J = gr.transpose();
        });
    const auto constraints = function(
        "g", m, [&](const VecX& y, VecX& out) { p->constraints(y, out); },
        [&](const VecX& y, MatX& J) {
          VecX v(p->jacobian_structure().size());
          p->jacobian_values(y, v);
          J = dense(p->jacobian_structure(), v, m, false);
        });
    // ∇ₓL = σ∇f + Jᵀλ, whose Jacobian is the Hessian of the Lagrangian.
    const auto lagrangian_gradient = function(
        "grad L", n,
        [&](const VecX& y, VecX& out) {
          VecX gr(n), v(p->jacobian_structure().size());
          p->objective_gradient(y, gr);
          p->jacobian_values(y, v);
          out = sigma * gr + dense(p->jacobian_structure(), v, m, false).transpose() * lambda;
        },
        [&](const VecX& y, MatX& H) {
          VecX v(p->hessian_structure().size());
          p->hessian_values(y, sigma, lambda, v);
          H = dense(p->hessian_structure(), v, n, true);
        });
    for (const auto* fn : {&objective, &constraints, &lagrangian_gradient}) {
      if (fn->nf == 0) continue;
      const auto reports = check_derivatives(*fn, x);
      for (const auto& r : reports) EXPECT_TRUE(r.passed()) << format_reports(reports);
    }
  }
}

// ---- API: names, option validation, problem validation, max_violation ----

TEST(SolverApi, NamesAndStatusText) {
  EXPECT_EQ(solvers::solver_names(),
            (std::vector<std::string>{"ipopt", "nlopt-slsqp", "nlopt-auglag", "nlopt-mma", "nlopt-ccsaq"}));
  EXPECT_STREQ(solvers::to_string(SolveStatus::Success), "Success");
  EXPECT_STREQ(solvers::to_string(SolveStatus::LocalInfeasibility), "LocalInfeasibility");
  EXPECT_STREQ(solvers::to_string(SolveStatus::Unsupported), "Unsupported");
}

TEST(SolverApi, UnknownSolverThrowsWithTheValidList) {
  Hs71 p;
  const std::string message = thrown_message([&] { solvers::solve(p, quiet("snopt")); });
  EXPECT_NE(message.find("snopt"), std::string::npos) << message;
  for (const auto& name : solvers::solver_names()) EXPECT_NE(message.find(name), std::string::npos) << message;
  EXPECT_NE(thrown_message([&] { solvers::solve(p, quiet("nlopt-cobyla")); }).find("nlopt-mma"), std::string::npos);
}

TEST(SolverApi, OutOfRangeOptionsThrowWithTheValue) {
  Hs71 p;
  for (const auto& [tolerance, text] : std::vector<std::pair<double, std::string>>{
           {0.0, "got 0"}, {-1e-3, "got -0.001"}, {NAN, "got nan"}}) {
    SolverOptions o = quiet("ipopt");
    o.tolerance = tolerance;
    const std::string message = thrown_message([&] { solvers::solve(p, o); });
    EXPECT_NE(message.find("tolerance must be > 0, " + text), std::string::npos) << message;
  }
  SolverOptions o = quiet("nlopt-slsqp");
  o.max_iterations = -1;
  EXPECT_NE(thrown_message([&] { solvers::solve(p, o); }).find("max_iterations must be >= 0, got -1"),
            std::string::npos);
  o = quiet("ipopt");
  o.max_wall_time = 0.0;
  EXPECT_NE(thrown_message([&] { solvers::solve(p, o); }).find("max_wall_time must be > 0 seconds, got 0"),
            std::string::npos);
  EXPECT_EQ(p.counts.objective, 0) << "options are checked before anything is evaluated";
}

TEST(SolverApi, UnknownNloptOptionThrowsWithTheValidList) {
  Hs71 p;
  for (const auto& solver : kNloptSolvers) {
    SolverOptions o = quiet(solver);
    o.passthrough["stopval"] = 1.0;
    const std::string message = thrown_message([&] { solvers::solve(p, o); });
    for (const char* valid : {"stopval", "xtol_rel", "ftol_rel", "maxeval", "inner_maxeval"})
      EXPECT_NE(message.find(valid), std::string::npos) << message;
  }
  SolverOptions o = quiet("nlopt-slsqp");
  o.passthrough["inner_maxeval"] = 10;
  EXPECT_NE(thrown_message([&] { solvers::solve(p, o); }).find("nlopt-auglag only"), std::string::npos);
  o = quiet("nlopt-mma");
  o.passthrough["maxeval"] = std::string("many");
  EXPECT_NE(thrown_message([&] { solvers::solve(p, o); }).find("maxeval"), std::string::npos);
}

TEST(SolverApi, BadIpoptOptionsThrowNamingTheOption) {
  Hs71 p;
  SolverOptions o = quiet("ipopt");
  o.passthrough["max_iterations"] = 10;  // the real name is max_iter
  std::string message = thrown_message([&] { solvers::solve(p, o); });
  EXPECT_NE(message.find("unknown Ipopt option 'max_iterations'"), std::string::npos) << message;
  EXPECT_NE(message.find("max_iter"), std::string::npos) << message;

  o = quiet("ipopt");
  o.passthrough["mu_strategy"] = std::string("bogus");
  message = thrown_message([&] { solvers::solve(p, o); });
  EXPECT_NE(message.find("mu_strategy"), std::string::npos) << message;
  EXPECT_NE(message.find("adaptive"), std::string::npos) << message;  // the valid values

  o = quiet("ipopt");
  o.passthrough["max_iter"] = -3;
  EXPECT_NE(thrown_message([&] { solvers::solve(p, o); }).find("max_iter"), std::string::npos);
  o = quiet("ipopt");
  o.passthrough["tol"] = std::string("tight");
  EXPECT_NE(thrown_message([&] { solvers::solve(p, o); }).find("'tol'"), std::string::npos);
}

TEST(SolverApi, IpoptPassthroughOverridesTheDefaults) {
  Hs71 p;
  SolverOptions o = quiet("ipopt");
  o.passthrough["max_iter"] = 3;
  o.passthrough["tol"] = 1;  // an int for a numeric option is accepted
  o.passthrough["mu_strategy"] = std::string("adaptive");
  const SolveResult r = solvers::solve(p, o);
  EXPECT_EQ(r.status, SolveStatus::MaxIterations) << describe(r);
  EXPECT_EQ(r.iterations, 3);
}

TEST(SolverApi, InvalidProblemIsAStatusNotAnException) {
  struct CrossedBounds : Hs71 {
    void bounds(VecRef xl, VecRef xu, VecRef gl, VecRef gu) const override {
      Hs71::bounds(xl, xu, gl, gu);
      xl[2] = 6.0;
    }
  } crossed;
  struct NanStart : Hs71 {
    void initial_guess(VecRef x0) const override { x0 << 1.0, NAN, 5.0, 1.0; }
  } nan_start;
  for (const auto& solver : solvers::solver_names()) {
    SolveResult r = solvers::solve(crossed, quiet(solver));
    EXPECT_EQ(r.status, SolveStatus::InvalidProblem) << describe(r);
    EXPECT_NE(r.solver_status.find("x[2]"), std::string::npos) << r.solver_status;
    r = solvers::solve(nan_start, quiet(solver));
    EXPECT_EQ(r.status, SolveStatus::InvalidProblem) << describe(r);
    EXPECT_NE(r.solver_status.find("x[1]"), std::string::npos) << r.solver_status;
  }
  EXPECT_EQ(crossed.counts.objective + nan_start.counts.objective, 0);
}

TEST(SolverApi, MaxViolationNamesTheWorstAndCountsNothing) {
  Infeasible p;
  int row = 7;
  std::string name;
  ocp::VecX x(1);
  x << 0.25;  // violates x ≥ 1 by 0.75, x ≤ 0 by 0.25
  EXPECT_DOUBLE_EQ(solvers::max_violation(p, x, &row, &name), 0.75);
  EXPECT_EQ(row, 0);
  EXPECT_EQ(name, "x_at_least_1");
  x << 12.0;  // also outside the bound x ≤ 10 by 2, but g ≤ 0 is violated by 12
  EXPECT_DOUBLE_EQ(solvers::max_violation(p, x, &row, &name), 12.0);
  EXPECT_EQ(name, "x_at_most_0");
  BoundedRosenbrock rosenbrock;
  const ocp::VecX y = (ocp::VecX(2) << 0.7, -1.1).finished();  // above x0 ≤ 0.5 by 0.2, below x1 ≥ -1 by 0.1
  EXPECT_NEAR(solvers::max_violation(rosenbrock, y, &row, &name), 0.2, 1e-12);
  EXPECT_EQ(row, -1);
  EXPECT_EQ(name, "x[0]");
  Hs71 hs;
  EXPECT_LT(solvers::max_violation(hs, Hs71::solution(), &row, &name), 1e-6);
  Disk disk(false);
  EXPECT_EQ(solvers::max_violation(disk, ocp::VecX::Zero(2), &row, &name), 0.0);
  EXPECT_EQ(row, -1);
  EXPECT_EQ(name, "");
  EXPECT_EQ(p.counts.constraints + hs.counts.constraints + disk.counts.constraints, 0);
  EXPECT_THROW(solvers::max_violation(hs, x, nullptr, nullptr), std::invalid_argument);
}

// ---- Ipopt ----

TEST(SolverIpopt, Hs71ReachesTheOptimumWithExactHessianAndLbfgs) {
  for (const auto mode : {solvers::HessianMode::Exact, solvers::HessianMode::Lbfgs}) {
    Hs71 p;
    const SolveResult r = solvers::solve(p, quiet("ipopt", mode));
    ASSERT_EQ(r.status, SolveStatus::Success) << describe(r);
    EXPECT_EQ(r.solver_status, "Solve_Succeeded");
    EXPECT_NEAR(r.objective, Hs71::kOptimum, 1e-6) << describe(r);
    EXPECT_LT((r.x - Hs71::solution()).lpNorm<Eigen::Infinity>(), 1e-6) << describe(r);
    // Ipopt relaxes bounds by bound_relax_factor (1e-8) · max(1, |bound|): 2.5e-7 for g0 ≥ 25.
    EXPECT_LT(r.max_violation, 1e-6);
    EXPECT_EQ(r.constraint_multipliers.size(), 2);
    EXPECT_EQ(r.bound_multipliers.size(), 4);
    EXPECT_GT(r.iterations, 0);
    EXPECT_GT(r.wall_time, 0.0);
    EXPECT_GT(r.counts.objective, 0);
    EXPECT_GT(r.counts.gradient, 0);
    EXPECT_GT(r.counts.constraints, 0);
    EXPECT_GT(r.counts.jacobian, 0);
    if (mode == solvers::HessianMode::Exact) {
      EXPECT_GT(r.counts.hessian, 0);
    } else {
      EXPECT_EQ(r.counts.hessian, 0);
    }
    EXPECT_EQ(r.counts.objective, p.counts.objective);
    std::printf("[ipopt %s] HS71: %d iterations, %.1f ms, %ld f evals\n",
                mode == solvers::HessianMode::Exact ? "exact" : "lbfgs", r.iterations, 1e3 * r.wall_time,
                r.counts.objective);
  }
}

TEST(SolverIpopt, EqualityQpMatchesTheClosedFormIncludingMultipliers) {
  for (const auto mode : {solvers::HessianMode::Exact, solvers::HessianMode::Lbfgs}) {
    EqualityQp p = EqualityQp::small();
    const auto [x_star, lambda_star] = p.solution();
    const SolveResult r = solvers::solve(p, quiet("ipopt", mode));
    ASSERT_EQ(r.status, SolveStatus::Success) << describe(r);
    EXPECT_LT((r.x - x_star).lpNorm<Eigen::Infinity>(), 1e-6) << describe(r);
    EXPECT_LT((r.constraint_multipliers - lambda_star).lpNorm<Eigen::Infinity>(), 1e-6)
        << r.constraint_multipliers.transpose() << " vs " << lambda_star.transpose();
  }
}

TEST(SolverIpopt, RosenbrockStopsOnTheActiveBound) {
  for (const auto mode : {solvers::HessianMode::Exact, solvers::HessianMode::Lbfgs}) {
    BoundedRosenbrock p;
    const SolveResult r = solvers::solve(p, quiet("ipopt", mode));
    ASSERT_EQ(r.status, SolveStatus::Success) << describe(r);
    EXPECT_NEAR(r.x[0], 0.5, 1e-6) << describe(r);
    EXPECT_NEAR(r.x[1], 0.25, 1e-6) << describe(r);
    EXPECT_NEAR(r.objective, 0.25, 1e-6);
    // ∇f(x*) = (−1, 0): the upper bound on x0 pushes back with ν0 = z_U − z_L = 1.
    EXPECT_NEAR(r.bound_multipliers[0], 1.0, 1e-5) << r.bound_multipliers.transpose();
    EXPECT_NEAR(r.bound_multipliers[1], 0.0, 1e-5);
    EXPECT_EQ(r.constraint_multipliers.size(), 0);
  }
}

TEST(SolverIpopt, DiskWithInequalitiesInBothDirections) {
  for (const bool lower_form : {false, true}) {
    Disk p(lower_form);
    const SolveResult r = solvers::solve(p, quiet("ipopt"));
    ASSERT_EQ(r.status, SolveStatus::Success) << describe(r);
    EXPECT_LT((r.x - ocp::VecX::Constant(2, -1.0)).lpNorm<Eigen::Infinity>(), 1e-6) << describe(r);
    EXPECT_NEAR(r.objective, -2.0, 1e-6);
  }
}

TEST(SolverIpopt, LargeSparseQpWithActiveBoundsSolvesWithMumps) {
  const int k = 10000;
  EqualityQp p = EqualityQp::banded(k);
  const SolveResult r = solvers::solve(p, quiet("ipopt"));
  ASSERT_EQ(r.status, SolveStatus::Success) << solvers::to_string(r.status) << " " << r.solver_status;
  // A convex QP: KKT is optimality. Stationarity x − a + Aᵀλ + ν = 0, feasibility, and ν ≤ 0 only
  // where the bound x ≥ −0.75 is active.
  const ocp::VecX stationarity = r.x - p.a() + p.A().transpose() * r.constraint_multipliers + r.bound_multipliers;
  EXPECT_LT(stationarity.lpNorm<Eigen::Infinity>(), 1e-6);
  // Ipopt iterates on bounds relaxed by 1e-8·max(1,|b|) and returns the point its convergence test
  // saw (not projected back onto the original bounds): the bounds hold to that relaxation, A x = b
  // to the tolerance.
  EXPECT_LT((p.A() * r.x - p.b()).lpNorm<Eigen::Infinity>(), 1e-7);
  EXPECT_GE(r.x.minCoeff(), -0.75 - 1e-8);
  EXPECT_LT((r.bound_multipliers.array() * (r.x.array() + 0.75)).abs().maxCoeff(), 1e-6) << "complementarity";
  const long active = (r.x.array() < -0.75 + 1e-6).count();
  EXPECT_GT(active, k / 10);
  std::printf("[ipopt] banded QP n = %d, m = %d, %ld active bounds: %d iterations, %.1f ms\n", 2 * k + 1, k, active,
              r.iterations, 1e3 * r.wall_time);
}

TEST(SolverIpopt, ProblemWithoutHessianFallsBackToLbfgs) {
  struct NoHessian : Hs71 {
    bool has_hessian() const override { return false; }
  } p;
  const SolveResult r = solvers::solve(p, quiet("ipopt"));  // asks for Exact
  ASSERT_EQ(r.status, SolveStatus::Success) << describe(r);
  EXPECT_LT((r.x - Hs71::solution()).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_EQ(r.counts.hessian, 0);
}

TEST(SolverIpopt, IgnoresAnIpoptOptFileInTheWorkingDirectory) {
  const auto dir = std::filesystem::temp_directory_path() / "predyn_test_solvers_ipopt_opt";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "ipopt.opt") << "max_iter 1\nprint_level 5\n";
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir);
  Hs71 p;
  testing::internal::CaptureStdout();
  const SolveResult r = solvers::solve(p, quiet("ipopt"));
  const std::string out = testing::internal::GetCapturedStdout();
  std::filesystem::current_path(cwd);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(r.status, SolveStatus::Success) << describe(r);
  EXPECT_EQ(out, "");
}

TEST(SolverIpopt, InfeasibleProblemKeepsXAndNamesTheWorstConstraint) {
  Infeasible p;
  const SolveResult r = solvers::solve(p, quiet("ipopt"));
  EXPECT_FALSE(solvers::succeeded(r.status)) << describe(r);
  EXPECT_EQ(r.status, SolveStatus::LocalInfeasibility) << describe(r);
  EXPECT_EQ(r.solver_status, "Infeasible_Problem_Detected");
  ASSERT_EQ(r.x.size(), 1);
  EXPECT_TRUE(std::isfinite(r.x[0]));
  EXPECT_GE(r.max_violation, 0.5 - 1e-9) << describe(r);
  EXPECT_TRUE(r.worst_constraint_name == "x_at_least_1" || r.worst_constraint_name == "x_at_most_0") << describe(r);
  EXPECT_EQ(r.worst_constraint, r.worst_constraint_name == "x_at_least_1" ? 0 : 1);
}

TEST(SolverIpopt, IterationAndTimeLimits) {
  Hs71 p;
  SolverOptions o = quiet("ipopt");
  o.max_iterations = 2;
  SolveResult r = solvers::solve(p, o);
  EXPECT_EQ(r.status, SolveStatus::MaxIterations) << describe(r);
  EXPECT_EQ(r.solver_status, "Maximum_Iterations_Exceeded");
  EXPECT_EQ(r.iterations, 2);
  ASSERT_EQ(r.x.size(), 4);
  EXPECT_NE(r.x, Hs71::solution());

  AwkwardRosenbrock slow;
  slow.sleep = std::chrono::milliseconds(10);
  o = quiet("ipopt");
  o.max_wall_time = 0.1;  // CPU time stays near 0 while sleeping: only the wall clock can stop it
  r = solvers::solve(slow, o);
  EXPECT_EQ(r.status, SolveStatus::MaxTime) << describe(r);
  EXPECT_LT(r.wall_time, 1.0);
  EXPECT_EQ(r.x.size(), 2);
}

TEST(SolverIpopt, ThrowingEvaluationIsANumericalError) {
  AwkwardRosenbrock p;
  p.throw_after = 5;
  SolveResult r;
  ASSERT_NO_THROW(r = solvers::solve(p, quiet("ipopt")));
  EXPECT_EQ(r.status, SolveStatus::NumericalError) << describe(r);
  EXPECT_NE(r.solver_status.find("model blew up"), std::string::npos) << r.solver_status;
  EXPECT_EQ(r.x.size(), 2);
}

TEST(SolverIpopt, QuietMeansSilentAndOtherwiseOnlyOurProgressLines) {
  for (const bool be_quiet : {true, false}) {
    Hs71 p;
    SolverOptions o;
    o.quiet = be_quiet;
    testing::internal::CaptureStdout();
    testing::internal::CaptureStderr();
    const SolveResult r = solvers::solve(p, o);
    const std::string err = testing::internal::GetCapturedStderr();
    const std::string out = testing::internal::GetCapturedStdout();
    EXPECT_EQ(r.status, SolveStatus::Success);
    EXPECT_EQ(out, "") << "Ipopt's banner or log leaked";
    if (be_quiet) {
      EXPECT_EQ(err, "");
    } else {
      EXPECT_NE(err.find("iter"), std::string::npos) << err;
      EXPECT_NE(err.find("inf_pr"), std::string::npos) << err;
      // header + one line per iteration, iteration 0 included
      EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), r.iterations + 2) << err;
    }
  }
}

// ---- NLopt ----

namespace {
struct Case {
  std::string solver, problem;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.solver << " on " << c.problem; }
class SolverNloptOnProblem : public testing::TestWithParam<Case> {};

std::vector<Case> all_cases() {
  std::vector<Case> cases;
  for (const auto& s : kNloptSolvers)
    for (const char* p : {"hs71", "qp", "rosenbrock", "disk_upper", "disk_lower"}) cases.push_back({s, p});
  return cases;
}
}  // namespace

TEST_P(SolverNloptOnProblem, ReachesTheKnownOptimumOrSaysUnsupported) {
  const auto& [solver, name] = GetParam();
  std::unique_ptr<TestNlp> p;
  ocp::VecX x_star;
  double f_star = 0.0;
  bool has_equalities = false;
  if (name == "hs71") {
    p = std::make_unique<Hs71>(), x_star = Hs71::solution(), f_star = Hs71::kOptimum, has_equalities = true;
  } else if (name == "qp") {
    auto qp = std::make_unique<EqualityQp>(EqualityQp::small());
    x_star = qp->solution().first;
    f_star = 0.5 * (x_star - qp->a()).squaredNorm();
    p = std::move(qp), has_equalities = true;
  } else if (name == "rosenbrock") {
    p = std::make_unique<BoundedRosenbrock>(), x_star = (ocp::VecX(2) << 0.5, 0.25).finished(), f_star = 0.25;
  } else {
    p = std::make_unique<Disk>(name == "disk_lower"), x_star = ocp::VecX::Constant(2, -1.0), f_star = -2.0;
  }
  SolverOptions o = quiet(solver);
  o.max_iterations = 20000;
  const SolveResult r = solvers::solve(*p, o);
  if (has_equalities && (solver == "nlopt-mma" || solver == "nlopt-ccsaq")) {
    EXPECT_EQ(r.status, SolveStatus::Unsupported) << describe(r);
    EXPECT_NE(r.solver_status.find("equality"), std::string::npos) << r.solver_status;
    EXPECT_EQ(p->counts.objective, 0);
    return;
  }
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  EXPECT_LT((r.x - x_star).lpNorm<Eigen::Infinity>(), 1e-4) << describe(r);
  EXPECT_NEAR(r.objective, f_star, 1e-4) << describe(r);
  EXPECT_LT(r.max_violation, 1e-6) << describe(r);
  EXPECT_EQ(r.iterations, r.counts.objective) << "NLopt iterations are objective evaluations";
  EXPECT_GT(r.counts.gradient, 0);
  if (p->num_constraints() > 0) {
    EXPECT_GT(r.counts.jacobian, 0);
  }
  EXPECT_EQ(r.counts.hessian, 0);
  EXPECT_EQ(r.constraint_multipliers.size(), 0);
  std::printf("[%s] %s: %s, %d evaluations, %.2f ms\n", solver.c_str(), name.c_str(), r.solver_status.c_str(),
              r.iterations, 1e3 * r.wall_time);
}

INSTANTIATE_TEST_SUITE_P(All, SolverNloptOnProblem, testing::ValuesIn(all_cases()), [](const auto& info) {
  std::string s = info.param.solver.substr(6) + "_" + info.param.problem;
  return s;
});

TEST(SolverNlopt, InfeasibleProblemIsNotASuccessAndNamesTheWorstConstraint) {
  for (const auto& solver : kNloptSolvers) {
    Infeasible p;
    const SolveResult r = solvers::solve(p, quiet(solver));
    EXPECT_FALSE(solvers::succeeded(r.status)) << describe(r);
    ASSERT_EQ(r.x.size(), 1) << solver;
    EXPECT_TRUE(std::isfinite(r.x[0])) << describe(r);
    EXPECT_GE(r.max_violation, 0.5 - 1e-9) << describe(r);
    EXPECT_TRUE(r.worst_constraint_name == "x_at_least_1" || r.worst_constraint_name == "x_at_most_0")
        << describe(r);
    std::printf("[%s] infeasible: %s -> %s\n", solver.c_str(), solvers::to_string(r.status), r.solver_status.c_str());
  }
}

TEST(SolverNlopt, SlsqpRefusesLargeProblemsNamingSizeAndLimit) {
  Separable big(2001);
  SolveResult r = solvers::solve(big, quiet("nlopt-slsqp"));
  EXPECT_EQ(r.status, SolveStatus::Unsupported);
  EXPECT_NE(r.solver_status.find("2001"), std::string::npos) << r.solver_status;
  EXPECT_NE(r.solver_status.find("2000"), std::string::npos) << r.solver_status;
  EXPECT_EQ(r.x.size(), 2001);
  // the first-order methods take it
  r = solvers::solve(big, quiet("nlopt-mma"));
  EXPECT_TRUE(solvers::succeeded(r.status)) << solvers::to_string(r.status) << " " << r.solver_status;
  EXPECT_LT((r.x.array() - 0.5).abs().maxCoeff(), 1e-4);
}

TEST(SolverNlopt, EvaluationAndTimeLimits) {
  for (const auto& solver : kNloptSolvers) {
    Hs71 hs;
    Disk disk(false);
    ocp::Nlp& p = solver == "nlopt-mma" || solver == "nlopt-ccsaq" ? static_cast<ocp::Nlp&>(disk) : hs;
    SolverOptions o = quiet(solver);
    o.max_iterations = 5;
    SolveResult r = solvers::solve(p, o);
    EXPECT_EQ(r.status, SolveStatus::MaxIterations) << describe(r);
    EXPECT_EQ(r.iterations, 5) << describe(r);
    EXPECT_EQ(r.x.size(), p.num_variables());

    o.max_iterations = 3000;
    o.passthrough["maxeval"] = 3;  // overrides max_iterations
    r = solvers::solve(p, o);
    EXPECT_EQ(r.status, SolveStatus::MaxIterations) << describe(r);
    EXPECT_EQ(r.iterations, 3) << describe(r);

    o.passthrough.clear();
    o.max_iterations = 0;
    r = solvers::solve(p, o);
    EXPECT_EQ(r.status, SolveStatus::MaxIterations) << describe(r);
    EXPECT_EQ(r.iterations, 0);

    AwkwardRosenbrock slow;
    slow.sleep = std::chrono::milliseconds(10);
    o = quiet(solver);
    o.max_wall_time = 0.1;
    r = solvers::solve(slow, o);
    EXPECT_EQ(r.status, SolveStatus::MaxTime) << describe(r);
    EXPECT_LT(r.wall_time, 1.0);
  }
}

TEST(SolverNlopt, ThrowingEvaluationIsANumericalError) {
  for (const auto& solver : kNloptSolvers) {
    AwkwardRosenbrock p;
    p.throw_after = 5;
    SolveResult r;
    ASSERT_NO_THROW(r = solvers::solve(p, quiet(solver)));
    EXPECT_EQ(r.status, SolveStatus::NumericalError) << describe(r);
    EXPECT_NE(r.solver_status.find("model blew up"), std::string::npos) << r.solver_status;
    EXPECT_EQ(r.iterations, 6);
  }
}

TEST(SolverNlopt, QuietMeansSilent) {
  for (const bool be_quiet : {true, false}) {
    Disk p(false);
    SolverOptions o = quiet("nlopt-slsqp");
    o.quiet = be_quiet;
    testing::internal::CaptureStdout();
    testing::internal::CaptureStderr();
    const SolveResult r = solvers::solve(p, o);
    const std::string err = testing::internal::GetCapturedStderr();
    const std::string out = testing::internal::GetCapturedStdout();
    EXPECT_TRUE(solvers::succeeded(r.status)) << describe(r);
    EXPECT_EQ(out, "");
    if (be_quiet) {
      EXPECT_EQ(err, "");
    } else {
      EXPECT_NE(err.find("eval"), std::string::npos) << err;
    }
  }
}
