// Time to solve the normal walking stride (and the running stride) of lower_body_18dof from the standing initial guess
// (problems/walking/normal.yaml's transcription), per dynamics mode and Hessian mode: the kinematic
// warm start and the stage itself, as `predyn walk` does. One solve per repetition; the counters
// report Ipopt iterations (both solves, and the warm start's) and the final objective. threads: the
// Hessian's finite-difference sweeps on one thread or two (ocp::OcpProblem::set_hessian_threads).
//   bench_walking --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <limits>
#include <optional>
#include <string>

#include "dynamics/model_io.hpp"
#include "problems/walking/walk.hpp"
#include "problems/walking/walking_file.hpp"
#include "problems/walking/walking_stage.hpp"
#include "solvers/solver.hpp"

using namespace predyn;

namespace {

void solve_normal_stride(benchmark::State& state, const std::string& file_path, WalkingMode mode,
                         solvers::HessianMode hessian, int threads = 2,
                         std::optional<FootStrike> strike = std::nullopt,
                         std::optional<TorqueCost> cost = std::nullopt) {
  ocp::OcpProblem::set_default_hessian_threads(threads);
  const WalkingStageFile file = load_walking_stage_file(file_path);
  WalkingStageSpec spec = file.spec;
  spec.mode = mode;
  if (strike) spec.gait.strike = *strike;
  if (cost) spec.torque_cost = *cost;
  solvers::SolverOptions options = file.solver;
  options.quiet = true;
  options.hessian = hessian;
  SolvedStage s;
  for (auto _ : state) s = solve_walking_stage(*file.model, "normal", spec, options);
  state.counters["iterations"] = s.result.iterations + s.warm_start_iterations;
  state.counters["warm_start_iterations"] = s.warm_start_iterations;
  state.counters["objective"] = s.result.objective;
  state.counters["solved"] = solvers::succeeded(s.result.status) ? 1 : 0;
}

void BM_NormalStride(benchmark::State& state) {
  solve_normal_stride(state, PREDYN_PROBLEMS_DIR "/walking/normal.yaml",
                      state.range(0) == 0 ? WalkingMode::Seed : WalkingMode::Contact,
                      state.range(1) == 0 ? solvers::HessianMode::Exact : solvers::HessianMode::Lbfgs,
                      static_cast<int>(state.range(2)));
}

/// The same stage on whole_body_55dof with its upper body held (problems/walking/whole_body/).
void BM_NormalStrideWholeBody(benchmark::State& state) {
  solve_normal_stride(state, PREDYN_PROBLEMS_DIR "/walking/whole_body/normal.yaml", WalkingMode::Contact,
                      solvers::HessianMode::Exact);
}

/// The normal running stride (problems/running/normal.yaml: kinematic warm start, contact mode on
/// the nodes, then with its force samples), heel or forefoot strike, under Eq. 8's effort or the
/// walk's min-max. Goal (docs/running.md): 10 s, 200 Ipopt iterations.
void BM_RunningStride(benchmark::State& state) {
  solve_normal_stride(state, PREDYN_PROBLEMS_DIR "/running/normal.yaml", WalkingMode::Contact,
                      solvers::HessianMode::Exact, 2, state.range(0) == 0 ? FootStrike::Heel : FootStrike::Forefoot,
                      state.range(1) == 0 ? TorqueCost::MinMax : TorqueCost::Effort);
}

/// Robustness on the shipped normal stage (contact mode): five standing guesses
/// perturbed by ±0.05 rad / m on every control point (solve_from_perturbed_guesses, as test_walking
/// on a coarse transcription). Counters: the objectives' spread (max − min) / min and how many solved.
void BM_NormalStrideFivePerturbedGuesses(benchmark::State& state) {
  const WalkingStageFile file = load_walking_stage_file(PREDYN_PROBLEMS_DIR "/walking/normal.yaml");
  solvers::SolverOptions options = file.solver;
  options.quiet = true;
  double lo = 0.0, hi = 0.0;
  int solved = 0;
  for (auto _ : state) {
    lo = std::numeric_limits<double>::infinity();
    hi = -lo;
    solved = 0;
    for (const PerturbedSolve& t : solve_from_perturbed_guesses(*file.model, file.spec, options, 5, 0.05, 11)) {
      if (!solvers::succeeded(t.stage.result.status)) continue;
      ++solved;
      lo = std::min(lo, t.stage.result.objective);
      hi = std::max(hi, t.stage.result.objective);
    }
  }
  state.counters["solved"] = solved;
  state.counters["objective_min"] = lo;
  state.counters["objective_max"] = hi;
  state.counters["spread"] = (hi - lo) / lo;
}

}  // namespace

BENCHMARK(BM_NormalStrideFivePerturbedGuesses)->Iterations(1)->Unit(benchmark::kSecond);

BENCHMARK(BM_NormalStride)
    ->ArgsProduct({{0, 1}, {0, 1}, {2, 1}})
    ->ArgNames({"contact", "lbfgs", "threads"})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

BENCHMARK(BM_NormalStrideWholeBody)->Iterations(1)->Unit(benchmark::kSecond);

BENCHMARK(BM_RunningStride)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->ArgNames({"forefoot", "effort"})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

BENCHMARK_MAIN();
