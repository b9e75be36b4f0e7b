// Running on the walking stage machinery: the contact schedule with flights, the composition of a
// run's distance, the stage files' running keys, the reference data and the running summary, and a
// solved stride whose flights are ballistic.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "dynamics/input_error.hpp"
#include "problems/running/running_report.hpp"
#include "problems/walking/walk.hpp"
#include "problems/walking/walking_file.hpp"
#include "problems/walking/walking_stage.hpp"
#include "support/sanitizers.hpp"
#include "support/shipped_models.hpp"

using namespace predyn;

namespace {

/// A running stage on 21 nodes (switches every 0.05 of the stride): flight 0.15, heel rocker 0.05,
/// push-off 0.1 (the shipped normal stride's).
WalkingStageSpec running_spec(WalkingStage stage, double strides = 1.0) {
  WalkingStageSpec s;
  s.stage = stage;
  s.mode = WalkingMode::Kinematic;
  s.gait.step_length = 1.1;
  s.gait.speed = 3.0;
  s.gait.double_support = 0.0;
  s.gait.flight = 0.15;
  s.gait.heel_rocker = 0.05;
  s.gait.push_off = 0.1;
  s.duration_strides = strides;
  s.nodes = static_cast<int>(20 * strides) + 1;
  s.control_points = static_cast<int>(14 * strides);
  if (stage != WalkingStage::Normal) s.boundary_state = VecX::Zero(2 * 18);
  return s;
}

bool down(const WalkingStageProblem& w, int k, int side) { return w.foot_mode[k][side] != FootContact::Swing; }

std::string write_temp(const std::string& name, const std::string& text) {
  const std::filesystem::path f = std::filesystem::temp_directory_path() / ("predyn_test_running_" + name + ".yaml");
  std::ofstream(f) << text;
  return f.string();
}

/// problems/running/<stage>.yaml with its model path made absolute.
std::string shipped_stage_text(const std::string& stage) {
  std::ifstream in(std::string(PREDYN_SOURCE_DIR) + "/problems/running/" + stage + ".yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string rel = "model: ../../dynamics/models/", abs = "model: " + std::string(PREDYN_MODELS_DIR) + "/";
  if (const size_t at = text.find(rel); at != std::string::npos) text.replace(at, rel.size(), abs);
  return text;
}

/// The shipped running stage `stage` with `from` replaced by `to` is rejected at a line, naming `key`.
void expect_rejected(const std::string& stage, const std::string& from, const std::string& to, const std::string& key) {
  std::string text = shipped_stage_text(stage);
  ASSERT_NE(text.find(from), std::string::npos) << from;
  text.replace(text.find(from), from.size(), to);
  const std::string f = write_temp(key, text);
  try {
    load_walking_stage_file(f);
    ADD_FAILURE() << "accepted: " << to;
  } catch (const InputError& e) {
    EXPECT_GT(e.line(), 0) << e.what();
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
  }
  std::filesystem::remove(f);
}

}  // namespace

TEST(RunningSchedule, TheStrideAlternatesSingleStancesAndFlightsWithoutDoubleSupport) {
  const Model model = load_shipped_or_random("lower_body_18dof.yaml");
  const WalkingStageProblem w = build_walking_stage(model, running_spec(WalkingStage::Normal));
  ASSERT_EQ(w.foot_mode.size(), 21u);
  int stance[2] = {0, 0}, flight = 0;
  for (int k = 0; k + 1 < 21; ++k) {  // node 20 is node 0's periodic image
    EXPECT_FALSE(down(w, k, 0) && down(w, k, 1)) << "double support at node " << k;
    for (int side = 0; side < 2; ++side) stance[side] += down(w, k, side) ? 1 : 0;
    flight += !down(w, k, 0) && !down(w, k, 1) ? 1 : 0;
  }
  // stance σ = 0.5 − 0.15 = 0.35 of the stride: nodes 0..7 (right), 10..17 (left); flights 8, 9 and 18, 19
  EXPECT_EQ(stance[0], 8);
  EXPECT_EQ(stance[1], 8);
  EXPECT_EQ(flight, 4);
  EXPECT_EQ(w.foot_mode[0][0], FootContact::Heel);
  EXPECT_EQ(w.foot_mode[3][0], FootContact::Flat);
  EXPECT_EQ(w.foot_mode[6][0], FootContact::Forefoot);
  EXPECT_EQ(w.foot_mode[10][1], FootContact::Heel);
  EXPECT_NE(gait_phase_name(w, 8).find("flight"), std::string::npos) << gait_phase_name(w, 8);
  EXPECT_NEAR(w.duration, 2 * 1.1 / 3.0, 1e-12);

  WalkingStageSpec fore = running_spec(WalkingStage::Normal);
  fore.gait.strike = FootStrike::Forefoot;
  const WalkingStageProblem f = build_walking_stage(model, fore);
  for (int k = 0; k <= 7; ++k) EXPECT_EQ(f.foot_mode[k][0], FootContact::Forefoot) << k;
  EXPECT_FALSE(f.in_contact[3][0]) << "a forefoot runner's heel stays off the floor";
}

TEST(RunningSchedule, TheInitialStageWalksOneStepThenRunsStepsGrowingToTheStride) {
  const Model model = load_shipped_or_random("lower_body_18dof.yaml");
  WalkingStageSpec spec = running_spec(WalkingStage::Initial, 2.0);
  spec.first_step = 0.55;
  const WalkingStageProblem w = build_walking_stage(model, spec);
  const int K = static_cast<int>(w.foot_mode.size());
  ASSERT_EQ(K, 41);
  EXPECT_TRUE(w.foot_mode[0][0] == FootContact::Flat && w.foot_mode[0][1] == FootContact::Flat);
  // the stances shorten from a walking step's 0.55 of a stride through 0.45 to the stride's 0.35:
  // the left strike at half a stride (node 10) and the right one at 1 (node 20) find the other foot
  // still down for a node; the right toe-off at 1.45 (node 29) comes a node before the left strike,
  // and the last step flies over nodes 38 and 39 (1.85 to 2 strides) as the stride does
  for (int k : {10, 11, 20, 21}) EXPECT_TRUE(down(w, k, 0) && down(w, k, 1)) << "double support at node " << k;
  int flight_nodes = 0;
  for (int k = 0; k < K; ++k) {
    if (k > 21) {
      EXPECT_FALSE(down(w, k, 0) && down(w, k, 1)) << "double support at node " << k;
    }
    flight_nodes += !down(w, k, 0) && !down(w, k, 1) ? 1 : 0;
  }
  EXPECT_EQ(flight_nodes, 2);
  EXPECT_TRUE(!down(w, 38, 0) && !down(w, 39, 1));
  EXPECT_NEAR(w.end_x, running_initial_advance(0.55, 1.1, 4), 1e-12);
  EXPECT_NEAR(w.end_x, 0.55 + (0.55 + 0.55 / 3) + (0.55 + 1.1 / 3) + 1.1, 1e-12);
  EXPECT_NEAR(w.duration, 2 * 2 * 1.1 / 3.0, 1e-12);

  // a stage longer than whole strides stands longer before the first step
  spec.duration_strides = 2.5;
  spec.nodes = 51;
  spec.control_points = 35;
  const WalkingStageProblem longer = build_walking_stage(model, spec);
  EXPECT_TRUE(longer.foot_mode[10][0] == FootContact::Flat && longer.foot_mode[10][1] == FootContact::Flat);
  EXPECT_NEAR(longer.end_x, w.end_x, 1e-12);

  // its own forefoot strike: every support before the stride's lands on the forefoot and stays
  // there; the last strike, the stride's start, keeps the stride's heel
  spec.own_strike = FootStrike::Forefoot;
  const WalkingStageProblem fore = build_walking_stage(model, spec);
  const int KL = static_cast<int>(fore.foot_mode.size());
  int heel_nodes = 0, forefoot_nodes = 0;
  for (int k = 22; k + 1 < KL; ++k)  // after the standing feet's roll-off (the right one's ends at 1.05)
    for (int side = 0; side < 2; ++side) {
      heel_nodes += fore.foot_mode[k][side] == FootContact::Heel || fore.foot_mode[k][side] == FootContact::Flat;
      forefoot_nodes += fore.foot_mode[k][side] == FootContact::Forefoot;
    }
  EXPECT_EQ(heel_nodes, 0);
  EXPECT_GT(forefoot_nodes, 20);
  EXPECT_EQ(fore.foot_mode[KL - 1][0], FootContact::Heel) << "the stride's heel strike ends the stage";
  EXPECT_NEAR(fore.end_x, w.end_x, 1e-12);
}

TEST(RunningSchedule, TheFinalStageStopsWithBothFeetAStepAhead) {
  const Model model = load_shipped_or_random("lower_body_18dof.yaml");
  const WalkingStageProblem w = build_walking_stage(model, running_spec(WalkingStage::Final, 2.0));
  const int K = static_cast<int>(w.foot_mode.size());
  EXPECT_EQ(w.foot_mode[0][0], FootContact::Heel);
  EXPECT_FALSE(down(w, 8, 0) || down(w, 8, 1)) << "the stride's flight";
  EXPECT_TRUE(w.foot_mode[K - 1][0] == FootContact::Flat && w.foot_mode[K - 1][1] == FootContact::Flat);
  EXPECT_NEAR(w.end_x, 1.1, 1e-12);
}

TEST(RunningSchedule, BadRunningSettingsAreRefusedWithTheirValues) {
  const Model model = load_shipped_or_random("lower_body_18dof.yaml");
  WalkingStageSpec s = running_spec(WalkingStage::Normal);
  s.gait.double_support = 0.1;
  EXPECT_THROW(build_walking_stage(model, s), std::invalid_argument) << "flight and double support";
  s = running_spec(WalkingStage::Normal);
  s.mode = WalkingMode::Seed;
  EXPECT_THROW(build_walking_stage(model, s), std::invalid_argument) << "a flight has no support polygon";
  s = running_spec(WalkingStage::Normal);
  s.gait.push_off = 0.3;  // heel rocker + push-off beyond the stance of 0.35
  EXPECT_THROW(build_walking_stage(model, s), std::invalid_argument);
  s = running_spec(WalkingStage::Normal);
  s.duration_strides = 2.0;
  EXPECT_THROW(build_walking_stage(model, s), std::invalid_argument) << "the normal stage is one stride";
  EXPECT_THROW(build_walking_stage_directly(model, running_spec(WalkingStage::Normal)), std::invalid_argument);
}

TEST(RunComposition, DistancesComposeFromGrowingStartingStepsStridesAndALastStep) {
  // D = N (s₁ + L) / 2 + 2 L n + L with 4 starting strikes
  const WalkComposition c = compose_run(6.6, 1.1, 4);
  EXPECT_EQ(c.normal_repeats, 1);
  EXPECT_NEAR(c.first_step, 0.55, 1e-12);
  const WalkComposition far = compose_run(20.0, 1.1, 4);
  EXPECT_NEAR(running_initial_advance(far.first_step, 1.1, 4) + 2 * 1.1 * far.normal_repeats + 1.1, 20.0, 1e-9);
  EXPECT_GE(far.first_step, 0.25 * 1.1);
  EXPECT_LE(far.first_step, 1.1);
  try {
    compose_run(3.0, 1.1, 4);
    ADD_FAILURE() << "a run shorter than its starting steps composed";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("shorter"), std::string::npos) << e.what();
  }
}

