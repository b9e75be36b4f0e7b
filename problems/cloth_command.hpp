#pragma once
/// @file cloth_command.hpp
/// `predyn cloth FILE --out DIR`: simulate a garment file (problems/cloth/*.yaml) and write
/// DIR/steps.csv (one row per step: angle, resisting torque, forces, energies, penetration, Newton
/// iterations, timings), DIR/summary.json, and ParaView frames DIR/frames/garment_NNNN.vtu (contact
/// force and traction per node, strain and stress per triangle) and bodies_NNNN.vtu with
/// DIR/garment.pvd and DIR/bodies.pvd.

#include <ostream>
#include <string>

#include "problems/cloth_file.hpp"

namespace predyn {

struct ClothCommandOptions {
  std::string file, out_dir;
  bool quiet = false;
  int frames_every = 0;  ///< 0: the file's output.frames_every
  int threads = 0;       ///< 1 or 2 threads per evaluation; 0: the scenario's (2 on a machine with ≥ 2 cores)
};

/// Exit status: 0 done; 1 a step failed to converge (message names time, residual and worst node;
/// the steps and frames computed so far are written); bad input throws InputError (→ 2, nothing written).
int run_cloth(const ClothCommandOptions& options, std::ostream& out, std::ostream& err);

/// The whole run on an already loaded scenario (used by the command, the benchmark and the tests).
struct ClothRunResult {
  bool converged = true;
  std::string message;
  int steps_done = 0, newton_iterations = 0, factorizations = 0;
  int drag_fallbacks = 0;  ///< steps that needed the proximal term at their start (cloth::StepReport)
  double peak_torque = 0.0, final_torque = 0.0, final_angle_deg = 0.0, final_slide = 0.0;
  double peak_pinch_torque = 0.0;  ///< largest part of the torque from fabric pinched between two bodies
  double max_penetration = 0.0;    ///< m, over the motion steps
  int self_contact_steps = 0;      ///< motion steps with garment self-contact (detected, not resolved)
  double first_self_contact_time = -1.0, first_self_contact_angle_deg = 0.0;  ///< time −1: none
  double seconds = 0.0, factorization_seconds = 0.0, assembly_seconds = 0.0;
  std::vector<double> angle_deg, torque, slide;  ///< per motion step (after settling)
};
/// Runs the scenario; writes files only when `out_dir` is not empty; progress lines to `err` unless quiet.
ClothRunResult simulate_cloth(const ClothScenario& scenario, const std::string& out_dir, bool quiet, std::ostream& err);

}  // namespace predyn
