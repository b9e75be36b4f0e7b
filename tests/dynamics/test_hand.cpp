// Hand biomechanics (Santos paper Eq. 9–16): the 25-DOF model, contact loads → joint torques
// against closed forms, the paper's two examples, torques → forces round trips, singular postures,
// least squares / NNLS, derivatives through the one derivative checker, and bad input files.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <functional>
#include <map>
#include <random>
#include <stdexcept>

#include "dynamics/hand/hand.hpp"
#include "dynamics/hand/hand_io.hpp"
#include "dynamics/lagrangian.hpp"
#include "dynamics/points.hpp"
#include "ocp/derivative_checker.hpp"
#include "support/shipped_hand.hpp"

using namespace predyn;
using namespace predyn::hand;
using namespace predyn::test_hand;

namespace {

/// Distance between the world axis points of two joints at q = 0 (bone length).
double bone_length(const HandModel& h, const std::string& from, const std::string& to) {
  HandStatics st(h);
  const Model& m = h.model();
  const int a = joint(h, to), b = joint(h, from);
  auto axis_point = [&](int j) -> Vec3 {
    const Mat4 Ap = m.joints[j].parent < 0 ? Mat4::Identity() : st.data().A[m.joints[j].parent];
    return (Ap * m.joints[j].origin).block<3, 1>(0, 3);
  };
  return (axis_point(a) - axis_point(b)).norm();
}

}  // namespace

// ---- the model ---------------------------------------------------------------------------------

TEST(HandModel, Has25DofGroupedAsThePaper) {
  const HandModel& h = shipped_hand();
  ASSERT_EQ(h.nq(), 25);
  std::map<std::string, int> count;
  for (int j = 0; j < h.nq(); ++j) ++count[h.finger_names()[h.finger_of_joint(j)]];
  EXPECT_EQ(count["wrist"], 2);
  EXPECT_EQ(count["thumb"], 5);
  EXPECT_EQ(count["index"], 4);
  EXPECT_EQ(count["middle"], 4);
  EXPECT_EQ(count["ring"], 5);
  EXPECT_EQ(count["little"], 5);
  EXPECT_EQ(h.num_contacts(), 18);  // palm + 3 thumb + 3 + 3 + 4 + 4
  EXPECT_TRUE(h.one_contact_per_link());
}

TEST(HandModel, PhalanxLengthsAreThePublishedOnes) {
  const HandModel& h = shipped_hand();
  // MoBL / MyoHand values (mm): proximal / middle / distal.
  const std::map<std::string, std::array<double, 3>> L = {
      {"index", {42.6, 25.1, 18.1}}, {"middle", {44.7, 29.1, 19.1}}, {"ring", {40.4, 24.9, 18.1}}, {"little", {36.1, 21.0, 17.3}}};
  for (const auto& [f, l] : L) {
    EXPECT_NEAR(bone_length(h, f + "_mcp_flexion", f + "_pip_flexion") * 1000, l[0], 1e-9) << f;
    EXPECT_NEAR(bone_length(h, f + "_pip_flexion", f + "_dip_flexion") * 1000, l[1], 1e-9) << f;
    // the distal phalanx ends at the tip marker (frame origin of the DIP joint)
    HandStatics st(h);
    const int dip = joint(h, f + "_dip_flexion");
    const Model& m = h.model();
    const Vec3 axis = (st.data().A[m.joints[dip].parent] * m.joints[dip].origin).block<3, 1>(0, 3);
    EXPECT_NEAR((st.data().A[dip].block<3, 1>(0, 3) - axis).norm() * 1000, l[2], 1e-9) << f;
  }
  EXPECT_NEAR(bone_length(h, "thumb_mcp_flexion", "thumb_ip_flexion") * 1000, 31.1, 1e-9);
}

TEST(HandModel, ContactsSitMidBoneOnThePalmarSide) {
  const HandModel& h = shipped_hand();
  HandStatics st(h);  // q = 0: palm faces −z
  for (int c = 0; c < h.num_contacts(); ++c) {
    const Vec3 n = st.contact_normal(c);
    EXPECT_NEAR(n.norm(), 1.0, 1e-12);
    if (h.finger_names()[h.finger_of_contact(c)] != "thumb") {
      EXPECT_NEAR(n.z(), -1.0, 1e-12) << h.contacts()[c].name;
    }
    // outward: the contact lies on the side of the bone's axis its normal points to
    const Contact& ct = h.contacts()[c];
    EXPECT_GE(ct.local.dot(ct.normal), 0.005) << ct.name;  // at least 5 mm out from the bone axis
  }
}

