#include "problems/cli/cloth_command.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace predyn {

int run_cloth(const ClothCommandOptions& options, std::ostream& out, std::ostream& err) {
  ClothScenario sc = load_cloth_scenario(options.file);
  if (options.frames_every > 0) sc.frames_every = options.frames_every;
  if (options.threads > 0) sc.model.solver.threads = options.threads;
  const std::string dir = options.out_dir.empty() ? "results/cloth/" + sc.name : options.out_dir;
  const ClothRunResult res = simulate_cloth(sc, dir, options.quiet, err);
  if (!res.converged) {
    err << fmt::format("predyn: cloth {}: step failed: {}; the {} steps before it are in {}\n", sc.name, res.message,
                       res.steps_done, dir);
    return 1;
  }
  out << fmt::format(
      "cloth {}: {} steps to {:.1f}°, peak resisting torque {:.4f} N·m, final {:.4f} N·m, slide {:+.1f} mm, "
      "{} Newton iterations, {:.2f} s (factorization {:.0f} %); results in {}\n",
      sc.name, res.steps_done, res.final_angle_deg, res.peak_torque, res.final_torque, res.final_slide * 1e3,
      res.newton_iterations, res.seconds, 100.0 * res.factorization_seconds / std::max(1e-12, res.seconds),
      dir);
  return 0;
}

}  // namespace predyn
