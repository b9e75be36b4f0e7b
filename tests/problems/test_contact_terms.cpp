// Contact in problem files (problems/common/terms/contact_terms.hpp, docs/body-terms.md "Contact"):
// ground reaction forces as unknowns on a phase, the Newton–Euler balance they make possible,
// carried loads and the ZMP inside the support polygon (Eq. 6), each against statics, a closed-form
// optimum or an independent code path (dynamics/whole_body.hpp's zmp()), and their input errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "dynamics/data.hpp"
#include "dynamics/lagrangian.hpp"
#include "dynamics/model_io.hpp"
#include "dynamics/points.hpp"
#include "dynamics/whole_body.hpp"
#include "problems/common/body_terms.hpp"
#include "problems/common/problem_file.hpp"
#include "problems/common/term_samples.hpp"
#include "problems/common/terms/contact_terms.hpp"
#include "solvers/solver.hpp"
#include "support/example_problems.hpp"
#include "support/sanitizers.hpp"

using namespace predyn;
using namespace predyn::test_problems;

namespace {

const std::string kModels = std::string(PREDYN_SOURCE_DIR) + "/dynamics/models/";
const std::string kLowerBody = kModels + "lower_body_18dof.yaml";
constexpr double kG = 9.81;

/// Writes `text` to a file in the test's temporary folder and returns its path.
std::string written(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/predyn_contact_terms_" + name;
  std::FILE* f = std::fopen(path.c_str(), "w");
  std::fputs(text.c_str(), f);
  std::fclose(f);
  return path;
}

/// A hopper: a foot (base_z, 1 kg, unactuated: the floating base) and a body (leg, 10 kg) that the
/// leg's actuator pushes up along z. With the foot on the floor (q_base = 0) the leg's force is
/// τ_leg = m (z̈ + g) and the floor pushes F_z = m (z̈ + g) + m_foot g.
constexpr const char* kHopper = R"(name: hopper
gravity: [0, 0, -9.81]
joints:
  - name: base_z
    parent: world
    type: prismatic
    actuated: false
    limits: {position: [-1, 1]}
    segment: {mass: 1.0, com: [0, 0, 0], inertia: [0.01, 0.01, 0.01, 0, 0, 0]}
    points:
      foot: [0, 0, 0]
  - name: leg
    parent: base_z
    type: prismatic
    limits: {position: [-1, 2]}
    segment: {mass: 10.0, com: [0, 0, 0], inertia: [0.1, 0.1, 0.1, 0, 0, 0]}
    points:
      top: [0, 0, 0.5]
)";

/// The hopper raises its body by h = 0.2 m in T = 1 s, rest to rest, minimizing ∫ τ_leg² dt, with
/// the foot held on the floor, `contact` (and `loads`) on the phase.
std::string hopper_problem(const std::string& model, const std::string& phase_keys) {
  return "model: " + model + R"(
phases:
  - name: push
    duration: 1.0
    from_model: true
    parametrization: {type: collocation, scheme: hermite_simpson, intervals: 8, dynamics: double_integrator}
    bounds:
      x: {lower: [0, -1, 0, -10], upper: [0, 2, 0, 10]}
      u: {lower: [0, -100], upper: [0, 100]}
)" + phase_keys +
         R"(
terms:
  - {type: boundary, phase: push, where: start, parameters: {channel: x, value: [0, 0, 0, 0]}}
  - {type: boundary, phase: push, where: end, parameters: {channel: x, value: [0, 0.2, 0, 0]}}
  - {type: passive_joints, phase: push}
  - {type: joint_torque_squares, phase: push, parameters: {joints: [leg]}}
)";
}

/// Standing still for 0.5 s on four foot points (every control point at q = 0: the forces are the
/// only unknowns) on `nodes` nodes, balanced, minimizing the net torques' squares; `contact` adds
/// lines to the phase's contact, `terms` to its terms.
std::string standing_problem(int nodes, const std::string& contact, const std::string& terms) {
  return "model: " + kLowerBody + R"(
phases:
  - name: stand
    duration: 0.5
    from_model: true
    parametrization: {type: bspline, degree: 1, control_points: 2, nodes: )" +
         std::to_string(nodes) + R"(}
    bounds: {q: {lower: 0, upper: 0}}
    contact:
      points: [right_heel, right_toe, left_heel, left_toe]
)" + contact +
         R"(terms:
  - {name: balance, type: passive_joints, phase: stand}
  - {type: joint_torque_squares, phase: stand}
)" + terms;
}

/// The scaled forces of node k (3 per contact point) at the solution x.
VecX forces_at(const LoadedProblem& lp, int phase, int k, const VecX& x) {
  const PhaseContact& pc = *lp.phases.at(phase).contact;
  const int m = 3 * static_cast<int>(pc.points.size());
  return x.segment(lp.problem->variable_offset(pc.forces) + k * m, m);
}

