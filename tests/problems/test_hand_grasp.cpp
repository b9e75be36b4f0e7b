// Grasp prediction on the optimal-control layer (problems/hand/hand_grasp.hpp): the shipped grasp
// problems solved and their solutions checked independently of the grasp terms, the box geometry,
// the Ferrari–Canny ε against closed forms and facet enumeration, and bad hand_grasp terms.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "dynamics/hand/hand.hpp"
#include "problems/common/problem_file.hpp"
#include "problems/hand/hand_grasp.hpp"
#include "problems/tasks.hpp"
#include "solvers/solver.hpp"
#include "support/shipped_hand.hpp"

using namespace predyn;
using namespace predyn::hand;
using namespace predyn::test_hand;

// ---- grasp optimization (beyond the paper) -----------------------------------------------------

namespace {
/// Solves a shipped grasp problem and checks the solution independently of the grasp terms: contacts
/// on the surface, forces in their friction cones and pushing, the object's equilibrium recomputed
/// from the forces, torques (Eq. 11 by HandStatics) within the limits, and no other contact point inside.
/// `opposition`: the thumb's contact and the fingertips' sit on opposite sides of the cylinder — around its
/// axis, the thumb is at least 120° from the mean direction of the index–little distal contacts.
void check_grasp(const std::string& file, double max_ratio_bound, bool opposition = false) {
  LoadedProblem lp = load_problem_file(kSource + "/problems/hand/" + file, task_terms());
  const auto setups = grasp_setups_of(lp);
  ASSERT_EQ(setups.size(), 1u);
  const auto& setup = setups.front();
  solvers::SolverOptions o = lp.solver;
  o.quiet = true;
  const solvers::SolveResult r = solvers::solve(*lp.problem, o);
  ASSERT_TRUE(solvers::succeeded(r.status)) << file << ": " << r.solver_status;
  const HandModel& h = *setup->hand;
  const ocp::PhaseId ph{setup->phase};
  const VecX q = lp.problem->sample(ph, 0, lp.problem->node_tau(ph, setup->node), r.x);
  for (int j = 0; j < h.nq(); ++j) {
    EXPECT_GE(q[j], h.model().joints[j].q_min - 1e-8);
    EXPECT_LE(q[j], h.model().joints[j].q_max + 1e-8);
  }
  HandStatics st(h);
  st.set_posture(q);
  const GraspObject& obj = setup->object;
  Vec3 force = obj.mass * Vec3(0, 0, -9.81), moment = Vec3::Zero();
  std::vector<Load> loads;
  for (size_t i = 0; i < setup->contacts.size(); ++i) {
    const int c = setup->contacts[i];
    const Vec3 F = r.x.segment<3>(lp.problem->variable_offset(setup->forces[i]));
    const Vec3 x = st.contact_position(c);
    // independent geometry: distance to the sphere centre / cylinder axis, or the box frame coordinates
    const Vec3 d = x - obj.position;
    Vec3 nu;
    if (obj.shape == GraspObject::Shape::Box) {
      const Vec3 local = obj.rotation.transpose() * d;  // in the box frame
      const int f = setup->faces[i], k = f / 2;
      const double sign = f % 2 == 0 ? 1.0 : -1.0;
      EXPECT_NEAR(sign * local[k], obj.half_size[k], 1e-7) << h.contacts()[c].name << " off its face";
      for (int a = 0; a < 3; ++a) {
        if (a == k) continue;
        EXPECT_LE(std::abs(local[a]), obj.half_size[a] + 1e-7) << h.contacts()[c].name << " beyond the face";
      }
      nu = sign * obj.rotation.col(k);
    } else {
      const Vec3 radial = obj.shape == GraspObject::Shape::Sphere ? d : Vec3(d - obj.axis() * obj.axis().dot(d));
      EXPECT_NEAR(radial.norm(), obj.radius, 1e-7) << h.contacts()[c].name;
      nu = radial.normalized();
    }
    const double fn = -F.dot(nu), ft = (F + fn * nu).norm();
    EXPECT_GT(fn, 0.0) << h.contacts()[c].name;
    EXPECT_LE(ft, setup->friction * fn * 1.002 + 1e-6) << h.contacts()[c].name;
    EXPECT_LT(st.contact_normal(c).dot(nu), -std::cos(30 * M_PI / 180) + 1e-7);  // opposed normals
    force += F;
    moment += d.cross(F);
    loads.push_back({h.contacts()[c].joint, h.contacts()[c].local, F, Vec3::Zero()});
  }
  EXPECT_LT(force.norm(), 1e-7);
  EXPECT_LT(moment.norm(), 1e-7);
  if (opposition) {
    ASSERT_EQ(obj.shape, GraspObject::Shape::Cylinder);
    auto around_axis = [&](int c) {
      const Vec3 d = st.contact_position(c) - obj.position;
      return Vec3(d - obj.axis() * obj.axis().dot(d)).normalized();
    };
    Vec3 tips = Vec3::Zero();
    for (const char* n : {"index_distal_contact", "middle_distal_contact", "ring_distal_contact", "little_distal_contact"})
      tips += around_axis(contact(h, n));
    const double angle = std::acos(std::clamp(around_axis(contact(h, "thumb_distal_contact")).dot(tips.normalized()), -1.0, 1.0));
    EXPECT_GT(angle * 180 / M_PI, 120.0) << "the thumb does not oppose the fingertips";
  }
  VecX tau(h.nq());
  st.torques(loads, tau);
  double worst = 0;
  for (int j = 0; j < h.nq(); ++j) {
    EXPECT_LE(tau[j], h.model().joints[j].tau_max + 1e-7);
    EXPECT_GE(tau[j], h.model().joints[j].tau_min - 1e-7);
    worst = std::max(worst, std::abs(tau[j]) / (tau[j] < 0 ? -h.model().joints[j].tau_min : h.model().joints[j].tau_max));
  }
  EXPECT_LT(worst, max_ratio_bound);
  for (int c = 0; c < h.num_contacts(); ++c) {
    if (std::find(setup->contacts.begin(), setup->contacts.end(), c) != setup->contacts.end()) continue;
    // independent: outside iff some box-frame coordinate beyond its half size / radial distance ≥ radius
    const Vec3 d = st.contact_position(c) - obj.position;
    double outside;
    if (obj.shape == GraspObject::Shape::Box) {
      outside = ((obj.rotation.transpose() * d).cwiseAbs() - obj.half_size).maxCoeff();
    } else {
      const Vec3 radial = obj.shape == GraspObject::Shape::Sphere ? d : Vec3(d - obj.axis() * obj.axis().dot(d));
      outside = radial.norm() - obj.radius;
    }
    EXPECT_GE(outside, -1e-7) << h.contacts()[c].name << " penetrates";
  }
}
}  // namespace

