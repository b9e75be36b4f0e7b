#include "problems/tasks.hpp"

#include "problems/common/term_samples.hpp"
#include "problems/hand/hand_grasp.hpp"

namespace predyn {

const TermRegistry& task_terms() {
  static const TermRegistry registry = [] {
    TermRegistry r = TermRegistry::builtin();
    hand::add_hand_terms(r);
    return r;
  }();
  return registry;
}

std::vector<ocp::TermSample> task_term_samples(const Model& model) {
  std::vector<ocp::TermSample> samples = term_samples(model);
  for (auto& s : hand::grasp_term_samples()) samples.push_back(std::move(s));
  return samples;
}

}  // namespace predyn
