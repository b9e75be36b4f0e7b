#include "problems/cli/walk_command.hpp"

#include <fmt/format.h>

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include <cmath>
#include <map>

#include "dynamics/input_error.hpp"
#include "dynamics/input_file.hpp"
#include "dynamics/model_io.hpp"
#include "ocp/bspline.hpp"
#include "problems/common/atomic_file.hpp"
#include "problems/common/data_paths.hpp"
#include "problems/common/output_checks.hpp"
#include "problems/common/passive_torque_file.hpp"
#include "problems/running/running_report.hpp"
#include "problems/walking/walk.hpp"
#include "problems/walking/walking_file.hpp"
#include "problems/walking/walking_report.hpp"

namespace predyn {
namespace {

/// What a verified motion must meet (docs/walking-format.md, "Verification").
struct Limits {
  double node_violation = 1e-6, penetration = 1e-3, joint_limits = 1e-6, zmp_outside = 1e-6, junction = 1e-9,
         replay = 1e-3;
};

/// Where a stage file's `model:` value is, 1-based line and column (0, 0 when it cannot be found).
std::pair<int, int> model_key_position(const std::string& path) {
  try {
    const YAML::Node n = YAML::LoadFile(path)["model"];
    if (n) return {n.Mark().line + 1, n.Mark().column + 1};
  } catch (const std::exception&) {
  }
  return {0, 0};
}

/// InputError at `other`'s `model:` naming both files and both models, when `other` names another
/// model than the normal stage file `normal`.
void check_same_model(const WalkingStageFile& other, const WalkingStageFile& normal) {
  if (same_file(other.model_path, normal.model_path)) return;
  const auto [line, column] = model_key_position(other.path);
  const auto [normal_line, normal_column] = model_key_position(normal.path);
  throw InputError(other.path, line, column,
                   fmt::format("model '{}' is not the model '{}' that {}:{}:{} names: the three stage files "
                               "must name the same model",
                               other.model_path, normal.model_path, normal.path, normal_line, normal_column));
}

/// The three stage files of opt.stages_dir into `req` (each stage's transcription and solver) and
/// the model they name; InputError when a file is wrong or the three do not fit together.
std::unique_ptr<Model> load_stage_files(const WalkCommandOptions& opt, WalkRequest& req) {
  namespace fs = std::filesystem;
  const fs::path dir(opt.stages_dir);
  WalkingStageFile fi = load_walking_stage_file((dir / "initial.yaml").string());
  WalkingStageFile fn = load_walking_stage_file((dir / "normal.yaml").string());
  WalkingStageFile ff = load_walking_stage_file((dir / "final.yaml").string());
  if (fi.spec.stage != WalkingStage::Initial || fn.spec.stage != WalkingStage::Normal ||
      ff.spec.stage != WalkingStage::Final)
    throw InputError(opt.stages_dir, 0, 0, "initial.yaml, normal.yaml and final.yaml must declare those stages");
  check_same_model(fi, fn);
  check_same_model(ff, fn);
  req.normal = fn.spec;
  req.solver = fn.solver;
  req.initial = fi.spec;
  req.final = ff.spec;
  req.initial_solver = fi.solver;
  req.final_solver = ff.solver;
  req.expand_model_path = fs::absolute(fn.model_path).lexically_normal().string();
  return std::move(fn.model);
}

/// The stages' control points of a previous walk's DIR/summary.json (`--initial-guess DIR`), each
/// checked against this walk's transcription of that stage (control_points × nq, finite): the
/// three stages', or with --stride-only the normal stage's alone.
std::map<std::string, VecX> read_initial_guess(const std::string& dir, const Model& model, const WalkRequest& req) {
  const std::string path = (std::filesystem::path(dir) / "summary.json").string();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_input_file(path, "initial guess"));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, 0, 0, fmt::format("--initial-guess: expected a walk's summary.json: {}", e.what()));
  }
  std::map<std::string, VecX> guess;
  std::vector<std::pair<std::string, const WalkingStageSpec*>> stages = {{"normal", &req.normal}};
  if (!req.stride_only) stages = {{"initial", &*req.initial}, {"normal", &req.normal}, {"final", &*req.final}};
  for (const auto& [name, spec] : stages) {
    const nlohmann::json* cp = nullptr;
    if (j.contains("stages") && j["stages"].contains(name) && j["stages"][name].contains("control_points"))
      cp = &j["stages"][name]["control_points"];
    if (!cp || !cp->is_array())
      throw InputError(path, 0, 0, fmt::format("--initial-guess: stages.{}.control_points missing (a summary.json "
                                               "of `predyn walk` holds them)",
                                               name));
    const int rows = static_cast<int>(cp->size()), n = model.nq;
    // the previous walk's degree (summary.json files written before it was recorded: this walk's)
    int degree = spec->degree;
    if (j["stages"][name].contains("degree")) {
      const nlohmann::json& d = j["stages"][name]["degree"];
      if (!d.is_number_integer() || d.get<int>() < 1 || d.get<int>() > ocp::BSplineBasis::kMaxDegree)
        throw InputError(path, 0, 0,
                         fmt::format("--initial-guess: stages.{}.degree: expected an integer from 1 to {}", name,
                                     ocp::BSplineBasis::kMaxDegree));
      degree = d.get<int>();
    }
    if (rows <= degree)
      throw InputError(path, 0, 0, fmt::format("--initial-guess: stage {} has {} control points, a degree-{} spline "
                                               "needs more than {}",
                                               name, rows, degree, degree));
    VecX x(rows * n);
    for (int c = 0; c < rows; ++c) {
      const nlohmann::json& row = (*cp)[static_cast<std::size_t>(c)];
      if (!row.is_array() || static_cast<int>(row.size()) != n)
        throw InputError(path, 0, 0, fmt::format("--initial-guess: stage {} control point {}: expected {} numbers "
                                                 "(the joints of model '{}')",
                                                 name, c, n, model.name));
      for (int i = 0; i < n; ++i) {
        if (!row[static_cast<std::size_t>(i)].is_number() || !std::isfinite(row[static_cast<std::size_t>(i)].get<double>()))
          throw InputError(path, 0, 0, fmt::format("--initial-guess: stage {} control point {}, joint {}: expected a "
                                                   "finite number",
                                                   name, c, model.joints[static_cast<std::size_t>(i)].name));
        x[c * n + i] = row[static_cast<std::size_t>(i)].get<double>();
      }
    }
    if (rows != spec->control_points || degree != spec->degree) {
      // another transcription of the stage: its profile refitted to this walk's basis
      using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
      const Eigen::MatrixXd from = Eigen::Map<const RowMajor>(x.data(), rows, n);
      const RowMajor to = ocp::refit_control_points(ocp::BSplineBasis(degree, rows), from,
                                                    ocp::BSplineBasis(spec->degree, spec->control_points));
      x = Eigen::Map<const VecX>(to.data(), to.size());
    }
    guess[name] = std::move(x);
  }
  return guess;
}

