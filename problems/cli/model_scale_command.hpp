#pragma once
/// @file model_scale_command.hpp
/// `predyn model scale MODEL --height H --mass M [--sex female|male] --out FILE`: a body model
/// scaled to a person (dynamics/model_scaling.hpp), written as a model file; with --muscles, the
/// muscle file of the model scaled along with it.

#include <ostream>
#include <string>

namespace predyn {

struct ModelScaleOptions {
  std::string model, out;
  double height = 0.0, mass = 0.0;
  std::string sex = "male";
  double reference_height = 1.741;
  std::string reference_sex = "male";
  std::string muscles, muscles_out;  ///< optional: a muscle file (world coordinates at q = 0) and where to write it
  std::string summary;               ///< optional: a summary.json of the scaled body (sweeps read it)
  bool quiet = false;
};

/// Scales, writes FILE atomically (and the muscle file), checks that the written model loads back
/// through load_model, and prints one line. Exit status 0, or 2 on bad input (nothing written).
int run_model_scale(const ModelScaleOptions& options, std::ostream& out, std::ostream& err);

/// The muscle file's text with every length (path points `at`, obstacle `centre`, `radius`,
/// `length`) multiplied by `factor` and its `model:` set to `model_name`. Its coordinates are the
/// world's at q = 0 with the origin on the ground, which a uniform scaling of the model scales by
/// the same factor.
std::string scale_muscle_file(const std::string& path, double factor, const std::string& model_name);

}  // namespace predyn
