// Physics against independent code paths: recursive Newton–Euler (3-vector, different algorithm),
// the paper's Eq. 1 in local frames, and identities (M symmetric positive definite, M q̈ + h = τ,
// static ZMP = ground projection of the centre of mass, Jᵀ F against Newton–Euler with forces).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

#include "dynamics/lagrangian.hpp"
#include "dynamics/model_io.hpp"
#include "dynamics/points.hpp"
#include "dynamics/whole_body.hpp"
#include "problems/common/dynamics_checks.hpp"
#include "support/newton_euler.hpp"
#include "support/paper_eq1.hpp"
#include "support/random_model.hpp"
#include "support/shipped_models.hpp"

using namespace predyn;

namespace {

struct State {
  VecX q, qd, qdd;
};
State random_qs(const Model& m, std::mt19937& rng) {
  const VecX x = random_state(m, "q,qd,qdd", rng);
  return {x.head(m.nq), x.segment(m.nq, m.nq), x.tail(m.nq)};
}
double rel_err(const VecX& a, const VecX& b) { return (a - b).lpNorm<Eigen::Infinity>() / (1.0 + b.lpNorm<Eigen::Infinity>()); }

class EveryModel : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { model = load_shipped_or_random(GetParam()); }
  Model model;
};

}  // namespace

TEST_P(EveryModel, LagrangianMatchesNewtonEulerOn100States) {
  Data d(model);
  std::mt19937 rng(11);
  for (int s = 0; s < 100; ++s) {
    const State x = random_qs(model, rng);
    const VecX tau = inverse_dynamics(model, d, x.q, x.qd, x.qdd);
    const VecX ref = oracle::newton_euler_torques(model, x.q, x.qd, x.qdd);
    ASSERT_LT(rel_err(tau, ref), 1e-9) << "state " << s << "\nlagrangian " << tau.transpose() << "\nnewton-euler "
                                       << ref.transpose();
  }
}

TEST_P(EveryModel, WorldFormMatchesPaperEquation1) {
  Data d(model);
  std::mt19937 rng(12);
  for (int s = 0; s < 100; ++s) {
    const State x = random_qs(model, rng);
    const VecX tau = inverse_dynamics(model, d, x.q, x.qd, x.qdd);
    ASSERT_LT(rel_err(tau, test_models::paper_eq1_torques(model, x.q, x.qd, x.qdd)), 1e-10) << "state " << s;
  }
}

TEST_P(EveryModel, MassMatrixIsSymmetricPositiveDefiniteAndConsistent) {
  Data d(model), d2(model);
  std::mt19937 rng(13);
  for (int s = 0; s < 100; ++s) {
    const State x = random_qs(model, rng);
    const MatX M = mass_matrix(model, d, x.q);
    ASSERT_LT((M - M.transpose()).lpNorm<Eigen::Infinity>(), 1e-12 * (1 + M.lpNorm<Eigen::Infinity>()));
    ASSERT_EQ(Eigen::LLT<MatX>(M).info(), Eigen::Success) << "M not positive definite at state " << s;
    inverse_dynamics_derivatives(model, d2, x.q, x.qd, x.qdd);
    ASSERT_LT((d2.M - M).lpNorm<Eigen::Infinity>(), 1e-10 * (1 + M.lpNorm<Eigen::Infinity>()));
    // M q̈ + h(q, q̇) = τ
    VecX h(model.nq);
    bias_forces(model, d, x.q, x.qd, h);
    const VecX tau = inverse_dynamics(model, d, x.q, x.qd, x.qdd);
    ASSERT_LT(rel_err(M * x.qdd + h, tau), 1e-10);
  }
}

TEST_P(EveryModel, ExternalForcesMatchNewtonEuler) {
  if (model.points.empty()) GTEST_SKIP() << "no named points";
  Data d(model);
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> u(-100, 100);
  for (int s = 0; s < 100; ++s) {
    const State x = random_qs(model, rng);
    std::vector<oracle::ExternalPointForce> forces;
    VecX tau_ext = VecX::Zero(model.nq);
    forward_kinematics(model, d, x.q);
    for (const NamedPoint& p : model.points) {
      const Vec3 F(u(rng), u(rng), u(rng));
      forces.push_back({p.joint, p.position, F});
      add_external_force(model, d, p.joint, p.position, F, Vec3::Zero(), tau_ext);
    }
    const VecX tau = inverse_dynamics(model, d, x.q, x.qd, x.qdd);
    ASSERT_LT(rel_err(tau - tau_ext, oracle::newton_euler_torques(model, x.q, x.qd, x.qdd, forces)), 1e-9);
  }
}