/// The command line over the stage files: distance, step length, speed and mode, each checked
/// (InputError naming the option), the solvers' verbosity and the garment's passive torques.
void apply_command_line(const WalkCommandOptions& opt, const Model& model, WalkRequest& req) {
  req.distance = opt.distance;
  req.stride_only = opt.stride_only;
  GaitParameters& gait = req.normal.gait;
  if (opt.running != gait.running())
    throw InputError(opt.stages_dir, 0, 0,
                     opt.running ? "predyn run: the stage files describe walking (their gait has no flight); give "
                                   "running stage files (gait.flight, e.g. problems/running)"
                                 : "predyn walk: the stage files describe running (their gait has a flight): use "
                                   "predyn run");
  if (opt.strike) {
    const std::optional<FootStrike> strike = foot_strike_named(*opt.strike);
    if (!strike) throw InputError("--style", 0, 0, fmt::format("expected heel or forefoot, got '{}'", *opt.strike));
    gait.strike = *strike;
  }
  if (opt.speed) gait.speed = *opt.speed;
  // a step frequency in the files: the step length follows the speed, L = v / f
  if (gait.step_frequency > 0.0) gait.step_length = gait.speed / gait.step_frequency;
  if (opt.step_length) gait.step_length = *opt.step_length;
  if (opt.mode) {
    if (*opt.mode == "seed") req.normal.mode = WalkingMode::Seed;
    else if (*opt.mode == "contact") req.normal.mode = WalkingMode::Contact;
    else throw InputError("--mode", 0, 0, fmt::format("expected seed or contact, got '{}'", *opt.mode));
  }
  if (!(req.distance > 0)) throw InputError("--distance", 0, 0, fmt::format("must be positive, got {}", req.distance));
  if (!(req.normal.gait.step_length > 0.1 && req.normal.gait.step_length < 2.0))
    throw InputError("--step-length", 0, 0,
                     fmt::format("expected a step length in (0.1, 2) m, got {}", req.normal.gait.step_length));
  if (!(req.normal.gait.speed > 0.1 && req.normal.gait.speed <= 10.0))
    throw InputError("--speed", 0, 0, fmt::format("expected a speed in (0.1, 10] m/s, got {}", req.normal.gait.speed));
  for (auto* s : {&req.solver, &*req.initial_solver, &*req.final_solver}) s->quiet = opt.quiet;
  if (opt.garment) req.normal.passive_torques = load_passive_torques(*opt.garment, model);
  if (opt.expand_dir) req.expand_dir = *opt.expand_dir;
}

