#pragma once
/// @file hand_io.hpp
/// Files of the hand layer (format: docs/hand.md): the hand description (model + fingers + contact
/// normals), postures, loads, joint-torque CSVs and contact sets for torques → forces. Every reader
/// throws InputError with file:line:column and what was expected (unknown joint, point or link,
/// posture outside the joint limits, NaN, …); nothing is half-read.

#include <memory>
#include <string>
#include <vector>

#include "dynamics/hand/hand.hpp"

namespace predyn::hand {

/// Loads a hand description file and the model it names (relative to the description's folder).
std::unique_ptr<HandModel> load_hand(const std::string& path);

/// A posture file: `angles: {joint: value}` (radians or "X deg"); unlisted joints are 0. Every angle
/// must lie within the joint's limits.
VecX read_posture(const std::string& path, const HandModel& hand);
VecX read_posture_from_string(const std::string& text, const std::string& name_for_errors, const HandModel& hand);

/// A loads file (the forces the hand applies, world frame unless `frame: link`). Needs the posture
/// for link-frame forces and normals, so it is resolved against the statics at that posture.
std::vector<Load> read_loads(const std::string& path, const HandStatics& statics);
std::vector<Load> read_loads_from_string(const std::string& text, const std::string& name_for_errors,
                                         const HandStatics& statics);

/// A torque CSV with a header naming at least the columns `joint` and `torque` (N m); other columns
/// are ignored (so `predyn hand torques` output can be read back). Unlisted joints are 0.
VecX read_torques_csv(const std::string& path, const HandModel& hand);
VecX read_torques_csv_from_string(const std::string& text, const std::string& name_for_errors,
                                  const HandModel& hand);

/// A contact set for torques → forces: `nonnegative: bool` and `contacts:` of {point | link +
/// position [+ normal]} with `model: normal | force | wrench`; optional `fingers: [name, ...]` restricts
/// the matched torques to those fingers' joints (the paper's per-finger τ^j).
struct ContactSetFile {
  std::vector<RecoveryContact> contacts;
  bool nonnegative = false;
  std::vector<int> joints;  ///< `fingers: [...]`: match only these fingers' joint torques (empty: all)
};
ContactSetFile read_contact_set(const std::string& path, const HandModel& hand);
ContactSetFile read_contact_set_from_string(const std::string& text, const std::string& name_for_errors,
                                            const HandModel& hand);

}  // namespace predyn::hand
