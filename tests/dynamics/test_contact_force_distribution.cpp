// Non-negative least squares against exhaustive enumeration of active sets, and the ground forces
// that balance the pelvis's virtual joints (ContactForceDistribution) on the 18-DOF model standing
// on its eight foot points: exact balance inside the friction pyramids where statics allows it, a
// remainder where it does not (a single heel point, a push beyond μ g).
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "dynamics/contact_force_distribution.hpp"
#include "dynamics/lagrangian.hpp"
#include "dynamics/nonnegative_least_squares.hpp"
#include "support/shipped_models.hpp"

namespace predyn {
namespace {

/// min ‖B x − y‖² over x ≥ 0 by trying every support set: the reference the active-set method is
/// checked against (n ≤ 8).
double brute_force_nnls(const MatX& B, const VecX& y, VecX& best_x) {
  const int n = static_cast<int>(B.cols());
  double best = std::numeric_limits<double>::infinity();
  for (int mask = 0; mask < (1 << n); ++mask) {
    std::vector<int> cols;
    for (int i = 0; i < n; ++i)
      if (mask & (1 << i)) cols.push_back(i);
    VecX x = VecX::Zero(n);
    if (!cols.empty()) {
      MatX Bs(B.rows(), cols.size());
      for (size_t i = 0; i < cols.size(); ++i) Bs.col(i) = B.col(cols[i]);
      const VecX z = Bs.colPivHouseholderQr().solve(y);
      if (z.minCoeff() < 0) continue;
      for (size_t i = 0; i < cols.size(); ++i) x[cols[i]] = z[i];
    }
    const double r = (B * x - y).squaredNorm();
    if (r < best) {
      best = r;
      best_x = x;
    }
  }
  return best;
}

TEST(NonnegativeLeastSquares, MatchesExhaustiveEnumerationOnRandomProblems) {
  std::mt19937 rng(3);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 2 + trial % 6, m = (trial % 3 == 0) ? n - 1 : n + 3;  // some under-determined
    MatX B(m, n);
    VecX y(m);
    for (int i = 0; i < m; ++i) {
      y[i] = N(rng);
      for (int j = 0; j < n; ++j) B(i, j) = N(rng);
    }
    VecX x(n), ref(n);
    NonnegativeLeastSquares nnls(n);
    const NonnegativeLeastSquares::Result r = nnls.solve(B.transpose() * B, B.transpose() * y, x);
    ASSERT_TRUE(r.converged) << "trial " << trial;
    EXPECT_GE(x.minCoeff(), 0.0);
    const double best = brute_force_nnls(B, y, ref);
    EXPECT_NEAR((B * x - y).squaredNorm(), best, 1e-9 * (1 + best)) << "trial " << trial;
    // KKT: the gradient Bᵀ(y − Bx) vanishes on the positive entries and is ≤ 0 on the zero ones
    const VecX w = B.transpose() * (y - B * x);
    for (int i = 0; i < n; ++i) EXPECT_LE(x[i] > 0 ? std::abs(w[i]) : w[i], 1e-9) << "trial " << trial << " i " << i;
  }
}

TEST(NonnegativeLeastSquares, PositiveUnconstrainedSolutionIsKept) {
  MatX B(3, 2);
  B << 1, 0, 0, 1, 1, 1;
  const VecX x_true = (VecX(2) << 0.5, 2.0).finished();
  VecX x(2);
  NonnegativeLeastSquares nnls(2);
  nnls.solve(B.transpose() * B, B.transpose() * (B * x_true), x);
  EXPECT_NEAR((x - x_true).norm(), 0.0, 1e-12);
}

/// The 18-DOF model standing (q = 0: both feet flat, see the model file) with its 8 foot points.
struct Standing {
  Model model = load_shipped_or_random("lower_body_18dof.yaml");
  Data data{model};
  std::vector<ContactForceDistribution::Contact> contacts;
  std::vector<std::string> names;
  VecX q = VecX::Zero(model.nq), qd = VecX::Zero(model.nq), qdd = VecX::Zero(model.nq);
  Standing() {
    for (const NamedPoint& p : model.points)
      if (p.kind == "contact") {
        contacts.push_back({p.joint, p.position});
        names.push_back(p.name);
      }
  }
  double weight() const { return model.total_mass * std::abs(model.gravity[2]); }
  int nc() const { return static_cast<int>(contacts.size()); }
};

TEST(ContactForceDistribution, StandingIsBalancedInsideThePyramidsAndCarriesTheWeight) {
  Standing s;
  ASSERT_EQ(s.nc(), 8);
  ContactForceDistribution dist(s.model, s.contacts, 0.8);
  const VecX& tau = inverse_dynamics(s.model, s.data, s.q, s.qd, s.qdd);
  VecX f(3 * s.nc()), f_ref = VecX::Zero(3 * s.nc());
  const auto r = dist.solve(s.data, tau, std::vector<bool>(s.nc(), true), f_ref, f);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.unbalanced, 1e-6 * s.weight());
  double fz = 0.0;
  for (int c = 0; c < s.nc(); ++c) {
    const Vec3 fc = f.segment<3>(3 * c);
    EXPECT_GE(fc.z(), -1e-12);
    EXPECT_LE(std::abs(fc.x()), 0.8 * fc.z() + 1e-9);
    EXPECT_LE(std::abs(fc.y()), 0.8 * fc.z() + 1e-9);
    fz += fc.z();
  }
  EXPECT_NEAR(fz, s.weight(), 1e-6 * s.weight());
}