/// What the walk fails to meet: the stages not solved, then each check beyond its limit (Limits).
std::vector<std::string> walk_failures(const WalkResult& w, WalkingMode mode) {
  const Limits lim;
  const WalkVerification& v = w.verification;
  std::vector<std::string> failures;
  for (const SolvedStage& s : w.stages)
    if (!solvers::succeeded(s.result.status))
      failures.push_back(fmt::format(
          "{} stage: {} ({}), worst constraint {} violated by {:.3g}", s.name, solvers::to_string(s.result.status),
          s.result.solver_status,
          s.result.worst_constraint >= 0 ? describe_walking_constraint(s.stage, s.result.worst_constraint)
                                         : s.result.worst_constraint_name,
          s.result.max_violation));
  auto check = [&](double value, double bound, const std::string& what) {
    if (!(value <= bound)) failures.push_back(fmt::format("{} {:.3g} exceeds {:.3g}", what, value, bound));
  };
  check(v.max_node_violation, lim.node_violation, "constraint violation at the nodes");
  check(v.max_penetration, lim.penetration, fmt::format("ground penetration between nodes (m; {})", v.penetration_worst));
  check(v.max_joint_limit_violation, lim.joint_limits,
        fmt::format("joint-limit violation between nodes (rad or m; {})", v.joint_limit_worst));
  if (mode == WalkingMode::Seed) check(v.max_zmp_outside, lim.zmp_outside, fmt::format("ZMP outside the support (m; {})", v.zmp_worst));
  check(std::max(v.max_junction_jump_q, v.max_junction_jump_qd), lim.junction, "stage junction jump");
  if (mode == WalkingMode::Contact) {
    check(v.replay.deviation, lim.replay, fmt::format("forward-dynamics replay deviation ({})", v.replay.worst));
  }
  return failures;
}

/// summary.json's entry of one stage: its solve and the size of its problem.
nlohmann::ordered_json stage_json(const SolvedStage& s, const Model& model) {
  nlohmann::ordered_json st;
  st["status"] = solvers::to_string(s.result.status);
  st["solver_status"] = s.result.solver_status;
  st["objective"] = s.result.objective;
  st["max_violation"] = s.result.max_violation;
  st["worst_constraint"] = s.result.worst_constraint_name;
  st["iterations"] = s.result.iterations;
  st["wall_time_s"] = s.result.wall_time;
  st["warm_start_iterations"] = s.warm_start_iterations;
  st["warm_start_wall_time_s"] = s.warm_start_seconds;
  st["variables"] = s.stage.problem->num_variables();
  st["constraints"] = s.stage.problem->num_constraints();
  st["duration_s"] = s.stage.duration;
  // the solution's control points, a row a control point (pelvis_tx relative to start_x_m): what
  // another walk starts from with --initial-guess
  st["start_x_m"] = s.start_x;
  const ocp::VecX cp = stage_control_points(s, model);
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int c = 0; c * model.nq < cp.size(); ++c)
    rows.push_back(std::vector<double>(cp.data() + c * model.nq, cp.data() + (c + 1) * model.nq));
  st["degree"] = s.stage.problem->basis(s.stage.phase).degree();
  st["control_points"] = rows;
  return st;
}

