#pragma once
/// @file tasks.hpp
/// Every shipped task's contribution to problem files, in one place: the term registry with the
/// generic and body terms plus each task's own (the hand's `hand_grasp`), and the term samples the
/// automatic value / derivative / sparsity / no-allocation tests run over. A task that adds a term
/// type registers it here with one line.

#include <vector>

#include "dynamics/model.hpp"
#include "ocp/term_check.hpp"
#include "problems/common/term_registry.hpp"

namespace predyn {

/// TermRegistry::builtin() plus every task's terms; what `predyn solve` and `predyn hand grasp` load with.
const TermRegistry& task_terms();

/// term_samples(model) plus every task's term samples (the hand's on the shipped hand).
std::vector<ocp::TermSample> task_term_samples(const Model& model);

}  // namespace predyn
