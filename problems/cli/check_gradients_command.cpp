#include "problems/cli/check_gradients_command.hpp"

#include <fmt/format.h>

#include <vector>

#include "dynamics/model_io.hpp"
#include "problems/common/dynamics_checks.hpp"
#include "problems/common/motion_csv.hpp"

namespace predyn {

namespace {

/// The states [q; q̇; q̈] of every sample of a motion CSV, in file order.
std::vector<VecX> motion_states(const Model& model, const std::string& motion_path) {
  std::vector<VecX> at;
  const Motion motion = read_motion_csv(motion_path, model);
  for (Eigen::Index r = 0; r < motion.q.rows(); ++r) {
    VecX s(3 * model.nq);
    s << motion.q.row(r).transpose(), motion.qd.row(r).transpose(), motion.qdd.row(r).transpose();
    at.push_back(s);
  }
  return at;
}

}  // namespace

int run_check_model_gradients(const std::string& model_path, const std::string& motion_path, int states, unsigned seed,
                              std::ostream& out) {
  const Model model = load_model(model_path);
  std::vector<VecX> at;
  if (!motion_path.empty()) at = motion_states(model, motion_path);
  const auto summary = at.empty() ? check_model_gradients(model, states, seed) : check_model_gradients_at(model, at, seed);
  out << fmt::format(
      "model {}: {} DOF, worst over {} {}states per quantity (worst = error / tolerance, "
      "passes at <= 1)\n",
      model.name, model.nq, summary.states, at.empty() ? "random " : "motion ");
  out << format_reports(summary.worst);
  const bool ok = summary.passed();
  out << (ok ? "all derivatives match finite differences and their declared sparsity\n"
             : "MISMATCH: some derivatives disagree with finite differences or their sparsity\n");
  return ok ? 0 : 1;
}

}  // namespace predyn
