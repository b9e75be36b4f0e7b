#pragma once
/// @file garment_run.hpp
/// A garment file's whole run: the simulation step by step, and (given an output folder)
/// DIR/steps.csv, DIR/summary.json and the ParaView frames (garment_NNNN.vtu, bodies_NNNN.vtu,
/// garment.pvd, bodies.pvd).

#include <ostream>
#include <string>
#include <vector>

#include "problems/cloth/cloth_file.hpp"

namespace predyn {

/// The whole run on an already loaded scenario (used by the command, the benchmark and the tests).
struct ClothRunResult {
  bool converged = true;
  std::string message;
  int steps_done = 0, newton_iterations = 0, factorizations = 0;
  int drag_fallbacks = 0;  ///< steps that needed the proximal term at their start (cloth::StepReport)
  double peak_torque = 0.0, final_torque = 0.0, final_angle_deg = 0.0, final_slide = 0.0;
  double peak_pinch_torque = 0.0;                                             ///< largest part of the torque from fabric pinched between two bodies
  double max_penetration = 0.0;                                               ///< m, over the motion steps
  int self_contact_steps = 0;                                                 ///< motion steps with garment self-contact (detected, not resolved)
  double first_self_contact_time = -1.0, first_self_contact_angle_deg = 0.0;  ///< time −1: none
  double seconds = 0.0, factorization_seconds = 0.0, assembly_seconds = 0.0;
  std::vector<double> angle_deg, torque, slide;  ///< per motion step (after settling)
};
/// Runs the scenario; writes files only when `out_dir` is not empty; progress lines to `err` unless quiet.
ClothRunResult simulate_cloth(const ClothScenario& scenario, const std::string& out_dir, bool quiet, std::ostream& err);

}  // namespace predyn
