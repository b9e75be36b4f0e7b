#include "problems/common/terms/torque_terms.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <memory>

#include "problems/common/body_terms.hpp"
#include "problems/common/terms/contact_terms.hpp"

namespace predyn {

namespace {

constexpr double kMaxTorque = 1e6;  ///< N m (N for a prismatic joint): a given torque bound beyond is a typo

/// The joints a torque constraint applies to: `joints` when given, else `fallback` (the joints the
/// term means by default); InputError when that is empty.
std::vector<int> selected_joints(const TermContext& c, const YAML::Node& joints, const std::vector<int>& fallback,
                                 const char* what_default) {
  if (YamlReader::present(joints)) return c.joints(joints);
  if (fallback.empty())
    c.fail(c.node()["type"], fmt::format("model '{}' has no {}: list them in 'joints'", c.require_model().name, what_default));
  return fallback;
}

/// The model's torque limits of `joints`; InputError for a joint without any.
std::pair<VecX, VecX> model_torque_limits(const TermContext& c, const std::vector<int>& joints) {
  const Model& model = c.require_model();
  VecX lo(static_cast<int>(joints.size())), hi(static_cast<int>(joints.size()));
  for (size_t r = 0; r < joints.size(); ++r) {
    const Joint& j = model.joints[joints[r]];
    if (!std::isfinite(j.tau_min) && !std::isfinite(j.tau_max))
      c.fail(c.node()["type"], fmt::format("joint '{}' of model '{}' has no torque limits: give 'lower'/'upper', or "
                                           "limits.torque in the model",
                                           j.name, model.name));
    lo[static_cast<int>(r)] = j.tau_min;
    hi[static_cast<int>(r)] = j.tau_max;
  }
  return {lo, hi};
}

/// Given bounds, each within ±kMaxTorque (or ±.inf), lower ≤ upper (TermContext::bounds checks that).
void check_given_torques(const TermContext& c, const YAML::Node& p, const VecX& lo, const VecX& hi) {
  for (int r = 0; r < lo.size(); ++r)
    for (const auto& [v, key] : {std::pair{lo[r], "lower"}, std::pair{hi[r], "upper"}})
      if (std::isfinite(v) && !(std::abs(v) <= kMaxTorque))
        c.fail(p[key], fmt::format("{}: expected torques in [-{:g}, {:g}] N m (or .inf), got {}", key, kMaxTorque,
                                   kMaxTorque, v));
}

/// lo ≤ τ_joints ≤ hi at every point of the term's `where` (default: all nodes) and between nodes;
/// on a phase with contact forces or loads τ is the net τ − Σ Jᵀ F (TermContext::torque_term), and
/// on a phase with contact force samples the rows hold on the samples inside the window too.
void add_torque_rows(const TermContext& c, const YAML::Node& p, const std::vector<int>& joints, const VecX& lo,
                     const VecX& hi) {
  const PhaseInfo& ph = c.phase();
  c.body_inputs(ph, 0);  // a phase without the model's state: the error before anything is built
  auto tau = c.torque_term(ph, joints);
  const Where where = c.where(Where::all());
  for (const PhasePoint& at : c.points(ph, where, c.between_nodes(p), p["between_nodes"]))
    c.problem().add_constraint(c.name(), tau, c.torque_inputs(ph, at, p["between_nodes"]), lo, hi, ph.id.index,
                               at.node);
  for (const int k : c.sampled_intervals(ph, c.nodes(ph, where)))
    for (int b = 0; b < ph.contact->samples; ++b)
      c.problem().add_constraint(c.name() + " between nodes", tau, c.sample_torque_inputs(ph, k, b), lo, hi,
                                 ph.id.index, k);
}

/// τ_min,j ≤ τ_j ≤ τ_max,j: the model's torque limits (joints: default the actuated joints that have
/// limits), or `lower` / `upper` (one number per joint, or one for all).
void joint_torque_bounds_term(const TermContext& c) {
  const YAML::Node p = c.parameters({"joints", "lower", "upper", "between_nodes"});
  const Model& model = c.require_model();
  std::vector<int> limited;
  for (int j = 0; j < model.nq; ++j)
    if (model.joints[j].actuated && (std::isfinite(model.joints[j].tau_min) || std::isfinite(model.joints[j].tau_max)))
      limited.push_back(j);
  const std::vector<int> joints = selected_joints(c, p["joints"], limited, "actuated joint with torque limits");
  const int m = static_cast<int>(joints.size());
  auto [lo, hi] = model_torque_limits(c, joints);
  if (YamlReader::present(p["lower"]) || YamlReader::present(p["upper"])) {
    const auto [given_lo, given_hi] = c.bounds(p, m);
    check_given_torques(c, p, given_lo, given_hi);
    // a side not given keeps the model's limit
    if (YamlReader::present(p["lower"])) lo = given_lo;
    if (YamlReader::present(p["upper"])) hi = given_hi;
    for (int r = 0; r < m; ++r)
      if (lo[r] > hi[r])
        c.fail(p[YamlReader::present(p["lower"]) ? "lower" : "upper"],
               fmt::format("joint '{}': lower bound {} above upper bound {}", model.joints[joints[r]].name, lo[r], hi[r]));
  }
  add_torque_rows(c, p, joints, lo, hi);
  c.attach(std::make_shared<const TorqueConstraintSet>(TorqueConstraintSet{c.phase().id.index, joints, lo, hi}));
}

/// On a B-spline phase the equations τ_j = 0 at every point constrain the same few control points:
/// as many equations as coefficients leave the motion no freedom (Ipopt: "not enough degrees of
/// freedom"), so that is an InputError saying what to do instead.
void check_degrees_of_freedom(const TermContext& c, const YAML::Node& p, int joints) {
  const PhaseInfo& ph = c.phase();
  if (!ph.bspline) return;
  const int points = static_cast<int>(c.points(ph, c.where(Where::all()), c.between_nodes(p), p["between_nodes"]).size());
  int coefficients = c.problem().variable_size(c.problem().trajectory_variable(ph.id));
  if (ph.contact && ph.contact->has_forces())  // the forces are free too (zero where not loaded)
    for (bool loaded : ph.contact->loaded) coefficients += loaded ? 3 * static_cast<int>(ph.contact->points.size()) : 0;
  if (points * joints >= coefficients)
    c.fail(c.node()["type"],
           fmt::format("{} equations tau = 0 on phase '{}', whose B-spline has only {} coefficients: the motion would "
                       "have no freedom left. Use a collocation phase (dynamics: double_integrator, from_model: true), "
                       "whose every node has its own variables, or fewer nodes",
                       points * joints, ph.name, coefficients));
}

/// τ_j = 0 for joints no actuator drives (default: the model's `actuated: false` joints): an
/// underactuated system (a cart-pole's pole) or a floating base with no external force (flight). On
/// a phase with contact forces the rows are τ_j − Σ_c J_cᵀ F_c = 0: for the virtual pelvis joints the
/// Newton–Euler balance of the whole body under its ground reaction forces (and loads).
void passive_joints_term(const TermContext& c) {
  const YAML::Node p = c.parameters({"joints", "between_nodes"});
  const Model& model = c.require_model();
  std::vector<int> unactuated;
  for (int j = 0; j < model.nq; ++j)
    if (!model.joints[j].actuated) unactuated.push_back(j);
  const std::vector<int> joints = selected_joints(c, p["joints"], unactuated, "unactuated joint (actuated: false)");
  const VecX zero = VecX::Zero(static_cast<int>(joints.size()));
  check_degrees_of_freedom(c, p, static_cast<int>(joints.size()));
  add_torque_rows(c, p, joints, zero, zero);
  c.attach(std::make_shared<const TorqueConstraintSet>(TorqueConstraintSet{c.phase().id.index, joints, {}, {}}));
}

}  // namespace

void add_torque_terms(TermRegistry& registry) {
  registry.add("joint_torque_bounds", joint_torque_bounds_term,
               "tau_min <= tau_j <= tau_max (the model's limits or given ones) at nodes and between nodes");
  registry.add("passive_joints", passive_joints_term,
               "tau_j = 0 for joints no actuator drives (default: the model's actuated: false joints)");
}

void add_torque_term_samples(const Model&, std::vector<ocp::TermSample>&) {}

}  // namespace predyn
