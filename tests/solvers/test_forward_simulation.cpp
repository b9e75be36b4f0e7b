// Forward dynamics and the CVODES integrator: forward_dynamics inverts inverse_dynamics, the
// integrator reproduces closed forms and conserves energy, a sampled motion is replayed by forward
// dynamics from its own inverse-dynamics torques, and failures come back as statuses.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include "dynamics/forward_dynamics.hpp"
#include "dynamics/lagrangian.hpp"
#include "dynamics/whole_body.hpp"
#include "problems/common/dynamics_checks.hpp"
#include "problems/common/motion_csv.hpp"
#include "solvers/forward_simulation.hpp"
#include "support/shipped_models.hpp"

using namespace predyn;
using solvers::simulate;
using solvers::SimulationOptions;
using solvers::SimulationResult;

namespace {

double rel_err(const VecX& a, const VecX& b) {
  return (a - b).lpNorm<Eigen::Infinity>() / (1.0 + b.lpNorm<Eigen::Infinity>());
}

std::vector<double> linspace(double a, double b, int n) {
  std::vector<double> t(n);
  for (int i = 0; i < n; ++i) t[i] = a + (b - a) * i / (n - 1);
  return t;
}

class EveryModel : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { model = load_shipped_or_random(GetParam()); }
  Model model;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// forward_dynamics

/// The accuracy a backward-stable solve can promise: 1e-9, or κ(M)·1e-16 when M is so badly
/// conditioned that rounding in τ and h alone moves q̈ by more. Random states put the 55-DOF model's
/// 3-DOF joint chains (the virtual pelvis rotations, the shoulders) near gimbal lock, where two joint
/// axes nearly align and M's smallest eigenvalue — the opposite motion of those two joints — goes to
/// zero: measured κ up to 3.8e8 (κ = 4.4e5 at q = 0), with 4e-9 relative error in q̈ at 1.6e-3 rad
/// from the pelvis lock. A property of the coordinates, not of the solver: the backward error (the
/// residual, checked separately) stays at rounding level there too.
double forward_tolerance(const MatX& M) {
  const Eigen::VectorXd lambda = Eigen::SelfAdjointEigenSolver<MatX>(M, Eigen::EigenvaluesOnly).eigenvalues();
  return std::max(1e-9, 1e-16 * lambda.maxCoeff() / lambda.minCoeff());
}

TEST_P(EveryModel, ForwardDynamicsInvertsInverseDynamicsOn100States) {
  Data d(model);
  std::mt19937 rng(21);
  VecX qdd(model.nq);
  int conditioned = 0;  // states where κ(M) sets the tolerance
  for (int s = 0; s < 100; ++s) {
    const VecX x = random_state(model, "q,qd,qdd", rng);
    const VecX q = x.head(model.nq), qd = x.segment(model.nq, model.nq), qdd_ref = x.tail(model.nq);
    const VecX tau = inverse_dynamics(model, d, q, qd, qdd_ref);
    forward_dynamics(model, d, q, qd, tau, qdd);
    // Backward error: M q̈ + h reproduces τ to rounding (forward_dynamics leaves M in d.M, h in d.tau).
    ASSERT_LT(rel_err(d.M * qdd + d.tau, tau), 1e-13) << "state " << s;
    const double tolerance = forward_tolerance(d.M);
    conditioned += tolerance > 1e-9;
    ASSERT_LT(rel_err(qdd, qdd_ref), tolerance)
        << "state " << s << "\nforward " << qdd.transpose() << "\nexpected " << qdd_ref.transpose();
  }
  if (conditioned > 0) std::printf("%s: %d of 100 states with kappa(M) > 1e7\n", GetParam().c_str(), conditioned);
}

TEST_P(EveryModel, ForwardDynamicsWithExternalForcesInvertsInverseDynamics) {
  if (model.points.empty()) GTEST_SKIP() << "no named points";
  Data d(model);
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> u(-100, 100);
  VecX qdd(model.nq), tau_ext(model.nq);
  std::vector<ExternalPointForce> forces;
  for (int s = 0; s < 100; ++s) {
    const VecX x = random_state(model, "q,qd,qdd", rng);
    const VecX q = x.head(model.nq), qd = x.segment(model.nq, model.nq), qdd_ref = x.tail(model.nq);
    forces.clear();
    tau_ext.setZero();
    forward_kinematics(model, d, q);
    for (const NamedPoint& p : model.points) {
      forces.push_back({p.joint, p.position, Vec3(u(rng), u(rng), u(rng)), 0.1 * Vec3(u(rng), u(rng), u(rng))});
      add_external_force(model, d, p.joint, p.position, forces.back().force, forces.back().moment, tau_ext);
    }
    // M q̈ + h = τ + τ_ext  ⇒  the joint torques that produce q̈ under these forces are ID − τ_ext.
    const VecX tau = inverse_dynamics(model, d, q, qd, qdd_ref) - tau_ext;
    forward_dynamics(model, d, q, qd, tau, forces, qdd);
    ASSERT_LT(rel_err(qdd, qdd_ref), forward_tolerance(d.M)) << "state " << s;
  }
}

INSTANTIATE_TEST_SUITE_P(Models, EveryModel, ::testing::ValuesIn(all_test_model_names()),
                         [](const auto& info) { return sanitize_test_name(info.param); });

namespace {

/// Two prismatic joints sliding along one axis, only the second carrying mass: M = m [1 1; 1 1]
/// up to rounding (the random origin rotation makes the two axes equal only to rounding).
Model coaxial_sliders() {
  Model m;
  m.name = "coaxial_sliders";
  Joint a;
  a.name = "outer";
  a.type = JointType::Prismatic;
  a.origin.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  Joint b;
  b.name = "inner";
  b.parent = 0;
  b.type = JointType::Prismatic;
  b.has_segment = true;
  b.segment.mass = 2.0;
  b.segment.com = Vec3(0.1, 0.2, 0.3);
  b.segment.inertia = Vec3(0.02, 0.03, 0.04).asDiagonal();
  m.joints = {a, b};
  m.finalize();
  return m;
}

/// A pendulum whose last joint carries no segment: M has an exactly zero row.
Model massless_leaf() {
  Model m;
  m.name = "massless_leaf";
  Joint a;
  a.name = "shoulder";
  a.a = 0.4;
  a.has_segment = true;
  a.segment.mass = 1.0;
  a.segment.com = Vec3(-0.2, 0, 0);
  a.segment.inertia = Vec3(0.001, 0.01, 0.01).asDiagonal();
  Joint b;
  b.name = "wrist";
  b.parent = 0;
  b.a = 0.1;
  m.joints = {a, b};
  m.finalize();
  return m;
}

}  // namespace

TEST(ForwardDynamics, SingularMassMatrixThrowsNamingTheModel) {
  for (const Model& model : {coaxial_sliders(), massless_leaf()}) {
    Data d(model);
    const VecX q = VecX::Constant(model.nq, 0.3), qd = VecX::Constant(model.nq, 0.5), tau = VecX::Ones(model.nq);
    VecX qdd(model.nq);
    try {
      forward_dynamics(model, d, q, qd, tau, qdd);
      FAIL() << model.name << ": no exception; qdd = " << qdd.transpose();
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("'" + model.name + "'"), std::string::npos) << what;
      EXPECT_NE(what.find("singular"), std::string::npos) << what;
      EXPECT_NE(what.find(model.joints[1].name), std::string::npos) << what;  // the degenerate joint
    }
  }
}