/// q, q̇, q̈ at node k of a phase of the model's state (B-spline or double-integrator collocation).
void state_at(const LoadedProblem& lp, int phase, int k, const VecX& x, VecX& q, VecX& qd, VecX& qdd) {
  const PhaseInfo& ph = lp.phases.at(phase);
  const double tau = lp.problem->node_tau(ph.id, k);
  const int n = lp.model->nq;
  if (ph.bspline) {
    q = lp.problem->sample(ph.id, 0, tau, x);
    qd = lp.problem->sample(ph.id, 1, tau, x);
    qdd = lp.problem->sample(ph.id, 2, tau, x);
  } else {
    const VecX s = lp.problem->sample(ph.id, 0, tau, x);
    q = s.head(n);
    qd = s.tail(n);
    qdd = lp.problem->sample(ph.id, 1, tau, x);
  }
}

/// The minimum of ∫ (m (z̈ + g))² dt rest to rest by h in T: z̈ = 6h/T² (1 − 2t/T), cost m² (12 h²/T³ + g² T).
double hopper_optimum(double m, double h, double T) { return m * m * (12.0 * h * h / (T * T * T) + kG * kG * T); }
double hopper_acceleration(double h, double T, double t) { return 6.0 * h / (T * T) * (1.0 - 2.0 * t / T); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// standing still: the statics of the solved forces

TEST(ContactForces, StandingStillTheForcesCarryTheWeightAndTheirCentreOfPressureIsTheCentreOfMass) {
  // every control point fixed at the standing posture q = 0: the forces are the only unknowns
  const std::string text = standing_problem(3, "      friction: {model: pyramid, coefficient: 0.8}\n", "");
  LoadedProblem lp = load_problem_from_string(text, "stand.yaml");
  const solvers::SolveResult r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  const Model& model = *lp.model;
  const PhaseContact& pc = *lp.phases[0].contact;
  const double weight = model.total_mass * kG;
  EXPECT_NEAR(pc.force_scale, weight, 1e-9 * weight) << "the default scale is the body weight";
  Data data(model);
  const VecX q0 = VecX::Zero(model.nq);
  const Vec3 com = center_of_mass(model, data, q0);
  forward_kinematics(model, data, q0);
  for (int k = 0; k < 3; ++k) {
    const VecX F = forces_at(lp, 0, k, r.x) * pc.force_scale;
    Vec3 total = Vec3::Zero(), moment = Vec3::Zero();  // about the centre of mass
    for (int c = 0; c < 4; ++c) {
      const Vec3 f = F.segment<3>(3 * c);
      const Vec3 p = point_position(data, pc.points[c].joint, pc.points[c].local);
      total += f;
      moment += (p - com).cross(f);
      EXPECT_GE(f.z(), -1e-9);
      EXPECT_LE(std::abs(f.x()), 0.8 * f.z() + 1e-8) << "friction pyramid";
      EXPECT_LE(std::abs(f.y()), 0.8 * f.z() + 1e-8) << "friction pyramid";
    }
    EXPECT_NEAR(total.z(), weight, 1e-8) << "node " << k;
    EXPECT_NEAR(total.x(), 0.0, 1e-8);
    EXPECT_NEAR(total.y(), 0.0, 1e-8);
    EXPECT_NEAR(moment.x(), 0.0, 1e-8) << "the centre of pressure is under the centre of mass";
    EXPECT_NEAR(moment.y(), 0.0, 1e-8);
    // so the centre of pressure is the centre of mass's projection
    double px = 0.0, py = 0.0;
    for (int c = 0; c < 4; ++c) {
      const Vec3 p = point_position(data, pc.points[c].joint, pc.points[c].local);
      px += p.x() * F[3 * c + 2] / total.z();
      py += p.y() * F[3 * c + 2] / total.z();
    }
    EXPECT_NEAR(px, com.x(), 1e-9);
    EXPECT_NEAR(py, com.y(), 1e-9);
  }
  // the effort counts the net torques τ − Σ Jᵀ F (at rest ∫ Σ_j r_j² dt = T Σ_j r_j², forces equal at
  // every node), recomputed with dynamics/points.hpp's add_external_force, and differs from τ alone
  const VecX tau = inverse_dynamics(model, data, q0, q0, q0);
  VecX ext = VecX::Zero(model.nq);
  const VecX F = forces_at(lp, 0, 1, r.x) * pc.force_scale;
  for (int c = 0; c < 4; ++c)
    add_external_force(model, data, pc.points[c].joint, pc.points[c].local, F.segment<3>(3 * c), Vec3::Zero(), ext);
  double net = 0.0, alone = 0.0;
  for (int j = 0; j < model.nq; ++j)
    if (model.joints[j].actuated) {
      net += 0.5 * std::pow(tau[j] - ext[j], 2);
      alone += 0.5 * tau[j] * tau[j];
    }
  // four points on two flat feet can hold a straight standing body with no joint torque at all
  EXPECT_NEAR(r.objective, net, 1e-9 + 1e-6 * net);
  EXPECT_LT(r.objective, 1e-6 * alone) << "τ alone would cost " << alone << ": the torque terms ignore the forces";
}

namespace {
/// lower_body_18dof standing still for 0.5 s on both feet (four contact points), then `rest`
/// (more phase keys and the terms).
std::string standing_still(const std::string& rest) {
  return "model: " + kLowerBody + R"(
phases:
  - name: stand
    duration: 0.5
    from_model: true
    parametrization: {type: bspline, degree: 1, control_points: 2, nodes: 3}
    bounds: {q: {lower: 0, upper: 0}}
    contact: {points: [right_heel, right_toe, left_heel, left_toe]}
)" + rest;
}
}  // namespace