/// summary.json's verification entry: the worst values on and between the nodes and of the replay.
nlohmann::ordered_json verification_json(const WalkVerification& v) {
  nlohmann::ordered_json by_stage = nlohmann::ordered_json::object();
  for (const auto& [stage, deviation] : v.replay.stage_deviation) by_stage[stage] = deviation;
  return nlohmann::ordered_json{{"max_node_violation", v.max_node_violation},
                                {"worst_node_constraint", v.worst_node_constraint},
                                {"max_penetration_between_nodes_m", v.max_penetration},
                                {"penetration_worst", v.penetration_worst},
                                {"max_stance_slip_m", v.max_stance_slip},
                                {"stance_slip_worst", v.stance_slip_worst},
                                {"max_contact_lift_m", v.max_contact_lift},
                                {"contact_lift_worst", v.contact_lift_worst},
                                {"max_joint_limit_violation", v.max_joint_limit_violation},
                                {"joint_limit_worst", v.joint_limit_worst},
                                {"max_zmp_outside_support_m", v.max_zmp_outside},
                                {"zmp_worst", v.zmp_worst},
                                {"max_junction_jump_q", v.max_junction_jump_q},
                                {"max_junction_jump_qd", v.max_junction_jump_qd},
                                {"max_replay_deviation_rad", v.replay.deviation},
                                {"replay_status", v.replay.status},
                                {"replay_worst", v.replay.worst},
                                {"replay_deviation_by_stage_rad", by_stage},
                                {"max_replay_force_change_n", v.replay.max_force_change},
                                {"replay_force_change_worst", v.replay.force_change_worst},
                                {"max_replay_unbalanced", v.replay.max_unbalanced},
                                {"replay_unbalanced_worst", v.replay.unbalanced_worst}};
}

/// summary.json: the verdict and its failures, the walk's composition, each stage, the verification
/// and the gait measures.
/// The residuals of solution.csv's rows against the guideline (walking_report.hpp).
nlohmann::ordered_json residuals_json(const ResidualSummary& r) {
  return {{"force_max_N", r.force_max},
          {"force_median_N", r.force_median},
          {"force_worst", r.force_worst},
          {"moment_max_Nm", r.moment_max},
          {"moment_median_Nm", r.moment_median},
          {"moment_worst", r.moment_worst},
          {"guideline",
           {{"source", "Hicks et al. 2015, J Biomech Eng 137(2):020905 (OpenSim best practices)"},
            {"force_N", r.force_guideline},
            {"moment_Nm", r.moment_guideline},
            {"peak_external_force_N", r.peak_external_force},
            {"com_height_m", r.com_height}}},
          {"within_guideline", r.within_guideline()},
          {"rows", r.rows},
          {"rows_with_balanced_forces", r.balanced_rows}};
}

nlohmann::ordered_json walk_summary(const WalkCommandOptions& opt, const WalkRequest& req, const WalkResult& w,
                                    const std::vector<std::string>& failures, const GaitSummary& gait,
                                    const Model& model) {
  nlohmann::ordered_json j;
  j["status"] = failures.empty() ? "solved" : "failed";
  j["failures"] = failures;
  j["distance_m"] = req.distance;
  j["mode"] = w.trajectory.mode;
  j["normal_stride_repeats"] = w.normal_repeats;
  j["first_step_m"] = w.first_step;
  j["duration_s"] = w.trajectory.time.empty() ? 0.0 : w.trajectory.time.back();
  j["garment"] = opt.garment ? nlohmann::ordered_json(*opt.garment) : nlohmann::ordered_json();
  for (const PassiveJointTorque& l : req.normal.passive_torques) j["passive_torque_joints"].push_back(l.joint_name);
  for (const SolvedStage& s : w.stages) j["stages"][s.name] = stage_json(s, model);
  j["verification"] = verification_json(w.verification);
  j["residuals"] = residuals_json(summarize_residuals(w.trajectory));
  j["gait"] = to_json(gait);
  return j;
}

/// The OpenSim motion file of a walk or a run.
const char* motion_file_name(bool running) { return running ? "run.mot" : "walk.mot"; }

/// The files the walk writes: solution.csv, walk.mot or run.mot (for OpenSim), summary.json.
struct WalkOutputs {
  std::string csv, mot, json;
  WalkOutputs(const std::string& out_dir, bool running)
      : csv((std::filesystem::path(out_dir) / "solution.csv").string()),
        mot((std::filesystem::path(out_dir) / motion_file_name(running)).string()),
        json((std::filesystem::path(out_dir) / "summary.json").string()) {}
};

/// The files the walk reads: the three stage files, the model and every file they name, the garment.
std::vector<InputFile> walk_inputs(const WalkCommandOptions& opt) {
  std::vector<InputFile> inputs;
  for (const char* stage : {"initial.yaml", "normal.yaml", "final.yaml"})
    for (InputFile& f : yaml_file_and_the_files_it_names((std::filesystem::path(opt.stages_dir) / stage).string(), "stage"))
      inputs.push_back(std::move(f));
  if (opt.garment)
    for (InputFile& f : yaml_file_and_the_files_it_names(*opt.garment, "garment")) inputs.push_back(std::move(f));
  if (opt.initial_guess_dir)
    inputs.push_back({(std::filesystem::path(*opt.initial_guess_dir) / "summary.json").string(), "initial guess"});
  return inputs;
}

