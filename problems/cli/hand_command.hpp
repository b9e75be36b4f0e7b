#pragma once
/// @file hand_command.hpp
/// `predyn hand torques` (contact loads → joint torques, Eq. 9–11) and `predyn hand forces` (joint
/// torques → contact forces, Eq. 12–16 or least squares). Formats in docs/hand.md.

#include <ostream>
#include <string>

namespace predyn {

struct HandCommandOptions {
  std::string hand_file;      ///< hand description (empty: the shipped hand_25dof_contacts.yaml)
  std::string posture_file;   ///< required
  std::string loads_file;     ///< torques: required
  std::string torques_file;   ///< forces: required (CSV with columns joint, torque)
  std::string contacts_file;  ///< forces: optional contact set (default: one normal force per link)
  bool nonnegative = false;   ///< forces: NNLS on the normal magnitudes (with or without --contacts)
  std::string out_dir;        ///< empty: results/hand
  bool quiet = false;         ///< no table on stdout
};

/// Every hand command checks before any work, creating nothing, that out_dir can take its files
/// and that none of them replaces an input (the hand, posture, loads, torques or contact-set file,
/// the model the hand names, a problem file and what it names); otherwise exit 2. Every number it
/// writes must be finite: one that is not is written anyway and the command exits 1 naming its
/// file, line and column. The only exception: forces.csv of a singular recursion (exit 1 already)
/// holds nan for the forces it could not determine.

/// Writes out_dir/torques.csv (joint, finger, torque, limit, ratio = τ / |limit in τ's direction|),
/// out_dir/posture.csv (world positions of every joint frame and contact, for scripts/plot_hand.py)
/// and out_dir/summary.json; prints the per-finger table. 0 on success, 1 when a written number is
/// not finite, 2 on bad input (nothing written).
int run_hand_torques(const HandCommandOptions& options, std::ostream& out, std::ostream& err);

/// Writes out_dir/forces.csv, out_dir/posture.csv and out_dir/summary.json. Returns 0 when the
/// forces reproduce the torques exactly and are unique; 1 when they do not (singular posture, rank
/// deficiency, residual, a written number that is not finite; files are still written and the
/// report says why); 2 on bad input.
int run_hand_forces(const HandCommandOptions& options, std::ostream& out, std::ostream& err);

/// `predyn hand grasp FILE`: solves a problem file with a `hand_grasp` term (as `predyn solve` does,
/// writing out_dir/solution.csv and summary.json) and adds the grasp report: out_dir/grasp.json (contact
/// forces, friction use, equilibrium check, grasp-matrix quality, the injury indicator τ/τ_max per
/// joint), out_dir/grasp_torques.csv and out_dir/posture.csv. 0 solved, 1 not solved or a written
/// number not finite (files written), 2 bad input (nothing written, no folder created, including a
/// solver option the solver rejects). out_dir empty: results/<file stem>.
int run_hand_grasp(const std::string& problem_file, const std::string& out_dir, bool quiet, std::ostream& out,
                   std::ostream& err);

}  // namespace predyn