TEST(HandGrasp, PinchSphereIsSolvedAndHoldsTheSphere) { check_grasp("pinch_sphere.yaml", 0.2); }
TEST(HandGrasp, PowerGraspCylinderIsAnOppositionGraspThatHoldsTheCylinder) {
  check_grasp("grasp_cylinder.yaml", 0.25, true);
}
TEST(HandGrasp, TripodGraspOfABoxIsSolvedAndHoldsTheBox) { check_grasp("grasp_box.yaml", 0.2); }

TEST(HandGrasp, BoxGeometryFacesExtentsAndSmoothDistance) {
  // a box turned in space: face planes and normals in closed form, the in-face coordinates, and the smooth
  // signed distance bounded by the exact one (max over faces) within s·log 6 from below
  GraspObject box;
  box.shape = GraspObject::Shape::Box;
  box.position = Vec3(0.1, -0.02, 0.03);
  box.half_size = Vec3(0.02, 0.01, 0.015);
  box.rotation = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (int t = 0; t < 200; ++t) {
    const Vec3 local(u(rng), u(rng), u(rng));
    const Vec3 x = box.position + box.rotation * local;
    const double exact = (local.cwiseAbs() - box.half_size).maxCoeff();
    Vec3 g;
    Mat3 D;
    const double smooth = box.distance(x, g, D);
    EXPECT_LE(smooth, exact + 1e-15);
    EXPECT_GE(smooth, exact - box.smoothing * std::log(6.0) - 1e-15);
    for (int f = 0; f < 6; ++f) {
      Vec3 n;
      const int k = f / 2;
      const double sign = f % 2 == 0 ? 1.0 : -1.0;
      EXPECT_NEAR(box.face_distance(f, x, n), sign * local[k] - box.half_size[k], 1e-15);
      EXPECT_LT((n - sign * box.rotation.col(k)).norm(), 1e-15);
      double e[2];
      Vec3 ge[2];
      ASSERT_EQ(box.extent(f, x, e, ge), 2);
      for (int i = 0; i < 2; ++i) {
        const int a = (k + 1 + i) % 3;
        EXPECT_NEAR(e[i], local[a], 1e-15);
        EXPECT_EQ(box.extent_limit(f, i), box.half_size[a]);
      }
    }
  }
  EXPECT_EQ(box_face_index("-z"), 5);
  EXPECT_EQ(box_face_index("z"), -1);
  EXPECT_STREQ(box_face_name(2), "+y");
}

// ---- Ferrari–Canny ε ------------------------------------------------------------------------------

