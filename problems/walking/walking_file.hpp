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

/// A stage file's model reduced by `upper_body: held` (its upper body locked at q = 0 and carried
/// by the pelvis) as a model file, naming the full model's file `full_model_path` as its origin:
/// what an expanded stage file names, since no shipped file holds that model.
std::string held_model_file(const Model& reduced, const std::string& full_model_path);

}  // namespace predyn
