#include "problems/walking/walking_file.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <initializer_list>

#include "dynamics/model_io.hpp"
#include "dynamics/model_reduction.hpp"
#include "dynamics/model_scaling.hpp"
#include "dynamics/yaml_reader.hpp"
#include "problems/common/problem_file.hpp"
#include "problems/walking/walking_stage.hpp"

namespace predyn {

namespace {

/// `stage`: which of the walk's three stages the file describes (Santos paper, Fig. 2).
void read_stage_kind(const YamlReader& r, const YAML::Node& root, WalkingStageSpec& s) {
  const std::string stage = r.str(r.require(root, "stage", "walking stage"), "stage");
  if (stage == "initial") s.stage = WalkingStage::Initial;
  else if (stage == "normal") s.stage = WalkingStage::Normal;
  else if (stage == "final") s.stage = WalkingStage::Final;
  else r.fail(root["stage"], fmt::format("stage: expected initial, normal or final, got '{}'", stage));
}

/// `model`: the body model, relative to the stage file's folder.
void load_stage_model(const YamlReader& r, const YAML::Node& mn, WalkingStageFile& f) {
  f.model_path = (std::filesystem::path(f.path).parent_path() / r.str(mn, "model")).lexically_normal().string();
  try {
    f.model = std::make_unique<Model>(load_model(f.model_path));
  } catch (const InputError& e) {
    r.fail(mn, fmt::format("model '{}' could not be loaded: {}", f.model_path, e.what()));
  }
}

/// `dynamics`: seed (the paper's formulation, no ground forces) or contact (ground reaction forces).
void read_dynamics_mode(const YamlReader& r, const YAML::Node& root, WalkingStageSpec& s) {
  if (!YamlReader::present(root["dynamics"])) return;
  const std::string m = r.str(root["dynamics"], "dynamics");
  if (m == "seed") s.mode = WalkingMode::Seed;
  else if (m == "contact") s.mode = WalkingMode::Contact;
  else r.fail(root["dynamics"], fmt::format("dynamics: expected seed or contact, got '{}'", m));
}

/// `upper_body: held`: the legs are every joint on a path from the world to a foot contact point; the
/// rest (spine, arms, head) is locked at q = 0 and rides on the pelvis as one rigid composite, so the
/// walk solves for the pelvis and the legs only.
void hold_upper_body(const YamlReader& r, const YAML::Node& root, const YAML::Node& mn, WalkingStageFile& f) {
  const Model& full = *f.model;
  std::vector<bool> leg(full.nq, false);
  try {
    const FootPoints feet = foot_points(full);
    for (const std::vector<int>* side : {&feet.right, &feet.left})
      for (int point : *side)
        for (int j = full.points[point].joint; j >= 0; j = full.joints[j].parent) leg[j] = true;
  } catch (const std::invalid_argument& e) {
    r.fail(mn, e.what());
  }
  std::vector<int> upper;
  for (int j = 0; j < full.nq; ++j)
    if (!leg[j]) {
      if (!(full.joints[j].q_min <= 0.0 && 0.0 <= full.joints[j].q_max))
        r.fail(root["upper_body"], fmt::format("upper_body: held at q = 0, outside the limits [{}, {}] of joint '{}'",
                                               full.joints[j].q_min, full.joints[j].q_max, full.joints[j].name));
      upper.push_back(j);
    }
  ReducedModel reduced = lock_joints(full, upper, VecX::Zero(full.nq));
  reduced.model.name = fmt::format("{} (upper body held: {} joints locked)", full.name, upper.size());
  f.model = std::make_unique<Model>(std::move(reduced.model));
}

/// `upper_body`: held (hold_upper_body) or free (the whole model walks).
void read_upper_body(const YamlReader& r, const YAML::Node& root, const YAML::Node& mn, WalkingStageFile& f) {
  if (!YamlReader::present(root["upper_body"])) return;
  const std::string u = r.str(root["upper_body"], "upper_body");
  if (u != "held" && u != "free")
    r.fail(root["upper_body"], fmt::format("upper_body: expected held or free, got '{}'", u));
  if (u == "held") hold_upper_body(r, root, mn, f);
}

/// node[key], when present, into v: a number in (lo, hi].
void read_in_range(const YamlReader& r, const YAML::Node& node, const char* key, double& v, double lo, double hi) {
  if (!YamlReader::present(node[key])) return;
  v = r.number(node[key], key);
  if (!(v > lo && v <= hi)) r.fail(node[key], fmt::format("{}: expected a value in ({}, {}], got {}", key, lo, hi, v));
}

/// The first of the fields `keys` present in `g`, else `g` itself: where a check across fields points.
YAML::Node first_present(const YAML::Node& g, std::initializer_list<const char*> keys) {
  for (const char* k : keys)
    if (YamlReader::present(g[k])) return g[k];
  return g;
}

/// Running keys of `gait`: `flight` (the fraction of the stride in each flight phase, (0, 0.45];
/// running has no double support, so `double_support` may not be given with it) and `strike` (heel
/// or forefoot).
void read_running(const YamlReader& r, const YAML::Node& g, GaitParameters& gait) {
  if (YamlReader::present(g["strike"])) {
    const std::string k = r.str(g["strike"], "strike");
    const std::optional<FootStrike> strike = foot_strike_named(k);
    if (!strike) r.fail(g["strike"], fmt::format("strike: expected heel or forefoot, got '{}'", k));
    gait.strike = *strike;
    if (!YamlReader::present(g["flight"])) r.fail(g["strike"], "strike: a running gait's key; give flight too");
  }
  if (!YamlReader::present(g["flight"])) return;
  if (YamlReader::present(g["double_support"]))
    r.fail(g["double_support"], "double_support: a running gait (flight given) has no double support");
  read_in_range(r, g, "flight", gait.flight, 0.0, 0.45);
  gait.double_support = 0.0;
}

/// `gait`: step length, speed, the phases of the stride, clearance, friction and the initial stage's
/// first step; then the fractions against each other (the contact schedule needs push_off in
/// [double_support, 0.5) and heel_rocker in (0, double_support]), at the field that breaks it.
void read_gait(const YamlReader& r, const YAML::Node& g, WalkingStageSpec& s) {
  r.allow_keys(g, {"step_length", "speed", "double_support", "push_off", "heel_rocker", "clearance", "friction", "first_step", "flight", "strike", "step_frequency"}, "gait");
  read_in_range(r, g, "step_length", s.gait.step_length, 0.0, 2.0);
  read_in_range(r, g, "speed", s.gait.speed, 0.0, 10.0);
  read_in_range(r, g, "double_support", s.gait.double_support, 0.0, 0.45);
  read_in_range(r, g, "push_off", s.gait.push_off, 0.0, 0.45);
  read_in_range(r, g, "heel_rocker", s.gait.heel_rocker, 0.0, 0.45);
  // the lowest point of the swing foot above the floor at mid-swing: a third of a metre is a high step
  if (YamlReader::present(g["clearance"]))
    s.gait.clearance = r.number_in(g["clearance"], "clearance", 0.0, 0.3, " m");
  read_in_range(r, g, "friction", s.gait.friction, 0.0, 5.0);
  read_in_range(r, g, "first_step", s.first_step, 0.0, 2.0);
  read_running(r, g, s.gait);
  if (YamlReader::present(g["step_frequency"])) {
    if (YamlReader::present(g["step_length"]))
      r.fail(g["step_frequency"], "step_frequency: give it or step_length, not both (the step length is speed / step_frequency)");
    s.gait.step_frequency = r.number_in(g["step_frequency"], "step_frequency", 0.5, 6.0, " steps/s");
    s.gait.step_length = s.gait.speed / s.gait.step_frequency;
  }
  const GaitParameters& gp = s.gait;
  if (gp.running()) {  // the stance against its rockers: running_schedule in walking_stage.cpp
    const double stance = 0.5 - gp.flight;
    if (gp.strike == FootStrike::Heel && !(gp.heel_rocker + gp.push_off < stance - 1e-12))
      r.fail(first_present(g, {"push_off", "heel_rocker", "flight"}),
             fmt::format("gait: heel_rocker {} + push_off {} must be below the stance fraction {} (0.5 - flight)",
                         gp.heel_rocker, gp.push_off, stance));
    return;
  }
  if (!(gp.push_off >= gp.double_support - 1e-12 && gp.push_off < 0.5 - 1e-12))  // as build_walking_stage
    r.fail(first_present(g, {"push_off", "double_support"}),
           fmt::format("gait: the push-off fraction {} must lie in [double support {}, 0.5)", gp.push_off,
                       gp.double_support));
  if (!(gp.heel_rocker > 0.0 && gp.heel_rocker <= gp.double_support + 1e-12))
    r.fail(first_present(g, {"heel_rocker", "double_support"}),
           fmt::format("gait: the heel-rocker fraction {} must lie in (0, double support {}]", gp.heel_rocker,
                       gp.double_support));
}

/// `transcription`: the B-spline (degree, control points), the nodes and the samples between them, and
/// contact mode's force samples and margins.
void read_transcription(const YamlReader& r, const YAML::Node& t, WalkingStageSpec& s) {
  r.allow_keys(t, {"degree", "control_points", "nodes", "between_node_points", "zmp_points", "force_points", "min_normal_force", "friction_margin"}, "transcription");
  if (YamlReader::present(t["force_points"])) s.force_points = r.integer(t["force_points"], "force_points", 0, 20);
  if (YamlReader::present(t["min_normal_force"])) {
    s.min_normal_force = r.number(t["min_normal_force"], "min_normal_force");
    if (!(s.min_normal_force >= 0.0 && s.min_normal_force < 0.25))
      r.fail(t["min_normal_force"],
             fmt::format("min_normal_force: expected body weights in [0, 0.25), got {}", s.min_normal_force));
  }
  if (YamlReader::present(t["friction_margin"])) {
    s.friction_margin = r.number(t["friction_margin"], "friction_margin");
    if (!(s.friction_margin >= 0.0 && s.friction_margin < 1.0))
      r.fail(t["friction_margin"],
             fmt::format("friction_margin: expected a fraction of mu in [0, 1), got {}", s.friction_margin));
  }
  if (YamlReader::present(t["between_node_points"]))
    s.between_node_points = r.integer(t["between_node_points"], "between_node_points", 0, 20);
  if (YamlReader::present(t["zmp_points"])) s.zmp_points = r.integer(t["zmp_points"], "zmp_points", 0, 50);
  if (YamlReader::present(t["degree"])) s.degree = r.integer(t["degree"], "degree", 1, 5);
  if (YamlReader::present(t["control_points"]))
    s.control_points = r.integer(t["control_points"], "control_points", s.degree + 2, 400);
  if (YamlReader::present(t["nodes"])) s.nodes = r.integer(t["nodes"], "nodes", 3, 2001);
}

/// c[key] as a cost weight: a finite number >= 0.
double read_weight(const YamlReader& r, const YAML::Node& c, const char* key) {
  const double w = r.number(c[key], key);
  if (!(w >= 0.0 && std::isfinite(w))) r.fail(c[key], fmt::format("{}: expected a finite weight >= 0, got {}", key, w));
  return w;
}

/// `cost`: the weights added to the min-max joint torque (Eq. 1) and whether it is normalized by the
/// torque limits.
void read_cost(const YamlReader& r, const YAML::Node& c, WalkingStageSpec& s) {
  r.allow_keys(c, {"normalize_by_torque_limits", "smoothing", "seed_smoothing", "standing_posture", "torques", "impulse_weight", "impulse_window"},
               "cost");
  if (YamlReader::present(c["torques"])) {
    const std::string t = r.str(c["torques"], "torques");
    if (t == "minmax")
      s.torque_cost = TorqueCost::MinMax;
    else if (t == "effort")
      s.torque_cost = TorqueCost::Effort;
    else
      r.fail(c["torques"], fmt::format("torques: expected minmax or effort, got '{}'", t));
  }
  if (YamlReader::present(c["impulse_weight"])) {
    s.impulse_weight = read_weight(r, c, "impulse_weight");
    if (s.torque_cost != TorqueCost::Effort || s.mode != WalkingMode::Contact)
      r.fail(c["impulse_weight"], "impulse_weight: with 'torques: effort' in contact mode only (the paper's Eq. 8)");
  }
  if (YamlReader::present(c["impulse_window"]))
    s.impulse_window = r.number_in(c["impulse_window"], "impulse_window", 1e-3, 1.0, " s");
  if (YamlReader::present(c["smoothing"])) s.smoothing = read_weight(r, c, "smoothing");
  if (YamlReader::present(c["seed_smoothing"])) s.seed_smoothing = read_weight(r, c, "seed_smoothing");
  if (YamlReader::present(c["standing_posture"])) {
    s.standing_posture = read_weight(r, c, "standing_posture");
    if (s.stage == WalkingStage::Normal)
      r.fail(c["standing_posture"], "standing_posture: the normal stage does not stand (initial and final stages only)");
  }
  if (YamlReader::present(c["normalize_by_torque_limits"]))
    s.normalize_torques = r.boolean(c["normalize_by_torque_limits"], "normalize_by_torque_limits");
}

}  // namespace

WalkingStageFile load_walking_stage_file(const std::string& path) {
  YamlReader r(path);
  const YAML::Node root = r.parse_file("walking stage file");
  if (!root.IsMap()) throw InputError(path, 1, 1, "expected a mapping with 'stage', 'model' and 'gait'");
  r.allow_keys(root, {"name", "description", "stage", "model", "dynamics", "upper_body", "gait", "duration_strides", "transcription", "cost", "solver"},
               "walking stage");
  WalkingStageFile f;
  f.path = path;
  WalkingStageSpec& s = f.spec;
  read_stage_kind(r, root, s);
  const YAML::Node mn = r.require(root, "model", "walking stage");
  load_stage_model(r, mn, f);
  read_dynamics_mode(r, root, s);
  read_upper_body(r, root, mn, f);
  if (const YAML::Node g = root["gait"]; YamlReader::present(g)) read_gait(r, g, s);
  // a running initial or final stage's own gait keys (the normal stage's gait applies otherwise)
  if (const YAML::Node g = root["gait"]; s.stage != WalkingStage::Normal && s.gait.running() && YamlReader::present(g)) {
    if (YamlReader::present(g["heel_rocker"])) s.own_heel_rocker = s.gait.heel_rocker;
    if (YamlReader::present(g["strike"])) {
      if (s.stage == WalkingStage::Final)
        r.fail(g["strike"],
               "strike: the final stage lands as the normal stride does (its first support is the stride's); "
               "give it in the normal or initial stage's file");
      s.own_strike = s.gait.strike;
    }
  }
  if (const YAML::Node u = root["duration_strides"]; YamlReader::present(u)) {
    s.duration_strides = r.number_in(u, "duration_strides", 1.0, 4.0, " strides");
    if (s.stage == WalkingStage::Normal || !s.gait.running())
      r.fail(u, "duration_strides: the initial and final stages of running only (a gait with flight)");
  }
  if (const YAML::Node t = root["transcription"]; YamlReader::present(t)) read_transcription(r, t, s);
  if (const YAML::Node c = root["cost"]; YamlReader::present(c)) read_cost(r, c, s);
  read_solver_options(r, root["solver"], f.solver);
  return f;
}

std::string held_model_file(const Model& reduced, const std::string& full_model_path) {
  return model_to_yaml(reduced,
                       fmt::format("{}: the upper body locked at q = 0 and carried by the pelvis (a walking stage "
                                   "file's upper_body: held)",
                                   full_model_path),
                       {fmt::format("derived from {}, whose sources it keeps", full_model_path)});
}

}  // namespace predyn