namespace {
/// Independent oracle: ε by exhaustive facet enumeration — every d-subset whose hyperplane aᵀw = 1 has all
/// wrenches on one side is a facet at distance 1/|a| (origin strictly inside assumed).
double epsilon_by_facet_enumeration(const MatX& W) {
  const int d = static_cast<int>(W.rows()), m = static_cast<int>(W.cols());
  std::vector<int> pick(d);
  for (int i = 0; i < d; ++i) pick[i] = i;
  double best = std::numeric_limits<double>::infinity();
  MatX S(d, d);
  while (true) {
    for (int i = 0; i < d; ++i) S.col(i) = W.col(pick[i]);
    Eigen::FullPivLU<MatX> lu(S.transpose());
    if (lu.isInvertible()) {
      const VecX a = lu.solve(VecX::Ones(d));
      if ((W.transpose() * a).maxCoeff() <= 1.0 + 1e-9) best = std::min(best, 1.0 / a.norm());
    }
    int i = d - 1;
    while (i >= 0 && pick[i] == m - d + i) --i;
    if (i < 0) break;
    ++pick[i];
    for (int k = i + 1; k < d; ++k) pick[k] = pick[k - 1] + 1;
  }
  return best;
}
}  // namespace

TEST(FerrariCanny, ClosedFormPolytopes) {
  // regular n-gon of circumradius R: inradius R cos(π/n)
  for (int n : {3, 5, 8, 17}) {
    MatX W(2, n);
    for (int i = 0; i < n; ++i) W.col(i) << 2.0 * std::cos(0.3 + 2 * M_PI * i / n), 2.0 * std::sin(0.3 + 2 * M_PI * i / n);
    EXPECT_NEAR(ferrari_canny_epsilon(W).epsilon, 2.0 * std::cos(M_PI / n), 1e-12) << n;
  }
  // 6-D cross-polytope conv{±e_k}: 1/√6; 6-D cube {±1}⁶: 1 (a cube of side 2 shifted by c has inradius 1 − |c|∞)
  MatX cross(6, 12);
  cross << MatX::Identity(6, 6), -MatX::Identity(6, 6);
  EXPECT_NEAR(ferrari_canny_epsilon(cross).epsilon, 1.0 / std::sqrt(6.0), 1e-12);
  MatX cube(6, 64);
  for (int v = 0; v < 64; ++v)
    for (int k = 0; k < 6; ++k) cube(k, v) = ((v >> k) & 1 ? 1.0 : -1.0) + (k == 2 ? 0.25 : 0.0);
  EXPECT_NEAR(ferrari_canny_epsilon(cube).epsilon, 0.75, 1e-12);
  // flat hulls and the origin outside: ε = 0
  EXPECT_EQ(ferrari_canny_epsilon(cross.topRows(5).leftCols(5)).epsilon, 0.0);
  MatX shifted = cross;
  shifted.row(0).array() += 1.5;
  EXPECT_EQ(ferrari_canny_epsilon(shifted).epsilon, 0.0);
}

TEST(FerrariCanny, FrictionlessOrTwoPointGraspsHaveNoClosure) {
  // frictionless contacts on a sphere: every normal passes through the centre, no moment at all (rank 3);
  // a frictional pinch: no moment about the line through the two contacts (rank 5)
  std::vector<Vec3> x, n;
  for (const Vec3& d : {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)}) {
    x.push_back(0.02 * d);
    n.push_back(-d);
  }
  const EpsilonReport frictionless = ferrari_canny_epsilon(friction_cone_wrenches(x, n, Vec3::Zero(), 0.0, 0.02, 4));
  EXPECT_EQ(frictionless.epsilon, 0.0);
  EXPECT_EQ(frictionless.rank, 3);
  const std::vector<Vec3> px{x[0], x[1]}, pn{n[0], n[1]};
  const EpsilonReport pinch = ferrari_canny_epsilon(friction_cone_wrenches(px, pn, Vec3::Zero(), 0.6, 0.02));
  EXPECT_EQ(pinch.epsilon, 0.0);
  EXPECT_EQ(pinch.rank, 5);
  EXPECT_NEAR(std::abs(pinch.direction[3]), 1.0, 1e-9);  // the missing wrench: a moment about x
}

