#pragma once
// The shipped whole_body_55dof model with its 134 muscle action lines, loaded once per test binary.
#include <string>

#include "dynamics/model_io.hpp"
#include "dynamics/muscles/muscle_io.hpp"

namespace predyn::test_muscles {

inline const std::string kModels = PREDYN_MODELS_DIR;

struct Body55 {
  Model model = load_model(kModels + "/whole_body_55dof.yaml");
  muscles::MuscleSet set = muscles::load_muscles(kModels + "/muscles_134.yaml", model);
};

inline const Body55& body55() {
  static const Body55 b;
  return b;
}

}  // namespace predyn::test_muscles