/// The summary's numbers that may be non-finite by design: the gait measures that cannot be
/// measured, and the replay deviation of an integration that failed (+inf, a failure already).
const std::vector<std::string> kSummaryNonFiniteAllowed{"/gait", "/running", "/verification/max_replay_deviation_rad"};

/// Healthy adults running, by speed (the running summary's reference).
constexpr const char* kRunningReference = "problems/data/healthy_running_spatiotemporal.csv";

/// Writes solution.csv, walk.mot and summary.json into out_dir (created now, when missing). A
/// non-finite result is written too and returned (the summary then says "failed" and names it).
std::optional<std::string> write_walk_files(const std::string& out_dir, bool running, const WalkingTrajectory& tr,
                                            nlohmann::ordered_json j) {
  const WalkOutputs o(out_dir, running);
  create_output_folder(out_dir);
  std::optional<std::string> non_finite = non_finite_in_json(o.json, j, kSummaryNonFiniteAllowed);
  try {
    write_walking_solution_csv(tr, o.csv);
  } catch (const NonFiniteOutput& e) {
    non_finite = e.what();
  }
  try {
    write_opensim_mot(tr, o.mot);
  } catch (const NonFiniteOutput& e) {
    if (!non_finite) non_finite = e.what();
  }
  if (non_finite) {
    j["status"] = "failed";
    j["failures"].push_back(*non_finite);
  }
  write_file_atomically(o.json, j.dump(2) + "\n");
  return non_finite;
}

/// The report on stdout: the walk's composition, each stage's solve, the checks between the nodes, the
/// replay (contact mode), the gait summary and where the files are.
void print_walk_report(std::ostream& out, const WalkCommandOptions& opt, const WalkRequest& req, const WalkResult& w,
                       double duration, const GaitSummary& gait, const RunningSummary* running) {
  const WalkVerification& v = w.verification;
  if (opt.stride_only)
    out << fmt::format("{} stride alone, periodic ({} mode), {:.2f} s\n", opt.running ? "running" : "walking",
                       w.trajectory.mode, duration);
  else
    out << fmt::format("{} of {} m: initial stage, {} x normal stride, final stage ({} mode), {:.2f} s\n",
                       opt.running ? "run" : "walk", req.distance, w.normal_repeats, w.trajectory.mode, duration);
  for (const SolvedStage& s : w.stages)
    out << fmt::format(
        "  {:<8} {:<16} objective {:.6g}  iterations {:>4}  {:.2f} s  max violation {:.2e}"
        "  (warm start: {} iterations, {:.2f} s)\n",
        s.name, solvers::to_string(s.result.status), s.result.objective, s.result.iterations,
        s.result.wall_time, s.result.max_violation, s.warm_start_iterations, s.warm_start_seconds);
  out << fmt::format(
      "  between nodes: penetration {:.2e} m, contact points lift {:.2e} m ({}) and slip {:.2e} m ({}), joint limits "
      "{:.2e}{}, ZMP outside {:.2e} m; junction jumps q {:.1e} qd {:.1e}\n",
      v.max_penetration, v.max_contact_lift, v.contact_lift_worst.empty() ? "none" : v.contact_lift_worst,
      v.max_stance_slip, v.stance_slip_worst.empty() ? "none" : v.stance_slip_worst, v.max_joint_limit_violation,
      v.joint_limit_worst.empty() ? "" : " (" + v.joint_limit_worst + ")", v.max_zmp_outside, v.max_junction_jump_q,
      v.max_junction_jump_qd);
  if (v.replay.deviation >= 0) {
    std::string by_stage;
    for (const auto& [stage, deviation] : v.replay.stage_deviation)
      by_stage += fmt::format("{}{} {:.2e}", by_stage.empty() ? "" : ", ", stage, deviation);
    out << fmt::format(
        "  forward-dynamics replay: deviation {:.2e} ({}; by stage: {}); forces within {:.1f} N of the interpolated "
        "samples ({}), unbalanced virtual-joint force {:.2e} ({})\n",
        v.replay.deviation, v.replay.worst, by_stage, v.replay.max_force_change, v.replay.force_change_worst,
        v.replay.max_unbalanced, v.replay.unbalanced_worst);
  }
  const ResidualSummary res = summarize_residuals(w.trajectory);
  out << fmt::format(
      "  residuals of solution.csv (virtual joints, {} of {} rows with forces balanced between the force samples): "
      "force max {:.2f} N (median {:.2f}; guideline {:.1f}), moment max {:.2f} N m (median {:.2f}; guideline {:.1f}): {}\n",
      res.balanced_rows, res.rows, res.force_max, res.force_median, res.force_guideline, res.moment_max,
      res.moment_median, res.moment_guideline, res.within_guideline() ? "within" : "beyond the guideline");
  out << (running ? format_running_summary(*running) + format_peak_torques(gait) : format_gait_summary(gait));
  out << fmt::format("results in {}/ (solution.csv, summary.json, {})\n", opt.out_dir, motion_file_name(opt.running));
}

}  // namespace

