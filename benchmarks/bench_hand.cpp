// Hand statics: forces → torques and torques → forces for the whole 25-DOF hand, per posture.
// Goal: ≤ 5 µs each (kinematics included). Run:
//   build/release/bin/bench_hand --benchmark_repetitions=9 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <fmt/format.h>

#include <random>

#include "dynamics/hand/hand.hpp"
#include "dynamics/hand/hand_io.hpp"
#include "problems/common/problem_file.hpp"
#include "problems/hand/hand_grasp.hpp"
#include "problems/tasks.hpp"
#include "solvers/solver.hpp"

using namespace predyn;
using namespace predyn::hand;

namespace {

const HandModel& hand() {
  static const auto h = load_hand(default_hand_file());
  return *h;
}

/// 64 random postures inside the limits (cycled so the branch predictor sees varied data).
const std::vector<VecX>& postures() {
  static const std::vector<VecX> v = [] {
    std::mt19937 rng(1);
    std::vector<VecX> out;
    for (int i = 0; i < 64; ++i) {
      VecX q(hand().nq());
      for (int j = 0; j < q.size(); ++j)
        q[j] = std::uniform_real_distribution<double>(hand().model().joints[j].q_min, hand().model().joints[j].q_max)(rng);
      out.push_back(q);
    }
    return out;
  }();
  return v;
}

std::vector<Load> normal_loads(const HandStatics& st, double f) {
  std::vector<Load> loads;
  for (int c = 0; c < st.hand().num_contacts(); ++c)
    loads.push_back({st.hand().contacts()[c].joint, st.hand().contacts()[c].local, f * st.contact_normal(c), Vec3::Zero()});
  return loads;
}

// Eq. 11 for 18 loads (one per link) including the posture's kinematics.
void BM_ForcesToTorques(benchmark::State& state) {
  HandStatics st(hand());
  const auto loads = normal_loads(st, 2.0);
  VecX tau(hand().nq());
  size_t i = 0;
  for (auto _ : state) {
    st.set_posture(postures()[i++ % postures().size()]);
    st.torques(loads, tau);
    benchmark::DoNotOptimize(tau.data());
  }
}
BENCHMARK(BM_ForcesToTorques);

// Eq. 12–16: the distal-to-proximal recursion, including the kinematics and the contact map.
void BM_TorquesToForcesRecursion(benchmark::State& state) {
  HandStatics st(hand());
  VecX f = VecX::Constant(hand().num_contacts(), 3.0), tau(hand().nq()), back(hand().num_contacts());
  st.torques_of_normal_forces(f, tau);
  size_t i = 0;
  for (auto _ : state) {
    st.set_posture(postures()[i++ % postures().size()]);
    benchmark::DoNotOptimize(st.normal_forces_from_torques(tau, back));
    benchmark::DoNotOptimize(back.data());
  }
}
BENCHMARK(BM_TorquesToForcesRecursion);

// Posture only (forward kinematics + contact map): the shared part of both.
void BM_SetPosture(benchmark::State& state) {
  HandStatics st(hand());
  size_t i = 0;
  for (auto _ : state) {
    st.set_posture(postures()[i++ % postures().size()]);
    benchmark::DoNotOptimize(st.normal_map().data());
  }
}
BENCHMARK(BM_SetPosture);

// General contact sets, kinematics included: least squares (18 normal unknowns, or 54 force unknowns) by the
// per-finger block elimination (range(1) = 0, the default) or one SVD of the whole map (2), and NNLS (1).
void BM_TorquesToForcesLeastSquares(benchmark::State& state) {
  const ContactModel model = state.range(0) == 0 ? ContactModel::Normal : ContactModel::Force;
  const bool nnls = state.range(1) == 1, whole_svd = state.range(1) == 2;
  HandStatics st(hand());
  std::vector<RecoveryContact> cs;
  for (const auto& c : hand().contacts()) cs.push_back({c.joint, c.local, c.normal, model, c.name});
  RecoveryOptions o;
  o.nonnegative = nnls;
  o.finger_blocks = !whole_svd;
  ForceRecovery rec(hand(), cs, o);
  VecX f = VecX::Constant(hand().num_contacts(), 3.0), tau(hand().nq()), x(rec.num_unknowns());
  st.set_posture(postures()[0]);
  st.torques_of_normal_forces(f, tau);
  size_t i = 0;
  for (auto _ : state) {
    st.set_posture(postures()[i++ % postures().size()]);
    benchmark::DoNotOptimize(rec.solve(st, tau, x));
  }
  state.SetLabel(fmt::format("{} unknowns, {}", rec.num_unknowns(), nnls ? "NNLS" : (whole_svd ? "whole-map SVD" : "finger blocks")));
}
BENCHMARK(BM_TorquesToForcesLeastSquares)->Args({0, 0})->Args({0, 2})->Args({0, 1})->Args({1, 0})->Args({1, 2});

// The shipped grasp problems, loaded once, solved from their initial guess (Ipopt, exact Hessian).
void BM_GraspSolve(benchmark::State& state, const char* file) {
  LoadedProblem lp = load_problem_file(std::string(PREDYN_PROBLEMS_DIR) + "/hand/" + file, task_terms());
  solvers::SolverOptions o = lp.solver;
  o.quiet = true;
  int iterations = 0;
  bool ok = true;
  for (auto _ : state) {
    const solvers::SolveResult r = solvers::solve(*lp.problem, o);
    iterations = r.iterations;
    ok = ok && solvers::succeeded(r.status);
  }
  state.SetLabel(fmt::format("{} Ipopt iterations{}", iterations, ok ? "" : ", NOT SOLVED"));
}
BENCHMARK_CAPTURE(BM_GraspSolve, pinch_sphere, "pinch_sphere.yaml")->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_GraspSolve, grasp_cylinder, "grasp_cylinder.yaml")->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_GraspSolve, grasp_box, "grasp_box.yaml")->Unit(benchmark::kMillisecond)->Iterations(1);

// Ferrari–Canny ε of a 13-contact grasp (8-edge pyramids: 104 wrenches), as `predyn hand grasp` reports it.
void BM_FerrariCannyEpsilon(benchmark::State& state) {
  std::vector<Vec3> x, n;
  for (int i = 0; i < 13; ++i) {
    const double a = 2 * M_PI * i / 13;
    const Vec3 d(std::cos(a), 0.3 * std::sin(3.0 * a), std::sin(a));
    x.push_back(0.02 * d.normalized());
    n.push_back(-d.normalized());
  }
  const MatX W = friction_cone_wrenches(x, n, Vec3::Zero(), 0.6, 0.02);
  for (auto _ : state) benchmark::DoNotOptimize(ferrari_canny_epsilon(W).epsilon);
}
BENCHMARK(BM_FerrariCannyEpsilon)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