TEST_P(EveryModel, StaticZmpIsTheGroundProjectionOfTheCentreOfMass) {
  Data d(model);
  std::mt19937 rng(15);
  const VecX zero = VecX::Zero(model.nq);
  for (int s = 0; s < 100; ++s) {
    const State x = random_qs(model, rng);
    inverse_dynamics(model, d, x.q, zero, zero);
    const Eigen::Vector2d p = zmp(model, d);
    const Vec3 c = oracle::center_of_mass(model, x.q);
    ASSERT_NEAR(p.x(), c.x(), 1e-9 * (1 + c.norm()));
    ASSERT_NEAR(p.y(), c.y(), 1e-9 * (1 + c.norm()));
    ASSERT_LT((center_of_mass(model, d, x.q) - c).norm(), 1e-12 * (1 + c.norm()));
  }
}

TEST_P(EveryModel, ZmpMomentBalanceHoldsInMotion) {
  // Independent check of Eq. 6 in motion: the moment of gravity and inertia forces, summed segment by
  // segment (m c × (c̈ − g) + I ω̇ + ω × I ω), has no horizontal component about the ZMP.
  Data d(model);
  std::mt19937 rng(16);
  for (int s = 0; s < 100; ++s) {
    const State x = random_qs(model, rng);
    inverse_dynamics(model, d, x.q, x.qd, x.qdd);
    const Vec3 g = model.gravity.head<3>();
    const double m = d.e_total[3];
    const Vec3 f = d.G_total.block<1, 3>(3, 0).transpose() - m * g;
    if (f.z() < 0.3 * m * g.norm()) continue;
    const Eigen::Vector2d p = zmp(model, d);
    Vec3 n = Vec3::Zero();
    for (int j = 0; j < model.nq; ++j) {
      const Joint& jt = model.joints[j];
      if (!jt.has_segment) continue;
      const PointState c = point_state(d, j, jt.segment.com);
      const Mat3 R = d.A[j].topLeftCorner<3, 3>();
      const Vec3 w(d.V[j](2, 1), d.V[j](0, 2), d.V[j](1, 0));
      const Vec3 wd(d.Vd[j](2, 1), d.Vd[j](0, 2), d.Vd[j](1, 0));
      const Mat3 I = R * jt.segment.inertia * R.transpose();
      n += jt.segment.mass * c.position.cross(c.acceleration - g) + I * wd + w.cross(I * w);
    }
    const Vec3 P(p.x(), p.y(), 0.0);
    const Vec3 nP = n - P.cross(f);
    ASSERT_LT(std::abs(nP.x()) + std::abs(nP.y()), 1e-8 * (1 + n.norm())) << "state " << s;
  }
}

INSTANTIATE_TEST_SUITE_P(Models, EveryModel, ::testing::ValuesIn(all_test_model_names()),
                         [](const auto& info) { return sanitize_test_name(info.param); });

TEST(PlanarArm, MatchesTheTextbookClosedForm) {
  // planar_arm_2link.yaml: frame j sits at the far end of link j (DH a = l_j), so the centre of
  // mass at −l_j/2 along x is lc_j = l_j/2 from the joint; the in-plane inertia is I_zz.
  const Model m = load_shipped_or_random("planar_arm_2link.yaml");
  ASSERT_EQ(m.nq, 2);
  const double l1 = m.joints[0].a, l2 = m.joints[1].a;
  const double lc1 = l1 + m.joints[0].segment.com.x(), lc2 = l2 + m.joints[1].segment.com.x();
  const double m1 = m.joints[0].segment.mass, m2 = m.joints[1].segment.mass;
  const double I1 = m.joints[0].segment.inertia(2, 2), I2 = m.joints[1].segment.inertia(2, 2);
  Data d(m);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int s = 0; s < 100; ++s) {
    const Eigen::Vector2d q(M_PI * u(rng), M_PI * u(rng)), qd(3 * u(rng), 3 * u(rng)), qdd(5 * u(rng), 5 * u(rng));
    const VecX tau = inverse_dynamics(m, d, q, qd, qdd);
    const Eigen::Vector2d ref = oracle::planar_two_link_torques(l1, lc1, lc2, m1, m2, I1, I2, 9.81, q, qd, qdd);
    ASSERT_LT((tau - ref).norm(), 1e-10 * (1 + ref.norm())) << "state " << s << ": " << tau.transpose() << " vs "
                                                            << ref.transpose();
  }
  // holding the arm horizontal takes g (m1 lc1 + m2 l1 + m2 lc2) at the shoulder and g m2 lc2 at the elbow
  const VecX z = VecX::Zero(2);
  const VecX hold = inverse_dynamics(m, d, z, z, z);
  EXPECT_NEAR(hold[0], 9.81 * (m1 * lc1 + m2 * (l1 + lc2)), 1e-10);
  EXPECT_NEAR(hold[1], 9.81 * m2 * lc2, 1e-10);
}
