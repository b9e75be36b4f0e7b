// predyn against Pinocchio, side by side: one program, one process, the same models, states and
// compiler flags. Built and run by run.sh next to this file (README.md there).
//
// For each body model (lower_body_18dof, whole_body_55dof) it builds the Pinocchio twin of
// predyn's model, first proves the twin exact (τ, ∂τ/∂q, ∂τ/∂q̇ and M of Pinocchio's rnea and
// computeRNEADerivatives against predyn's at random states; aborts otherwise), then times
//   tau/predyn        predyn::inverse_dynamics               (τ, Santos Eq. 1)
//   tau/pinocchio     pinocchio::rnea                        (τ)
//   derivs/predyn     predyn::inverse_dynamics_derivatives   (τ, ∂τ/∂q, ∂τ/∂q̇, M)
//   derivs/pinocchio  pinocchio::computeRNEADerivatives      (τ, ∂τ/∂q, ∂τ/∂v, M upper triangle)
// over one fixed set of random states (iteration i uses state i mod kStates, for both libraries).

// Pinocchio first: it sets Boost.MPL limits that must precede any Boost header.
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "dynamics/lagrangian.hpp"
#include "dynamics/model_io.hpp"

namespace {

using predyn::JointType;
using predyn::Mat4;
using predyn::MatX;
using predyn::VecX;

constexpr int kStates = 64;        // states cycled through by every timing loop
constexpr int kCheckStates = 200;  // random states of the twin check
constexpr double kTolerance = 1e-9;

[[noreturn]] void fail(const std::string& message) {
  std::fprintf(stderr, "bench_vs_pinocchio: %s\n", message.c_str());
  std::exit(2);
}

Mat4 rot_z(double t) {
  Mat4 T = Mat4::Identity();
  T(0, 0) = std::cos(t), T(0, 1) = -std::sin(t), T(1, 0) = std::sin(t), T(1, 1) = std::cos(t);
  return T;
}
Mat4 rot_x(double t) {
  Mat4 T = Mat4::Identity();
  T(1, 1) = std::cos(t), T(1, 2) = -std::sin(t), T(2, 1) = std::sin(t), T(2, 2) = std::cos(t);
  return T;
}
Mat4 trans(double x, double y, double z) {
  Mat4 T = Mat4::Identity();
  T(0, 3) = x, T(1, 3) = y, T(2, 3) = z;
  return T;
}
pinocchio::SE3 se3(const Mat4& T) {
  return pinocchio::SE3(Eigen::Matrix3d(T.topLeftCorner<3, 3>()), Eigen::Vector3d(T.topRightCorner<3, 1>()));
}

/// Pinocchio's model of the same mechanism with the same coordinates (Pinocchio joint j+1 is
/// predyn joint j, q and v in predyn's order).
///
/// predyn: A_j = A_p · F_j · Rz(θ_j) · Tz(d_j) · Tx(a_j) · Rx(α_j) with q_j added to θ_j (revolute)
/// or d_j (prismatic); joint j moves about/along z of A_p · F_j · Rz(θ0) (· Tz(d0) when prismatic),
/// and its segment is expressed in frame j. Pinocchio: oMi = oMparent · placement_i · Rz(q) or
/// Tz(q). So joint j's Pinocchio frame is predyn's frame j before the constant tail
/// B_j = Tz(d0) Tx(a) Rx(α) (revolute) or Tx(a) Rx(α) (prismatic): placement_j = B_p F_j Rz(θ0)
/// [Tz(d0)], and the segment is appended through body placement B_j.
struct Twin {
  pinocchio::Model model;
  std::vector<Mat4> tail;  // B_j: predyn frame j = Pinocchio joint frame j · B_j
};

Twin make_twin(const predyn::Model& m) {
  Twin t;
  t.model.name = m.name + " (twin)";
  t.model.gravity = pinocchio::Motion(Eigen::Vector3d(m.gravity.head<3>()), Eigen::Vector3d::Zero());
  t.tail.resize(m.nq);
  for (int j = 0; j < m.nq; ++j) {
    const predyn::Joint& jt = m.joints[j];
    // Pinocchio needs a depth-first order (each subtree one contiguous block of v).
    if (j > 0 && jt.parent != j - 1) {
      for (int k = j - 1; k != jt.parent; k = m.joints[k].parent)
        if (k < 0) fail("model '" + m.name + "' is not in depth-first order at joint '" + jt.name + "'");
    }
    const bool revolute = jt.type == JointType::Revolute;
    Mat4 pre = jt.origin * rot_z(jt.theta);
    if (!revolute) pre = pre * trans(0, 0, jt.d);
    t.tail[j] = (revolute ? trans(0, 0, jt.d) : Mat4::Identity()) * trans(jt.a, 0, 0) * rot_x(jt.alpha);
    const Mat4 placement = (jt.parent < 0 ? Mat4::Identity() : t.tail[jt.parent]) * pre;
    const pinocchio::JointIndex parent = jt.parent < 0 ? 0 : static_cast<pinocchio::JointIndex>(jt.parent + 1);
    const pinocchio::JointIndex id =
        revolute ? t.model.addJoint(parent, pinocchio::JointModelRZ(), se3(placement), jt.name)
                 : t.model.addJoint(parent, pinocchio::JointModelPZ(), se3(placement), jt.name);
    if (id != static_cast<pinocchio::JointIndex>(j + 1) || t.model.idx_vs[id] != j)
      fail("twin of '" + m.name + "': unexpected joint index for '" + jt.name + "'");
    if (jt.has_segment) {
      const predyn::Segment& s = jt.segment;
      t.model.appendBodyToJoint(id, pinocchio::Inertia(s.mass, s.com, s.inertia), se3(t.tail[j]));
    }
  }
  if (t.model.nq != m.nq || t.model.nv != m.nq) fail("twin of '" + m.name + "': nq/nv differ");
  return t;
}

struct State {
  VecX q, qd, qdd;
};

/// The distribution of bench_dynamics (q ∈ ±0.5, q̇ ∈ ±1, q̈ ∈ ±2); `scale` widens it for the check.
std::vector<State> random_states(int nq, int count, unsigned seed, double scale) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<State> states(count);
  for (State& s : states) {
    s.q = VecX::NullaryExpr(nq, [&] { return scale * 0.5 * u(rng); });
    s.qd = VecX::NullaryExpr(nq, [&] { return scale * 1.0 * u(rng); });
    s.qdd = VecX::NullaryExpr(nq, [&] { return scale * 2.0 * u(rng); });
  }
  return states;
}

