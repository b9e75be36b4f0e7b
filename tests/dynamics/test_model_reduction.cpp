// lock_joints: the reduced model against the full model with the locked joints at rest (q̇ = q̈ = 0)
// — Eq. 1 torques on the kept joints, point positions, mass and centre of mass must agree.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <random>

#include "dynamics/lagrangian.hpp"
#include "dynamics/model_reduction.hpp"
#include "dynamics/points.hpp"
#include "dynamics/whole_body.hpp"
#include "problems/common/dynamics_checks.hpp"
#include "support/shipped_models.hpp"

namespace predyn {
namespace {

/// Locks every `stride`-th joint from `first` on (at random values within the limits) and compares.
void expect_reduction_exact(const Model& full, int first, int stride, unsigned seed) {
  std::mt19937 rng(seed);
  const int n = full.nq;
  const VecX x = random_state(full, "q,qd,qdd", rng);
  VecX q = x.segment(0, n), qd = x.segment(n, n), qdd = x.segment(2 * n, n);
  std::vector<int> locked;
  for (int j = first; j < n; j += stride) {
    locked.push_back(j);
    qd[j] = qdd[j] = 0.0;
  }
  const ReducedModel red = lock_joints(full, locked, q);
  const Model& m = red.model;
  ASSERT_EQ(m.nq + static_cast<int>(locked.size()), n);
  EXPECT_NEAR(m.total_mass, full.total_mass, 1e-12 * full.total_mass);
  VecX qr(m.nq), qdr(m.nq), qddr(m.nq);
  for (int r = 0; r < m.nq; ++r) {
    qr[r] = q[red.kept[r]];
    qdr[r] = qd[red.kept[r]];
    qddr[r] = qdd[red.kept[r]];
  }
  Data df(full), dr(m);
  const VecX tau_full = inverse_dynamics(full, df, q, qd, qdd);
  const VecX tau_red = inverse_dynamics(m, dr, qr, qdr, qddr);
  const double scale = 1.0 + tau_full.cwiseAbs().maxCoeff();
  for (int r = 0; r < m.nq; ++r)
    EXPECT_NEAR(tau_red[r], tau_full[red.kept[r]], 1e-10 * scale) << "joint " << m.joints[r].name;
  ASSERT_EQ(m.points.size(), full.points.size());
  for (size_t i = 0; i < m.points.size(); ++i) {
    const Vec3 pf = point_position(df, full.points[i].joint, full.points[i].position);
    const Vec3 pr = point_position(dr, m.points[i].joint, m.points[i].position);
    EXPECT_LT((pf - pr).norm(), 1e-12) << full.points[i].name;
  }
  EXPECT_LT((center_of_mass(full, df, q) - center_of_mass(m, dr, qr)).norm(), 1e-12);
}

TEST(ModelReduction, WholeBodyUpperBodyAndScatteredJointsMatchTheFullModel) {
  const Model full = load_shipped_or_random("whole_body_55dof.yaml");
  expect_reduction_exact(full, 20, 1, 1u);  // spine, arms, head: the walking "upper body held"
  expect_reduction_exact(full, 7, 3, 2u);   // joints in the middle of chains: children re-attached
}

TEST(ModelReduction, RandomTreesMatchTheFullModel) {
  for (int size : {7, 12, 20}) {
    const Model full = load_shipped_or_random(fmt::format("random_tree_{}", size));
    expect_reduction_exact(full, 1, 2, 10u + size);
  }
}

TEST(ModelReduction, BadRequestsThrowWithTheOffendingValues) {
  const Model full = load_shipped_or_random("lower_body_18dof.yaml");
  const VecX q = VecX::Zero(full.nq);
  EXPECT_THROW(lock_joints(full, {full.nq}, q), std::invalid_argument);
  EXPECT_THROW(lock_joints(full, {0}, VecX::Zero(3)), std::invalid_argument);
  std::vector<int> all(full.nq);
  for (int j = 0; j < full.nq; ++j) all[j] = j;
  EXPECT_THROW(lock_joints(full, all, q), std::invalid_argument);
  try {
    lock_joints(full, {full.nq + 4}, q);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(full.nq + 4)), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace predyn