int run_walk(const WalkCommandOptions& opt, std::ostream& out, std::ostream& err) {
  WalkRequest req;
  std::vector<RunningReferenceRow> running_reference;
  std::unique_ptr<Model> model;
  try {
    model = load_stage_files(opt, req);
    apply_command_line(opt, *model, req);
    // Before minutes of solving, creating nothing: the folder can take the results, and they
    // replace no input.
    const WalkOutputs o(opt.out_dir, opt.running);
    check_output_folder(opt.out_dir);
    check_outputs_are_not_inputs({o.csv, o.mot, o.json}, walk_inputs(opt));
    if (opt.expand_dir) {
      check_output_folder(*opt.expand_dir);
      namespace fs = std::filesystem;
      // The expanded problem files name the walk's model. One reduced by `upper_body: held` is in
      // no model file: it is written beside them, as DIR/model.yaml.
      const bool reduced = load_model(req.expand_model_path).nq != model->nq;
      const fs::path reduced_file = fs::absolute(fs::path(*opt.expand_dir) / "model.yaml").lexically_normal();
      std::vector<std::string> expanded;
      for (const char* stage : {"initial", "normal", "final"})
        expanded.push_back((fs::path(*opt.expand_dir) / (std::string(stage) + ".yaml")).string());
      if (reduced) expanded.push_back(reduced_file.string());
      check_outputs_are_not_inputs(expanded, walk_inputs(opt));
      fs::create_directories(*opt.expand_dir);
      if (reduced) {
        write_file_atomically(reduced_file.string(), held_model_file(*model, req.expand_model_path));
        req.expand_model_path = reduced_file.string();
      }
    }
    if (opt.initial_guess_dir) req.initial_guess = read_initial_guess(*opt.initial_guess_dir, *model, req);
    if (opt.running) running_reference = load_running_reference(data_file(kRunningReference));
  } catch (const std::exception& e) {  // InputError included: its what() is "file:line:column: message"
    err << "predyn: error: " << e.what() << "\n";
    return 2;
  }

  WalkResult w;
  try {
    w = solve_walk(*model, req);
  } catch (const std::invalid_argument& e) {
    err << "predyn: error: " << e.what() << "\n";
    return 2;
  }

  const std::vector<std::string> failures = walk_failures(w, req.normal.mode);
  // steady walking: the gait measures come from the repeated normal strides when there are any
  GaitSummaryOptions gait_options;
  for (int r = 0; r < w.normal_repeats; ++r) gait_options.stages.push_back(opt.stride_only ? 0 : 1 + r);
  const GaitSummary gait = summarize_gait(w.trajectory, gait_options);
  nlohmann::ordered_json j = walk_summary(opt, req, w, failures, gait, *model);
  std::optional<RunningSummary> running;
  if (opt.running) {
    running = summarize_running(w.trajectory, gait_options.stages, running_reference);
    j["running"] = to_json(*running);
  }
  std::optional<std::string> non_finite;
  try {
    non_finite = write_walk_files(opt.out_dir, opt.running, w.trajectory, j);
  } catch (const std::exception& e) {
    err << "predyn: error: " << e.what() << "\n";
    return 2;
  }
  print_walk_report(out, opt, req, w, j["duration_s"].get<double>(), gait, running ? &*running : nullptr);
  for (const std::string& f : failures) err << "predyn: " << f << "\n";
  if (non_finite) err << "predyn: error: " << *non_finite << " (the files are written for inspection)\n";
  return failures.empty() && !non_finite ? 0 : 1;
}

}  // namespace predyn
