#pragma once
/// @file model_info.hpp
/// Human-readable description of a body model (`predyn info`).

#include <string>

#include "dynamics/model.hpp"

namespace predyn {

/// The joint tree, the DOF table with limits, the segment table and the named points, with joint
/// axes and points in the world frame at q = 0.
std::string describe_model(const Model& model);

}  // namespace predyn
