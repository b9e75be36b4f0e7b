// The optimal-control layer on problems with known answers: derivatives of the assembled NLP
// (Jacobian, gradient, Hessian against finite differences and declared sparsity) for every
// parametrization, and B-spline basis identities.
#include <gtest/gtest.h>

#include <random>

#include "ocp/bspline.hpp"
#include "ocp/nlp_check.hpp"
#include "ocp/problem.hpp"
#include "ocp/terms.hpp"
#include "support/ocp_examples.hpp"

using namespace predyn;
using namespace predyn::ocp;

TEST(BSpline, PartitionOfUnityAndDerivatives) {
  for (int p = 1; p <= 5; ++p) {
    BSplineBasis b(p, p + 4);
    for (double t : {0.0, 0.13, 0.43, 0.77, 1.0}) {  // off the knots 0.25, 0.5, 0.75
      const auto v = b.evaluate(t);
      double s0 = 0, s1 = 0, s2 = 0;
      for (int j = 0; j <= p; ++j) {
        s0 += v.values[0][j];
        s1 += v.values[1][j];
        s2 += v.values[2][j];
      }
      EXPECT_NEAR(s0, 1.0, 1e-14);
      EXPECT_NEAR(s1, 0.0, 1e-11);
      EXPECT_NEAR(s2, 0.0, 1e-9);
      // derivative by central differences of the basis values
      const double h = 1e-6;
      if (t > h && t < 1 - h) {
        const auto vp = b.evaluate(t + h), vm = b.evaluate(t - h);
        ASSERT_EQ(vp.first, v.first);
        ASSERT_EQ(vm.first, v.first);
        for (int j = 0; j <= p; ++j) {
          EXPECT_NEAR(v.values[1][j], (vp.values[0][j] - vm.values[0][j]) / (2 * h), 1e-6);
          EXPECT_NEAR(v.values[2][j], (vp.values[1][j] - vm.values[1][j]) / (2 * h), 1e-4);
        }
      }
    }
  }
  EXPECT_THROW(BSplineBasis(6, 10), std::invalid_argument);
  EXPECT_THROW(BSplineBasis(3, 3), std::invalid_argument);
}

namespace {
void expect_nlp_derivatives(OcpProblem& p, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  VecX x0(p.num_variables());
  p.initial_guess(x0);
  VecX xl(p.num_variables()), xu(p.num_variables()), gl(p.num_constraints()), gu(p.num_constraints());
  p.bounds(xl, xu, gl, gu);
  for (int s = 0; s < 5; ++s) {
    VecX x = x0;
    for (int j = 0; j < x.size(); ++j) {
      x[j] += 0.3 * u(rng);
      if (std::isfinite(xl[j]) && std::isfinite(xu[j])) x[j] = xl[j] + (xu[j] - xl[j]) * 0.5 * (u(rng) + 1.0);
    }
    VecX lambda = VecX::NullaryExpr(p.num_constraints(), [&] { return u(rng); });
    const auto reports = check_nlp_derivatives(p, x, lambda, 0.7);
    for (const auto& r : reports) EXPECT_TRUE(r.passed()) << format_reports(reports);
  }
}
}  // namespace

TEST(OcpDerivatives, DoubleIntegratorBSpline) {
  auto p = examples::double_integrator_bspline(1.0, 2.0, 3, 8, false);
  expect_nlp_derivatives(*p, 1);
}

TEST(OcpDerivatives, DoubleIntegratorBSplineFreeDuration) {
  auto p = examples::double_integrator_bspline(1.0, 2.0, 4, 9, true);
  expect_nlp_derivatives(*p, 2);
}

TEST(OcpDerivatives, DoubleIntegratorCollocation) {
  for (auto scheme : {CollocationScheme::Trapezoidal, CollocationScheme::HermiteSimpson}) {
    auto p = examples::double_integrator_collocation(1.0, 2.0, 6, scheme, false);
    expect_nlp_derivatives(*p, 3);
  }
}

TEST(OcpDerivatives, MinMaxEpigraphAndMinimumTime) {
  auto p = examples::double_integrator_minmax(1.0, 2.0, 8);
  expect_nlp_derivatives(*p, 4);
  auto q = examples::double_integrator_minimum_time(1.0, 8, CollocationScheme::HermiteSimpson);
  expect_nlp_derivatives(*q, 5);
}

TEST(OcpDerivatives, Brachistochrone) {
  for (auto scheme : {CollocationScheme::Trapezoidal, CollocationScheme::HermiteSimpson}) {
    auto p = examples::brachistochrone(1.0, -0.6, 6, scheme);
    expect_nlp_derivatives(*p, 6);
  }
}

TEST(OcpStructure, AffineRowsAndNames) {
  auto p = examples::double_integrator_collocation(1.0, 2.0, 4, CollocationScheme::Trapezoidal, false);
  const auto lin = p->linear_constraint_rows();
  ASSERT_EQ(static_cast<int>(lin.size()), p->num_constraints());
  EXPECT_TRUE(std::all_of(lin.begin(), lin.end(), [](bool b) { return b; })) << "double integrator defects are linear";
  EXPECT_NE(p->constraint_name(0).find("defect"), std::string::npos) << p->constraint_name(0);
}

TEST(ConvexHull, HalfPlanesOfASquareWithInteriorPoints) {
  MatX A;
  VecX c;
  convex_hull_halfplanes({{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.2, 0.7}}, A, c);
  ASSERT_EQ(A.rows(), 4);
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(0.01, 0.99)})
    EXPECT_TRUE(((A * p - c).array() < 0).all());
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(1.01, 0.5), Eigen::Vector2d(-0.01, 0.5), Eigen::Vector2d(0.5, 1.2)})
    EXPECT_FALSE(((A * p - c).array() <= 0).all());
  EXPECT_THROW(convex_hull_halfplanes({{0, 0}, {1, 1}, {2, 2}}, A, c), std::invalid_argument);
  // fewer than three points (an empty support region once crashed instead of throwing)
  EXPECT_THROW(convex_hull_halfplanes({}, A, c), std::invalid_argument);
  EXPECT_THROW(convex_hull_halfplanes({{0, 0}, {1, 0}}, A, c), std::invalid_argument);
}