TEST(ContactForces, EveryTorqueTermOfAContactPhaseBoundsTheNetTorques) {
  // standing still, the floor can take the whole weight off the joints: with τ − Σ Jᵀ F the
  // min-max of the actuated torques goes to zero and |τ_net| <= 0.1 N m at the ankles is feasible, while τ alone
  // (a body hung by its pelvis: the feet hang from the ankles) needs 0.63 N m there
  const std::string text = standing_still(R"(terms:
  - {name: balance, type: passive_joints, phase: stand}
  - {type: joint_torque_bounds, phase: stand, parameters: {joints: [right_ankle_dorsiflexion, left_ankle_dorsiflexion], lower: -0.1, upper: 0.1}}
  - {type: joint_torque_minmax, phase: stand}
)");
  LoadedProblem lp = load_problem_from_string(text, "stand_minmax.yaml");
  const solvers::SolveResult r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  EXPECT_LT(r.objective, 1e-6);
  const Model& model = *lp.model;
  Data data(model);
  const VecX q0 = VecX::Zero(model.nq);
  const VecX tau = inverse_dynamics(model, data, q0, q0, q0);
  EXPECT_GT(std::abs(tau[model.joint_index("right_ankle_dorsiflexion")]), 0.3) << "the test could not tell";
}

// ---------------------------------------------------------------------------------------------
// known optima: the hopper pushing its body up, with and without a carried load

TEST(ContactForces, TheHopperPushesUpAlongItsClosedFormOptimumAndTheFloorCarriesIt) {
  const std::string model = written("hopper.yaml", kHopper);
  LoadedProblem lp = load_problem_from_string(hopper_problem(model, "    contact: {points: [foot]}\n"), "hop.yaml");
  const solvers::SolveResult r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  const double m = 10.0, mf = 1.0, h = 0.2, T = 1.0;
  // Hermite–Simpson is exact on the cubic optimum and Simpson's rule on its quadratic integrand
  EXPECT_NEAR(r.objective, hopper_optimum(m, h, T), 1e-6 * hopper_optimum(m, h, T));
  const PhaseContact& pc = *lp.phases[0].contact;
  for (int k = 0; k < lp.problem->num_nodes(lp.phases[0].id); ++k) {
    const double t = lp.problem->node_tau(lp.phases[0].id, k) * T;
    const double Fz = forces_at(lp, 0, k, r.x)[2] * pc.force_scale;
    EXPECT_NEAR(Fz, m * (hopper_acceleration(h, T, t) + kG) + mf * kG, 1e-5) << "node " << k;
  }
  // solution.csv's columns: the force in newtons and the net torques, zero on the balanced foot
  const std::vector<std::string> cols = solution_columns(lp, 0);
  const auto col = [&](const std::string& name) {
    return static_cast<int>(std::find(cols.begin(), cols.end(), name) - cols.begin());
  };
  ASSERT_LT(col("force_foot_z"), static_cast<int>(cols.size()));
  ASSERT_LT(col("tau_net_leg"), static_cast<int>(cols.size()));
  for (const double tau : {0.0, 0.25, 0.5, 1.0}) {  // nodes of the 8 intervals' Hermite–Simpson grid
    const VecX v = solution_values(lp, 0, tau, r.x);
    EXPECT_NEAR(v[col("force_foot_z")], m * (hopper_acceleration(h, T, tau * T) + kG) + mf * kG, 1e-5);
    EXPECT_NEAR(v[col("tau_net_base_z")], 0.0, 1e-6);
    EXPECT_NEAR(v[col("tau_net_leg")], v[col("tau_leg")], 1e-9) << "the foot's force does not act on the leg";
  }
}

TEST(ContactForces, ACarriedMassAddsItsWeightAndInertiaAndAForceLoadItsForce) {
  const std::string model = written("hopper_load.yaml", kHopper);
  const double m = 10.0, mf = 1.0, h = 0.2, T = 1.0, load = 5.0;
  {  // a 5 kg point mass: the leg pushes (m + m_load)(z̈ + g)
    LoadedProblem lp = load_problem_from_string(
        hopper_problem(model, "    contact: {points: [foot]}\n    loads: [{point: top, mass: 5}]\n"), "mass.yaml");
    const solvers::SolveResult r = solve(lp);
    ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
    EXPECT_NEAR(r.objective, hopper_optimum(m + load, h, T), 1e-6 * hopper_optimum(m + load, h, T));
    const PhaseContact& pc = *lp.phases[0].contact;
    for (int k = 0; k < lp.problem->num_nodes(lp.phases[0].id); ++k) {
      const double t = lp.problem->node_tau(lp.phases[0].id, k) * T;
      EXPECT_NEAR(forces_at(lp, 0, k, r.x)[2] * pc.force_scale, (m + load) * (hopper_acceleration(h, T, t) + kG) + mf * kG,
                  1e-5);
    }
  }
  {  // a constant 50 N pull down: τ_leg = m (z̈ + g) + 50, so ∫ τ² = m² (12 h²/T³) + (m g + 50)² T
    LoadedProblem lp = load_problem_from_string(
        hopper_problem(model, "    contact: {points: [foot]}\n    loads: [{point: top, force: [0, 0, -50]}]\n"),
        "force.yaml");
    const solvers::SolveResult r = solve(lp);
    ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
    const double optimum = m * m * 12.0 * h * h / (T * T * T) + std::pow(m * kG + 50.0, 2) * T;
    EXPECT_NEAR(r.objective, optimum, 1e-6 * optimum);
  }
}

