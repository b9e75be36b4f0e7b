// The walking stages as problem files: the document that expand_walking_stage writes, loaded by the
// problem-file loader, is the NLP of the direct C++ assembly bit for bit (variables, bounds, initial
// guess, rows in order, values and derivatives), in every stage and mode; `predyn solve` on the
// written file builds it too.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "dynamics/input_error.hpp"
#include "dynamics/model_io.hpp"
#include "problems/common/problem_file.hpp"
#include "problems/common/terms/contact_terms.hpp"
#include "problems/walking/walking_file.hpp"
#include "problems/walking/walking_stage.hpp"

using namespace predyn;

namespace {

const std::string kModel = std::string(PREDYN_MODELS_DIR) + "/lower_body_18dof.yaml";

/// The shipped stage file's spec (its transcription) for `stage`, in `mode`, with a boundary state
/// for the end stages and a perturbed initial guess (a warm start's, as in a walk).
WalkingStageSpec shipped_spec(const std::string& stage, WalkingMode mode, const Model& model, bool warm) {
  WalkingStageFile f = load_walking_stage_file(std::string(PREDYN_SOURCE_DIR) + "/problems/walking/" + stage + ".yaml");
  WalkingStageSpec s = f.spec;
  WalkingStageFile normal = load_walking_stage_file(std::string(PREDYN_SOURCE_DIR) + "/problems/walking/normal.yaml");
  s.gait = normal.spec.gait;
  s.mode = mode;
  const int n = model.nq;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  if (s.stage != WalkingStage::Normal) {
    s.boundary_state = VecX::NullaryExpr(2 * n, [&] { return u(rng); });
    s.start_x = 1.3;
    if (s.stage == WalkingStage::Initial) s.first_step = 0.4;
  }
  if (warm) s.initial_control_points = VecX::NullaryExpr(s.control_points * n, [&] { return u(rng); });
  return s;
}

/// Every piece of the two NLPs is equal, bit for bit.
void expect_same_nlp(ocp::OcpProblem& a, ocp::OcpProblem& b, const std::string& what) {
  ASSERT_EQ(a.num_variables(), b.num_variables()) << what;
  ASSERT_EQ(a.num_constraints(), b.num_constraints()) << what;
  const int n = a.num_variables(), m = a.num_constraints();
  VecX xla(n), xua(n), gla(m), gua(m), xlb(n), xub(n), glb(m), gub(m);
  a.bounds(xla, xua, gla, gua);
  b.bounds(xlb, xub, glb, gub);
  for (int j = 0; j < n; ++j) {
    ASSERT_EQ(xla[j], xlb[j]) << what << ": lower bound of " << a.variable_name(j);
    ASSERT_EQ(xua[j], xub[j]) << what << ": upper bound of " << a.variable_name(j);
  }
  for (int i = 0; i < m; ++i) {
    ASSERT_EQ(gla[i], glb[i]) << what << ": lower bound of " << a.constraint_name(i) << " / " << b.constraint_name(i);
    ASSERT_EQ(gua[i], gub[i]) << what << ": upper bound of " << a.constraint_name(i) << " / " << b.constraint_name(i);
  }
  VecX x0a(n), x0b(n);
  a.initial_guess(x0a);
  b.initial_guess(x0b);
  for (int j = 0; j < n; ++j) ASSERT_EQ(x0a[j], x0b[j]) << what << ": initial guess of " << a.variable_name(j);
  EXPECT_EQ(a.linear_constraint_rows(), b.linear_constraint_rows()) << what;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  VecX x = x0a;
  for (int j = 0; j < n; ++j) x[j] += 0.01 * u(rng);
  const VecX lambda = VecX::NullaryExpr(m, [&] { return u(rng); });
  for (const VecX& at : {x0a, x}) {
    EXPECT_EQ(a.objective(at), b.objective(at)) << what;
    VecX ga(n), gb(n), ca(m), cb(m);
    a.objective_gradient(at, ga);
    b.objective_gradient(at, gb);
    for (int j = 0; j < n; ++j) ASSERT_EQ(ga[j], gb[j]) << what << ": gradient " << a.variable_name(j);
    a.constraints(at, ca);
    b.constraints(at, cb);
    for (int i = 0; i < m; ++i) ASSERT_EQ(ca[i], cb[i]) << what << ": " << a.constraint_name(i);
    const ocp::Triplets &ja = a.jacobian_structure(), &jb = b.jacobian_structure();
    ASSERT_EQ(ja.rows, jb.rows) << what;
    ASSERT_EQ(ja.cols, jb.cols) << what;
    VecX va(ja.size()), vb(jb.size());
    a.jacobian_values(at, va);
    b.jacobian_values(at, vb);
    for (int e = 0; e < ja.size(); ++e) ASSERT_EQ(va[e], vb[e]) << what << ": Jacobian of " << a.constraint_name(ja.rows[e]);
    const ocp::Triplets &ha = a.hessian_structure(), &hb = b.hessian_structure();
    ASSERT_EQ(ha.rows, hb.rows) << what;
    ASSERT_EQ(ha.cols, hb.cols) << what;
    VecX wa(ha.size()), wb(hb.size());
    a.hessian_values(at, 0.7, lambda, wa);
    b.hessian_values(at, 0.7, lambda, wb);
    for (int e = 0; e < ha.size(); ++e)
      ASSERT_EQ(wa[e], wb[e]) << what << ": Hessian (" << a.variable_name(ha.rows[e]) << ", " << a.variable_name(ha.cols[e]) << ")";
  }
}

struct Case {
  std::string stage;
  WalkingMode mode;
};

class ExpandedStage : public ::testing::TestWithParam<Case> {};

TEST_P(ExpandedStage, BuildsTheDirectAssemblysNlpBitForBit) {
  const Model model = load_model(kModel);
  for (const bool warm : {false, true}) {
    const WalkingStageSpec spec = shipped_spec(GetParam().stage, GetParam().mode, model, warm);
    WalkingStageProblem direct = build_walking_stage_directly(model, spec);
    WalkingStageProblem expanded = build_walking_stage(model, spec);
    const std::string what = GetParam().stage + (warm ? " (warm)" : " (standing guess)");
    expect_same_nlp(*direct.problem, *expanded.problem, what);
    EXPECT_EQ(direct.forces.index, expanded.forces.index) << what;
    EXPECT_EQ(direct.forces_between.index, expanded.forces_between.index) << what;
    EXPECT_EQ(direct.torque_bound.index, expanded.torque_bound.index) << what;
    EXPECT_EQ(direct.force_scale, expanded.force_scale) << what;
    EXPECT_EQ(direct.force_points, expanded.force_points) << what;
    EXPECT_EQ(direct.in_contact, expanded.in_contact) << what;
    EXPECT_EQ(direct.toe_flexed, expanded.toe_flexed) << what;
    EXPECT_EQ(direct.foot_mode, expanded.foot_mode) << what;
    EXPECT_EQ(direct.contact_points, expanded.contact_points) << what;
    EXPECT_EQ(direct.actuated, expanded.actuated) << what;
    EXPECT_EQ(direct.end_x, expanded.end_x) << what;
    EXPECT_EQ(direct.duration, expanded.duration) << what;
    for (int i = 0; i < direct.problem->num_constraints(); ++i) {
      const auto ra = direct.problem->constraint_row_info(i), rb = expanded.problem->constraint_row_info(i);
      ASSERT_EQ(ra.node, rb.node) << what << ": " << direct.problem->constraint_name(i) << " / "
                                  << expanded.problem->constraint_name(i);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Stages, ExpandedStage,
                         ::testing::Values(Case{"normal", WalkingMode::Kinematic}, Case{"normal", WalkingMode::Seed},
                                           Case{"normal", WalkingMode::Contact}, Case{"initial", WalkingMode::Kinematic},
                                           Case{"initial", WalkingMode::Seed}, Case{"initial", WalkingMode::Contact},
                                           Case{"final", WalkingMode::Kinematic}, Case{"final", WalkingMode::Seed},
                                           Case{"final", WalkingMode::Contact}),
                         [](const auto& info) {
                           const char* m = info.param.mode == WalkingMode::Kinematic ? "kinematic"
                                           : info.param.mode == WalkingMode::Seed    ? "seed"
                                                                                     : "contact";
                           return info.param.stage + "_" + m;
                         });

/// The written file, with the model's path, is loaded by load_problem_file into the same NLP.
TEST(ExpandedStageFile, LoadsAsAProblemFileIntoTheSameNlp) {
  const Model model = load_model(kModel);
  for (const WalkingMode mode : {WalkingMode::Seed, WalkingMode::Contact}) {
    const WalkingStageSpec spec = shipped_spec("final", mode, model, true);
    const std::filesystem::path file = std::filesystem::temp_directory_path() / "predyn_test_walking_expand_final.yaml";
    std::ofstream(file) << expand_walking_stage(model, spec, kModel);
    LoadedProblem lp = load_problem_file(file.string());
    WalkingStageProblem direct = build_walking_stage_directly(model, spec);
    expect_same_nlp(*direct.problem, *lp.problem, "final stage from its file");
    std::filesystem::remove(file);
  }
}

/// A stage file whose upper body is held walks a reduced model that no shipped file holds: written
/// as a model file (what `predyn walk --expand` puts beside the stages), it loads back, and the
/// expanded stage naming it builds the same NLP.
TEST(ExpandedStageFile, AHeldUpperBodyIsWrittenAsAModelFileThatBuildsTheSameNlp) {
  const WalkingStageFile f =
      load_walking_stage_file(std::string(PREDYN_SOURCE_DIR) + "/problems/walking/whole_body/normal.yaml");
  const Model& reduced = *f.model;
  ASSERT_LT(reduced.nq, load_model(f.model_path).nq) << "the shipped whole-body stage holds its upper body";
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "predyn_test_walking_expand_held";
  std::filesystem::create_directories(dir);
  const std::string model_file = (dir / "model.yaml").string();
  std::ofstream(model_file) << held_model_file(reduced, f.model_path);
  const Model back = load_model(model_file);
  ASSERT_EQ(back.nq, reduced.nq);
  EXPECT_NEAR(back.total_mass, reduced.total_mass, 1e-12 * reduced.total_mass);
  WalkingStageSpec spec = f.spec;
  spec.mode = WalkingMode::Contact;
  std::ofstream(dir / "normal.yaml") << expand_walking_stage(reduced, spec, model_file);
  LoadedProblem lp = load_problem_file((dir / "normal.yaml").string());
  WalkingStageProblem direct = build_walking_stage_directly(reduced, spec);
  expect_same_nlp(*direct.problem, *lp.problem, "whole-body normal stage from its file and the held model's");
  std::filesystem::remove_all(dir);
}

TEST(ExpandedStage, TheEffortCostReplacesTheMinMaxInBothModesAndTheDirectAssemblyRefusesIt) {
  // with torques: effort the stage has no epigraph bound and, in contact mode, its virtual joints'
  // balance as passive_joints rows; the objective is ∫ Σ (τ/limit)² at the guess, which is positive
  const Model model = load_model(kModel);
  for (const WalkingMode mode : {WalkingMode::Seed, WalkingMode::Contact}) {
    WalkingStageSpec spec = shipped_spec("normal", mode, model, true);
    spec.torque_cost = TorqueCost::Effort;
    const std::string doc = expand_walking_stage(model, spec, kModel);
    EXPECT_EQ(doc.find("joint_torque_minmax"), std::string::npos);
    EXPECT_NE(doc.find("type: joint_torque_squares"), std::string::npos);
    EXPECT_EQ(doc.find("type: passive_joints") != std::string::npos, mode == WalkingMode::Contact);
    WalkingStageProblem w = build_walking_stage(model, spec);
    EXPECT_EQ(w.torque_bound.index, -1) << "no epigraph";
    VecX x0(w.problem->num_variables());
    w.problem->initial_guess(x0);
    EXPECT_GT(w.problem->objective(x0), 0.0);
    EXPECT_THROW(build_walking_stage_directly(model, spec), std::invalid_argument);
  }
}

}  // namespace

namespace {

/// A walking stage with a garment's passive torques builds the direct assembly's NLP too.
TEST(ExpandedStage, WithPassiveTorquesBuildsTheSameNlp) {
  const Model model = load_model(kModel);
  PassiveJointTorque law;
  law.joint = model.joint_index("right_knee_flexion");
  ASSERT_GE(law.joint, 0);
  law.joint_name = "right_knee_flexion";
  law.reference_angle = 0.1;
  law.angle_coefficients = {0.2, -1.5, 0.7};
  law.damping = 0.03;
  law.angle_min = -0.1;
  law.angle_max = 1.3;
  for (const WalkingMode mode : {WalkingMode::Seed, WalkingMode::Contact}) {
    WalkingStageSpec spec = shipped_spec("normal", mode, model, true);
    spec.passive_torques = {law};
    WalkingStageProblem direct = build_walking_stage_directly(model, spec);
    WalkingStageProblem expanded = build_walking_stage(model, spec);
    expect_same_nlp(*direct.problem, *expanded.problem, "normal stage with a passive torque");
    EXPECT_NE(expand_walking_stage(model, spec, kModel).find("passive_torques:"), std::string::npos);
  }
}

/// A B-spline phase of the lower body with `extra` phase keys and `terms`.
std::string body_problem(const std::string& extra, const std::string& terms) {
  return "model: " + kModel +
         "\nphases:\n  - name: stride\n    duration: 1.0\n    from_model: true\n"
         "    parametrization: {type: bspline, degree: 3, control_points: 8, nodes: 11}\n" +
         extra + "terms:\n" + terms;
}

std::string load_error_message(const std::string& text) {
  try {
    load_problem_from_string(text, "vocabulary.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError for:\n"
                << text;
  return "";
}

const std::string kSmoothing = "  - {name: smooth, type: control_point_smoothing, phase: stride, weight: 0.001}\n";
const std::string kContact =
    "    contact:\n      points: [right_heel, left_heel]\n"
    "      windows: {right_heel: [[0, 0.5]], left_heel: [[0.5, 1]]}\n"
    "      zero_at_switches: true\n      normal_force: [0.03, 3]\n      samples_between_nodes: 2\n"
    "      friction: {coefficient: 0.8, margin: 0.3, rows: terms}\n";

TEST(ProblemVocabulary, GaitKeysLoadAndLayOutTheirVariables) {
  LoadedProblem lp = load_problem_from_string(
      "hessian_differences: forward\n" + body_problem(kContact, kSmoothing +
                                                                    "  - {name: friction, type: contact_friction, phase: stride}\n"
                                                                    "  - {name: max torque, type: joint_torque_minmax, phase: stride, parameters: {normalize: true, balance: true}}\n"),
      "vocabulary.yaml");
  const PhaseContact& pc = *lp.phases.at(0).contact;
  ASSERT_EQ(pc.in_contact.size(), 11u);
  // right heel on nodes 0..5, zero on node 5 (its contact ends there); left heel on 5..10, zero on 5
  EXPECT_TRUE(pc.in_contact[5][0] && pc.in_contact[5][1]);
  EXPECT_FALSE(pc.point_loaded[5][0] || pc.point_loaded[5][1]);
  EXPECT_TRUE(pc.point_loaded[0][0] && pc.point_loaded[10][1]);
  EXPECT_FALSE(pc.loaded_inside(5, 0));
  EXPECT_TRUE(pc.loaded_inside(4, 0));
  EXPECT_EQ(lp.problem->variable_size(pc.forces_between), 11 * 2 * 2 * 3);
  VecX xl(lp.problem->num_variables()), xu(xl.size()), gl(lp.problem->num_constraints()), gu(gl.size());
  lp.problem->bounds(xl, xu, gl, gu);
  const int f = lp.problem->variable_offset(pc.forces);
  EXPECT_EQ(xl[f + 2], 0.03);  // node 0, right heel F_z
  EXPECT_EQ(xu[f + 2], 3.0);
  EXPECT_EQ(xu[f + 0], 0.8 * 3.0);
  EXPECT_EQ(xu[f + 5], 0.0);  // node 0, left heel: not in contact
}

TEST(ProblemVocabulary, BadGaitKeysAreInputErrors) {
  EXPECT_NE(load_error_message(body_problem("hessian_differences: sideways\n", kSmoothing)).find("expected central or forward"),
            std::string::npos);
  EXPECT_NE(load_error_message(body_problem("    bounds: {control_points: [{index: 8, value: 0}]}\n", kSmoothing))
                .find("control_points index"),
            std::string::npos);
  EXPECT_NE(load_error_message(body_problem("    initial_guess: {q: {control_points: [[0]]}}\n", kSmoothing))
                .find("expected a list of 8 control points"),
            std::string::npos);
  EXPECT_NE(load_error_message(body_problem("    contact:\n      points: [right_heel, left_heel]\n"
                                            "      windows: {right_heel: [[0, 1]]}\n",
                                            kSmoothing))
                .find("no entry for contact point 'left_heel'"),
            std::string::npos);
  EXPECT_NE(load_error_message(body_problem(kContact, kSmoothing)).find("no contact_friction term"), std::string::npos);
  EXPECT_NE(load_error_message(body_problem(kContact,
                                            "  - {type: contact_friction, phase: stride}\n"
                                            "  - {type: contact_friction, phase: stride}\n"))
                .find("already placed"),
            std::string::npos);
  EXPECT_NE(load_error_message(body_problem("", "  - {type: joint_torque_minmax, phase: stride, parameters: {lower_weights: 1}}\n"))
                .find("give 'weights' too"),
            std::string::npos);
  EXPECT_NE(load_error_message(body_problem("", "  - {type: joint_torque_minmax, phase: stride, parameters: {normalize: true, balance: true}}\n"))
                .find("no contact forces"),
            std::string::npos);
  EXPECT_NE(load_error_message(body_problem("",
                                            "  - {type: zmp_in_support, phase: stride, where: start, parameters: "
                                            "{polygon: [[0, 0], [1, 1], [2, 2]]}}\n"))
                .find("collinear"),
            std::string::npos);
}

}  // namespace

namespace {

/// The whole-body stages (toe joints, the upper body held: a reduced model in memory) too.
TEST(ExpandedStage, WholeBodyStagesBuildTheSameNlp) {
  for (const char* stage : {"normal", "final"}) {
    const WalkingStageFile f =
        load_walking_stage_file(std::string(PREDYN_SOURCE_DIR) + "/problems/walking/whole_body/" + stage + ".yaml");
    WalkingStageSpec spec = f.spec;
    const int n = f.model->nq;
    if (spec.stage != WalkingStage::Normal) spec.boundary_state = VecX::Zero(2 * n);
    for (const WalkingMode mode : {WalkingMode::Seed, WalkingMode::Contact}) {
      spec.mode = mode;
      WalkingStageProblem direct = build_walking_stage_directly(*f.model, spec);
      WalkingStageProblem expanded = build_walking_stage(*f.model, spec);
      expect_same_nlp(*direct.problem, *expanded.problem, std::string("whole body ") + stage);
      EXPECT_EQ(direct.toe_flexed, expanded.toe_flexed);
    }
  }
}

}  // namespace
