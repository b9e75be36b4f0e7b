// The arm–sleeve study 0 → 57° on a mesh of ≥ 2,000 nodes (problems/cloth/sleeve_fine.yaml), run
// once per repetition, on two threads (the default where the machine has two cores; the goal: 30 s
// wall) and on one (SolverOptions::threads; same numbers to the bit); counters: time per step,
// Newton iterations per step, and the share of the CHOLMOD numeric factorization and of the
// assembly in the run time, and the process CPU time of both threads (the machine is shared: wall
// time depends on the other jobs' load).
#include <benchmark/benchmark.h>

#include <ctime>
#include <iostream>
#include <sstream>

#include "problems/cloth/garment_run.hpp"

namespace {

void BM_SleeveStudy(benchmark::State& state) {
  predyn::ClothScenario sc = predyn::load_cloth_scenario(PREDYN_PROBLEMS_DIR "/cloth/sleeve_fine.yaml");
  sc.model.solver.threads = static_cast<int>(state.range(0));
  predyn::ClothRunResult res;
  double cpu = 0.0;
  for (auto _ : state) {
    const std::clock_t c0 = std::clock();
    std::ostringstream sink;
    res = predyn::simulate_cloth(sc, "", true, sink);
    cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    if (!res.converged) state.SkipWithError(res.message.c_str());
  }
  state.counters["cpu_seconds"] = cpu;
  state.counters["nodes"] = sc.model.mesh.num_nodes();
  state.counters["steps"] = res.steps_done;
  state.counters["s_per_step"] = res.seconds / std::max(1, res.steps_done);
  state.counters["newton_per_step"] = static_cast<double>(res.newton_iterations) / std::max(1, res.steps_done);
  state.counters["factorizations_per_step"] = static_cast<double>(res.factorizations) / std::max(1, res.steps_done);
  state.counters["seconds_total"] = res.seconds;
  state.counters["factorization_share"] = res.factorization_seconds / res.seconds;
  state.counters["assembly_share"] = res.assembly_seconds / res.seconds;
  state.counters["peak_torque_Nm"] = res.peak_torque;
}
BENCHMARK(BM_SleeveStudy)->ArgName("threads")->Arg(2)->Arg(1)->Unit(benchmark::kSecond)->Iterations(1)->Repetitions(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