TEST(ContactForces, ALoadAtTheTipOfAHorizontalArmNeedsItsWeightTimesItsLeverArm) {
  // the planar arm held horizontal at rest (q = 0): the holding torques G (model file's closed form)
  // plus m_load g times the lever arm of the tip (1.8 m from the shoulder, 0.8 m from the elbow)
  const Model model = load_model(kModels + "planar_arm_2link.yaml");
  const NamedPoint& tip = model.points[model.point_index("tip")];
  const double load = 5.0;
  ContactTorqueTerm term(model, {}, {0, 1}, 1.0, {}, {{tip.joint, tip.position, load, Vec3::Zero()}});
  VecX out(2);
  term.evaluate(VecX::Zero(6), out);
  EXPECT_NEAR(out[0], 30.4110 + load * kG * 1.8, 1e-3);
  EXPECT_NEAR(out[1], 5.8860 + load * kG * 0.8, 1e-3);
  // the same load as a force: the same torques at rest
  ContactTorqueTerm as_force(model, {}, {0, 1}, 1.0, {}, {{tip.joint, tip.position, 0.0, Vec3(0, 0, -load * kG)}});
  VecX out_f(2);
  as_force.evaluate(VecX::Zero(6), out_f);
  EXPECT_NEAR(out_f[0], out[0], 1e-9);
  EXPECT_NEAR(out_f[1], out[1], 1e-9);
}

TEST(ContactForces, APhasesPassiveTorquesActWithItsLoadsToo) {
  // net_torque_term on a phase with a carried load and a passive law (a garment's) subtracts the
  // law on its joint and nothing elsewhere
  const Model model = load_model(kLowerBody);
  const int knee = model.joint_index("right_knee_flexion");
  const NamedPoint& toe = model.points[model.point_index("right_toe")];
  PhaseContact pc;
  pc.loads = {{{"right_toe", toe.joint, toe.position}, 4.0, Vec3::Zero()}};
  pc.passive = {{knee, "right_knee_flexion", 0.1, {0.5, -3.0, 1.5}, 0.7}};
  std::vector<int> rows(model.nq);
  for (int j = 0; j < model.nq; ++j) rows[j] = j;
  const auto with = net_torque_term(model, &pc, rows);
  ContactTorqueTerm without(model, {}, rows, pc.force_scale, {}, torque_loads(pc));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const VecX in = VecX::NullaryExpr(3 * model.nq, [&] { return u(rng); });
  VecX a(model.nq), b(model.nq);
  with->evaluate(in, a);
  without.evaluate(in, b);
  const double law = pc.passive[0].value(in[knee], in[model.nq + knee]);
  ASSERT_GT(std::abs(law), 1e-3) << "the test could not tell";
  for (int j = 0; j < model.nq; ++j) EXPECT_NEAR(a[j], b[j] - (j == knee ? law : 0.0), 1e-9) << model.joints[j].name;
}

TEST(ContactForces, ACarriedPointMassMovesLikeThatMassAddedToItsSegment) {
  // An independent path: a point mass rigidly held at a point acts on the body as the same mass
  // added to that point's segment (its centre of mass and its inertia by the parallel-axis
  // theorem). τ of Eq. 1 on the heavier model must equal τ − J_lᵀ m (g − ẍ_p) on the original one,
  // in motion (q, q̇, q̈ random), on every joint.
  const Model model = load_model(kLowerBody);
  const NamedPoint& p = model.points[model.point_index("right_toe")];
  ASSERT_TRUE(model.joints[p.joint].has_segment);
  const double ml = 7.5;
  Model heavier = model;
  Segment& s = heavier.joints[p.joint].segment;
  const double M = s.mass + ml;
  const Vec3 com = (s.mass * s.com + ml * p.position) / M;
  auto shifted = [](double m, const Vec3& d) { return Mat3(m * (d.squaredNorm() * Mat3::Identity() - d * d.transpose())); };
  s.inertia = s.inertia + shifted(s.mass, s.com - com) + shifted(ml, p.position - com);
  s.mass = M;
  s.com = com;
  heavier.finalize();
  std::vector<int> rows(model.nq);
  for (int j = 0; j < model.nq; ++j) rows[j] = j;
  ContactTorqueTerm loaded(model, {}, rows, 1.0, {}, {{p.joint, p.position, ml, Vec3::Zero()}});
  Data data(heavier);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    const VecX in = VecX::NullaryExpr(3 * model.nq, [&] { return u(rng); });
    VecX r(model.nq);
    loaded.evaluate(in, r);
    const VecX tau = inverse_dynamics(heavier, data, in.head(model.nq), in.segment(model.nq, model.nq), in.tail(model.nq));
    EXPECT_LT((r - tau).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, tau.cwiseAbs().maxCoeff())) << "trial " << trial;
  }
}