TEST(ContactForceDistribution, ForcesNearestTheReferenceAmongTheBalancingOnes) {
  // a balancing reference comes back unchanged; a reference that pulls (F_z < 0) still gives
  // balancing forces that push
  Standing s;
  ContactForceDistribution dist(s.model, s.contacts, 0.8);
  const VecX tau = inverse_dynamics(s.model, s.data, s.q, s.qd, s.qdd);
  const std::vector<bool> all(s.nc(), true);
  VecX f0(3 * s.nc()), f1(3 * s.nc()), pull = VecX::Zero(3 * s.nc());
  dist.solve(s.data, tau, all, VecX::Zero(3 * s.nc()), f0);
  dist.solve(s.data, tau, all, f0, f1);
  EXPECT_LT((f1 - f0).norm(), 1e-6 * s.weight());
  for (int c = 0; c < s.nc(); ++c) pull[3 * c + 2] = -100.0;
  const auto r = dist.solve(s.data, tau, all, pull, f1);
  EXPECT_LT(r.unbalanced, 1e-6 * s.weight());
  for (int c = 0; c < s.nc(); ++c) EXPECT_GE(f1[3 * c + 2], -1e-12);
}

TEST(ContactForceDistribution, OnePointUnderTheHeelCannotBalanceTheStandingBody) {
  Standing s;
  ContactForceDistribution dist(s.model, s.contacts, 0.8);
  const VecX tau = inverse_dynamics(s.model, s.data, s.q, s.qd, s.qdd);
  std::vector<bool> heel(s.nc(), false);
  for (int c = 0; c < s.nc(); ++c) heel[c] = s.names[c] == "right_heel";
  VecX f(3 * s.nc());
  const auto r = dist.solve(s.data, tau, heel, VecX::Zero(3 * s.nc()), f);
  // the weight acts ~0.1 m from the heel point: a moment of the order of 70 N m stays unbalanced
  EXPECT_GT(r.unbalanced, 10.0);
  for (int c = 0; c < s.nc(); ++c)
    if (!heel[c]) {
      EXPECT_EQ(f.segment<3>(3 * c).norm(), 0.0);
    }
}

TEST(ContactForceDistribution, FrictionLimitsTheHorizontalPush) {
  // accelerating the whole body forward by a (pelvis_tx) needs m a of friction: balanced for
  // a < μ g, not for a > μ g. μ is small so that a stays small: the push at the floor must also
  // move the centre of pressure back by a h / g, and at q = 0 the CoM is only a few cm ahead of
  // the heels (measured: balanced up to a ≈ 0.3 m/s² whatever μ)
  Standing s;
  const int tx = s.model.joint_index("pelvis_tx");
  ASSERT_GE(tx, 0);
  const double mu = 0.01, g = std::abs(s.model.gravity[2]);
  ContactForceDistribution dist(s.model, s.contacts, mu);
  const std::vector<bool> all(s.nc(), true);
  VecX f(3 * s.nc());
  for (const double a : {0.5 * mu * g, 2.0 * mu * g}) {
    s.qdd.setZero();
    s.qdd[tx] = a;
    const VecX tau = inverse_dynamics(s.model, s.data, s.q, s.qd, s.qdd);
    const auto r = dist.solve(s.data, tau, all, VecX::Zero(3 * s.nc()), f);
    if (a < mu * g) {
      EXPECT_LT(r.unbalanced, 1e-6 * s.weight()) << "a = " << a;
      double fx = 0.0;
      for (int c = 0; c < s.nc(); ++c) fx += f[3 * c];
      EXPECT_NEAR(fx, s.model.total_mass * a, 1e-6 * s.weight());
    } else {
      EXPECT_GT(r.unbalanced, 0.1 * s.model.total_mass * (a - mu * g)) << "a = " << a;
    }
  }
}

TEST(ContactForceDistribution, RejectsBadSettings) {
  Standing s;
  EXPECT_THROW(ContactForceDistribution(s.model, s.contacts, 0.0), std::invalid_argument);
  EXPECT_THROW(ContactForceDistribution(s.model, s.contacts, 0.5, -1.0), std::invalid_argument);
  EXPECT_THROW(ContactForceDistribution(s.model, {{99, Vec3::Zero()}}, 0.5), std::invalid_argument);
}

}  // namespace
}  // namespace predyn