TEST(RunningFiles, TheShippedStagesReadAndRunningKeysAreChecked) {
  const std::string dir = std::string(PREDYN_SOURCE_DIR) + "/problems/running/";
  const WalkingStageFile n = load_walking_stage_file(dir + "normal.yaml");
  EXPECT_TRUE(n.spec.gait.running());
  EXPECT_EQ(n.spec.gait.double_support, 0.0);
  EXPECT_GT(n.spec.gait.step_frequency, 0.0);
  EXPECT_NEAR(n.spec.gait.step_length, n.spec.gait.speed / n.spec.gait.step_frequency, 1e-12);
  const WalkingStageFile initial = load_walking_stage_file(dir + "initial.yaml");
  EXPECT_GT(initial.spec.duration_strides, 1.0);
  // the two-stride stages' own heel rocker: one interval of their grid
  EXPECT_NEAR(initial.spec.own_heel_rocker, initial.spec.duration_strides / (initial.spec.nodes - 1), 1e-12);
  EXPECT_EQ(n.spec.own_heel_rocker, 0.0);
  // the initial stage accelerates on its forefoot; the stride and the final stage land on the heel
  EXPECT_EQ(initial.spec.own_strike, FootStrike::Forefoot);
  EXPECT_FALSE(n.spec.own_strike.has_value());
  EXPECT_EQ(n.spec.gait.strike, FootStrike::Heel);
  expect_rejected("normal", "  flight: 0.15", "  flight: 0.15\n  double_support: 0.1", "double_support");
  expect_rejected("normal", "  flight: 0.15", "  flight: 0.6", "flight");
  expect_rejected("normal", "  strike: heel", "  strike: toe", "strike");
  expect_rejected("normal", "  step_frequency:", "  step_length: 1.1\n  step_frequency:", "step_frequency");
  expect_rejected("normal", "dynamics: contact", "dynamics: contact\nduration_strides: 2", "duration_strides");
  expect_rejected("initial", "duration_strides: 2", "duration_strides: 9", "duration_strides");
  expect_rejected("final", "  flight: 0.15", "  flight: 0.15\n  strike: forefoot", "strike");
  // the whole-body stages: every joint of whole_body_55dof moves (the arms swing freely), under
  // Eq. 8's effort, in which the arms' torques count as the legs' do
  for (const char* stage : {"initial", "normal", "final"}) {
    const WalkingStageFile w = load_walking_stage_file(dir + "whole_body/" + stage + ".yaml");
    EXPECT_EQ(w.model->nq, 55) << stage << ": the upper body is free";
    EXPECT_EQ(w.spec.torque_cost, TorqueCost::Effort) << stage;
    EXPECT_TRUE(w.spec.gait.running()) << stage;
  }
  expect_rejected("normal", "cost:\n", "cost:\n  torques: comfort\n", "torques");
  expect_rejected("normal", "cost:\n", "cost:\n  impulse_weight: 10\n", "impulse_weight");
  expect_rejected("normal", "cost:\n", "cost:\n  torques: effort\n  impulse_weight: -1\n", "impulse_weight");
  expect_rejected("normal", "cost:\n", "cost:\n  torques: effort\n  impulse_window: 2\n", "impulse_window");
}