TEST(ForwardDynamics, RejectsWrongSizes) {
  const Model model = load_shipped_or_random("pendulum_3link.yaml");
  Data d(model);
  const VecX ok = VecX::Zero(model.nq), bad = VecX::Zero(model.nq + 1);
  VecX qdd(model.nq);
  EXPECT_THROW(forward_dynamics(model, d, bad, ok, ok, qdd), std::invalid_argument);
  EXPECT_THROW(forward_dynamics(model, d, ok, ok, bad, qdd), std::invalid_argument);
  EXPECT_THROW(forward_dynamics(model, d, ok, ok, d.tau, qdd), std::invalid_argument);
  const ExternalPointForce f{model.nq, Vec3::Zero(), Vec3::UnitX(), Vec3::Zero()};
  EXPECT_THROW(forward_dynamics(model, d, ok, ok, ok, std::span(&f, 1), qdd), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// simulate: closed forms and invariants

TEST(Simulate, HarmonicOscillatorsMatchTheClosedForm) {
  // q̈_i = −ω_i² q_i:  q_i(t) = q0_i cos ω_i t + (q̇0_i / ω_i) sin ω_i t, over 10 s (≈ 5 periods of the fast one).
  const Eigen::Vector2d w(1.0, 3.0), q0(1.0, 0.5), qd0(0.0, 1.0);
  auto accel = [&](double, const VecX& q, const VecX&, VecX& qdd) {
    qdd = -w.array().square().matrix().cwiseProduct(q);
  };
  const std::vector<double> times = linspace(0.0, 10.0, 101);
  for (const bool adams : {true, false}) {
    SimulationOptions o;
    o.adams = adams;
    const SimulationResult r = simulate(2, accel, q0, qd0, times, o);
    ASSERT_TRUE(r.ok) << r.status;
    EXPECT_EQ(r.status, "CV_SUCCESS");
    ASSERT_EQ(r.times, times);
    ASSERT_EQ(r.q.rows(), 101);
    double worst = 0.0;
    for (int i = 0; i < 101; ++i) {
      const Eigen::Array2d wt = w.array() * times[i];
      const Eigen::Vector2d q = q0.array() * wt.cos() + qd0.array() / w.array() * wt.sin();
      const Eigen::Vector2d qd = -q0.array() * w.array() * wt.sin() + qd0.array() * wt.cos();
      worst = std::max({worst, (r.q.row(i).transpose() - q).lpNorm<Eigen::Infinity>(),
                        (r.qd.row(i).transpose() - qd).lpNorm<Eigen::Infinity>()});
    }
    std::printf("harmonic oscillators, %s: worst error %.2e over 10 s, %ld steps, %ld evaluations\n",
                adams ? "Adams" : "BDF", worst, r.steps, r.rhs_evaluations);
    // Global error after ~1300 steps at local tolerances 1e-10 (measured 1.3e-7 Adams, 7e-8 BDF).
    EXPECT_LT(worst, 1e-6) << (adams ? "Adams" : "BDF");
    EXPECT_GT(r.steps, 0);
    EXPECT_GE(r.rhs_evaluations, r.steps);
  }
}

TEST(Simulate, PendulumReleasedFromRestConservesEnergy) {
  const Model model = load_shipped_or_random("pendulum_3link.yaml");
  Data d(model);
  const VecX zero_tau = VecX::Zero(model.nq);
  auto accel = [&](double, const VecX& q, const VecX& qd, VecX& out) {
    forward_dynamics(model, d, q, qd, zero_tau, out);
  };
  const VecX q0 = Eigen::Vector3d(1.2, -0.8, 1.5), qd0 = VecX::Zero(3);
  const std::vector<double> times = linspace(0.0, 2.0, 201);
  const SimulationResult r = simulate(model.nq, accel, q0, qd0, times, {});
  ASSERT_TRUE(r.ok) << r.status;
  // E = ½ q̇ᵀ M(q) q̇ − m gᵀ c(q); the drift is measured against the peak kinetic energy, the energy
  // actually exchanged (E itself depends on the potential's datum).
  Data e(model);
  auto energy = [&](int i, double* kinetic) {
    const VecX q = r.q.row(i).transpose(), qd = r.qd.row(i).transpose();
    *kinetic = 0.5 * qd.dot(mass_matrix(model, e, q) * qd);
    return *kinetic - model.total_mass * model.gravity.head<3>().dot(center_of_mass(model, e, q));
  };
  double t0 = 0.0, peak = 0.0, kinetic = 0.0, drift = 0.0;
  const double E0 = energy(0, &t0);
  for (int i = 1; i < r.q.rows(); ++i) {
    drift = std::max(drift, std::abs(energy(i, &kinetic) - E0));
    peak = std::max(peak, kinetic);
  }
  std::printf(
      "3-link pendulum, 2 s: energy drift %.2e J, peak kinetic energy %.3f J (relative %.2e), %ld steps, "
      "%ld evaluations\n",
      drift, peak, drift / peak, r.steps, r.rhs_evaluations);
  ASSERT_GT(peak, 1.0);  // it really swings
  EXPECT_LT(drift / peak, 1e-7);
}

// ---------------------------------------------------------------------------------------------
// Replay of a sampled motion by forward dynamics (the walk's verification, without contact)

TEST(Simulate, SampleMotionReplaysFromItsInverseDynamicsTorques) {
  const Model model = load_shipped_or_random("lower_body_18dof.yaml");
  const Motion motion =
      read_motion_csv(std::string(PREDYN_SOURCE_DIR) + "/problems/data/sample_motion_18dof.csv", model);
  const int n = model.nq, samples = static_cast<int>(motion.time.size());
  ASSERT_EQ(n, 18);
  Data d(model), d_ref(model);
  // τ at every sample by inverse dynamics of the motion's own (q, q̇, q̈) — on the six virtual joints
  // too: without ground contact they carry the residual forces that make the replay consistent, so
  // this is a full 18-DOF replay of the floating base.
  Eigen::MatrixXd tau(samples, n);
  for (int k = 0; k < samples; ++k)
    tau.row(k) = inverse_dynamics(model, d, motion.q.row(k).transpose(), motion.qd.row(k).transpose(),
                                  motion.qdd.row(k).transpose())
                     .transpose();
  // The motion between samples is the cubic spline through q (as read_motion_csv differentiates it).
  std::vector<CubicSpline> tau_of_t, q_of_t;
  for (int j = 0; j < n; ++j) {
    const VecX tj = tau.col(j), qj = motion.q.col(j);
    tau_of_t.emplace_back(motion.time, std::span<const double>(tj.data(), samples));
    q_of_t.emplace_back(motion.time, std::span<const double>(qj.data(), samples));
  }
  VecX tau_t(n), q_t(n), qd_t(n), qdd_t(n);
  // What the walking verification does: τ interpolated between the nodes.
  auto spline_torques = [&](double t, const VecX& q, const VecX& qd, VecX& qdd) {
    for (int j = 0; j < n; ++j) tau_t[j] = tau_of_t[j].value(t);
    forward_dynamics(model, d, q, qd, tau_t, qdd);
  };
  // The exact torques of the spline motion at every t: isolates integrator + forward dynamics.
  auto exact_torques = [&](double t, const VecX& q, const VecX& qd, VecX& qdd) {
    for (int j = 0; j < n; ++j) {
      const CubicSpline::Derivatives e = q_of_t[j].evaluate(t);
      q_t[j] = e.value;
      qd_t[j] = e.first;
      qdd_t[j] = e.second;
    }
    forward_dynamics(model, d, q, qd, inverse_dynamics(model, d_ref, q_t, qd_t, qdd_t), qdd);
  };
  auto q_ref = [&](double t) {
    VecX q(n);
    for (int j = 0; j < n; ++j) q[j] = q_of_t[j].value(t);
    return q;
  };

  // One window per sample interval, from the sample's (q, q̇) — the walking verification's scheme —
  // compared with the motion at the window's midpoint and end.
  struct Replay {
    double worst_q = 0.0, worst_qd = 0.0, seconds = 0.0;
    long steps = 0, evaluations = 0;
  };
  auto replay = [&](const solvers::AccelerationFunction& accel) {
    Replay out;
    for (int k = 0; k + 1 < samples; ++k) {
      const double t0 = motion.time[k], t1 = motion.time[k + 1];
      const auto start = std::chrono::steady_clock::now();
      const SimulationResult r =
          simulate(n, accel, motion.q.row(k).transpose(), motion.qd.row(k).transpose(), {t0, 0.5 * (t0 + t1), t1});
      out.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      EXPECT_TRUE(r.ok) << "window " << k << ": " << r.status;
      if (!r.ok) return out;
      out.steps += r.steps;
      out.evaluations += r.rhs_evaluations;
      out.worst_q = std::max({out.worst_q, (r.q.row(1).transpose() - q_ref(0.5 * (t0 + t1))).lpNorm<Eigen::Infinity>(),
                              (r.q.row(2) - motion.q.row(k + 1)).lpNorm<Eigen::Infinity>()});
      out.worst_qd = std::max(out.worst_qd, (r.qd.row(2) - motion.qd.row(k + 1)).lpNorm<Eigen::Infinity>());
    }
    return out;
  };
  const int windows = samples - 1;
  for (const bool exact : {false, true}) {
    const Replay r = replay(exact ? solvers::AccelerationFunction(exact_torques) : spline_torques);
    std::printf(
        "18-DOF replay, %s torques, %d windows of %.3f s: worst |dq| %.2e (rad or m), worst |dqd| at the "
        "ends %.2e; per window %.1f steps, %.1f evaluations, %.0f us\n",
        exact ? "exact" : "spline", windows, motion.time[1] - motion.time[0], r.worst_q, r.worst_qd,
        double(r.steps) / windows, double(r.evaluations) / windows, 1e6 * r.seconds / windows);
    if (exact) {
      // Only the integrator's tolerances and rounding (measured 1.1e-10 rad, 1.4e-9 rad/s).
      EXPECT_LT(r.worst_q, 1e-8);
      EXPECT_LT(r.worst_qd, 1e-7);
    } else {
      // The torque spline through the samples cannot follow the true τ(t), which has kinks at the
      // samples (the motion's q̈ is piecewise linear): the replay's q̈ is off by up to ~0.5 rad/s² at
      // the ankles, which moves q by 2.8e-5 rad over 0.01 s (measured; at every tolerance from 1e-6
      // to 1e-10 — it is interpolation, not integration, error). Well below the walk's
      // 1e-3 rad, but it grows like h³: thinning the same motion to 0.02 / 0.05 s nodes gave
      // 2.7e-4 / 1.1e-2 rad.
      EXPECT_LT(r.worst_q, 1e-4);
      EXPECT_LT(r.worst_qd, 2e-2);
    }
  }

  // The whole motion in one run from the first sample, open loop: a floating 18-DOF body driven by
  // recorded torques has no restoring force, so the window errors above compound (measured 0.087
  // rad after 1.2 s). Reported, not bounded: it is why the verification restarts at every node.
  const SimulationResult whole =
      simulate(n, spline_torques, motion.q.row(0).transpose(), motion.qd.row(0).transpose(), motion.time);
  ASSERT_TRUE(whole.ok) << whole.status;
  double worst_whole = 0.0;
  for (int k = 0; k < samples; ++k)
    worst_whole = std::max(worst_whole, (whole.q.row(k) - motion.q.row(k)).lpNorm<Eigen::Infinity>());
  std::printf("18-DOF replay, one run over %.2f s: worst |dq| %.2e, %ld steps, %ld evaluations\n",
              motion.time.back() - motion.time.front(), worst_whole, whole.steps, whole.rhs_evaluations);
}

// ---------------------------------------------------------------------------------------------
// simulate: failures are statuses, never crashes

TEST(Simulate, ThrowingCallbackGivesTheMessage) {
  auto accel = [](double t, const VecX& q, const VecX&, VecX& qdd) {
    if (t > 0.5) throw std::runtime_error("boom from the callback");
    qdd = -q;
  };
  const VecX q0 = VecX::Ones(1), qd0 = VecX::Zero(1);
  for (const bool adams : {true, false}) {
    SimulationOptions o;
    o.adams = adams;
    const SimulationResult r = simulate(1, accel, q0, qd0, linspace(0.0, 1.0, 11), o);
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.status.rfind("CV_", 0), 0u) << r.status;  // the CVODES flag name first
    EXPECT_NE(r.status.find("boom from the callback"), std::string::npos) << r.status;
    // The output times before the failure are kept (0.5 itself needs a step past it, which throws).
    ASSERT_GE(r.times.size(), 5u);
    EXPECT_LT(r.times.size(), 11u);
    EXPECT_EQ(r.q.rows(), static_cast<Eigen::Index>(r.times.size()));
    EXPECT_NEAR(r.q(4, 0), std::cos(0.4), 1e-7);
    // …and the run ends promptly: CVODES' fixed-point iteration would otherwise retry ever smaller
    // steps toward t = 0.5 until max_steps (10^5 steps).
    EXPECT_LT(r.rhs_evaluations, 1000) << r.status;
  }
  // Throwing at the very first evaluation.
  auto always = [](double, const VecX&, const VecX&, VecX&) { throw std::logic_error("no accelerations here"); };
  const SimulationResult r = simulate(1, always, q0, qd0, {0.0, 1.0});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.status.find("no accelerations here"), std::string::npos) << r.status;
  EXPECT_EQ(r.times.size(), 1u);
}

