#include "problems/cli/cloth_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <regex>

#include "dynamics/input_error.hpp"
#include "problems/common/output_checks.hpp"

namespace predyn {
namespace {

/// Before the run, creating nothing: `dir` can take the results, and none of them (steps.csv,
/// summary.json, the .pvd collections, frames/garment_NNNN.vtu and bodies_NNNN.vtu) replaces a file
/// the garment file is or names. InputError otherwise.
void check_cloth_outputs(const std::string& garment_file, const std::string& dir) {
  namespace fs = std::filesystem;
  try {
    check_output_folder(dir);
    const std::vector<InputFile> inputs = yaml_file_and_the_files_it_names(garment_file, "garment");
    std::vector<std::string> outputs;
    for (const char* f : {"steps.csv", "summary.json", "garment.pvd", "bodies.pvd"})
      outputs.push_back((fs::path(dir) / f).string());
    check_outputs_are_not_inputs(outputs, inputs);
    // the frames are numbered as the run goes: refuse an input that has a frame's name in frames/
    static const std::regex frame_name(R"((garment|bodies)_[0-9]{4,}\.vtu)");
    std::error_code ec;
    const fs::path frames = fs::weakly_canonical(fs::path(dir) / "frames", ec);
    for (const InputFile& in : inputs) {
      const fs::path p = fs::weakly_canonical(in.path, ec);
      if (!ec && p.parent_path() == frames && std::regex_match(p.filename().string(), frame_name))
        throw std::runtime_error(
            fmt::format("the output frames in '{}' would replace the {} file '{}': choose another --out",
                        frames.string(), in.what, in.path));
    }
  } catch (const std::runtime_error& e) {
    throw InputError("--out", 0, 0, e.what());
  }
}

}  // namespace

int run_cloth(const ClothCommandOptions& options, std::ostream& out, std::ostream& err) {
  ClothScenario sc = load_cloth_scenario(options.file);
  if (options.frames_every > 0) sc.frames_every = options.frames_every;
  if (options.threads > 0) sc.model.solver.threads = options.threads;
  const std::string dir = options.out_dir.empty() ? "results/cloth/" + sc.name : options.out_dir;
  check_cloth_outputs(options.file, dir);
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
