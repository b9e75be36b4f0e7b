#pragma once
/// @file walking_file.hpp
/// Walking stage files (problems/walking/*.yaml, format in docs/walking-format.md): the gait,
/// transcription, dynamics mode and solver of one stage of the walk.

#include <memory>
#include <string>

#include "dynamics/model.hpp"
#include "problems/walking/walking_stage.hpp"
#include "solvers/solver.hpp"

namespace predyn {

struct WalkingStageFile {
  std::string path, model_path;
  std::unique_ptr<Model> model;
  WalkingStageSpec spec;
  solvers::SolverOptions solver;
};

/// Throws InputError (file, line, column, what was expected) on any problem.
WalkingStageFile load_walking_stage_file(const std::string& path);

}  // namespace predyn
