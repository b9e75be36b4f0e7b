#pragma once
/// @file term_samples.hpp
/// One sample of every generic ocp and body Term type, each with valid random inputs (the tasks'
/// own terms: problems/tasks.hpp).
/// The test suite runs value/derivative/sparsity/no-allocation checks over this list, so a new term
/// type is checked by adding one entry here.

#include <vector>

#include "dynamics/model.hpp"
#include "dynamics/passive_torque.hpp"
#include "ocp/term_check.hpp"

namespace predyn {

/// Body terms are built on `model` (which must outlive the samples).
std::vector<ocp::TermSample> term_samples(const Model& model);

/// The samples' passive law (a garment's fitted law) on the first actuated joint: cubic in angle,
/// linear in velocity, a fitted range narrower than the random states so both branches are
/// exercised. Empty when no joint is actuated.
std::vector<PassiveJointTorque> sample_passive_law(const Model& model);

}  // namespace predyn