TEST(FerrariCanny, MatchesFacetEnumerationOnFrictionalGrasps) {
  // three or four frictional contacts around a sphere (4-edge pyramids: 12 or 16 wrenches; 8 edges: 24), with
  // a closed form check of the wrench set itself: each edge has unit normal part and tangential part μ
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<Vec3> x, n;
    const int nc = trial < 2 || trial == 5 ? 3 : 4, edges = trial == 5 ? 8 : 4;
    for (int i = 0; i < nc; ++i) {
      Vec3 d = Vec3(std::cos(2 * M_PI * i / nc), std::sin(2 * M_PI * i / nc), 0.3 * g(rng)).normalized();
      x.push_back(0.03 * d);
      n.push_back(-d);
    }
    const double mu = 0.5 + 0.2 * trial;
    const MatX W = friction_cone_wrenches(x, n, Vec3(0.001, 0, 0), mu, 0.03, edges);
    for (int c = 0; c < W.cols(); ++c) {
      const Vec3 f = W.block<3, 1>(0, c), ni = n[c / edges];
      EXPECT_NEAR(f.dot(ni), 1.0, 1e-12);
      EXPECT_NEAR((f - ni).norm(), mu, 1e-12);
    }
    const EpsilonReport rep = ferrari_canny_epsilon(W);
    const double exact = epsilon_by_facet_enumeration(W);
    ASSERT_TRUE(std::isfinite(exact));
    EXPECT_TRUE(rep.force_closure);
    EXPECT_NEAR(rep.epsilon, exact, 1e-9 * std::max(1.0, exact)) << "trial " << trial;
  }
}

TEST(HandGrasp, BadGraspTermsNameTheOffendingNode) {
  const std::string base = std::string("model: ") + PREDYN_MODELS_DIR + "/hand_25dof.yaml\n" +
                           "phases:\n  - name: hold\n    duration: 1\n    from_model: true\n"
                           "    parametrization: {type: bspline, degree: 1, control_points: 2, nodes: 2, quadrature: trapezoidal}\n"
                           "terms:\n  - type: hand_grasp\n    phase: hold\n    where: start\n    parameters:\n"
                           "      object: {shape: sphere, radius: 0.01, mass: 0.02, position: [0.09, 0.01, -0.06]}\n";
  auto err = [&](const std::string& extra) {
    return error_of([&] { load_problem_from_string(base + extra, kSource + "/problems/hand/g.yaml", task_terms()); });
  };
  EXPECT_NE(err("      contacts: [thumb_distal_contact, index_nail]\n").find("g.yaml:13:40: term 'hand_grasp' (hand_grasp): contacts: unknown hand contact 'index_nail'"),
            std::string::npos)
      << err("      contacts: [thumb_distal_contact, index_nail]\n");
  EXPECT_NE(err("      contacts: [thumb_distal_contact]\n      friction: -1\n").find("friction: expected mu > 0"), std::string::npos);
  EXPECT_NE(err("      contacts: [thumb_distal_contact]\n      objective: fastest\n").find("objective: expected squares or minmax"),
            std::string::npos);
  EXPECT_EQ(err("      contacts: [thumb_distal_contact, index_distal_contact]\n"), "no error");
  // boxes: every contact needs its face, faces only on boxes, a valid face name, a proper size
  const std::string box_base = base.substr(0, base.find("      object:")) +
                               "      object: {shape: box, size: [0.03, 0.02, 0.02], mass: 0.05, position: [0.1, 0.02, -0.06]}\n";
  auto box_err = [&](const std::string& extra) {
    return error_of([&] { load_problem_from_string(box_base + extra, kSource + "/problems/hand/g.yaml", task_terms()); });
  };
  EXPECT_NE(box_err("      contacts: [thumb_distal_contact]\n").find("g.yaml:13:18: term 'hand_grasp' (hand_grasp): contacts: "
                                                                     "'thumb_distal_contact' on a box needs its face"),
            std::string::npos)
      << box_err("      contacts: [thumb_distal_contact]\n");
  EXPECT_NE(box_err("      contacts: [{contact: thumb_distal_contact, face: top}]\n").find("face 'top': expected +x, -x, +y, -y, +z or -z"),
            std::string::npos);
  EXPECT_EQ(box_err("      contacts: [{contact: thumb_distal_contact, face: -x}, {contact: index_distal_contact, face: +x}]\n"),
            "no error");
  EXPECT_NE(err("      contacts: [{contact: thumb_distal_contact, face: +x}]\n").find("a face is only for a box object"),
            std::string::npos);
  const std::string flat = box_base.substr(0, box_base.find("      object:")) +
                           "      object: {shape: box, size: [0.03, 0, 0.02], mass: 0.05, position: [0.1, 0.02, -0.06]}\n"
                           "      contacts: [{contact: thumb_distal_contact, face: -x}]\n";
  EXPECT_NE(error_of([&] { load_problem_from_string(flat, kSource + "/problems/hand/g.yaml", task_terms()); })
                .find("box size: expected three lengths > 0, got [0.03, 0, 0.02]"),
            std::string::npos);
}