TEST(ContactForces, TheMinMaxBalancesTheBodyWithACarriedMass) {
  // joint_torque_minmax with balance: true on a phase with a load: its balance rows carry the
  // load, so standing still the floor holds the body's weight and the load's
  const std::string text = standing_still(R"(    loads: [{point: right_toe, mass: 12}]
terms:
  - {name: max torque, type: joint_torque_minmax, phase: stand, parameters: {balance: true}}
)");
  LoadedProblem lp = load_problem_from_string(text, "stand_loaded.yaml");
  const solvers::SolveResult r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  const PhaseContact& pc = *lp.phases[0].contact;
  for (int k = 0; k < lp.problem->num_nodes(lp.phases[0].id); ++k) {
    const VecX F = forces_at(lp, 0, k, r.x) * pc.force_scale;
    double fz = 0.0;
    for (int c = 0; c < 4; ++c) fz += F[3 * c + 2];
    EXPECT_NEAR(fz, (lp.model->total_mass + 12.0) * kG, 1e-6) << "node " << k;
  }
}

// ---------------------------------------------------------------------------------------------
// zero at the ends, the cone

TEST(ContactForces, ZeroAtEndsHoldsTheWindowsEndForcesAtZeroAndTheConeHolds) {
  const std::string model = written("hopper_ends.yaml", kHopper);
  LoadedProblem lp = load_problem_from_string(
      hopper_problem(model, "    contact: {points: [foot], zero_at_ends: true, friction: {model: cone, coefficient: 0.5}}\n"),
      "ends.yaml");
  const solvers::SolveResult r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  const int K = lp.problem->num_nodes(lp.phases[0].id);
  EXPECT_EQ(forces_at(lp, 0, 0, r.x).norm(), 0.0);
  EXPECT_EQ(forces_at(lp, 0, K - 1, r.x).norm(), 0.0);
  for (int k = 1; k + 1 < K; ++k) {
    const VecX F = forces_at(lp, 0, k, r.x);
    EXPECT_GT(F[2], 0.0);
    EXPECT_GE(0.25 * F[2] * F[2] - F[0] * F[0] - F[1] * F[1], -1e-8) << "friction cone at node " << k;
  }
  // where the floor lets go, the foot's weight and the body's fall balance: m z̈ = −(m + m_foot) g
  VecX q, qd, qdd;
  state_at(lp, 0, K - 1, r.x, q, qd, qdd);
  EXPECT_NEAR(qdd[1], -11.0 / 10.0 * kG, 1e-6);
}

// ---------------------------------------------------------------------------------------------
// ZMP in the support polygon (seed formulation, no forces)

