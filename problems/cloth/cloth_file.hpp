#pragma once
/// @file cloth_file.hpp
/// Garment simulation files (`problems/cloth/*.yaml`, format in docs/cloth.md): the garment (tube,
/// sheet or explicit mesh), its fabric, the ellipsoid bodies and their prescribed rotations, the
/// boundary conditions, contact and solver settings, and what to report (the resisting torque
/// about a joint axis, how far a ring of nodes slides along a body). Every problem is an InputError
/// with file:line:column.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "dynamics/cloth/simulator.hpp"

namespace predyn {

/// Nodes chosen by a plane through `point` with unit normal: |(x₀ − point)·normal| ≤ tolerance.
struct NodePlane {
  Eigen::Vector3d point = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::UnitX();
  double tolerance = 1e-6;
};

struct ClothScenario {
  std::string file, name;
  cloth::ClothModel model;
  double duration = 1.0;
  int steps = 10, settle_steps = 0;
  // reporting
  int torque_body = -1;
  Eigen::Vector3d torque_point = Eigen::Vector3d::Zero(), torque_axis = Eigen::Vector3d::UnitZ();
  /// torque_point / torque_axis are in the torque body's frame and move with it (a wearer's joint axis)
  bool torque_in_body_frame = false;
  /// the angle reported per step, sampled over time (a wearer's joint, degrees); empty: the rotation
  /// angle of the torque body's motion
  std::vector<double> angle_times, angle_samples_deg;
  int slide_body = -1;  ///< body along whose first axis the tracked nodes' sliding is measured
  std::vector<int> slide_nodes;
  int frames_every = 1;
  std::vector<double> snapshot_angles_deg;  ///< write these frames in any case (closest steps)
};

/// Reads and checks a garment file; throws InputError (file:line:column: what was expected).
ClothScenario load_cloth_scenario(const std::string& path);

}  // namespace predyn