double rel_err(const MatX& a, const MatX& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

struct Case {
  predyn::Model model;
  predyn::Data data;
  Twin twin;
  pinocchio::Data pdata;
  std::vector<State> states;

  explicit Case(const std::string& file)
      : model(predyn::load_model(std::string(PREDYN_MODELS_DIR) + "/" + file)),
        data(model),
        twin(make_twin(model)),
        pdata(twin.model),
        states(random_states(model.nq, kStates, 42, 1.0)) {
    check();
  }

  /// The twin must be exact: frames, τ (virtual joints included) and the three derivative matrices.
  void check() {
    double e_frame = 0, e_tau = 0, e_dq = 0, e_dv = 0, e_m = 0;
    // bench_dynamics' range, then up to ±π/2 in q (the virtual translations ±1.6 m)
    std::vector<State> s1 = random_states(model.nq, kCheckStates / 2, 7, 1.0);
    std::vector<State> s2 = random_states(model.nq, kCheckStates / 2, 8, M_PI);
    s1.insert(s1.end(), s2.begin(), s2.end());
    for (const State& s : s1) {
      predyn::inverse_dynamics_derivatives(model, data, s.q, s.qd, s.qdd);
      pinocchio::forwardKinematics(twin.model, pdata, s.q);
      for (int j = 0; j < model.nq; ++j) {
        const Mat4 Apin = pdata.oMi[j + 1].toHomogeneousMatrix() * twin.tail[j];
        e_frame = std::max(e_frame, (Apin - data.A[j]).cwiseAbs().maxCoeff());
      }
      const VecX tau = pinocchio::rnea(twin.model, pdata, s.q, s.qd, s.qdd);
      e_tau = std::max(e_tau, rel_err(data.tau, tau));
      pinocchio::computeRNEADerivatives(twin.model, pdata, s.q, s.qd, s.qdd);
      MatX Mpin = pdata.M;  // Pinocchio fills the upper triangle only
      Mpin.triangularView<Eigen::StrictlyLower>() = Mpin.transpose();
      e_tau = std::max(e_tau, rel_err(data.tau, pdata.tau));
      e_dq = std::max(e_dq, rel_err(data.dtau_dq, pdata.dtau_dq));
      e_dv = std::max(e_dv, rel_err(data.dtau_dqd, pdata.dtau_dv));
      e_m = std::max(e_m, rel_err(data.M, Mpin));
    }
    std::printf(
        "twin %-17s %2d DOF, %d states: max error of frames %.1e m, relative error of tau %.1e, "
        "dtau/dq %.1e, dtau/dqd %.1e, M %.1e\n",
        model.name.c_str(), model.nq, kCheckStates, e_frame, e_tau, e_dq, e_dv, e_m);
    if (e_frame > kTolerance || e_tau > kTolerance || e_dq > kTolerance || e_dv > kTolerance ||
        e_m > kTolerance)
      fail("the Pinocchio twin of '" + model.name +
           "' does not reproduce predyn (tolerance 1e-9 relative); no timing is meaningful");
  }
};

Case& the_case(int dof) {
  static Case c18("lower_body_18dof.yaml");
  static Case c55("whole_body_55dof.yaml");
  if (dof == 18) return c18;
  if (dof == 55) return c55;
  fail("no model with " + std::to_string(dof) + " DOF");
}

void tau_predyn(benchmark::State& st) {
  Case& c = the_case(static_cast<int>(st.range(0)));
  int i = 0;
  for (auto _ : st) {
    const State& s = c.states[i++ % kStates];
    benchmark::DoNotOptimize(predyn::inverse_dynamics(c.model, c.data, s.q, s.qd, s.qdd).data());
    benchmark::ClobberMemory();
  }
}

void tau_pinocchio(benchmark::State& st) {
  Case& c = the_case(static_cast<int>(st.range(0)));
  int i = 0;
  for (auto _ : st) {
    const State& s = c.states[i++ % kStates];
    benchmark::DoNotOptimize(pinocchio::rnea(c.twin.model, c.pdata, s.q, s.qd, s.qdd).data());
    benchmark::ClobberMemory();
  }
}

void derivs_predyn(benchmark::State& st) {
  Case& c = the_case(static_cast<int>(st.range(0)));
  int i = 0;
  for (auto _ : st) {
    const State& s = c.states[i++ % kStates];
    predyn::inverse_dynamics_derivatives(c.model, c.data, s.q, s.qd, s.qdd);
    benchmark::DoNotOptimize(c.data.dtau_dq.data());
    benchmark::ClobberMemory();
  }
}

void derivs_pinocchio(benchmark::State& st) {
  Case& c = the_case(static_cast<int>(st.range(0)));
  int i = 0;
  for (auto _ : st) {
    const State& s = c.states[i++ % kStates];
    pinocchio::computeRNEADerivatives(c.twin.model, c.pdata, s.q, s.qd, s.qdd);
    benchmark::DoNotOptimize(c.pdata.dtau_dq.data());
    benchmark::ClobberMemory();
  }
}

}  // namespace