TEST(ZmpInSupport, AMinimumTimeShiftKeepsTheZmpInsideTheFeetAndNearsTheBangBangOptimum) {
  // the whole body translates forward rigidly by d (pelvis_tx; every other joint fixed at 0) in
  // minimum time with the ZMP in the hull of the feet: zmp_x = c_x − c_z ẍ / g, so accelerating
  // pushes it back to the heels (ẍ ≤ a₊ = g (c_x − x_heel)/c_z) and braking forward to the toes
  // (−ẍ ≤ a₋ = g (x_toe − c_x)/c_z): bang-bang, T* = t₁ (1 + a₊/a₋), t₁² = 2 d a₋ / (a₊ (a₊ + a₋)).
  const Model model = load_model(kLowerBody);
  const int n = model.nq;
  const double d = 0.3;
  std::string lower = "[", upper = "[", to = "[";
  for (int j = 0; j < n; ++j) {
    const bool tx = model.joints[j].name == "pelvis_tx";
    lower += std::string(j ? ", " : "") + (tx ? "-1" : "0");
    upper += std::string(j ? ", " : "") + (tx ? "1" : "0");
    to += std::string(j ? ", " : "") + (tx ? "0.3" : "0");
  }
  lower += "]";
  upper += "]";
  to += "]";
  const std::string text = "model: " + kLowerBody + R"(
phases:
  - name: shift
    duration: {free: true, guess: 1.0, lower: 0.1, upper: 5}
    from_model: true
    parametrization: {type: bspline, degree: 3, control_points: 40, nodes: 81}
    bounds: {q: {lower: )" +
                           lower + ", upper: " + upper + R"(}}
    initial_guess: {q: {from: 0, to: )" +
                           to + R"(}}
terms:
  - {type: boundary, phase: shift, where: start, parameters: {channel: q, components: [pelvis_tx], value: 0}}
  - {type: boundary, phase: shift, where: start, parameters: {channel: qd, components: [pelvis_tx], value: 0}}
  - {type: boundary, phase: shift, where: end, parameters: {channel: q, components: [pelvis_tx], value: 0.3}}
  - {type: boundary, phase: shift, where: end, parameters: {channel: qd, components: [pelvis_tx], value: 0}}
  - {type: zmp_in_support, phase: shift, parameters: {points: [right_heel, right_toe, left_heel, left_toe, right_met1]}}
  - {type: minimum_time, phase: shift}
)";
  LoadedProblem lp = load_problem_from_string(text, "shift.yaml");
  const solvers::SolveResult r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  Data data(model);
  const VecX q0 = VecX::Zero(n);
  const Vec3 c = center_of_mass(model, data, q0);
  forward_kinematics(model, data, q0);
  const auto x_of = [&](const char* p) {
    const NamedPoint& np = model.points[model.point_index(p)];
    return point_position(data, np.joint, np.position).x();
  };
  const double a_plus = kG * (c.x() - x_of("right_heel")) / c.z(), a_minus = kG * (x_of("right_toe") - c.x()) / c.z();
  const double t1 = std::sqrt(2.0 * d * a_minus / (a_plus * (a_plus + a_minus)));
  const double T_star = t1 * (1.0 + a_plus / a_minus);
  const double T = lp.problem->duration_value(lp.phases[0].id, r.x);
  EXPECT_GT(T, 0.999 * T_star) << "closed form " << T_star;
  EXPECT_LT(T, 1.005 * T_star) << "closed form " << T_star;
  // the ZMP by whole_body.hpp's zmp() (an independent code path) at every node, inside the hull of
  // the four corner points at that node's posture
  const std::vector<std::string> corners = {"right_heel", "right_toe", "left_toe", "left_heel"};  // counter-clockwise
  for (int k = 0; k < lp.problem->num_nodes(lp.phases[0].id); ++k) {
    VecX q, qd, qdd;
    state_at(lp, 0, k, r.x, q, qd, qdd);
    inverse_dynamics(model, data, q, qd, qdd);
    const Eigen::Vector2d z = zmp(model, data);
    for (size_t e = 0; e < corners.size(); ++e) {
      const NamedPoint& pa = model.points[model.point_index(corners[e])];
      const NamedPoint& pb = model.points[model.point_index(corners[(e + 1) % corners.size()])];
      const Eigen::Vector2d a = point_position(data, pa.joint, pa.position).head<2>();
      const Eigen::Vector2d b = point_position(data, pb.joint, pb.position).head<2>();
      const Eigen::Vector2d u = (b - a).normalized();
      EXPECT_GE(u.x() * (z - a).y() - u.y() * (z - a).x(), -1e-7) << "node " << k << ", edge " << corners[e];
    }
  }
}

TEST(ZmpInSupport, TheHullDropsInnerAndCollinearPointsAndOrdersCounterClockwise) {
  const std::vector<Eigen::Vector2d> p = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.5, 0}};
  const std::vector<int> hull = convex_hull_order(p);
  ASSERT_EQ(hull.size(), 4u);
  double area = 0.0;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d a = p[hull[i]], b = p[hull[(i + 1) % hull.size()]];
    area += a.x() * b.y() - a.y() * b.x();
  }
  EXPECT_NEAR(area / 2.0, 1.0, 1e-12) << "counter-clockwise: positive area";
}

// ---------------------------------------------------------------------------------------------
// the example problem

TEST(ContactExample, TheSquatSolvesAndItsForcesBalanceTheBody) {
#if PREDYN_UNDER_ASAN
  GTEST_SKIP() << "a whole-body solve: run in the release build only (117 s under the sanitizers)";
#endif
  LoadedProblem lp = load_problem_file(example_path("standing_balance"));
  const solvers::SolveResult r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  // the balance rows are in N m, of order 100 here: Ipopt stops with residuals of a few 1e-6 N m
  EXPECT_LT(r.max_violation, 1e-5) << describe(r);
  // the vertical forces carry the weight plus m c̈_z at every node (Newton)
  const Model& model = *lp.model;
  const PhaseContact& pc = *lp.phases[0].contact;
  Data data(model);
  for (int k = 0; k < lp.problem->num_nodes(lp.phases[0].id); ++k) {
    VecX q, qd, qdd;
    state_at(lp, 0, k, r.x, q, qd, qdd);
    inverse_dynamics(model, data, q, qd, qdd);
    const Vec3 m = zmp_moments(model, data);  // m_z = f_z = m (c̈_z + g)
    double Fz = 0.0;
    const VecX F = forces_at(lp, 0, k, r.x) * pc.force_scale;
    for (size_t c = 0; c < pc.points.size(); ++c) Fz += F[3 * c + 2];
    EXPECT_NEAR(Fz, m.z(), 1e-5 * model.total_mass * kG) << "node " << k;
  }
}

// ---------------------------------------------------------------------------------------------
// input errors