TEST(Simulate, SingularModelInTheCallbackIsAStatus) {
  const Model model = massless_leaf();
  Data d(model);
  const VecX tau = VecX::Zero(model.nq);
  auto accel = [&](double, const VecX& q, const VecX& qd, VecX& qdd) { forward_dynamics(model, d, q, qd, tau, qdd); };
  const SimulationResult r = simulate(model.nq, accel, VecX::Zero(2), VecX::Zero(2), {0.0, 0.1});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.status.find("'massless_leaf'"), std::string::npos) << r.status;
}

TEST(Simulate, NonFiniteAccelerationAndStepLimitFail) {
  const VecX q0 = VecX::Ones(1), qd0 = VecX::Zero(1);
  auto nan_after = [](double t, const VecX& q, const VecX&, VecX& qdd) {
    qdd = -q;
    if (t > 0.25) qdd[0] = std::nan("");
  };
  const SimulationResult r = simulate(1, nan_after, q0, qd0, {0.0, 0.2, 1.0});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.status.find("non-finite acceleration"), std::string::npos) << r.status;
  EXPECT_EQ(r.times.size(), 2u);
  EXPECT_LT(r.rhs_evaluations, 1000) << r.status;

  SimulationOptions few;
  few.max_steps = 5;
  auto oscillator = [](double, const VecX& q, const VecX&, VecX& qdd) { qdd = -q; };
  const SimulationResult s = simulate(1, oscillator, q0, qd0, {0.0, 100.0}, few);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.status.rfind("CV_TOO_MUCH_WORK", 0), 0u) << s.status;

  const SimulationResult nan_start = simulate(1, oscillator, VecX::Constant(1, std::nan("")), qd0, {0.0, 1.0});
  EXPECT_FALSE(nan_start.ok);
}

TEST(Simulate, RejectsBadArguments) {
  auto f = [](double, const VecX& q, const VecX&, VecX& qdd) { qdd = -q; };
  const VecX one = VecX::Ones(1);
  EXPECT_THROW(simulate(0, f, one, one, {0.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(simulate(2, f, one, one, {0.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(simulate(1, f, one, one, {}), std::invalid_argument);
  EXPECT_THROW(simulate(1, f, one, one, {0.0, 1.0, 1.0}), std::invalid_argument);
  SimulationOptions o;
  o.rtol = o.atol = 0.0;
  EXPECT_THROW(simulate(1, f, one, one, {0.0, 1.0}, o), std::invalid_argument);
  o = {};
  o.max_steps = 0;
  EXPECT_THROW(simulate(1, f, one, one, {0.0, 1.0}, o), std::invalid_argument);
  // One output time: just the initial state.
  const SimulationResult r = simulate(1, f, one, one, {0.5});
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.q.rows(), 1);
  EXPECT_EQ(r.rhs_evaluations, 0);
}