TEST(RunningCost, TheEffortCostExpandsIntoBalanceEffortAndTheImpulsesOfEveryStrikeAndToeOff) {
  // Eq. 8 on the stride: the balance of the virtual joints on the nodes and samples, ∫ Σ (τ/limit)²
  // and |I|² over 0.05 s after each strike and before each toe-off (stance σ = 0.35: the right foot
  // strikes at 0 and leaves at 0.35, the left at 0.5 and 0.85); the stages standing at their start or
  // end have no strike or toe-off there
  const Model model = load_shipped_or_random("lower_body_18dof.yaml");
  WalkingStageSpec spec = running_spec(WalkingStage::Normal);
  spec.mode = WalkingMode::Contact;
  spec.force_points = 1;
  spec.torque_cost = TorqueCost::Effort;
  spec.impulse_weight = 10.0;
  spec.impulse_window = 0.05;
  const std::string doc = expand_walking_stage(model, spec, "");
  const auto count = [](const std::string& text, const std::string& what) {
    int n = 0;
    for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count(doc, "type: joint_torque_minmax"), 0);
  EXPECT_EQ(count(doc, "type: passive_joints"), 1);
  EXPECT_EQ(count(doc, "type: joint_torque_squares"), 1);
  EXPECT_EQ(count(doc, "type: contact_impulse"), 4);
  const double d = 0.05 / (2 * 1.1 / 3.0);  // the window in strides
  for (const std::string& term :
       {fmt::format("\"right strike impulse\", type: contact_impulse, phase: stride, where: {{window: [0, {}]}}", d),
        fmt::format("\"left strike impulse\", type: contact_impulse, phase: stride, where: {{window: [0.5, {}]}}", 0.5 + d),
        fmt::format("\"left toe-off impulse\", type: contact_impulse, phase: stride, where: {{window: [{}, 0.85]}}",
                    0.85 - d)})
    EXPECT_NE(doc.find(term), std::string::npos) << term << "\n"
                                                 << doc.substr(doc.find("impulse") - 100, 1200);
  spec.stage = WalkingStage::Initial;
  spec.duration_strides = 2.0;
  spec.nodes = 41;
  spec.control_points = 28;
  spec.boundary_state = VecX::Zero(2 * 18);
  // four strikes (the last at the stage's end, the stride's: nothing after it here) and the four
  // toe-offs before them, but the feet standing at the start neither strike nor leave there
  const std::string initial = expand_walking_stage(model, spec, "");
  const int strikes = count(initial, "strike impulse"), toe_offs = count(initial, "toe-off impulse");
  EXPECT_EQ(strikes, 3);
  EXPECT_EQ(toe_offs, 5);
}