TEST(ContactErrors, EachIsAnInputErrorAtItsLineAndColumn) {
  const auto phase_text = [](const std::string& contact) {
    return "model: " + kLowerBody + R"(
phases:
  - name: stand
    duration: 0.5
    from_model: true
    parametrization: {type: bspline, degree: 1, control_points: 2, nodes: 3}
)" + contact;
  };
  struct Case {
    std::string contact, message;
    int line, column;
  };
  const std::vector<Case> cases = {
      {"    contact: {points: [right_heel, nose]}\n", "has no point 'nose'", 7, 36},
      {"    contact: {points: [right_heel], friction: {coefficient: -0.5}}\n", "friction coefficient: expected a number in [0, 10], got -0.5", 7, 61},
      {"    contact: {points: [right_heel], window: [0.5, 1.2]}\n", "window: expected [a, b] with 0 <= a <= b <= 1", 7, 45},
      {"    contact: {points: [right_heel], force_scale: -1}\n", "force_scale: expected newtons in (0, 1e+07]", 7, 50},
      {"    contact: {points: [right_heel], friction: {model: coulomb}}\n", "expected pyramid or cone", 7, 55},
      {"    loads: [{point: right_heel, mass: -2}]\n", "mass: expected kilograms in (0, 10000]", 7, 39},
      {"    loads: [{point: right_heel}]\n", "give either 'mass' (kg) or 'force'", 7, 13},
  };
  for (const Case& c : cases) {
    try {
      load_problem_from_string(phase_text(c.contact), "errors.yaml");
      ADD_FAILURE() << "accepted: " << c.contact;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_EQ(e.column(), c.column) << e.what();
    }
  }
  // contact on a phase without the model's state
  try {
    load_problem_from_string("model: " + kLowerBody + R"(
phases:
  - name: plain
    duration: 1.0
    dimension: 2
    parametrization: {type: bspline, degree: 1, control_points: 2, nodes: 3}
    contact: {points: [right_heel]}
)",
                             "plain.yaml");
    ADD_FAILURE() << "contact on a phase without the model's state accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does not carry the model's state"), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), 7);
    EXPECT_EQ(e.column(), 14);
  }
  // torques between nodes on a phase with contact forces, and a bad ZMP parameter
  const auto term_error = [&](const std::string& term) -> std::string {
    try {
      load_problem_from_string(phase_text("    contact: {points: [right_heel, left_heel]}\nterms:\n" + term), "terms.yaml");
    } catch (const InputError& e) {
      return e.what();
    }
    return "accepted";
  };
  std::string e = term_error("  - {type: joint_torque_bounds, phase: stand, parameters: {between_nodes: 2}}\n");
  EXPECT_NE(e.find("contact forces, which are variables at its nodes only"), std::string::npos) << e;
  e = term_error("  - {type: zmp_in_support, phase: stand, parameters: {points: [right_heel, left_heel]}}\n");
  EXPECT_NE(e.find("at least 3 named points"), std::string::npos) << e;
  e = term_error("  - {type: zmp_in_support, phase: stand, parameters: {points: [right_heel, left_heel, right_toe], margin: 0.5}}\n");
  EXPECT_NE(e.find("margin: expected metres in [0, 0.1]"), std::string::npos) << e;
}

// ---------------------------------------------------------------------------------------------
// contact_impulse: the ground-force impulse over a window

/// The value of the cost named `name` at x.
double cost_value(LoadedProblem& lp, const VecX& x, const std::string& name) {
  for (const auto& t : lp.problem->term_reports(x))
    if (t.is_cost && t.name == name) return t.value;
  ADD_FAILURE() << "no cost named " << name;
  return std::nan("");
}

TEST(ContactImpulse, StandingStillItIsTheWeightTimesTheWindowAndTheSamplesAreBalancedToo) {
  // standing on four points for 0.5 s with a force sample inside each of the 4 intervals: the
  // balance (passive_joints) holds on the samples too, so over [0.25, 0.75] of the phase the floor
  // pushes 1 body weight × 0.25 s whatever the distribution; its horizontal impulse is zero
  const std::string text = standing_problem(5, "      samples_between_nodes: 1\n", R"(  - {name: vertical, type: contact_impulse, phase: stand, where: {window: [0.25, 0.75]}, weight: 2, parameters: {components: [z]}}
  - {name: horizontal, type: contact_impulse, phase: stand, weight: 3, parameters: {components: [x, y]}}
  - {name: right foot, type: contact_impulse, phase: stand, weight: 1, parameters: {points: [right_heel, right_toe], components: [z]}}
)");
  LoadedProblem lp = load_problem_from_string(text, "impulse.yaml");
  const solvers::SolveResult r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  EXPECT_NEAR(cost_value(lp, r.x, "vertical"), 2.0 * 0.25 * 0.25, 1e-8);
  EXPECT_NEAR(cost_value(lp, r.x, "horizontal"), 0.0, 1e-8);
  // the impulse cost unloads the right foot as far as the balance lets it: the left foot cannot
  // stand alone (the centre of mass is between the feet), so some force stays on the right one
  const double right = cost_value(lp, r.x, "right foot");
  EXPECT_GT(right, 1e-6);
  EXPECT_LT(right, 0.5 * 0.5 * 0.5);
  const PhaseContact& pc = *lp.phases[0].contact;
  const VecX between = r.x.segment(lp.problem->variable_offset(pc.forces_between), 4 * 12);
  for (int k = 0; k < 4; ++k) {
    double fz = 0.0;
    for (int c = 0; c < 4; ++c) fz += between[12 * k + 3 * c + 2];
    EXPECT_NEAR(fz, 1.0, 1e-8) << "the sample inside interval " << k << " carries the weight";
  }
}

