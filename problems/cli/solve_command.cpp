#include "problems/cli/solve_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <variant>

#include "ocp/nlp_check.hpp"
#include "problems/common/atomic_file.hpp"
#include "problems/common/body_verification.hpp"
#include "problems/common/motion_csv.hpp"
#include "problems/common/output_checks.hpp"
#include "problems/tasks.hpp"

namespace predyn {
namespace {

using ocp::VecX;

/// Error messages must fit on one line (some come from libraries and may contain newlines).
std::string one_line(const char* what) {
  std::string s(what);
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

const char* hessian_name(solvers::HessianMode h) { return h == solvers::HessianMode::Exact ? "exact" : "lbfgs"; }

/// summary.json as a document (summary_json dumps it).
nlohmann::ordered_json summary_document(const LoadedProblem& lp, const solvers::SolverOptions& o,
                                        const solvers::SolveResult& r);

}  // namespace

namespace {

/// solution.csv's header and rows (NaN in the columns a row's phase does not have).
struct SolutionTable {
  std::vector<std::string> header;
  Eigen::MatrixXd rows;
  int column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
};

SolutionTable solution_table(const LoadedProblem& lp, const Eigen::VectorXd& x) {
  std::vector<std::string> header{"time", "phase", "node"};
  std::map<std::string, int> index;
  std::vector<std::vector<int>> phase_cols;
  for (int p = 0; p < static_cast<int>(lp.phases.size()); ++p) {
    std::vector<int> cols;
    for (const std::string& c : solution_columns(lp, p)) {
      auto it = index.find(c);
      if (it == index.end()) {
        it = index.emplace(c, static_cast<int>(header.size())).first;
        header.push_back(c);
      }
      cols.push_back(it->second);
    }
    phase_cols.push_back(std::move(cols));
  }
  const int P = static_cast<int>(lp.phases.size());
  std::vector<std::vector<SolutionRow>> phase_rows;
  Eigen::Index count = 0;
  for (int p = 0; p < P; ++p) {
    phase_rows.push_back(solution_rows(lp, p));
    count += static_cast<Eigen::Index>(phase_rows.back().size());
  }
  Eigen::MatrixXd rows = Eigen::MatrixXd::Constant(count, static_cast<Eigen::Index>(header.size()),
                                                   std::numeric_limits<double>::quiet_NaN());
  double t0 = 0.0;
  Eigen::Index r = 0;
  for (int p = 0; p < P; ++p) {
    const double T = lp.problem->duration_value(lp.phases[p].id, x);
    for (const SolutionRow& row : phase_rows[p]) {
      rows(r, 0) = t0 + row.tau * T;
      rows(r, 1) = p;
      rows(r, 2) = row.node;
      const VecX v = solution_values(lp, p, row.tau, x);
      for (size_t i = 0; i < phase_cols[p].size(); ++i) rows(r, phase_cols[p][i]) = v[static_cast<Eigen::Index>(i)];
      ++r;
    }
    t0 += T;
  }
  return {std::move(header), std::move(rows)};
}

}  // namespace

std::string solution_csv(const LoadedProblem& lp, const Eigen::VectorXd& x) {
  const SolutionTable t = solution_table(lp, x);
  return format_csv(t.header, t.rows);
}

std::optional<std::string> solution_csv_non_finite(const LoadedProblem& lp, const std::string& file,
                                                   const std::string& csv) {
  // solution_csv writes the solution_rows() of every phase, in phase order
  std::vector<std::vector<std::string>> own(lp.phases.size());
  std::vector<std::size_t> phase_of_row;
  for (int p = 0; p < static_cast<int>(lp.phases.size()); ++p) {
    own[p] = solution_columns(lp, p);
    phase_of_row.insert(phase_of_row.end(), solution_rows(lp, p).size(), static_cast<std::size_t>(p));
  }
  return non_finite_in_table(file, csv, ',', 1, [&](std::size_t row, const std::string& column) {
    const std::vector<std::string>& cols = own[phase_of_row[std::min(row - 1, phase_of_row.size() - 1)]];
    return column != "time" && column != "phase" && column != "node" &&
           std::find(cols.begin(), cols.end(), column) == cols.end();
  });
}

std::vector<InputFile> problem_file_inputs(const LoadedProblem& lp) {
  std::vector<InputFile> inputs = yaml_file_and_the_files_it_names(lp.path, "problem");
  inputs.push_back({lp.model_path, "model"});
  return inputs;
}

std::string summary_json(const LoadedProblem& lp, const solvers::SolverOptions& o, const solvers::SolveResult& r) {
  return summary_document(lp, o, r).dump(2) + "\n";
}

namespace {

/// Every cost term's value and every constraint block's largest violation at the solution, by term
/// name in file order: {"costs": [{name, value}], "constraints": [{name, rows, max_violation, worst_row}]}.
nlohmann::ordered_json term_summary(const LoadedProblem& lp, const solvers::SolveResult& r) {
  using nlohmann::ordered_json;
  ordered_json costs = ordered_json::array(), constraints = ordered_json::array();
  if (r.x.size() == lp.problem->num_variables())
    for (const ocp::OcpProblem::TermReport& t : lp.problem->term_reports(r.x)) {
      if (t.is_cost) {
        costs.push_back({{"name", t.name}, {"value", t.value}});
        continue;
      }
      constraints.push_back({{"name", t.name},
                             {"rows", t.rows},
                             {"max_violation", t.max_violation},
                             {"worst_row", t.worst_row < 0 ? ordered_json(nullptr) : ordered_json(lp.problem->constraint_name(t.worst_row))}});
    }
  return {{"costs", costs}, {"constraints", constraints}};
}

nlohmann::ordered_json summary_document(const LoadedProblem& lp, const solvers::SolverOptions& o,
                                        const solvers::SolveResult& r) {
  using nlohmann::ordered_json;
  ordered_json j;
  j["status"] = solvers::succeeded(r.status) ? "solved" : "failed";
  j["solve_status"] = solvers::to_string(r.status);
  j["solver_status"] = r.solver_status;
  j["objective"] = r.objective;
  j["max_violation"] = r.max_violation;
  j["worst_constraint"] = r.worst_constraint_name.empty() ? ordered_json(nullptr) : ordered_json(r.worst_constraint_name);
  j["terms"] = term_summary(lp, r);
  j["iterations"] = r.iterations;
  j["wall_time_s"] = r.wall_time;
  j["evaluations"] = {{"objective", r.counts.objective}, {"gradient", r.counts.gradient}, {"constraints", r.counts.constraints}, {"jacobian", r.counts.jacobian}, {"hessian", r.counts.hessian}};
  j["solver"] = r.solver.empty() ? o.solver : r.solver;
  j["hessian"] = hessian_name(o.hessian);
  ordered_json pass = ordered_json::object();
  for (const auto& option : o.passthrough) std::visit([&](const auto& val) { pass[option.first] = val; }, option.second);
  j["options"] = {{"tolerance", o.tolerance},
                  {"max_iterations", o.max_iterations},
                  {"max_wall_time_s", o.max_wall_time},
                  {"passthrough", pass}};
  j["problem_file"] = lp.path;
  j["problem_file_hash"] = {{"algorithm", "FNV-1a 64-bit"}, {"hex", lp.fnv1a64}};
  j["model_file"] = lp.model_path.empty() ? ordered_json(nullptr) : ordered_json(lp.model_path);
  j["variables"] = lp.problem->num_variables();
  j["constraints"] = lp.problem->num_constraints();
  ordered_json phases = ordered_json::array();
  double t0 = 0.0;
  for (const PhaseInfo& ph : lp.phases) {
    const double T = r.x.size() == lp.problem->num_variables() ? lp.problem->duration_value(ph.id, r.x) : 0.0;
    phases.push_back({{"name", ph.name},
                      {"start_time_s", t0},
                      {"duration_s", T},
                      {"free_duration", lp.problem->duration_variable(ph.id).index >= 0}});
    t0 += T;
  }
  j["phases"] = phases;
  j["outputs"] = {{"solution_csv", "solution.csv"}, {"samples_per_phase", lp.outputs.samples}};
  return j;
}

/// Whether the problem has a model and a phase that carries its state (a motion of the body).
bool has_body_motion(const LoadedProblem& lp) {
  return lp.model && std::any_of(lp.phases.begin(), lp.phases.end(), [](const PhaseInfo& ph) { return ph.body_state; });
}

/// The body's motion as an OpenSim motion file (.mot, Storage format: a header up to "endheader",
/// then a tab-separated table; revolute joints in degrees): the solution.csv rows of every phase that
/// carries the model's state, time strictly increasing (a junction's repeated row once).
std::string solution_mot(const LoadedProblem& lp, const VecX& x, const std::string& file_name) {
  std::vector<double> times;
  std::vector<VecX> postures;
  double t0 = 0.0;
  for (int p = 0; p < static_cast<int>(lp.phases.size()); ++p) {
    const PhaseInfo& ph = lp.phases[p];
    const double T = lp.problem->duration_value(ph.id, x);
    if (ph.body_state)
      for (const SolutionRow& row : solution_rows(lp, p)) {
        VecX q, qd, qdd;
        body_state_at(lp, p, row.tau, x, q, qd, qdd);
        times.push_back(t0 + row.tau * T);
        postures.push_back(q);
      }
    t0 += T;
  }
  Eigen::MatrixXd Q(static_cast<Eigen::Index>(postures.size()), lp.model->nq);
  for (std::size_t i = 0; i < postures.size(); ++i) Q.row(static_cast<Eigen::Index>(i)) = postures[i].transpose();
  return opensim_mot(*lp.model, file_name, times, Q);
}

/// summary.json's "body": the model's tree (each joint's parent, for stick figures) and every joint's
/// peak net torque |τ − Σ Jᵀ F| over the solution.csv rows of the phases that carry its state, with
/// its time and its fraction of the model's torque limit on that side (null without a limit).
nlohmann::ordered_json body_summary(const LoadedProblem& lp, const SolutionTable& t) {
  using nlohmann::ordered_json;
  const Model& m = *lp.model;
  ordered_json tree = ordered_json::array();
  for (const Joint& j : m.joints)
    tree.push_back({{"joint", j.name},
                    {"parent", j.parent < 0 ? ordered_json(nullptr) : ordered_json(m.joints[j.parent].name)},
                    {"type", j.type == JointType::Revolute ? "revolute" : "prismatic"}});
  // per row the net torque where the row's phase has contact (tau_net_), else τ (tau_)
  VecX peak = VecX::Zero(m.nq), at = VecX::Zero(m.nq), sign = VecX::Ones(m.nq);
  for (int j = 0; j < m.nq; ++j) {
    const int net = t.column("tau_net_" + m.joints[j].name), tau = t.column("tau_" + m.joints[j].name);
    for (Eigen::Index r = 0; r < t.rows.rows(); ++r) {
      const double v = net >= 0 && std::isfinite(t.rows(r, net)) ? t.rows(r, net) : tau >= 0 ? t.rows(r, tau)
                                                                                             : std::numeric_limits<double>::quiet_NaN();
      if (std::isfinite(v) && std::abs(v) > peak[j]) {
        peak[j] = std::abs(v);
        at[j] = t.rows(r, 0);
        sign[j] = v < 0 ? -1.0 : 1.0;
      }
    }
  }
  ordered_json peaks = ordered_json::array();
  for (int j = 0; j < m.nq; ++j) {
    const double limit = sign[j] < 0 ? -m.joints[j].tau_min : m.joints[j].tau_max;
    peaks.push_back({{"joint", m.joints[j].name},
                     {"peak", sign[j] * peak[j]},
                     {"time_s", at[j]},
                     {"fraction_of_limit", std::isfinite(limit) && limit > 0 ? ordered_json(peak[j] / limit) : ordered_json(nullptr)}});
  }
  return {{"tree", tree}, {"peak_net_torques", peaks}};
}

/// summary.json's "verification": per body phase, the between-node checks and the replay
/// (body_verification.hpp), with the largest figures over all phases first.
nlohmann::ordered_json verification_summary(const std::vector<BodyPhaseVerification>& checks) {
  using nlohmann::ordered_json;
  const auto text = [](const std::string& s) { return s.empty() ? ordered_json(nullptr) : ordered_json(s); };
  ordered_json phases = ordered_json::array();
  double unbalanced = 0, excess = 0, depth = 0, deviation = 0;
  for (const BodyPhaseVerification& v : checks) {
    unbalanced = std::max(unbalanced, v.unbalanced);
    excess = std::max(excess, v.torque_excess);
    depth = std::max(depth, v.penetration);
    deviation = std::max(deviation, v.replay_deviation);
    phases.push_back({{"phase", v.phase},
                      {"node_intervals", v.intervals},
                      {"points_per_interval", v.points_per_interval},
                      {"passive_unbalanced_max", v.unbalanced},
                      {"passive_unbalanced_worst", text(v.unbalanced_worst)},
                      {"torque_bound_excess_max", v.torque_excess},
                      {"torque_bound_excess_worst", text(v.torque_excess_worst)},
                      {"floor_penetration_max_m", v.penetration},
                      {"floor_penetration_worst", text(v.penetration_worst)},
                      {"replay_deviation_max", std::isfinite(v.replay_deviation) ? ordered_json(v.replay_deviation) : ordered_json(nullptr)},
                      {"replay_worst", text(v.replay_worst)},
                      {"replay_status", v.replay_status}});
  }
  return {{"method",
           "between nodes: the scheme's interpolant at 9 points inside every node interval; replay: CVODES over each "
           "tenth of every node interval from the interpolant's state, open loop (docs/body-terms.md, \"Verification\")"},
          {"passive_unbalanced_max", unbalanced},
          {"torque_bound_excess_max", excess},
          {"floor_penetration_max_m", depth},
          {"replay_deviation_max", std::isfinite(deviation) ? ordered_json(deviation) : ordered_json(nullptr)},
          {"phases", phases}};
}

}  // namespace

int run_solve(const std::string& path, const std::string& solver_override, const std::string& hessian_override,
              const std::string& out_dir, bool quiet, std::ostream& err) {
  try {
    LoadedProblem lp = load_problem_file(path, task_terms());
    solvers::SolverOptions o = lp.solver;
    if (!solver_override.empty()) {
      const auto names = solvers::solver_names();
      if (std::find(names.begin(), names.end(), solver_override) == names.end())
        throw std::runtime_error(
            fmt::format("--solver: unknown solver '{}' (valid: {})", solver_override, join_names(names)));
      o.solver = solver_override;
    }
    if (!hessian_override.empty()) {
      if (hessian_override == "exact") o.hessian = solvers::HessianMode::Exact;
      else if (hessian_override == "lbfgs") o.hessian = solvers::HessianMode::Lbfgs;
      else throw std::runtime_error(fmt::format("--hessian: expected exact or lbfgs, got '{}'", hessian_override));
    }
    o.quiet = quiet;
    const std::filesystem::path dir =
        out_dir.empty() ? std::filesystem::path("results") / std::filesystem::path(path).stem() : std::filesystem::path(out_dir);
    const std::string csv_path = (dir / "solution.csv").string(), json_path = (dir / "summary.json").string();
    const std::string mot_path = (dir / "solution.mot").string();
    const bool body = has_body_motion(lp);
    // Before the solve, creating nothing: the folder can take the results, and they replace no input
    // (the problem file, its model, an initial-guess solution.csv).
    check_output_folder(dir.string());
    check_outputs_are_not_inputs({csv_path, json_path, mot_path}, problem_file_inputs(lp));

    solvers::SolveResult r;
    try {
      r = solvers::solve(*lp.problem, o);
    } catch (const std::invalid_argument& e) {  // options the solver rejects: point at the solver section
      throw InputError(lp.path, lp.solver_line, lp.solver_column, fmt::format("solver settings: {}", e.what()));
    }
    const SolutionTable table = solution_table(lp, r.x);
    const std::string csv = format_csv(table.header, table.rows);
    nlohmann::ordered_json summary = summary_document(lp, o, r);
    std::optional<std::string> non_finite = solution_csv_non_finite(lp, csv_path, csv);
    std::string mot;
    if (body && r.x.size() == lp.problem->num_variables()) {
      summary["verification"] = verification_summary(verify_body_solution(lp, r.x));
      summary["body"] = body_summary(lp, table);
      summary["outputs"]["solution_mot"] = "solution.mot";
      mot = solution_mot(lp, r.x, "solution.mot");
      if (!non_finite) non_finite = non_finite_in_table(mot_path, mot, '\t', 7);
    }
    if (!non_finite) non_finite = non_finite_in_json(json_path, summary);
    if (non_finite) {
      summary["status"] = "failed";
      summary["failure"] = *non_finite;
    }
    // Created only now that the solver has accepted its options: bad input leaves no folder behind.
    create_output_folder(dir.string());
    write_file_atomically(csv_path, csv);
    if (!mot.empty()) write_file_atomically(mot_path, mot);
    write_file_atomically(json_path, summary.dump(2) + "\n");
    const bool ok = solvers::succeeded(r.status);
    if (!quiet || !ok || non_finite)
      err << fmt::format(
          "predyn: {} {}: {} ({}), objective {:.10g}, max violation {:.3g}{}, {} iterations, {:.3f} s; "
          "wrote {} and {}\n",
          ok ? "solved" : "FAILED to solve", path, solvers::to_string(r.status), r.solver_status,
          r.objective, r.max_violation,
          r.worst_constraint_name.empty() ? "" : " (worst: " + r.worst_constraint_name + ")",
          r.iterations, r.wall_time, csv_path, json_path);
    if (non_finite) err << "predyn: error: " << one_line(non_finite->c_str()) << '\n';
    return ok && !non_finite ? 0 : 1;
  } catch (const std::exception& e) {  // InputError included: its what() is "file:line:column: message"
    err << "predyn: error: " << one_line(e.what()) << '\n';
    return 2;
  }
}

int run_check_problem_gradients(const std::string& path, int states, unsigned seed, std::ostream& out) {
  LoadedProblem lp = load_problem_file(path, task_terms());
  ocp::OcpProblem& p = *lp.problem;
  const int n = p.num_variables(), m = p.num_constraints();
  VecX x0(n), xl(n), xu(n), gl(m), gu(m);
  p.initial_guess(x0);
  p.bounds(xl, xu, gl, gu);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<BlockReport> worst;
  const auto worse = [](const BlockReport& a, const BlockReport& b) {  // is a worse than b?
    if ((a.sparsity_violations > 0) != (b.sparsity_violations > 0)) return a.sparsity_violations > 0;
    return a.worst_ratio > b.worst_ratio;
  };
  for (int s = 0; s < std::max(states, 1); ++s) {
    VecX x = x0;
    if (s > 0)
      for (int j = 0; j < n; ++j)
        x[j] = std::clamp(x0[j] + 0.1 * std::max(1.0, std::abs(x0[j])) * u(rng), xl[j], xu[j]);
    const VecX lambda = VecX::NullaryExpr(m, [&] { return u(rng); });
    for (const BlockReport& r : ocp::check_nlp_derivatives(p, x, lambda, 1.0)) {
      auto it = std::find_if(worst.begin(), worst.end(),
                             [&](const BlockReport& w) { return w.function == r.function && w.block == r.block; });
      if (it == worst.end()) worst.push_back(r);
      else if (worse(r, *it)) *it = r;
    }
  }
  out << fmt::format(
      "problem {}: {} variables, {} constraints; whole-NLP derivative check at the initial guess and {} "
      "random points near it, random multipliers (worst = error / tolerance, passes at <= 1)\n",
      path, n, m, std::max(states, 1) - 1);
  out << format_reports(worst);
  // the plugins' term samples (docs/plugins.md): each term alone, at random valid inputs
  const bool samples_ok = check_plugin_term_samples(lp.plugins, 20, seed, out);
  const bool ok = samples_ok && std::all_of(worst.begin(), worst.end(), [](const BlockReport& r) { return r.passed(); });
  out << (ok ? "all derivatives match finite differences and their declared sparsity\n"
             : "MISMATCH: some derivatives disagree with finite differences or their sparsity\n");
  return ok ? 0 : 1;
}

}  // namespace predyn