TEST(RunningReference, TheShippedTableReadsAndABadRowNamesItsLine) {
  const std::vector<RunningReferenceRow> rows =
      load_running_reference(std::string(PREDYN_SOURCE_DIR) + "/problems/data/healthy_running_spatiotemporal.csv");
  ASSERT_GT(rows.size(), 10u);
  for (const RunningReferenceRow& r : rows) {
    EXPECT_TRUE(std::isfinite(r.mean)) << r.quantity;
    EXPECT_FALSE(r.source.empty()) << r.quantity;
  }
  const std::filesystem::path f = std::filesystem::temp_directory_path() / "predyn_test_running_reference.csv";
  std::ofstream(f) << "# a comment\nspeed_m_s,quantity,mean,sd,source\n3.0,stance_time_s,0.25,,x\n3.0,flight_time_s,nan,,x\n";
  try {
    load_running_reference(f.string());
    ADD_FAILURE() << "a NaN mean was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 4) << e.what();
  }
  std::filesystem::remove(f);
}

TEST(RunningStride, SolvesWithBallisticFlightsAndIsMeasuredAgainstHealthyRunners) {
  // The shipped normal stride: kinematic warm start, contact mode balanced on the nodes, then with
  // its force samples. In flight no force acts: the centre of mass falls at g and the angular
  // momentum about it is conserved, on the transcription's own samples and between them.
#if PREDYN_UNDER_ASAN
  GTEST_SKIP() << "three stage solves of a running stride: run in the release build only";
#endif
  const std::string dir = std::string(PREDYN_SOURCE_DIR) + "/problems/running/";
  const WalkingStageFile file = load_walking_stage_file(dir + "normal.yaml");
  const Model& model = *file.model;
  solvers::SolverOptions options = file.solver;
  options.quiet = true;
  const SolvedStage s = solve_walking_stage(model, "normal", file.spec, options);
  ASSERT_TRUE(solvers::succeeded(s.result.status)) << s.result.solver_status;
  WalkingTrajectory tr;
  tr.model = &model;
  tr.mode = "contact";
  tr.speed = file.spec.gait.speed;
  tr.step_length = file.spec.gait.step_length;
  append_stage_samples(model, s.stage, s.result.x, 0.0, 0.0, 1, 20, file.spec.gait.friction, tr);
  const RunningSummary r = summarize_running(
      tr, {1}, load_running_reference(std::string(PREDYN_SOURCE_DIR) + "/problems/data/healthy_running_spatiotemporal.csv"));
  EXPECT_EQ(r.flights, 2);
  EXPECT_NEAR(r.stance_fraction.value, 0.5 - file.spec.gait.flight, 0.02);
  EXPECT_NEAR(r.flight_time.value, file.spec.gait.flight * 2 * tr.step_length / tr.speed, 0.01);
  // exact at the nodes and force samples, on the spline between them within (measured) 0.11 m/s²
  // and 8e-4 of the stride's largest angular momentum
  EXPECT_LT(r.flight_com_acceleration_error, 0.3) << "m/s^2";
  EXPECT_LT(r.flight_angular_momentum_change_relative, 3e-3);
  EXPECT_GT(r.vertical_grf_peak.value, 1.5) << "running lands on one foot at a time";
  EXPECT_TRUE(std::isfinite(r.step_frequency.reference)) << "a reference near " << tr.speed << " m/s";
  const std::string text = format_running_summary(r);
  EXPECT_NE(text.find("flight"), std::string::npos);
  std::printf("%s", text.c_str());
}