// ---- forces → torques (Eq. 9–11) ----------------------------------------------------------------

TEST(HandStatics, NormalForcesOnAFingerMatchThePlanarClosedForm) {
  // For a finger in its flexion plane with normal forces f at mid-bone, the lever arm of the distal
  // contact about the DIP is L3/2, about the PIP L2 cos(q_dip) + L3/2, about the MCP
  // L1 cos(q_pip + q_dip) + L2 cos(q_dip) + L3/2 — whatever the abduction, wrist and palm offsets.
  const HandModel& h = shipped_hand();
  HandStatics st(h);
  const double L1 = 0.0447, L2 = 0.0291, L3 = 0.0191;
  const double qm = 0.4, qp = 0.9, qd = 0.5;
  VecX q = deg_posture(h, {{"middle_mcp_abduction", 7}, {"wrist_flexion", 20}, {"wrist_deviation", -10}});
  q[joint(h, "middle_mcp_flexion")] = qm;
  q[joint(h, "middle_pip_flexion")] = qp;
  q[joint(h, "middle_dip_flexion")] = qd;
  st.set_posture(q);
  const double f = 2.0;
  const int c = contact(h, "middle_distal_contact");
  VecX tau(h.nq());
  st.torques({{h.contacts()[c].joint, h.contacts()[c].local, f * st.contact_normal(c), Vec3::Zero()}}, tau);
  EXPECT_NEAR(tau[joint(h, "middle_dip_flexion")], f * L3 / 2, 1e-14);
  EXPECT_NEAR(tau[joint(h, "middle_pip_flexion")], f * (L2 * std::cos(qd) + L3 / 2), 1e-14);
  EXPECT_NEAR(tau[joint(h, "middle_mcp_flexion")], f * (L1 * std::cos(qp + qd) + L2 * std::cos(qd) + L3 / 2), 1e-14);
  EXPECT_NEAR(tau[joint(h, "middle_mcp_abduction")], 0.0, 1e-14);  // the force lies in the plane of its axis
  for (int j = 0; j < h.nq(); ++j)                                 // no other finger feels it
    if (h.finger_of_joint(j) != h.finger_of_contact(c) && h.finger_names()[h.finger_of_joint(j)] != "wrist") {
      EXPECT_EQ(tau[j], 0.0) << h.model().joints[j].name;
    }
}