TEST(ContactImpulse, ThePushingHopperGetsItsMomentumChangePlusItsWeightOverTheWindow) {
  // the impulse-momentum theorem: ∫ F_z dt over [t_a, t_b] = m (ż_b − ż_a) + (m + m_foot) g (t_b − t_a)
  const std::string model = written("hopper_impulse.yaml", kHopper);
  const std::string text = "model: " + model + R"(
phases:
  - name: push
    duration: 1.0
    from_model: true
    parametrization: {type: bspline, degree: 4, control_points: 12, nodes: 41}
    bounds: {q: {lower: [0, -1], upper: [0, 2]}}
    contact: {points: [foot], samples_between_nodes: 1}
terms:
  - {type: boundary, phase: push, where: start, parameters: {channel: q, value: [0, 0]}}
  - {type: boundary, phase: push, where: end, parameters: {channel: q, value: [0, 0.2]}}
  - {type: boundary, phase: push, where: start, parameters: {channel: qd, value: [0, 0]}}
  - {type: boundary, phase: push, where: end, parameters: {channel: qd, value: [0, 0]}}
  - {type: passive_joints, phase: push}
  - {type: joint_torque_squares, phase: push, parameters: {joints: [leg]}}
  - {name: impulse, type: contact_impulse, phase: push, where: {window: [0.05, 0.4]}, weight: 1.0e-3, parameters: {components: [z]}}
)";
  LoadedProblem lp = load_problem_from_string(text, "hopper_impulse.yaml");
  const solvers::SolveResult r = solve(lp);
  ASSERT_TRUE(solvers::succeeded(r.status)) << describe(r);
  const ocp::PhaseId ph = lp.phases[0].id;
  const double zd_a = lp.problem->sample(ph, 1, 0.05, r.x)[1], zd_b = lp.problem->sample(ph, 1, 0.4, r.x)[1];
  ASSERT_GT(std::abs(zd_b - zd_a), 0.1) << "the test could not tell the momentum change from none";
  const double scale = lp.phases[0].contact->force_scale;
  const double impulse = (10.0 * (zd_b - zd_a) + 11.0 * kG * 0.35) / scale;
  EXPECT_NEAR(cost_value(lp, r.x, "impulse"), 1e-3 * impulse * impulse, 1e-3 * 1e-3 * impulse * impulse);
}

TEST(ContactImpulse, ItsInputErrorsNameThePlace) {
  const auto error = [](const std::string& contact, const std::string& term) -> std::string {
    try {
      load_problem_from_string("model: " + kLowerBody + R"(
phases:
  - name: stand
    duration: 0.5
    from_model: true
    parametrization: {type: bspline, degree: 1, control_points: 2, nodes: 3}
)" + contact + "terms:\n" + term,
                               "impulse_errors.yaml");
    } catch (const InputError& e) {
      return e.what();
    }
    return "accepted";
  };
  const std::string contact = "    contact: {points: [right_heel, left_heel]}\n";
  std::string e = error("", "  - {type: contact_impulse, phase: stand}\n");
  EXPECT_NE(e.find("has no contact forces"), std::string::npos) << e;
  e = error(contact, "  - {type: contact_impulse, phase: stand, parameters: {points: [right_toe]}}\n");
  EXPECT_NE(e.find("'right_toe' is not a contact point of phase 'stand' (its points: right_heel, left_heel)"),
            std::string::npos)
      << e;
  e = error(contact, "  - {type: contact_impulse, phase: stand, parameters: {points: [left_heel, left_heel]}}\n");
  EXPECT_NE(e.find("listed twice"), std::string::npos) << e;
  e = error(contact, "  - {type: contact_impulse, phase: stand, where: end}\n");
  EXPECT_NE(e.find("needs at least two nodes"), std::string::npos) << e;
  e = error(contact, "  - {type: contact_impulse, phase: stand, parameters: {components: [w]}}\n");
  EXPECT_NE(e.find("unknown component 'w'"), std::string::npos) << e;
}

// ---------------------------------------------------------------------------------------------
// the term samples (their value, Jacobian, pattern, linear inputs and allocations are checked by
// test_terms and test_no_allocation)

TEST(ContactSamples, EveryNewTermClassHasASample) {
  const Model model = load_model(kLowerBody);
  std::vector<std::string> names;
  for (const ocp::TermSample& s : term_samples(model)) names.push_back(s.name);
  for (const char* name : {"contact_torque(loads, passive)", "friction_cone", "zmp_support"})
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
}