TEST(RunningStride, UnderEq8sEffortAndImpulsesTheFloorCarriesTheStridesWeightAndNoNetPush) {
  // The paper's cost: ∫ Σ (τ/limit)² dt plus the strike and toe-off impulses (weight 100). Over a
  // periodic stride the body's momentum returns to its start, so the floor's impulse over the
  // stride is the weight times the stride time, vertically, and zero forwards (impulse-momentum,
  // from the forces of solution.csv's samples, an independent path from the cost's quadrature).
#if PREDYN_UNDER_ASAN
  GTEST_SKIP() << "three stage solves of a running stride: run in the release build only";
#endif
  const WalkingStageFile file = load_walking_stage_file(std::string(PREDYN_SOURCE_DIR) + "/problems/running/normal.yaml");
  const Model& model = *file.model;
  WalkingStageSpec spec = file.spec;
  spec.torque_cost = TorqueCost::Effort;
  spec.impulse_weight = 100.0;
  solvers::SolverOptions options = file.solver;
  options.quiet = true;
  const SolvedStage s = solve_walking_stage(model, "normal", spec, options);
  ASSERT_TRUE(solvers::succeeded(s.result.status)) << s.result.solver_status;
  EXPECT_LT(s.result.iterations + s.warm_start_iterations, 390) << "the min-max's count: the smooth cost takes fewer";
  WalkingTrajectory tr;
  tr.model = &model;
  tr.mode = "contact";
  tr.speed = spec.gait.speed;
  tr.step_length = spec.gait.step_length;
  append_stage_samples(model, s.stage, s.result.x, 0.0, 0.0, 1, 20, spec.gait.friction, tr);
  double fx = 0.0, fz = 0.0;
  for (size_t i = 0; i + 1 < tr.time.size(); ++i) {
    const double dt = tr.time[i + 1] - tr.time[i];
    for (int c = 0; c < 8; ++c) {
      fx += 0.5 * dt * (tr.force(i, 3 * c) + tr.force(i + 1, 3 * c));
      fz += 0.5 * dt * (tr.force(i, 3 * c + 2) + tr.force(i + 1, 3 * c + 2));
    }
  }
  const double weight_impulse = model.total_mass * std::abs(model.gravity[2]) * s.stage.duration;
  EXPECT_NEAR(fz, weight_impulse, 0.01 * weight_impulse);
  EXPECT_NEAR(fx, 0.0, 0.01 * weight_impulse);
  const RunningSummary r = summarize_running(
      tr, {1}, load_running_reference(std::string(PREDYN_SOURCE_DIR) + "/problems/data/healthy_running_spatiotemporal.csv"));
  EXPECT_LT(r.flight_com_acceleration_error, 0.3) << "m/s^2: the flights stay ballistic";
}
