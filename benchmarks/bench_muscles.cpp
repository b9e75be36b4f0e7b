// Speed of the 134 muscle action lines of muscles_134.yaml on whole_body_55dof (goal: >= 10,000
// frames per second on one core; the paper's 30+ fps). One "frame" is a full evaluation from q:
// forward kinematics, every obstacle pose, every wrapped path, all lengths, directions of pull and
// all moment arms. The postures cycle through a precomputed set so that wraps engage and disengage.
//   bench_muscles --benchmark_repetitions=9 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <random>
#include <string>

#include "dynamics/lagrangian.hpp"
#include "dynamics/model_io.hpp"
#include "dynamics/muscles/muscle_io.hpp"

using namespace predyn;
using namespace predyn::muscles;

namespace {

struct Fixture {
  Model model = load_model(std::string(PREDYN_MODELS_DIR) + "/whole_body_55dof.yaml");
  MuscleSet set = load_muscles(std::string(PREDYN_MODELS_DIR) + "/muscles_134.yaml", model);
  Data data{model};
  MuscleData md{set};
  std::vector<VecX> postures;
  Fixture() {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(0.05, 0.95);
    for (int i = 0; i < 64; ++i) {
      VecX q(model.nq);
      for (int k = 0; k < model.nq; ++k) {
        const Joint& j = model.joints[k];
        q[k] = j.actuated ? j.q_min + (j.q_max - j.q_min) * u(rng) : 0.1 * (u(rng) - 0.5);
      }
      postures.push_back(q);
    }
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

/// Kinematics plus all 134 lines: the whole per-frame cost.
void BM_Muscles134_Frame(benchmark::State& state) {
  Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) {
    const VecX& q = f.postures[i++ & 63];
    forward_kinematics(f.model, f.data, q);
    evaluate(f.model, f.data, f.set, f.md);
    benchmark::DoNotOptimize(f.md.moment_arm.data());
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["lines"] = static_cast<double>(f.set.lines.size());
  state.counters["moment_arms"] = static_cast<double>(f.set.total_arms);
}
BENCHMARK(BM_Muscles134_Frame);

/// The muscle part alone (kinematics already done).
void BM_Muscles134_WrapOnly(benchmark::State& state) {
  Fixture& f = fixture();
  forward_kinematics(f.model, f.data, f.postures[3]);
  for (auto _ : state) {
    evaluate(f.model, f.data, f.set, f.md);
    benchmark::DoNotOptimize(f.md.moment_arm.data());
  }
}
BENCHMARK(BM_Muscles134_WrapOnly);

/// One sphere and one cylinder wrap.
void BM_WrapSphere(benchmark::State& state) {
  WrapResult w;
  Vec3 P(0.05, 0.01, 0.02), Q(-0.06, 0.015, -0.01);
  for (auto _ : state) {
    wrap_sphere(P, Q, Vec3::Zero(), 0.03, Vec3::UnitZ(), w);
    benchmark::DoNotOptimize(w.length);
    P.x() += 1e-12;
  }
}
BENCHMARK(BM_WrapSphere);

void BM_WrapCylinder(benchmark::State& state) {
  WrapResult w;
  Vec3 P(0.05, 0.01, 0.02), Q(-0.06, 0.015, -0.01);
  for (auto _ : state) {
    wrap_cylinder(P, Q, Vec3::Zero(), Mat3::Identity(), 0.02, 0.1, 1, w);
    benchmark::DoNotOptimize(w.length);
    P.x() += 1e-12;
  }
}
BENCHMARK(BM_WrapCylinder);

}  // namespace

BENCHMARK_MAIN();