// Registered pairwise (predyn, then Pinocchio on the same model); run.sh also interleaves the
// repetitions at random (--benchmark_enable_random_interleaving).
BENCHMARK(tau_predyn)->Name("tau/predyn")->Arg(18)->Unit(benchmark::kMicrosecond);
BENCHMARK(tau_pinocchio)->Name("tau/pinocchio")->Arg(18)->Unit(benchmark::kMicrosecond);
BENCHMARK(derivs_predyn)->Name("derivs/predyn")->Arg(18)->Unit(benchmark::kMicrosecond);
BENCHMARK(derivs_pinocchio)->Name("derivs/pinocchio")->Arg(18)->Unit(benchmark::kMicrosecond);
BENCHMARK(tau_predyn)->Name("tau/predyn")->Arg(55)->Unit(benchmark::kMicrosecond);
BENCHMARK(tau_pinocchio)->Name("tau/pinocchio")->Arg(55)->Unit(benchmark::kMicrosecond);
BENCHMARK(derivs_predyn)->Name("derivs/predyn")->Arg(55)->Unit(benchmark::kMicrosecond);
BENCHMARK(derivs_pinocchio)->Name("derivs/pinocchio")->Arg(55)->Unit(benchmark::kMicrosecond);

int main(int argc, char** argv) {
  the_case(18);  // load, build and check both twins before any timing
  the_case(55);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