TEST(HandStatics, ArbitraryLoadsAnywhereMatchVirtualWork) {
  // Eq. 11 with several forces and moments at arbitrary points of arbitrary links against an
  // independent path: virtual work τ_i = Σ F·∂x/∂q_i + n·∂θ/∂q_i with ∂x/∂q by the checker's central
  // differences of point positions, and the moment part from the joint axes.
  const HandModel& h = shipped_hand();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  HandStatics st(h);
  for (int trial = 0; trial < 5; ++trial) {
    const VecX q = random_posture(h, rng);
    st.set_posture(q);
    std::vector<Load> loads;
    for (int k = 0; k < 6; ++k) {
      const int j = std::uniform_int_distribution<int>(0, h.nq() - 1)(rng);
      loads.push_back({j, Vec3(u(rng), u(rng), u(rng)) * 0.02, Vec3(u(rng), u(rng), u(rng)) * 3, Vec3::Zero()});
    }
    VecX tau(h.nq());
    st.torques(loads, tau);
    VecX expect = VecX::Zero(h.nq());
    for (const Load& l : loads) {
      DifferentiableFunction x_of_q{"x(q)", h.nq(), 3, {}, {}, {}, {}};
      Data d(h.model());
      x_of_q.value = [&](const VecX& qq, VecX& x) {
        forward_kinematics(h.model(), d, qq);
        const Vec3 p = point_position(d, l.joint, l.local);
        for (int i = 0; i < 3; ++i) x[i] = p[i];
      };
      const MatX Jfd = finite_difference_jacobian(x_of_q, q);
      expect += Jfd.transpose() * l.force;
    }
    EXPECT_LT((tau - expect).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
    // moments: τ_i = n · ω_i for every revolute ancestor
    const Vec3 n(0.3, -0.2, 0.1);
    const int j = joint(h, "thumb_ip_flexion");
    st.torques({{j, Vec3::Zero(), Vec3::Zero(), n}}, tau);
    for (int k = 0; k < h.nq(); ++k) {
      const Mat4& Z = st.data().Z[k];
      const double want = h.model().is_ancestor_or_self(k, j) ? n.dot(Vec3(Z(2, 1), Z(0, 2), Z(1, 0))) : 0.0;
      EXPECT_NEAR(tau[k], want, 1e-15);
    }
  }
}

TEST(HandStatics, PaperFig22TwoNewtonsOnEveryLink) {
  // The paper's first example: 2 N normal to every finger segment of a grasp posture. Per finger the DIP
  // (IP) torque is 2 N · L3/2 exactly, PIP adds the middle contact, MCP the proximal one — closed forms.
  const HandModel& h = shipped_hand();
  HandStatics st(h);
  st.set_posture(read_posture(kGraspPosture, h));
  const auto loads = read_loads(kSource + "/problems/hand/paper_fig22_loads.yaml", st);
  EXPECT_EQ(loads.size(), 17u);  // every contact but the palm
  VecX tau(h.nq());
  st.torques(loads, tau);
  const VecX& q = st.posture();
  const std::map<std::string, std::array<double, 3>> L = {
      {"index", {0.0426, 0.0251, 0.0181}}, {"middle", {0.0447, 0.0291, 0.0191}}, {"ring", {0.0404, 0.0249, 0.0181}}, {"little", {0.0361, 0.0210, 0.0173}}};
  for (const auto& [f, l] : L) {
    const double qp = q[joint(h, f + "_pip_flexion")], qd = q[joint(h, f + "_dip_flexion")];
    EXPECT_NEAR(tau[joint(h, f + "_dip_flexion")], 2.0 * l[2] / 2, 1e-14) << f;
    EXPECT_NEAR(tau[joint(h, f + "_pip_flexion")], 2.0 * (l[1] / 2 + l[1] * std::cos(qd) + l[2] / 2), 1e-14) << f;
    EXPECT_NEAR(tau[joint(h, f + "_mcp_flexion")],
                2.0 * (l[0] / 2 + l[0] * std::cos(qp) + l[1] / 2 + l[0] * std::cos(qp + qd) + l[1] * std::cos(qd) + l[2] / 2),
                1e-14)
        << f;
    EXPECT_NEAR(tau[joint(h, f + "_mcp_abduction")], 0.0, 1e-14) << f;
    EXPECT_GT(tau[joint(h, f + "_mcp_flexion")], tau[joint(h, f + "_pip_flexion")]);  // the shape of Fig. 22
  }
  EXPECT_NEAR(tau[joint(h, "thumb_ip_flexion")], 2.0 * 0.0237 / 2, 1e-14);
}

// ---- torques → forces (Eq. 12–16) ----------------------------------------------------------------

TEST(HandStatics, PaperFig24ForcesComeBackExactly) {
  // The paper's second example: the torques of per-finger forces 3.5, 4.0, 2.5, 3.0, 2.5 N (thumb, index,
  // middle, ring, little) give back exactly those forces by the distal-to-proximal recursion.
  const HandModel& h = shipped_hand();
  HandStatics st(h);
  st.set_posture(read_posture(kGraspPosture, h));
  VecX tau(h.nq());
  st.torques(read_loads(kSource + "/problems/hand/paper_finger_forces.yaml", st), tau);
  VecX f(h.num_contacts());
  const RecursionReport rep = st.normal_forces_from_torques(tau, f);
  ASSERT_FALSE(rep.singular);
  EXPECT_TRUE(rep.reproducible);
  const std::map<std::string, double> want = {{"thumb", 3.5}, {"index", 4.0}, {"middle", 2.5}, {"ring", 3.0}, {"little", 2.5}, {"wrist", 0.0}};
  for (int c = 0; c < h.num_contacts(); ++c)
    EXPECT_NEAR(f[c], want.at(h.finger_names()[h.finger_of_contact(c)]), 1e-10) << h.contacts()[c].name;
}

TEST(HandStatics, RoundTripOnRandomPosturesTo1em10) {
  const HandModel& h = shipped_hand();
  HandStatics st(h);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> mag(0.0, 10.0);
  VecX f(h.num_contacts()), back(h.num_contacts()), tau(h.nq());
  ForceRecovery ls(h, [&] {
    std::vector<RecoveryContact> v;
    for (const auto& c : h.contacts()) v.push_back({c.joint, c.local, c.normal, ContactModel::Normal, c.name});
    return v;
  }());
  VecX x(ls.num_unknowns());
  for (int trial = 0; trial < 50; ++trial) {
    st.set_posture(random_posture(h, rng));
    for (int c = 0; c < f.size(); ++c) f[c] = mag(rng);
    st.torques_of_normal_forces(f, tau);
    // same torques through Eq. 11 with explicit load vectors (a second code path for B)
    std::vector<Load> loads;
    for (int c = 0; c < f.size(); ++c)
      loads.push_back({h.contacts()[c].joint, h.contacts()[c].local, f[c] * st.contact_normal(c), Vec3::Zero()});
    VecX tau2(h.nq());
    st.torques(loads, tau2);
    ASSERT_LT((tau - tau2).cwiseAbs().maxCoeff(), 1e-13);
    const RecursionReport rep = st.normal_forces_from_torques(tau, back);
    ASSERT_FALSE(rep.singular);
    EXPECT_TRUE(rep.reproducible);
    EXPECT_LT((back - f).cwiseAbs().maxCoeff(), 1e-10) << "trial " << trial;
    const RecoveryReport lrep = ls.solve(st, tau, x);  // the SVD path agrees
    EXPECT_TRUE(lrep.determined && lrep.reproducible);
    EXPECT_LT((x - f).cwiseAbs().maxCoeff(), 1e-10) << "trial " << trial;
  }
}

TEST(HandStatics, AbductionTorqueIsReportedAsNotReproducible) {
  // Normal forces cannot make an MCP abduction torque: the recursion says so and names the joint.
  const HandModel& h = shipped_hand();
  HandStatics st(h);
  st.set_posture(read_posture(kGraspPosture, h));
  VecX tau(h.nq()), f = VecX::Constant(h.num_contacts(), 1.5);
  st.torques_of_normal_forces(f, tau);
  tau[joint(h, "index_mcp_abduction")] += 0.05;
  const RecursionReport rep = st.normal_forces_from_torques(tau, f);
  EXPECT_FALSE(rep.singular);
  EXPECT_FALSE(rep.reproducible);
  EXPECT_EQ(rep.worst_joint, joint(h, "index_mcp_abduction"));
  EXPECT_NEAR(rep.residual_norm, 0.05, 1e-12);
}

TEST(HandStatics, ZeroLeverArmIsDetectedNotDividedBy) {
  // A contact on a joint's own axis (the zero-length abduction link) has no lever arm about its joint.
  const HandModel& base = shipped_hand();
  Model m = base.model();
  std::vector<int> jf(base.nq());
  for (int j = 0; j < base.nq(); ++j) jf[j] = base.finger_of_joint(j);
  std::vector<Contact> cs = base.contacts();
  cs.push_back({"on_axis", m.joint_index("index_mcp_abduction"), Vec3::Zero(), Vec3(0, 0, -1)});
  const HandModel h(m, base.finger_names(), jf, cs);
  HandStatics st(h);
  st.set_posture(read_posture(kGraspPosture, h));
  VecX tau = VecX::Constant(h.nq(), 0.1), f(h.num_contacts());
  const RecursionReport rep = st.normal_forces_from_torques(tau, f);
  EXPECT_TRUE(rep.singular);
  EXPECT_EQ(h.contacts()[rep.singular_contact].name, "on_axis");
  EXPECT_LT(rep.smallest_pivot, 1e-12);
  EXPECT_FALSE(rep.reproducible);
  EXPECT_TRUE(std::isnan(f[h.num_contacts() - 1]));
  for (int c = 0; c < h.num_contacts(); ++c) EXPECT_FALSE(std::isinf(f[c]));
}

TEST(ForceRecovery, StraightFingerTipForceIsSingular) {
  // A 3-D force at the fingertip (the tip marker, on the line of the bone axes) from the index torques:
  // unique on a bent finger, rank 2 on a straight one (the force along the finger makes no torque) —
  // reported, minimum-norm, never divided through. (The palmar contact points sit r = 7 mm off that
  // line, so there the axial force has a small lever arm: ill-conditioned, not singular.)
  const HandModel& h = shipped_hand();
  HandStatics st(h);
  const int tip_point = h.model().point_index("index_tip");
  ASSERT_GE(tip_point, 0);
  struct {
    int joint;
    Vec3 local;
  } tip{h.model().points[tip_point].joint, h.model().points[tip_point].position};
  // the paper's per-finger problem: match the index joints' torques (with the wrist rows the axial force
  // would be seen through the wrist's lever arm)
  RecoveryOptions opt;
  for (int j = 0; j < h.nq(); ++j)
    if (h.finger_names()[h.finger_of_joint(j)] == "index") opt.joints.push_back(j);
  ForceRecovery rec(h, {{tip.joint, tip.local, Vec3::UnitZ(), ContactModel::Force, "tip"}}, opt);
  const Vec3 F(0.5, -0.3, -2.0);
  VecX tau(h.nq()), x(3);
  // bent
  st.set_posture(deg_posture(h, {{"index_mcp_flexion", 30}, {"index_pip_flexion", 40}, {"index_dip_flexion", 20}, {"index_mcp_abduction", 5}}));
  st.torques({{tip.joint, tip.local, F, Vec3::Zero()}}, tau);
  RecoveryReport rep = rec.solve(st, tau, x);
  EXPECT_TRUE(rep.determined);
  EXPECT_TRUE(rep.reproducible);
  EXPECT_LT((x - F).cwiseAbs().maxCoeff(), 1e-10);
  // straight (all flexions 0): singular
  st.set_posture(VecX::Zero(h.nq()));
  st.torques({{tip.joint, tip.local, F, Vec3::Zero()}}, tau);
  rep = rec.solve(st, tau, x);
  EXPECT_EQ(rep.rank, 2);
  EXPECT_FALSE(rep.determined);
  EXPECT_LT(rep.sigma_min, 1e-12 * rep.sigma_max);
  EXPECT_TRUE(rep.reproducible);  // torques made by a force are reproduced by the minimum-norm one
  EXPECT_TRUE(x.allFinite());
  // the unobservable part is the component along the finger (world x, rotated by the 4 deg ray yaw)
  const Vec3 axis = st.data().A[joint(h, "index_dip_flexion")].block<3, 1>(0, 0);
  EXPECT_LT(((x - F) - (x - F).dot(axis) * axis).norm(), 1e-10);
  EXPECT_NEAR(x.dot(axis), 0.0, 1e-10);
}

TEST(ForceRecovery, NonNegativeLeastSquares) {
  const HandModel& h = shipped_hand();
  HandStatics st(h);
  st.set_posture(read_posture(kGraspPosture, h));
  // More unknowns than the finger has joints: two normal contacts per index bone.
  std::vector<RecoveryContact> cs;
  for (const char* n : {"index_proximal_contact", "index_middle_contact", "index_distal_contact"}) {
    const Contact& c = h.contacts()[contact(h, n)];
    cs.push_back({c.joint, c.local, c.normal, ContactModel::Normal, n});
    cs.push_back({c.joint, c.local + Vec3(-0.004, 0, 0), c.normal, ContactModel::Normal, std::string(n) + "_b"});
  }
  RecoveryOptions opt;
  opt.nonnegative = true;
  ForceRecovery rec(h, cs, opt);
  EXPECT_THROW(ForceRecovery(h, {{cs[0].joint, cs[0].local, cs[0].normal, ContactModel::Force, "x"}}, opt),
               std::invalid_argument);
  VecX x(6), tau(h.nq());
  VecX f_true(6);
  f_true << 1.0, 0.5, 2.0, 0.0, 1.5, 0.7;
  // build τ = B f_true through the map
  tau = rec.contact_map(st) * f_true;
  RecoveryReport rep = rec.solve(st, tau, x);
  EXPECT_TRUE(rep.nonnegative && rep.nnls_converged);
  EXPECT_FALSE(rep.determined);  // 6 unknowns, 3 independent torques
  EXPECT_TRUE(rep.reproducible);
  EXPECT_GE(x.minCoeff(), 0.0);
  // torques that would need a pulling force: best non-negative fit, KKT conditions hold
  tau.setZero();
  tau[joint(h, "index_dip_flexion")] = -0.05;
  tau[joint(h, "index_pip_flexion")] = 0.1;
  rep = rec.solve(st, tau, x);
  EXPECT_TRUE(rep.nnls_converged);
  EXPECT_FALSE(rep.reproducible);
  const MatX& B = rec.contact_map(st);
  const VecX w = B.transpose() * (tau - B * x);  // ≤ 0 where x = 0, = 0 where x > 0
  for (int i = 0; i < 6; ++i) {
    EXPECT_GE(x[i], 0.0);
    if (x[i] > 0) {
      EXPECT_NEAR(w[i], 0.0, 1e-12);
    } else {
      EXPECT_LE(w[i], 1e-12);
    }
  }
}

TEST(ForceRecovery, WrenchAtOneContactPerFinger) {
  const HandModel& h = shipped_hand();
  HandStatics st(h);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1, 1);
  // A full wrench (6 unknowns) on the thumb's distal link from the 5 thumb joints: under-determined.
  const Contact& c = h.contacts()[contact(h, "thumb_distal_contact")];
  RecoveryOptions opt;
  for (int j = 0; j < h.nq(); ++j)
    if (h.finger_names()[h.finger_of_joint(j)] == "thumb") opt.joints.push_back(j);
  ForceRecovery rec(h, {{c.joint, c.local, c.normal, ContactModel::Wrench, "thumb"}}, opt);
  st.set_posture(random_posture(h, rng));
  const Vec3 F(u(rng), u(rng), u(rng)), M = Vec3(u(rng), u(rng), u(rng)) * 0.01;
  VecX tau(h.nq()), x(6);
  st.torques({{c.joint, c.local, F, M}}, tau);
  const RecoveryReport rep = rec.solve(st, tau, x);
  EXPECT_EQ(rep.rank, 5);
  EXPECT_FALSE(rep.determined);
  EXPECT_TRUE(rep.reproducible);
  VecX tau_back(h.nq());
  st.torques({{c.joint, c.local, x.head<3>(), x.tail<3>()}}, tau_back);
  for (int j : opt.joints) EXPECT_NEAR(tau_back[j], tau[j], 1e-12);
  // with the wrist rows as well, 7 torques determine the 6 wrench components
  ForceRecovery all(h, {{c.joint, c.local, c.normal, ContactModel::Wrench, "thumb"}});
  const RecoveryReport rep_all = all.solve(st, tau, x);
  EXPECT_TRUE(rep_all.determined && rep_all.reproducible);
  EXPECT_LT((x.head<3>() - F).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((x.tail<3>() - M).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(ForceRecovery, FingerBlockPathEqualsTheWholeMapSvd) {
  // The per-finger block elimination against one SVD of the whole map (an independent code path): the same
  // minimum-norm least-squares forces, rank and residual, on random postures, every contact model, random
  // (not reproducible) torques, the per-finger row masks, and the straight (singular) fingers.
  const HandModel& h = shipped_hand();
  std::mt19937 rng(21);
  std::normal_distribution<double> g;
  for (ContactModel model : {ContactModel::Normal, ContactModel::Force, ContactModel::Wrench}) {
    std::vector<RecoveryContact> cs;
    for (const auto& c : h.contacts())
      if (model != ContactModel::Wrench || c.name.find("distal") != std::string::npos || c.name == "palm_contact")
        cs.push_back({c.joint, c.local, c.normal, model, c.name});
    for (int mask = 0; mask < 2; ++mask) {
      RecoveryOptions blocks, svd;
      svd.finger_blocks = false;
      if (mask)
        for (int j = 0; j < h.nq(); ++j)
          if (h.finger_names()[h.finger_of_joint(j)] != "wrist") blocks.joints.push_back(j), svd.joints.push_back(j);
      ForceRecovery fast(h, cs, blocks), ref(h, cs, svd);
      HandStatics st(h);
      for (int trial = 0; trial < 8; ++trial) {
        VecX q = random_posture(h, rng);
        if (trial == 0) q.setZero();  // every finger straight: rank deficient
        st.set_posture(q);
        VecX tau(h.nq());
        for (int j = 0; j < h.nq(); ++j) tau[j] = g(rng);
        VecX xf(fast.num_unknowns()), xr(ref.num_unknowns());
        const RecoveryReport rf = fast.solve(st, tau, xf), rr = ref.solve(st, tau, xr);
        const std::string what = fmt::format("model {} mask {} trial {}", static_cast<int>(model), mask, trial);
        EXPECT_EQ(rf.rank, rr.rank) << what;
        EXPECT_EQ(rf.determined, rr.determined) << what;
        EXPECT_LT((xf - xr).norm(), 1e-8 * std::max(1.0, xr.norm())) << what;
        EXPECT_NEAR(rf.residual_norm, rr.residual_norm, 1e-9 * std::max(1.0, tau.norm())) << what;
        EXPECT_TRUE(rr.sigma_exact);
        EXPECT_FALSE(rf.sigma_exact);
        if (rr.determined) {
          EXPECT_GT(rf.sigma_min, 0.0) << what;
        } else {
          EXPECT_LE(rf.sigma_min, 1e-9 * rf.sigma_max) << what;
        }
      }
    }
  }
}

// ---- derivatives through the one checker ----------------------------------------------------------

TEST(HandDerivatives, ContactMapIsTheJacobianOfContactPositions) {
  // Force-model columns of the contact map are ∂x_c/∂q (transposed): check them, with their sparsity
  // (only the contact's ancestors), against the derivative checker.
  const HandModel& h = shipped_hand();
  std::vector<RecoveryContact> cs;
  for (const auto& c : h.contacts()) cs.push_back({c.joint, c.local, c.normal, ContactModel::Force, c.name});
  const int nc = static_cast<int>(cs.size());
  HandStatics st(h);
  ForceRecovery rec(h, cs);
  Data d(h.model());
  DifferentiableFunction f;
  f.name = "hand contact positions";
  f.nx = h.nq();
  f.nf = 3 * nc;
  f.value = [&](const VecX& q, VecX& y) {
    forward_kinematics(h.model(), d, q);
    for (int c = 0; c < nc; ++c) y.segment<3>(3 * c) = point_position(d, cs[c].joint, cs[c].local);
  };
  f.jacobian = [&](const VecX& q, MatX& J) {
    st.set_posture(q);
    J = rec.contact_map(st).transpose();
  };
  f.pattern = Pattern::Constant(f.nf, f.nx, false);
  for (int c = 0; c < nc; ++c)
    for (int k = 0; k < h.nq(); ++k)
      if (h.model().is_ancestor_or_self(k, cs[c].joint)) f.pattern.block(3 * c, k, 3, 1).setConstant(true);
  std::mt19937 rng(4);
  for (int trial = 0; trial < 5; ++trial) {
    const auto reports = check_derivatives(f, random_posture(h, rng));
    for (const auto& r : reports) EXPECT_TRUE(r.passed()) << format_reports(reports);
  }
}

TEST(HandDerivatives, TorquesOfNormalForcesInPostureAndForces) {
  // τ(q, f) = B(q) f: ∂/∂f = B and ∂/∂q from add_external_force_derivative, both checked.
  const HandModel& h = shipped_hand();
  const int nq = h.nq(), nc = h.num_contacts();
  HandStatics st(h);
  DifferentiableFunction fn;
  fn.name = "hand tau(q, f)";
  fn.nx = nq + nc;
  fn.nf = nq;
  fn.column_blocks = {{"q", nq}, {"f", nc}};
  fn.value = [&](const VecX& x, VecX& tau) {
    st.set_posture(x.head(nq));
    st.torques_of_normal_forces(x.tail(nc), tau);
  };
  fn.jacobian = [&](const VecX& x, MatX& J) {
    st.set_posture(x.head(nq));
    J.setZero();
    for (int c = 0; c < nc; ++c) {
      const Contact& ct = h.contacts()[c];
      add_external_force_derivative(h.model(), st.data(), ct.joint, ct.local, x[nq + c] * st.contact_normal(c),
                                    Vec3::Zero(), J.leftCols(nq));
    }
    // the normal rotates with its link: ∂(Jᵀ R n f)/∂q_k adds f (∂x/∂q_i)ᵀ (ω_k × n) for k ancestor of the link
    for (int c = 0; c < nc; ++c) {
      const Contact& ct = h.contacts()[c];
      const Vec3 n = st.contact_normal(c);
      const Vec4 xh = st.data().A[ct.joint] * Vec4(ct.local.x(), ct.local.y(), ct.local.z(), 1.0);
      for (int k = ct.joint; k >= 0; k = h.model().joints[k].parent) {
        const Mat4& Zk = st.data().Z[k];
        const Vec3 dn = Vec3(Zk(2, 1), Zk(0, 2), Zk(1, 0)).cross(n);
        for (int i = ct.joint; i >= 0; i = h.model().joints[i].parent)
          J(i, k) += x[nq + c] * dn.dot(st.data().Z[i].topRows<3>() * xh);
      }
    }
    J.rightCols(nc) = st.normal_map();
  };
  std::mt19937 rng(5);
  for (int trial = 0; trial < 3; ++trial) {
    VecX x(nq + nc);
    x.head(nq) = random_posture(h, rng);
    for (int c = 0; c < nc; ++c) x[nq + c] = std::uniform_real_distribution<double>(0.5, 5)(rng);
    const auto reports = check_derivatives(fn, x);
    for (const auto& r : reports) EXPECT_TRUE(r.passed()) << format_reports(reports);
  }
}

// ---- bad input -------------------------------------------------------------------------------

TEST(HandInput, BadPosturesAreRejectedWithPositions) {
  const HandModel& h = shipped_hand();
  auto posture = [&](const std::string& text) { return error_of([&] { read_posture_from_string(text, "p.yaml", h); }); };
  EXPECT_EQ(posture("angles:\n  index_mcp_flexion: 0.3\n  pinky_mcp: 0.1\n"),
            "p.yaml:3:3: posture: unknown link 'pinky_mcp' (expected a joint name of model 'hand_25dof')");
  EXPECT_NE(posture("angles:\n  index_pip_flexion: \"120 deg\"\n").find("p.yaml:2:22: posture angle of 'index_pip_flexion' = "
                                                                        "120.0000 deg is outside the joint limits [0.0000, 110.0000] deg"),
            std::string::npos)
      << posture("angles:\n  index_pip_flexion: \"120 deg\"\n");
  EXPECT_NE(posture("angles:\n  index_pip_flexion: .nan\n").find("p.yaml:2:22: posture angle of 'index_pip_flexion'"),
            std::string::npos);
  EXPECT_NE(posture("angles:\n  index_pip_flexion: [1]\n").find("p.yaml:2:22"), std::string::npos);
  EXPECT_NE(posture("angle:\n  x: 1\n").find("p.yaml:1:1: posture: unknown key 'angle'"), std::string::npos);
  EXPECT_NE(posture("angles: {a: 1").find("YAML syntax error"), std::string::npos);
}

TEST(HandInput, BadLoadsAreRejectedWithPositions) {
  const HandModel& h = shipped_hand();
  HandStatics st(h);
  auto loads = [&](const std::string& text) { return error_of([&] { read_loads_from_string(text, "l.yaml", st); }); };
  EXPECT_NE(loads("loads:\n  - {point: index_tip_contact, normal_force: 2}\n")
                .find("l.yaml:2:13: load point: unknown point 'index_tip_contact'"),
            std::string::npos);
  EXPECT_NE(loads("loads:\n  - {link: index_pip, position: [0, 0, 0], force: [0, 0, 1]}\n")
                .find("l.yaml:2:12: load link: unknown link 'index_pip'"),
            std::string::npos);
  EXPECT_NE(loads("loads:\n  - {point: index_tip, normal_force: 2}\n").find("normal_force needs a contact point"),
            std::string::npos);
  EXPECT_NE(loads("loads:\n  - {point: index_tip, force: [0, .nan, 1]}\n").find("l.yaml:2:35: load force (N): expected a number"),
            std::string::npos)
      << loads("loads:\n  - {point: index_tip, force: [0, .nan, 1]}\n");
  EXPECT_NE(loads("loads:\n  - {finger: pinky, normal_force: 2}\n").find("unknown finger 'pinky'"), std::string::npos);
  EXPECT_EQ(loads("loads:\n  - {point: index_tip, force: [0, 0, 1]}\n"), "no error");
}

TEST(HandInput, BadTorqueCsvIsRejectedWithPositions) {
  const HandModel& h = shipped_hand();
  auto csv = [&](const std::string& text) { return error_of([&] { read_torques_csv_from_string(text, "t.csv", h); }); };
  EXPECT_EQ(csv("joint,torque\nindex_pip_flexion,0.1\nindex_pip,0.2\n"), "t.csv:3:1: unknown joint 'index_pip' of model 'hand_25dof'");
  EXPECT_EQ(csv("joint,torque\nindex_pip_flexion,nan\n"),
            "t.csv:2:19: torque of 'index_pip_flexion': expected a finite number (N m), got 'nan'");
  EXPECT_EQ(csv("name,value\n"), "t.csv:1:1: expected a header with the columns 'joint' and 'torque' (N m)");
  EXPECT_EQ(csv("joint,torque\nindex_pip_flexion,1\nindex_pip_flexion,2\n"), "t.csv:3:1: joint 'index_pip_flexion' listed twice");
  const VecX tau = read_torques_csv_from_string("joint,finger,torque\nindex_pip_flexion,index,0.25\n", "t.csv", h);
  EXPECT_EQ(tau[joint(h, "index_pip_flexion")], 0.25);
  EXPECT_EQ(tau.cwiseAbs().sum(), 0.25);
}
