// Garment mechanics (dynamics/cloth/): membrane patch and orthotropy tests against closed forms,
// mesh convergence, bending plate law, derivatives by the library's finite-difference checker,
// exact ellipsoid distance, the capstan law with Coulomb friction, and a sheet at rest on an
// ellipsoid. Small meshes only: the whole binary runs in a few seconds.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <random>
#include <sstream>

#include "dynamics/cloth/elements.hpp"
#include "dynamics/cloth/ellipsoid.hpp"
#include "dynamics/cloth/mesh.hpp"
#include "dynamics/cloth/simulator.hpp"
#include "ocp/derivative_checker.hpp"

using namespace predyn;
using namespace predyn::cloth;

namespace {

FabricMaterial orthotropic() {
  FabricMaterial m;
  m.young_warp = 2.0e6;
  m.young_weft = 0.5e6;
  m.shear = 0.1e6;
  m.poisson_warp_weft = 0.2;
  m.thickness = 1e-3;
  return m;
}

/// Apply x = F0·X + c to every node of a flat sheet in the z = 0 plane (X = (u, v, 0)).
Mat3X deform(const ClothMesh& mesh, const Eigen::Matrix<double, 3, 2>& f0, const Vec3& c) {
  Mat3X x(3, mesh.num_nodes());
  for (int i = 0; i < mesh.num_nodes(); ++i) x.col(i) = f0 * mesh.positions.col(i).head<2>() + c;
  return x;
}

}  // namespace

TEST(ClothMembrane, UniformStretchGivesTheExactStressAndNoInteriorForce) {
  const ClothMesh mesh = make_sheet(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), 0.3, 0.2, 6, 4);
  const FabricMaterial mat = orthotropic();
  const Eigen::Matrix3d q = mat.plane_stress_stiffness();
  // a large deformation: stretches 1.3 × 0.9 with shear, then a rigid rotation
  Eigen::Matrix<double, 3, 2> f0;
  f0 << 1.3, 0.2, 0.0, 0.9, 0.0, 0.0;
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Matrix<double, 3, 2> f = rot * f0;
  const Eigen::Matrix2d c = f0.transpose() * f0;
  const Eigen::Vector3d eps_exact(0.5 * (c(0, 0) - 1), 0.5 * (c(1, 1) - 1), c(0, 1));
  const Eigen::Vector3d s_exact = q * eps_exact;
  const Mat3X x = deform(mesh, f, Vec3(0.1, -0.2, 0.3));
  Mat3X force = Mat3X::Zero(3, mesh.num_nodes());
  double energy = 0;
  for (int e = 0; e < mesh.num_triangles(); ++e) {
    const auto& t = mesh.triangles[e];
    const MembraneElement el = make_membrane_element(mesh.corner_uv[e]);
    const Mat32 fe = deformation_gradient(el, x.col(t[0]), x.col(t[1]), x.col(t[2]));
    EXPECT_NEAR((green_strain(fe) - eps_exact).norm(), 0.0, 1e-12);
    Vec9 g;
    energy += membrane_energy(el, q, mat.thickness, x.col(t[0]), x.col(t[1]), x.col(t[2]), &g, nullptr);
    for (int a = 0; a < 3; ++a) force.col(t[a]) += g.segment<3>(3 * a);
  }
  // S = Q E exactly; energy = ½ εᵀQε × area × t
  EXPECT_NEAR(energy, 0.5 * eps_exact.dot(s_exact) * 0.3 * 0.2 * mat.thickness, 1e-12 * energy);
  // interior nodes carry no resultant; an edge node carries the traction P·N × tributary length
  const int nu = 7;
  for (int j = 1; j < 4; ++j)
    for (int i = 1; i < 6; ++i) EXPECT_LT(force.col(j * nu + i).norm(), 1e-9 * s_exact.norm() * mat.thickness);
  Eigen::Matrix2d s2;
  s2 << s_exact[0], s_exact[2], s_exact[2], s_exact[1];
  const Vec3 traction_right = f * s2 * Eigen::Vector2d(1, 0) * mat.thickness;  // N/m on the edge u = 0.3
  const Vec3 edge_node = force.col(2 * nu + 6);                                // ∂W/∂x = the load that holds that edge node
  EXPECT_NEAR((edge_node - traction_right * 0.05).norm(), 0.0, 1e-9 * traction_right.norm());
  // a rigid motion stores no energy
  Vec9 g;
  const MembraneElement el = make_membrane_element(mesh.corner_uv[0]);
  const auto& t = mesh.triangles[0];
  const Mat3X xr = deform(mesh, rot.leftCols<2>(), Vec3(1, 2, 3));
  EXPECT_NEAR(membrane_energy(el, q, 1e-3, xr.col(t[0]), xr.col(t[1]), xr.col(t[2]), &g, nullptr), 0.0, 1e-18);
  EXPECT_LT(g.norm(), 1e-12);
}

namespace {
/// A skewed rest triangle (no edge along an axis), for the derivative checks.
MembraneElement skewed_test_element() {
  Eigen::Matrix<double, 2, 3> uv;
  uv << 0.0, 0.02, 0.005, 0.0, 0.003, 0.018;
  return make_membrane_element(uv);
}

/// One membrane element's energy (Jacobian: its gradient) and gradient (Jacobian: the element's
/// Newton Hessian of `kind`), as the library's derivative checker takes them.
struct MembraneFunctions {
  DifferentiableFunction energy, gradient;
};
MembraneFunctions membrane_functions(const std::string& name, const MembraneElement& el, const Eigen::Matrix3d& q,
                                     double thickness, MembraneHessian kind = MembraneHessian::tension_only,
                                     double compression_stiffness = 1.0) {
  auto eval = [=](const VecX& x, Vec9* g, Mat9* h) {
    return membrane_energy(el, q, thickness, x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), g, h, kind,
                           compression_stiffness);
  };
  MembraneFunctions f{{name + " energy", 9, 1, {}, {}, {}, {}}, {name + " gradient", 9, 9, {}, {}, {}, {}}};
  f.energy.value = [=](const VecX& x, VecX& out) { out[0] = eval(x, nullptr, nullptr); };
  f.energy.jacobian = [=](const VecX& x, MatX& j) {
    Vec9 g;
    eval(x, &g, nullptr);
    j = g.transpose();
  };
  f.gradient.value = [=](const VecX& x, VecX& out) {
    Vec9 g;
    eval(x, &g, nullptr);
    out = g;
  };
  f.gradient.jacobian = [=](const VecX& x, MatX& j) {
    Mat9 h;
    eval(x, nullptr, &h);
    j = h;
  };
  return f;
}
}  // namespace

TEST(ClothMembrane, GradientAndHessianMatchFiniteDifferences) {
  const FabricMaterial mat = orthotropic();
  const Eigen::Matrix3d q = mat.plane_stress_stiffness();
  const MembraneElement el = skewed_test_element();
  const MembraneFunctions fns = membrane_functions("membrane", el, q, mat.thickness);
  const DifferentiableFunction& energy = fns.energy;
  const DifferentiableFunction& gradient = fns.gradient;
  // a stretched (tension in both principal directions, rotated) state: the Hessian is exact there
  VecX x(9);
  x << 0.0, 0.0, 0.0, 0.0235, 0.001, 0.0005, 0.006, 0.0035, 0.021;
  const auto r1 = check_derivatives(energy, x);
  EXPECT_TRUE(r1[0].passed()) << format_reports(r1);
  const auto r2 = check_derivatives(gradient, x);
  EXPECT_TRUE(r2[0].passed()) << format_reports(r2);
  // the checker can fail: under compression the projected Hessian is not the true one
  VecX xc(9);
  xc << 0.0, 0.0, 0.0, 0.012, 0.0, 0.004, 0.003, 0.002, 0.009;
  const auto r3 = check_derivatives(gradient, xc);
  EXPECT_FALSE(r3[0].passed());
  Mat9 h;
  membrane_energy(el, q, mat.thickness, xc.segment<3>(0), xc.segment<3>(3), xc.segment<3>(6), nullptr, &h);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat9>(h).eigenvalues().minCoeff(), -1e-9 * h.norm());
}

namespace {
/// Brute-force relaxed energy density: min over wrinkle directions φ (a fine scan) and wrinkle
/// strains w ≥ 0 (closed form) of ½(ε + w v)ᵀQ(ε + w v); slack (E ⪯ 0) excluded by the callers.
double relaxed_by_scan(const Eigen::Matrix3d& q, const Eigen::Vector3d& eps) {
  double best = 0.5 * eps.dot(q * eps);
  for (int k = 0; k < 200000; ++k) {
    const double phi = std::numbers::pi * k / 200000.0;
    const Eigen::Vector3d v(std::cos(phi) * std::cos(phi), std::sin(phi) * std::sin(phi), 2 * std::sin(phi) * std::cos(phi));
    const double n = v.dot(q * eps);
    if (n < 0) best = std::min(best, 0.5 * eps.dot(q * eps) - 0.5 * n * n / v.dot(q * v));
  }
  return best;
}
}  // namespace

// The tension-field membrane against closed forms: an isotropic sheet stretched along x with its
// width squeezed more than Poisson's ratio allows wrinkles and carries the uniaxial stress E ε₁₁
// (also rotated); taut states keep Saint Venant–Kirchhoff; an all-round compression is slack; an
// orthotropic wrinkled state equals the brute-force minimum over wrinkle directions.
TEST(ClothMembrane, TensionFieldMatchesTheRelaxedEnergyClosedForms) {
  const double young = 1.0e6, nu = 0.3;
  FabricMaterial iso;
  iso.young_warp = iso.young_weft = young;
  iso.poisson_warp_weft = nu;
  iso.shear = young / (2 * (1 + nu));
  const Eigen::Matrix3d qi = iso.plane_stress_stiffness();
  const double e1 = 0.01;
  MembraneResponse r = membrane_response(qi, Eigen::Vector3d(e1, -0.01, 0), 0.0);
  EXPECT_EQ(r.state, MembraneState::wrinkled);
  EXPECT_NEAR(r.energy_density, 0.5 * young * e1 * e1, 1e-9 * young * e1 * e1);
  EXPECT_LT((r.stress - Eigen::Vector3d(young * e1, 0, 0)).norm(), 1e-8 * young * e1);
  EXPECT_NEAR(r.wrinkle_strain, 0.01 - nu * e1, 1e-12);  // squeezed 1 %, Poisson's ratio gives 0.3 % of it
  // the same strain rotated by 30°: the stress is uniaxial along the rotated stretch
  const double c = std::cos(std::numbers::pi / 6), s = std::sin(std::numbers::pi / 6);
  Eigen::Matrix2d rot;
  rot << c, -s, s, c;
  const Eigen::Matrix2d strain = rot * Eigen::Vector2d(e1, -0.01).asDiagonal() * rot.transpose();
  r = membrane_response(qi, Eigen::Vector3d(strain(0, 0), strain(1, 1), 2 * strain(0, 1)), 0.0);
  const Eigen::Matrix2d uniaxial = young * e1 * rot.col(0) * rot.col(0).transpose();
  EXPECT_NEAR(r.energy_density, 0.5 * young * e1 * e1, 1e-9 * young * e1 * e1);
  EXPECT_LT((r.stress - Eigen::Vector3d(uniaxial(0, 0), uniaxial(1, 1), uniaxial(0, 1))).norm(), 1e-8 * young * e1);
  // taut (the squeeze is within Poisson's): Saint Venant–Kirchhoff exactly
  const Eigen::Vector3d taut(e1, -0.2 * e1, 0.001);
  r = membrane_response(qi, taut, 0.0);
  EXPECT_EQ(r.state, MembraneState::taut);
  EXPECT_EQ(r.wrinkle_strain, 0.0);
  EXPECT_EQ(r.energy_density, 0.5 * taut.dot(qi * taut));
  // slack: compressed every way
  r = membrane_response(qi, Eigen::Vector3d(-0.01, -0.02, 0.001), 0.0);
  EXPECT_EQ(r.state, MembraneState::slack);
  EXPECT_NEAR(r.wrinkle_strain, 0.015 + std::hypot(0.005, 0.0005), 1e-15);  // the larger contraction
  EXPECT_EQ(r.energy_density, 0.0);
  EXPECT_EQ(r.stress.norm(), 0.0);
  // orthotropic, sheared: the brute-force minimum; no compressive principal stress
  const Eigen::Matrix3d qo = orthotropic().plane_stress_stiffness();
  for (const Eigen::Vector3d& eps : {Eigen::Vector3d(0.02, -0.01, 0.015), Eigen::Vector3d(-0.004, 0.01, -0.02),
                                     Eigen::Vector3d(0.001, -0.03, 0.004)}) {
    r = membrane_response(qo, eps, 0.0);
    EXPECT_EQ(r.state, MembraneState::wrinkled) << eps.transpose();
    const double brute = relaxed_by_scan(qo, eps);
    EXPECT_NEAR(r.energy_density, brute, 1e-7 * brute) << eps.transpose();
    EXPECT_LT(r.energy_density, 0.5 * eps.dot(qo * eps));
    Eigen::Matrix2d st;
    st << r.stress[0], r.stress[2], r.stress[2], r.stress[1];
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(st).eigenvalues().minCoeff(), -1e-9 * r.stress.norm());
    // a per-element hint (the last ψ) changes the work, not the answer: a near one, a far one
    for (const double hint : {0.0, 1.0, 2.5, 4.0, 5.5}) {
      double angle = hint;
      const MembraneResponse hinted = membrane_response(qo, eps, 0.0, &angle);
      EXPECT_NEAR(hinted.energy_density, r.energy_density, 1e-12 * brute) << hint;
      EXPECT_LT((hinted.stress - r.stress).norm(), 1e-9 * r.stress.norm()) << hint;
      double again = angle;
      membrane_response(qo, eps, 0.0, &again);
      EXPECT_NEAR(std::remainder(again - angle, 2 * std::numbers::pi), 0.0, 1e-9);
    }
    // a residual compressive stiffness r blends in r of the full law
    const MembraneResponse blended = membrane_response(qo, eps, 0.1);
    EXPECT_NEAR(blended.energy_density, r.energy_density + 0.1 * (0.5 * eps.dot(qo * eps) - r.energy_density),
                1e-12 * brute);
  }
  // slight compression (−10⁻³ of the tension), off the scan's samples: the window of wrinkle
  // directions that release energy is narrow (≈ 0.13 rad of 2φ) and must still be found
  for (const Eigen::Matrix3d& qm : {qi, qo})
    for (const double turn : {0.0, 0.37, 1.1, 2.9}) {
      Eigen::Matrix2d rot_s;
      rot_s << std::cos(turn), -std::sin(turn), std::sin(turn), std::cos(turn);
      const Eigen::Matrix2d stress = rot_s * Eigen::Vector2d(1.0e4, -10.0).asDiagonal() * rot_s.transpose();
      const Eigen::Vector3d eps = qm.inverse() * Eigen::Vector3d(stress(0, 0), stress(1, 1), stress(0, 1));
      r = membrane_response(qm, eps, 0.0);
      EXPECT_EQ(r.state, MembraneState::wrinkled) << turn;
      const double brute = relaxed_by_scan(qm, eps);
      EXPECT_NEAR(r.energy_density, brute, 1e-9 * brute) << turn;
      EXPECT_LT(r.energy_density, 0.5 * eps.dot(qm * eps)) << turn;
      Eigen::Matrix2d st;
      st << r.stress[0], r.stress[2], r.stress[2], r.stress[1];
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(st).eigenvalues().minCoeff(), -1e-9 * r.stress.norm()) << turn;
      EXPECT_GT(r.wrinkle_strain, 0.0) << turn;
    }
  // r = 1 is Saint Venant–Kirchhoff even in compression
  const Eigen::Vector3d squeeze(0.01, -0.02, 0.003);
  EXPECT_EQ(membrane_response(qo, squeeze, 1.0).energy_density, 0.5 * squeeze.dot(qo * squeeze));
}

// Stress = ∂w/∂ε and tangent = ∂S/∂ε of the tension-field law by the library's checker, in wrinkled
// states (the tangent includes the turning of the wrinkles; the fixed-direction tangent does not
// pass), and the element's gradient and Hessian in a wrinkled element.
TEST(ClothMembrane, TensionFieldStressTangentAndElementDerivativesMatchFiniteDifferences) {
  const Eigen::Matrix3d q = orthotropic().plane_stress_stiffness();
  for (const double residual : {0.0, 0.01}) {
    DifferentiableFunction density{"relaxed energy density", 3, 1, {}, {}, {}, {}};
    density.value = [&](const VecX& e, VecX& f) { f[0] = membrane_response(q, e, residual).energy_density; };
    density.jacobian = [&](const VecX& e, MatX& j) { j = membrane_response(q, e, residual).stress.transpose(); };
    DifferentiableFunction stress{"relaxed stress", 3, 3, {}, {}, {}, {}};
    stress.value = [&](const VecX& e, VecX& f) { f = membrane_response(q, e, residual).stress; };
    stress.jacobian = [&](const VecX& e, MatX& j) { j = membrane_response(q, e, residual).tangent; };
    for (const Eigen::Vector3d& eps : {Eigen::Vector3d(0.02, -0.01, 0.015), Eigen::Vector3d(-0.004, 0.01, -0.02)}) {
      ASSERT_EQ(membrane_response(q, eps, residual).state, MembraneState::wrinkled);
      const auto r1 = check_derivatives(density, eps);
      EXPECT_TRUE(r1[0].passed()) << format_reports(r1);
      const auto r2 = check_derivatives(stress, eps);
      EXPECT_TRUE(r2[0].passed()) << format_reports(r2);
      const Eigen::Matrix3d c = membrane_response(q, eps, residual).tangent;
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(0.5 * (c + c.transpose())).eigenvalues().minCoeff(),
                -1e-9 * c.norm());
    }
  }
  // the checker can fail: the tangent at a fixed wrinkle direction misses the wrinkles' turning
  DifferentiableFunction fixed_direction{"fixed-direction tangent", 3, 3, {}, {}, {}, {}};
  fixed_direction.value = [&](const VecX& e, VecX& f) { f = membrane_response(q, e, 0.0).stress; };
  fixed_direction.jacobian = [&](const VecX& e, MatX& j) {
    const MembraneResponse r = membrane_response(q, e, 0.0);
    const Eigen::Vector3d eps = e;
    // the stress is Q(ε + w v) = Q_φ ε at a fixed direction: recover Q_φ from the uniaxial stress
    const Eigen::Vector3d sigma = q * eps, release = sigma - r.stress;
    const Eigen::Matrix3d q_phi = q - (release / release.dot(q.inverse() * release)) * release.transpose();
    j = q_phi;
  };
  const auto rf = check_derivatives(fixed_direction, Eigen::Vector3d(0.02, -0.01, 0.015));
  EXPECT_FALSE(rf[0].passed());
  // element level: a squeezed-and-stretched triangle
  const FabricMaterial mat = orthotropic();
  const MembraneElement el = skewed_test_element();
  const MembraneFunctions fns =
      membrane_functions("tension-field membrane", el, q, mat.thickness, MembraneHessian::tension_only, 0.0);
  const DifferentiableFunction& energy = fns.energy;
  const DifferentiableFunction& gradient = fns.gradient;
  VecX x(9);  // stretched 1.15 along warp, squeezed to 0.9 along weft, sheared, in 3-D
  x << 0.0, 0.0, 0.0, 0.023, 0.0005, 0.001, 0.0062, 0.0028, 0.0155;
  const Mat32 f = deformation_gradient(el, x.segment<3>(0), x.segment<3>(3), x.segment<3>(6));
  ASSERT_EQ(membrane_response(q, green_strain(f), 0.0).state, MembraneState::wrinkled) << green_strain(f).transpose();
  const auto e1 = check_derivatives(energy, x);
  EXPECT_TRUE(e1[0].passed()) << format_reports(e1);
  const auto e2 = check_derivatives(gradient, x);
  EXPECT_TRUE(e2[0].passed()) << format_reports(e2);
}

TEST(ClothMembrane, OrthotropicSheetStiffnessAlongWarpWeftAndBias) {
  // A long strip pulled by an end load: in its middle the stress is uniaxial, so the measured
  // modulus must be E(θ) with 1/E(θ) = cos⁴θ/E₁ + sin⁴θ/E₂ + (1/G₁₂ − 2ν₁₂/E₁) sin²θ cos²θ.
  const FabricMaterial mat = orthotropic();
  for (const double theta_deg : {0.0, 90.0, 45.0}) {
    const double th = theta_deg * std::numbers::pi / 180.0;
    const double length = 0.4, width = 0.04;
    ClothModel model;
    model.mesh = make_sheet(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), length, width, 40, 4);
    // rotate the pattern so that the strip axis makes θ with the warp
    const Eigen::Matrix2d r = Eigen::Rotation2Dd(-th).toRotationMatrix();
    for (auto& uv : model.mesh.corner_uv) uv = r * uv;
    model.material = mat;
    model.material.bending_scale = 0.0;
    model.material.density = 0.0;
    model.gravity.setZero();
    const int n = model.mesh.num_nodes();
    model.constraints.assign(n, NodeConstraint{});
    model.applied_forces = Mat3X::Zero(3, n);
    const double force_per_width = 2.0;  // N/m → stress 2 kPa, strain ~ 1e-3
    for (int j = 0; j <= 4; ++j) {
      model.constraints[j * 41].rule = NodeRule::fixed;
      const double tributary = (j == 0 || j == 4) ? 0.5 : 1.0;
      model.applied_forces(0, j * 41 + 40) = force_per_width * width / 4 * tributary;
    }
    model.solver.force_tolerance = 1e-10;
    ClothSimulator sim(model);
    const StepReport rep = sim.step_to(0.0);
    EXPECT_LE(rep.residual, 1e-10);
    // strain in the middle third from the node displacements along the strip axis (nodes on the centre line)
    const int a = 2 * 41 + 13, b = 2 * 41 + 27;
    const double strain = (sim.positions()(0, b) - sim.positions()(0, a)) /
                              (model.mesh.positions(0, b) - model.mesh.positions(0, a)) -
                          1.0;
    const double c = std::cos(th), s = std::sin(th);
    const double inv_e = std::pow(c, 4) / mat.young_warp + std::pow(s, 4) / mat.young_weft +
                         (1.0 / mat.shear - 2.0 * mat.poisson_warp_weft / mat.young_warp) * s * s * c * c;
    const double expected = 1.0 / inv_e;
    const double measured = force_per_width / mat.thickness / strain;
    EXPECT_NEAR(measured / expected, 1.0, 0.03) << "theta = " << theta_deg << " deg";
  }
}

TEST(ClothMembrane, StretchedSheetConvergesUnderMeshRefinement) {
  // a square sheet clamped on two opposite edges and pulled 5 %: the reaction converges with h
  auto reaction = [](int cells) {
    ClothModel model;
    model.mesh = make_sheet(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), 0.2, 0.2, cells, cells);
    model.material = orthotropic();
    model.material.bending_scale = 0.0;
    model.gravity.setZero();
    const int n = model.mesh.num_nodes();
    model.constraints.assign(n, NodeConstraint{});
    for (int j = 0; j <= cells; ++j) {
      model.constraints[j * (cells + 1)].rule = NodeRule::fixed;
      auto& c = model.constraints[j * (cells + 1) + cells];
      c.rule = NodeRule::path;
      c.velocity = Vec3(0.01, 0, 0);  // 1 cm per second
    }
    model.solver.force_tolerance = 1e-9;
    ClothSimulator sim(model);
    sim.step_to(1.0);
    const Mat3X r = sim.reactions();
    double fx = 0;
    for (int j = 0; j <= cells; ++j) fx += r(0, j * (cells + 1) + cells);
    return fx;
  };
  const double f4 = reaction(4), f8 = reaction(8), f16 = reaction(16);
  const double uniaxial_bound = 0.2 * 1e-3 * 2.0e6 * (0.05 + 0.5 * 0.05 * 0.05);  // ≥ E₁ t w ε_Green
  EXPECT_GT(f16, 0.99 * uniaxial_bound);
  EXPECT_LT(std::abs(f16 - f8), 0.5 * std::abs(f8 - f4)) << f4 << " " << f8 << " " << f16;
  EXPECT_LT(std::abs(f16 - f8) / f16, 0.01);
}

namespace {
/// The bending energy of one hinge as a function of its 12 coordinates, for the derivative checker.
DifferentiableFunction bending_energy_function(const BendingElement& be, const char* name) {
  DifferentiableFunction energy{name, 12, 1, {}, {}, {}, {}};
  energy.value = [be](const VecX& x, VecX& f) {
    f[0] = bending_energy(be, x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), x.segment<3>(9), nullptr, nullptr);
  };
  energy.jacobian = [be](const VecX& x, MatX& j) {
    Vec12 g;
    bending_energy(be, x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), x.segment<3>(9), &g, nullptr);
    j = g.transpose();
  };
  return energy;
}

/// The 12 coordinates (e0, e1, a, b) of a hinge, the checker's point.
VecX hinge_coordinates(const Vec3& e0, const Vec3& e1, const Vec3& a, const Vec3& b) {
  VecX x(12);
  x.segment<3>(0) = e0;  // (not a comma initializer: GCC 12 warns of a 4-wide read of a Vec3 there)
  x.segment<3>(3) = e1;
  x.segment<3>(6) = a;
  x.segment<3>(9) = b;
  return x;
}
}  // namespace

TEST(ClothBending, DihedralAngleAndBendingGradientMatchFiniteDifferences) {
  BendingElement be{0.37, 0.2};
  DifferentiableFunction angle{"dihedral angle", 12, 1, {}, {}, {}, {}};
  angle.value = [](const VecX& x, VecX& f) {
    f[0] = dihedral_angle(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), x.segment<3>(9), nullptr);
  };
  angle.jacobian = [](const VecX& x, MatX& j) {
    Vec12 g;
    dihedral_angle(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), x.segment<3>(9), &g);
    j = g.transpose();
  };
  const DifferentiableFunction energy = bending_energy_function(be, "bending energy");
  VecX x(12);
  x << 0.0, 0.0, 0.0, 1.0, 0.1, 0.0, 0.3, 0.9, 0.2, 0.5, -0.8, 0.4;
  const auto r1 = check_derivatives(angle, x);
  EXPECT_TRUE(r1[0].passed()) << format_reports(r1);
  const auto r2 = check_derivatives(energy, x);
  EXPECT_TRUE(r2[0].passed()) << format_reports(r2);
  // a flat hinge has θ = 0; folding the second triangle up by 30° gives |θ| = 30°
  VecX flat(12);
  flat << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -1, 0;
  EXPECT_NEAR(dihedral_angle(flat.segment<3>(0), flat.segment<3>(3), flat.segment<3>(6), flat.segment<3>(9), nullptr), 0.0,
              1e-15);
  const double a30 = std::numbers::pi / 6;
  const Vec3 b(0.5, -std::cos(a30), std::sin(a30));
  EXPECT_NEAR(std::abs(dihedral_angle(flat.segment<3>(0), flat.segment<3>(3), flat.segment<3>(6), b, nullptr)), a30, 1e-12);
}

// Where a fold closes flat the dihedral angle (an atan2) jumps from π to −π. With a rest angle
// θ₀ ≠ 0 the energy k(θ − θ₀)² jumped there, from k(π − θ₀)² to k(π + θ₀)²: a cliff in front of
// which Newton stalled (the 2 mm pants with little or no quasi-static drag). Wrapped, it is
// continuous across the cut, and its derivatives still check on both sides.
TEST(ClothBending, BendingEnergyIsContinuousWhereAFoldClosesFlat) {
  const BendingElement be{0.37, 0.7};
  const Vec3 e0(0, 0, 0), e1(1, 0, 0), a(0.5, 1, 0);
  // the second triangle's apex at fold angle φ from the flat hinge about the edge (x axis)
  auto apex = [](double phi) { return Vec3(0.5, -std::cos(phi), std::sin(phi)); };
  const double before = std::numbers::pi - 1e-6, after = std::numbers::pi + 1e-6;
  const double ta = dihedral_angle(e0, e1, a, apex(before), nullptr), tb = dihedral_angle(e0, e1, a, apex(after), nullptr);
  EXPECT_GT(std::abs(ta - tb), 6.0);  // the angle does jump by ~2π across the cut
  const double wa = bending_energy(be, e0, e1, a, apex(before), nullptr, nullptr);
  const double wb = bending_energy(be, e0, e1, a, apex(after), nullptr, nullptr);
  std::cout << "fold through flat: theta " << ta << " -> " << tb << ", energy " << wa << " -> " << wb << " J\n";
  EXPECT_NEAR(wa, wb, 1e-5 * wa);
  EXPECT_NEAR(wa, be.stiffness * (std::numbers::pi - 0.7) * (std::numbers::pi - 0.7), 1e-5 * wa);
  const DifferentiableFunction energy = bending_energy_function(be, "bending energy near the cut");
  for (const double phi : {std::numbers::pi - 0.2, std::numbers::pi + 0.2}) {
    const auto r = check_derivatives(energy, hinge_coordinates(e0, e1, a, apex(phi)));
    EXPECT_TRUE(r[0].passed()) << phi << "\n"
                               << format_reports(r);
  }
}

// A triangle squeezed flat (its apex onto the hinge edge) has no normal and ∇θ ~ 1/height: in
// the tension-field pants a knee crease collapsed triangles (to ~10⁻¹² m by the gradient) and the residual reached
// 10⁸ N. The hinge fades out with the height ratio q: full energy for q ≥ q₁, none for q ≤ q₀, a
// bounded gradient in between that still checks against finite differences, and no NaN when the
// apex lies exactly on the edge.
TEST(ClothBending, HingeFadesOutWhereATriangleCollapses) {
  // rest: two triangles of area ½ on the unit edge (0,0,0)–(1,0,0), apexes at height 1, so q = height
  const BendingElement be = make_bending_element(0.74, 1.0, 0.5, 0.5, 0.3);
  ASSERT_NEAR(be.stiffness, 0.37, 1e-15);
  const Vec3 e0(0, 0, 0), e1(1, 0, 0), b(0.4, -0.8, 0.5);
  auto apex = [](double height) { return Vec3(0.3, height * std::cos(0.4), height * std::sin(0.4)); };
  const double unfaded = bending_energy(BendingElement{be.stiffness, be.rest_angle}, e0, e1, apex(0.5), b, nullptr, nullptr);
  EXPECT_EQ(bending_energy(be, e0, e1, apex(0.5), b, nullptr, nullptr), unfaded);  // q = 0.5 ≥ q₁: untouched
  const DifferentiableFunction energy = bending_energy_function(be, "bending energy, fading");
  double largest_gradient = 0;
  for (const double height : {0.018, 0.0125, 0.009, 0.007}) {  // q = height: inside the fade
    const auto r = check_derivatives(energy, hinge_coordinates(e0, e1, apex(height), b));
    EXPECT_TRUE(r[0].passed()) << height << "\n"
                               << format_reports(r);
    Vec12 g;
    bending_energy(be, e0, e1, apex(height), b, &g, nullptr);
    largest_gradient = std::max(largest_gradient, g.norm());
  }
  // without the fade ∇θ of the squeezed triangle alone is 1/height (453 k at 0.007); with it the
  // gradient stays bounded (≲ 2k|d|/q₁ plus the fade's own term)
  std::cout << "largest gradient in the fade " << largest_gradient / be.stiffness << " k\n";
  EXPECT_LT(largest_gradient, 300.0 * be.stiffness);
  Vec12 faded, full;
  bending_energy(be, e0, e1, apex(0.0055), b, &faded, nullptr);
  bending_energy(BendingElement{be.stiffness, be.rest_angle}, e0, e1, apex(0.0055), b, &full, nullptr);
  EXPECT_LT(faded.norm(), 0.05 * full.norm()) << faded.norm() << " " << full.norm();
  for (const double height : {bending_fade_end, 1e-9, 0.0}) {
    Vec12 g;
    Mat12 h;
    EXPECT_EQ(bending_energy(be, e0, e1, apex(height), b, &g, &h), 0.0);
    EXPECT_TRUE(g.isZero(0) && h.isZero(0));
  }
  {  // a hinge edge shrunk to a point: no energy either, and no NaN, fade or not
    Vec12 g;
    EXPECT_EQ(bending_energy(be, e0, e0, apex(0.5), b, &g, nullptr), 0.0);
    EXPECT_TRUE(g.isZero(0));
    EXPECT_EQ(bending_energy(BendingElement{be.stiffness, be.rest_angle}, e0, e0, apex(0.5), b, &g, nullptr), 0.0);
    EXPECT_TRUE(g.isZero(0));
  }
  // triangle b fading (its blocks are e0, e1 and b), and both at once; unequal rest areas
  const BendingElement uneven = make_bending_element(0.74, 1.0, 0.4, 0.7, 0.3);
  auto apex_b = [](double height) { return Vec3(0.6, -height * std::cos(0.7), height * std::sin(0.7)); };
  for (const auto& [qa, qb] : {std::pair{0.5, 0.01}, std::pair{0.012, 0.015}}) {
    const Vec3 a = apex(qa / uneven.inverse_rest_aspect_a), bb = apex_b(qb / uneven.inverse_rest_aspect_b);  // height = q |ē|/c
    const auto r = check_derivatives(bending_energy_function(uneven, "bending energy, b fading"), hinge_coordinates(e0, e1, a, bb));
    EXPECT_TRUE(r[0].passed()) << qa << " " << qb << "\n"
                               << format_reports(r);
    EXPECT_GT(bending_energy(uneven, e0, e1, a, bb, nullptr, nullptr), 0.0);
  }
  // continuous into the fade: just above q₁ and just below it agree
  EXPECT_NEAR(bending_energy(be, e0, e1, apex(bending_fade_start + 1e-9), b, nullptr, nullptr),
              bending_energy(be, e0, e1, apex(bending_fade_start - 1e-9), b, nullptr, nullptr), 1e-6);
}

TEST(ClothBending, CylindricalBendFollowsThePlateLawAndScalesWithThicknessCubed) {
  // A sheet rolled onto a cylinder of radius ρ: W = ½ D A / ρ² (D = E t³ / 12(1 − ν₁₂ν₂₁))
  FabricMaterial mat;
  mat.young_warp = mat.young_weft = 1.2e6;
  mat.poisson_warp_weft = 0.3;
  const double len = 0.2, wid = 0.1, rho = 0.1;
  ClothMesh mesh = make_sheet(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), len, wid, 40, 20);
  for (int i = 0; i < mesh.num_nodes(); ++i) {  // roll along u (warp)
    const double u = mesh.positions(0, i), phi = u / rho;
    mesh.positions.col(i) = Vec3(rho * std::sin(phi), mesh.positions(1, i), rho * (1 - std::cos(phi)));
  }
  auto total = [&](double t) {
    mat.thickness = t;
    const auto hinges = build_hinges(mesh);
    double w = 0;
    for (const auto& h : hinges) {
      const MembraneElement ea = make_membrane_element(mesh.corner_uv[h.tri_a]);
      const MembraneElement eb = make_membrane_element(mesh.corner_uv[h.tri_b]);
      const double le2 = (mesh.positions.col(h.e1) - mesh.positions.col(h.e0)).squaredNorm();
      // rest edge length from the pattern (the rolled sheet is isometric to it up to chord error)
      const BendingElement be = make_bending_element(mat.bending_stiffness(), le2, ea.rest_area, eb.rest_area);
      w += bending_energy(be, mesh.positions.col(h.e0), mesh.positions.col(h.e1), mesh.positions.col(h.a),
                          mesh.positions.col(h.b), nullptr, nullptr);
    }
    return w;
  };
  const double w1 = total(1e-3), w2 = total(2e-3);
  mat.thickness = 1e-3;
  const double exact = 0.5 * mat.bending_stiffness() * len * wid / (rho * rho);
  EXPECT_NEAR(w1 / exact, 1.0, 0.05);
  EXPECT_NEAR(w2 / w1, 8.0, 1e-9);
}

TEST(ClothEllipsoid, SignedDistanceIsExact) {
  const Vec3 axes(0.15, 0.06, 0.045);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  int outside = 0, inside = 0;
  for (int k = 0; k < 400; ++k) {
    const Vec3 y(u(rng), u(rng) * 0.5, u(rng) * 0.5);
    const SurfaceProjection p = project_onto_ellipsoid(axes, y);
    // on the surface, along the normal, and on the correct side
    EXPECT_NEAR(p.closest.cwiseQuotient(axes).squaredNorm(), 1.0, 1e-10);
    const Vec3 grad = p.closest.cwiseQuotient(axes.cwiseProduct(axes)).normalized();
    EXPECT_NEAR((grad - p.normal).norm(), 0.0, 1e-9);
    EXPECT_NEAR((y - p.closest - p.distance * p.normal).norm(), 0.0, 1e-9);
    const bool in = y.cwiseQuotient(axes).squaredNorm() < 1;
    (in ? inside : outside)++;
    EXPECT_EQ(p.distance < 0, in);
    EXPECT_LE(distance_lower_bound(axes, y), p.distance + 1e-15);  // the cheap bound never overestimates
    if (!in) {
      EXPECT_GT(distance_lower_bound(axes, y), 0.0);
    }
    // outside: no sampled surface point is closer (independent brute force)
    if (!in) {
      double best = 1e9;
      for (int i = 0; i <= 200; ++i)
        for (int j = 0; j < 100; ++j) {
          const double th = std::numbers::pi * i / 200, ph = 2 * std::numbers::pi * j / 100;
          const Vec3 s(axes[0] * std::cos(th), axes[1] * std::sin(th) * std::cos(ph), axes[2] * std::sin(th) * std::sin(ph));
          best = std::min(best, (y - s).norm());
        }
      EXPECT_LE(p.distance, best + 1e-12);
      EXPECT_GT(p.distance, best - 2e-3);
    }
  }
  EXPECT_GT(inside, 20);
  EXPECT_GT(outside, 200);
}

TEST(ClothSimulator, TotalPotentialGradientWithContactAndFrictionMatchesFiniteDifferences) {
  ClothModel model;
  model.mesh = make_sheet(Vec3(-0.05, -0.05, 0.05), Vec3::UnitX(), Vec3::UnitY(), 0.1, 0.1, 3, 3);
  model.material = orthotropic();
  model.bodies.push_back({"ball", Vec3(0.1, 0.08, 0.05), RigidPose{}});
  model.motions.push_back({0, Vec3::Zero(), Vec3::UnitX(), {0.0, 1.0}, {0.0, 0.3}});
  model.contact.friction = 0.4;
  model.contact.slip_smoothing = 1e-3;
  model.contact.stiffness_per_area = 1e6;
  model.belts.push_back({{0, 1, 5, 4}, 0.05});  // a belt around the first cell (its four sides are mesh edges)
  ClothSimulator sim(model);
  sim.step_to(0.1);  // sets lagged contacts and anchors
  sim.begin_step_for_test(0.2);
  const int n = model.mesh.num_nodes();
  DifferentiableFunction pot{"incremental potential", 3 * n, 1, {}, {}, {}, {}};
  pot.value = [&](const VecX& x, VecX& f) { f[0] = sim.potential_for_test(Eigen::Map<const Mat3X>(x.data(), 3, n), nullptr); };
  pot.jacobian = [&](const VecX& x, MatX& j) {
    Mat3X g(3, n);
    sim.potential_for_test(Eigen::Map<const Mat3X>(x.data(), 3, n), &g);
    j = Eigen::Map<const VecX>(g.data(), 3 * n).transpose();
  };
  Mat3X x = sim.positions();
  x.row(2).array() -= 0.002;  // press into the body: contact and friction active
  for (int i = 0; i < n; ++i) x(0, i) += 1e-4 * std::sin(3.0 * i);
  const VecX xv = Eigen::Map<const VecX>(x.data(), 3 * n);
  // the sticking friction term has third derivatives ∝ μλ/ε²: a tenth of the checker's default step
  // keeps the central-difference truncation error (∝ h²) below the tolerance
  DerivativeCheckOptions small_step;
  small_step.step_factor = 0.1;
  const auto r = check_derivatives(pot, xv, small_step);
  EXPECT_TRUE(r[0].passed()) << format_reports(r);
  EXPECT_GT(r[0].worst_ratio, 0.0);
}

// The belt segment's gradient and Hessian by the library's checker (the Hessian is exact).
TEST(ClothBelt, SegmentEnergyDerivativesMatchFiniteDifferences) {
  const double tension = 3.0;
  DifferentiableFunction energy{"belt segment energy", 6, 1, {}, {}, {}, {}};
  energy.value = [&](const VecX& x, VecX& f) { f[0] = belt_segment_energy(tension, x.head<3>(), x.tail<3>(), nullptr, nullptr); };
  energy.jacobian = [&](const VecX& x, MatX& j) {
    Eigen::Matrix<double, 6, 1> g;
    belt_segment_energy(tension, x.head<3>(), x.tail<3>(), &g, nullptr);
    j = g.transpose();
  };
  DifferentiableFunction gradient{"belt segment gradient", 6, 6, {}, {}, {}, {}};
  gradient.value = [&](const VecX& x, VecX& f) {
    Eigen::Matrix<double, 6, 1> g;
    belt_segment_energy(tension, x.head<3>(), x.tail<3>(), &g, nullptr);
    f = g;
  };
  gradient.jacobian = [&](const VecX& x, MatX& j) {
    Eigen::Matrix<double, 6, 6> h;
    belt_segment_energy(tension, x.head<3>(), x.tail<3>(), nullptr, &h);
    j = h;
  };
  VecX x(6);
  x << 0.01, -0.02, 0.03, 0.05, 0.01, -0.02;
  const auto r1 = check_derivatives(energy, x);
  EXPECT_TRUE(r1[0].passed()) << format_reports(r1);
  const auto r2 = check_derivatives(gradient, x);
  EXPECT_TRUE(r2[0].passed()) << format_reports(r2);
  EXPECT_NEAR(belt_segment_energy(tension, x.head<3>(), x.tail<3>(), nullptr, nullptr),
              tension * (x.tail<3>() - x.head<3>()).norm(), 1e-15);
}

// A belt of tension T cinched around a frictionless round body: the waist ring settles on the body
// and presses on it with the belt's pull, the normal forces summing to K · 2T sin(π/K) (→ 2πT) for a
// ring of K nodes, and the belt's length becomes the body's girth (as a K-gon).
TEST(ClothBelt, BeltCinchesTheWaistOntoTheBodyWithItsTension) {
  const int around = 24, rings = 3;
  const double r_body = 0.1, tension = 5.0;
  ClothModel model;
  model.mesh = make_tube(Vec3(-0.02, 0, 0), Vec3::UnitX(), Vec3::UnitY(), r_body + 0.004, 0.04, around, rings);
  model.bodies.push_back({"waist", Vec3(0.3, r_body, r_body), RigidPose{}});
  model.gravity = Vec3::Zero();
  model.material.compression_stiffness = 0.01;  // the waistband gathers instead of resisting
  model.contact.friction = 0.0;
  Belt belt;
  belt.tension = tension;
  for (int i = 0; i < around; ++i) belt.nodes.push_back(tube_node(around, 1, i));
  model.belts.push_back(belt);
  model.solver.force_tolerance = 1e-7;
  model.solver.max_newton_iterations = 200;
  model.solver.max_step_length = 0.002;
  ClothSimulator sim(model);
  StepReport rep;
  for (int k = 0; k < 12; ++k) rep = sim.step_to(0.0);
  double pressing = 0;
  for (int i = 0; i < model.mesh.num_nodes(); ++i) pressing += sim.contact_forces().col(i).norm();
  const double polygon = around * 2.0 * std::sin(std::numbers::pi / around);
  std::cout << "belt: normal forces " << pressing << " N (belt " << polygon * tension << " N), length " << rep.belt_length
            << " m (girth " << polygon * r_body << " m), penetration " << rep.max_penetration * 1e3 << " mm\n";
  EXPECT_NEAR(pressing, polygon * tension, 0.03 * polygon * tension);
  EXPECT_NEAR(rep.belt_length, polygon * r_body, 1e-3);
  // without the belt nothing touches
  model.belts.clear();
  ClothSimulator loose(model);
  StepReport none;
  for (int k = 0; k < 3; ++k) none = loose.step_to(0.0);
  EXPECT_EQ(none.contact_nodes, 0);
}

namespace {

/// A band of width w over a fixed horizontal cylinder (radius R, axis z; a long ellipsoid), half
/// wrapped (θ = π): the left leg carries a hanging load T₁, the right end is pulled down at constant
/// speed so that the band slides over the cylinder. Returns the pulling force T₂ at the last step.
double capstan_pull(double mu, double t1, bool fast_options = false, StepReport* totals = nullptr) {
  const double radius = 0.05, leg = 0.08, width = 0.02;
  const double arc = std::numbers::pi * radius, total = 2 * leg + arc;
  const int cells_along = 70, cells_across = 2;
  ClothModel model;
  model.mesh = make_sheet(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), total, width, cells_along, cells_across);
  const double lift = 2e-5;  // just touching
  for (int i = 0; i < model.mesh.num_nodes(); ++i) {
    const double s = model.mesh.positions(0, i), z = model.mesh.positions(1, i) - 0.5 * width;
    const double r = radius + lift;
    Vec3 p;
    if (s < leg) p = Vec3(-r, -(leg - s), z);
    else if (s < leg + arc) {
      const double phi = std::numbers::pi - (s - leg) / radius;
      p = Vec3(r * std::cos(phi), r * std::sin(phi), z);
    } else p = Vec3(r, -(s - leg - arc), z);
    model.mesh.positions.col(i) = p;
  }
  model.material.thickness = 1e-3;
  model.material.young_warp = model.material.young_weft = 1.2e6;
  model.material.shear = 1e5;
  model.material.density = 0.0;
  model.gravity.setZero();
  model.bodies.push_back({"cylinder", Vec3(radius, radius, 10.0), RigidPose{}});
  const int n = model.mesh.num_nodes(), nu = cells_along + 1;
  model.constraints.assign(n, NodeConstraint{});
  model.applied_forces = Mat3X::Zero(3, n);
  for (int j = 0; j <= cells_across; ++j) {
    const double share = (j == 0 || j == cells_across) ? 0.5 / cells_across : 1.0 / cells_across;
    model.applied_forces(1, j * nu) = -t1 * share;  // the hanging load on the left end
    auto& c = model.constraints[j * nu + cells_along];
    c.rule = NodeRule::path;
    c.velocity = Vec3(0, -0.01, 0);  // pulled down 1 cm per second
  }
  model.contact.friction = mu;
  model.contact.stiffness_per_area = 1e8;
  model.contact.slip_smoothing = 1e-4;
  model.solver.force_tolerance = 1e-7;  // N, on end loads of 1 N (1e-8 is at round-off in -O1 builds)
  model.solver.max_lag_iterations = 8;
  if (fast_options) {
    model.solver.krylov_iterations = 30;
    model.solver.early_lag_tolerance_factor = 30;
    model.solver.step_expansion = true;
    model.solver.project_predictor = true;
  }
  ClothSimulator sim(model);
  StepReport sum;
  for (int k = 0; k <= 8; ++k) {  // k = 0: equilibrium under the load with the right end held
    const StepReport r = sim.step_to(0.5 * k);
    sum.newton_iterations += r.newton_iterations;
    sum.factorizations += r.factorizations;
  }
  if (totals) *totals = sum;
  const Mat3X r = sim.reactions();
  double t2 = 0;
  for (int j = 0; j <= cells_across; ++j) t2 -= r(1, j * nu + cells_along);  // the support pulls down
  return t2;
}

}  // namespace

TEST(ClothFriction, BandPulledOverACylinderFollowsTheCapstanLaw) {
  const double t1 = 1.0;
  const double t2_frictionless = capstan_pull(0.0, t1);
  EXPECT_NEAR(t2_frictionless / t1, 1.0, 0.01);
  for (const double mu : {0.2, 0.4}) {
    const double t2 = capstan_pull(mu, t1);
    std::cout << "capstan: mu = " << mu << "  T2/T1 = " << t2 / t1 << "  e^(mu pi) = " << std::exp(mu * std::numbers::pi) << "\n";
    EXPECT_NEAR(t2 / t1 / std::exp(mu * std::numbers::pi), 1.0, 0.05) << "mu = " << mu << ": T2/T1 = " << t2 / t1;
  }
}

TEST(ClothContact, SheetRestingOnAnEllipsoidCarriesItsWeight) {
  ClothModel model;
  const Vec3 axes(0.15, 0.1, 0.08);
  model.mesh = make_sheet(Vec3(-0.07, -0.07, axes.z() + 1e-3), Vec3::UnitX(), Vec3::UnitY(), 0.14, 0.14, 10, 10);
  model.material = FabricMaterial{};  // the paper's fabric, t = 1 mm
  model.bodies.push_back({"torso", axes, RigidPose{}});
  model.gravity = Vec3(0, 0, -9.81);
  model.contact.friction = 0.3;
  model.solver.force_tolerance = 1e-8;
  ClothSimulator sim(model);
  StepReport rep;
  for (int k = 1; k <= 20; ++k) rep = sim.step_to(0.05 * k);
  const double weight = model.material.areal_density() * 0.14 * 0.14 * 9.81;
  const Vec3 support = rep.normal_force + rep.friction_force;
  EXPECT_NEAR(support.z() / weight, 1.0, 0.01) << "support " << support.transpose() << ", weight " << weight;
  std::cout << "sheet on ellipsoid: support / weight = " << support.z() / weight << ", max penetration "
            << rep.max_penetration * 1e3 << " mm, " << rep.contact_nodes << " nodes in contact\n";
  EXPECT_LT(support.head<2>().norm(), 0.01 * weight);
  EXPECT_LT(rep.max_penetration, 0.5e-3);
  EXPECT_GT(rep.contact_nodes, 20);
  // the sheet has settled: its nodes moved less than 0.1 mm in the last step
  const Mat3X before = sim.positions();
  sim.step_to(1.05);
  EXPECT_LT((sim.positions() - before).colwise().norm().maxCoeff(), 1e-4);
}

// The supernodal LLᵀ path (CHOLMOD's supernodal solves) and the simplicial LDLᵀ path (our own
// in-place triangular solves) are independent codes: the same draped sheet must come out of both.
// Also checks that chord steps (factor reuse) happen, i.e. fewer factorizations than iterations.
TEST(ClothSimulator, SupernodalAndSimplicialFactorizationsGiveTheSameDrape) {
  auto drape = [](Factorization kind, StepReport& last) {
    ClothModel model;
    model.mesh = make_sheet(Vec3(-0.07, -0.07, 0.08 + 1e-3), Vec3::UnitX(), Vec3::UnitY(), 0.14, 0.14, 8, 8);
    model.bodies.push_back({"torso", Vec3(0.15, 0.1, 0.08), RigidPose{}});
    model.gravity = Vec3(0, 0, -9.81);
    model.contact.friction = 0.3;
    model.solver.force_tolerance = 1e-9;
    model.solver.factorization = kind;
    ClothSimulator sim(model);
    int factorizations = 0, iterations = 0;
    for (int k = 1; k <= 6; ++k) {
      last = sim.step_to(0.05 * k);
      factorizations += last.factorizations;
      iterations += last.newton_iterations;
    }
    last.factorizations = factorizations;
    last.newton_iterations = iterations;
    return Mat3X(sim.positions());
  };
  StepReport simplicial, supernodal;
  const Mat3X a = drape(Factorization::simplicial, simplicial), b = drape(Factorization::supernodal, supernodal);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_GT(simplicial.contact_nodes, 10);
  EXPECT_LT(simplicial.factorizations, simplicial.newton_iterations);
  EXPECT_GT(supernodal.factorizations, 0);
}

// The projected membrane Hessian (full geometric stiffness, negative eigenvalues clamped) is the
// eigen-clamp of the true Hessian — computed independently here from the library checker's
// central differences of the analytic gradient — both in tension and under compression.
TEST(ClothMembrane, ProjectedHessianIsTheClampedTrueHessian) {
  const FabricMaterial mat = orthotropic();
  const Eigen::Matrix3d q = mat.plane_stress_stiffness();
  const MembraneElement el = skewed_test_element();
  const DifferentiableFunction gradient =
      membrane_functions("membrane", el, q, mat.thickness, MembraneHessian::projected).gradient;
  VecX tension(9), compression(9);
  tension << 0.0, 0.0, 0.0, 0.0235, 0.001, 0.0005, 0.006, 0.0035, 0.021;
  compression << 0.0, 0.0, 0.0, 0.012, 0.0, 0.004, 0.003, 0.002, 0.009;
  const auto r = check_derivatives(gradient, tension);  // exact (PSD) in tension
  EXPECT_TRUE(r[0].passed()) << format_reports(r);
  const MatX fd = finite_difference_jacobian(gradient, compression);
  Eigen::SelfAdjointEigenSolver<Mat9> es(Mat9(0.5 * (fd + fd.transpose())));
  ASSERT_LT(es.eigenvalues().minCoeff(), 0.0);  // the true Hessian is indefinite here
  const Mat9 clamped = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
  Mat9 h, tension_only;
  membrane_energy(el, q, mat.thickness, compression.segment<3>(0), compression.segment<3>(3), compression.segment<3>(6),
                  nullptr, &h, MembraneHessian::projected);
  membrane_energy(el, q, mat.thickness, compression.segment<3>(0), compression.segment<3>(3), compression.segment<3>(6),
                  nullptr, &tension_only);
  EXPECT_LT((h - clamped).norm(), 1e-5 * clamped.norm());
  EXPECT_GT((tension_only - clamped).norm(), 1e-2 * clamped.norm());  // a different matrix: the test can fail
}

namespace {

/// A small sleeve on the study's two arm ellipsoids (elbow at the origin, gravity −y), its
/// shoulder ring (x = −0.3) clamped or held on its plane only; R = 0.06 m and 12 × 8 nodes unless told.
ClothModel small_sleeve(NodeRule shoulder, int around = 12, int rings = 8, double radius = 0.06) {
  ClothModel model;
  model.mesh = make_tube(Vec3(-0.3, 0, 0), Vec3::UnitX(), Vec3::UnitY(), radius, 0.5, around, rings);
  model.bodies.push_back({"upper_arm", Vec3(0.1485, 0.050, 0.050), RigidPose{Eigen::Matrix3d::Identity(), Vec3(-0.1335, 0, 0)}});
  model.bodies.push_back({"forearm", Vec3(0.1420, 0.043, 0.040), RigidPose{Eigen::Matrix3d::Identity(), Vec3(0.1270, 0, 0)}});
  model.gravity = Vec3(0, -9.81, 0);
  model.constraints.assign(model.mesh.num_nodes(), NodeConstraint{});
  for (int i = 0; i < around; ++i) {
    model.constraints[tube_node(around, 0, i)].rule = shoulder;
    model.constraints[tube_node(around, 0, i)].normal = Vec3::UnitX();
  }
  model.contact.friction = 0.5;
  model.solver.force_tolerance = 1e-6;
  model.solver.max_step_length = 0.005;
  model.solver.max_newton_iterations = 200;
  return model;
}

}  // namespace

// The shoulder seam held on its plane: the ring keeps its axial position but drops, and gravity
// lays the sleeve on the arm; a clamped ring holds the whole sleeve off the arm (nothing touches).
// Closed-form check: the seam acts along x only, so at rest the bodies carry the whole weight.
TEST(ClothSimulator, InPlaneShoulderSeamLetsTheSleeveRestOnTheArm) {
  const int around = 12;
  ClothSimulator held(small_sleeve(NodeRule::in_plane)), clamped(small_sleeve(NodeRule::fixed));
  StepReport rh, rc;
  for (int k = 0; k < 12; ++k) rc = clamped.step_to(0.0);
  for (int k = 0; k < 40; ++k) rh = held.step_to(0.0);
  const double weight = held.nodal_area().sum() * FabricMaterial{}.areal_density() * 9.81;
  EXPECT_LT(rc.normal_force.y(), 0.1 * weight);
  EXPECT_GT(rh.contact_nodes, 5);
  EXPECT_GT(rh.normal_force.y(), 0.5 * weight) << "weight " << weight;
  double ring_drop = 0, axial_shift = 0;
  for (int i = 0; i < around; ++i) {
    const int node = tube_node(around, 0, i);
    const Vec3 d = held.positions().col(node) - held.model().mesh.positions.col(node);
    ring_drop = std::min(ring_drop, d.y());
    axial_shift = std::max(axial_shift, std::abs(d.x()));
  }
  std::cout << "in-plane seam: " << rh.contact_nodes << " contact nodes, bodies carry " << rh.normal_force.y() / weight
            << " of the weight, ring drop " << -ring_drop * 1e3 << " mm, axial shift " << axial_shift * 1e3 << " mm\n";
  EXPECT_LT(ring_drop, -2e-3);
  EXPECT_LT(axial_shift, 1e-6);
  // vertical balance at rest: the seam holds along x only, so the bodies carry the whole weight
  EXPECT_NEAR((rh.normal_force + rh.friction_force).y(), weight, 1e-2 * weight);
}

// The paper's thickness study on a coarse sleeve: with the tension-field membrane the resisting
// torque of a 2 mm sleeve is about double that of a 1 mm one (membrane and weight ∝ t); the
// Saint Venant–Kirchhoff membrane, which resists the bend's compressed side, is far from that ratio.
namespace {
/// The forearm's motion of the small-sleeve studies: flexion to `degrees` over 1 s.
void flex_forearm_to(ClothModel& model, double degrees) {
  model.motions.push_back({1, Vec3::Zero(), Vec3::UnitZ(), {0.0, 1.0}, {0.0, degrees * std::numbers::pi / 180}});
}
/// The largest resisting torque about the elbow over the flexion, in 10 steps (after settling).
double peak_torque_over_flexion(ClothSimulator& sim) {
  double peak = 0;
  for (int k = 1; k <= 10; ++k) {
    sim.step_to(0.1 * k);
    peak = std::max(peak, sim.resisting_torque(1, Vec3::Zero(), Vec3::UnitZ()));
  }
  return peak;
}
}  // namespace

TEST(ClothSimulator, TensionFieldSleeveTorqueDoublesWithThickness) {
  auto flexed_torque = [](double thickness, double compression_stiffness) {
    ClothModel model = small_sleeve(NodeRule::in_plane);
    model.material.thickness = thickness;
    model.material.compression_stiffness = compression_stiffness;
    model.solver.force_tolerance = 1e-5;
    flex_forearm_to(model, 30.0);
    ClothSimulator sim(model);
    for (int k = 0; k < 12; ++k) sim.step_to(0.0);
    return peak_torque_over_flexion(sim);
  };
  const double thin = flexed_torque(1e-3, 0.01), thick = flexed_torque(2e-3, 0.01);
  const double svk_thin = flexed_torque(1e-3, 1.0), svk_thick = flexed_torque(2e-3, 1.0);
  std::cout << "peak torque to 30°, 96-node sleeve: tension field " << thin << " / " << thick << " N·m (ratio "
            << thick / thin << "), Saint Venant–Kirchhoff " << svk_thin << " / " << svk_thick << " (ratio "
            << svk_thick / svk_thin << ")\n";
  EXPECT_GT(thin, 0.0);
  EXPECT_NEAR(thick / thin, 2.0, 0.4);
  EXPECT_GT(std::abs(svk_thick / svk_thin - 2.0), 0.5);  // the test tells the two laws apart
}

// Quasi-static steps must not depend on the step length. With the proximal term centred at each
// step's start, its drag m Δx/h² ∝ 1/h stays in every converged step (the 600-node sleeve's
// torque at 20°: 0.080 / 0.109 / 0.165 N·m with 57 / 114 / 228 steps to 57°); centred on the
// iterate it only damps Newton, and halving the steps changes the torque by ~2% (0.048 / 0.047).
TEST(ClothSimulator, QuasiStaticSleeveTorqueDoesNotDependOnTheStepLength) {
  auto torque_at_20deg = [](int steps, ProximalCentre centre, double scale = 1.0) {
    ClothModel model = small_sleeve(NodeRule::in_plane);
    model.solver.force_tolerance = 1e-5;
    model.solver.max_newton_iterations = 500;
    model.solver.proximal_centre = centre;
    model.solver.proximal_scale = scale;
    flex_forearm_to(model, 20.0);
    ClothSimulator sim(model);
    for (int k = 0; k < 12; ++k) sim.step_to(0.0);
    for (int k = 1; k <= steps; ++k) sim.step_to(double(k) / steps);
    return sim.resisting_torque(1, Vec3::Zero(), Vec3::UnitZ());
  };
  const double r10 = torque_at_20deg(10, ProximalCentre::recentred), r40 = torque_at_20deg(40, ProximalCentre::recentred);
  const double s10 = torque_at_20deg(10, ProximalCentre::step_start), s40 = torque_at_20deg(40, ProximalCentre::step_start);
  std::cout << "torque at 20°, 10 / 40 steps: recentred " << r10 << " / " << r40 << ", step_start " << s10 << " / " << s40
            << " N·m\n";
  EXPECT_NEAR(r40 / r10, 1.0, 0.03);
  // the drag the test guards against: its share grows as the step count (4× the steps: measured 3.2×)
  EXPECT_GT(s10 - r10, 0.01 * r10);
  EXPECT_GT(s40 - r40, 2.5 * (s10 - r10));
  // and it scales with the proximal weight (simulation.proximal_scale): a quarter of the weight,
  // about a quarter of the drag
  const double q40 = torque_at_20deg(40, ProximalCentre::step_start, 0.25);
  std::cout << "step_start, 40 steps, proximal_scale 0.25: " << q40 << " N·m\n";
  EXPECT_NEAR((q40 - r40) / (s40 - r40), 0.25, 0.1);
}

// A tube generated inside the arm (smaller than it) is put on the arm by the settle steps: the
// predictor puts swallowed nodes back on the surface and contact holds them there, so it ends
// stretched around the arm. The paper's fit study needs that: its R = 0.06 m sleeve is the tight
// one. Measured on this mesh with the bodies' girth grown from 70% to full size instead (pulled
// on): the same rings to 0.05 mm, for tubes 1.7 cm inside the arm, so no donning procedure is used.
namespace {
/// The 96-node sleeve of radius `radius` on an arm that fills a 0.06 m tube (docs/cloth.md, "Fit"),
/// settled 24 steps, its forearm to flex to 30°.
std::unique_ptr<ClothSimulator> settled_filled_arm_sleeve(double radius, double friction = 0.5, int around = 12,
                                                          int rings = 8) {
  ClothModel model = small_sleeve(NodeRule::in_plane, around, rings, radius);
  model.contact.friction = friction;
  model.bodies[0].semi_axes = Vec3(0.1485, 0.062, 0.062);
  model.bodies[1].semi_axes = Vec3(0.1420, 0.062, 0.060);
  model.solver.force_tolerance = 1e-5;
  model.solver.project_predictor = true;
  flex_forearm_to(model, 30.0);
  auto sim = std::make_unique<ClothSimulator>(model);
  for (int k = 0; k < 24; ++k) sim->step_to(0.0);
  return sim;
}
}  // namespace

TEST(ClothSimulator, ATubeGeneratedInsideTheArmSettlesStretchedAroundIt) {
  const int around = 12;
  for (const double radius : {0.06, 0.05}) {
    const std::unique_ptr<ClothSimulator> sim = settled_filled_arm_sleeve(radius);
    // the ring over the upper arm's middle (ring 2, x ≈ −0.157 m) and the arm's radius there
    const double x = sim->model().mesh.positions(0, tube_node(around, 2, 0));
    const double xl = x + 0.1335, arm = 0.062 * std::sqrt(1.0 - (xl / 0.1485) * (xl / 0.1485));
    double smallest = 1, largest = 0;
    for (int i = 0; i < around; ++i) {
      const Vec3 p = sim->positions().col(tube_node(around, 2, i));
      smallest = std::min(smallest, std::hypot(p.y(), p.z()));
      largest = std::max(largest, std::hypot(p.y(), p.z()));
    }
    std::cout << "tube R " << radius << " inside a " << arm << " m arm: ring radius " << smallest << " .. " << largest << " m\n";
    EXPECT_GT(arm, radius);
    EXPECT_GT(smallest, 0.995 * arm) << radius;  // on the arm all around, i.e. stretched
    EXPECT_LT(largest, 1.001 * arm) << radius;
  }
}

// The paper's fit trend on the filled arm: the tight sleeve (R = 0.06 m, stretched around the arm)
// resists flexion more than the loose one (R = 0.07 m). On the adult arm of sleeve.yaml, where
// both are loose, it is the other way round (docs/cloth.md).
TEST(ClothSimulator, OnAFilledArmTheTighterSleeveResistsMore) {
  const double tight = peak_torque_over_flexion(*settled_filled_arm_sleeve(0.06));
  const double loose = peak_torque_over_flexion(*settled_filled_arm_sleeve(0.07));
  std::cout << "peak torque to 30°, 96-node sleeve on the filled arm: R 0.06 " << tight << ", R 0.07 " << loose
            << " N·m (ratio " << tight / loose << ")\n";
  EXPECT_GT(tight, 1.2 * loose);
}

// The paper's friction trend on the same tight sleeve: with μ = 0.1 its end slides down the rising
// forearm, with μ = 0.5 it barely moves (600 nodes, 1° steps to 45°: 23.6 against 9.4 mm,
// docs/cloth.md), and the low-friction sleeve resists less. A 16 × 13 tube: on the 12 × 8 one the
// slides differ by only a third.
TEST(ClothSimulator, OnAFilledArmLowFrictionLetsTheTightSleeveSlide) {
  const int around = 16, rings = 13, end_ring = rings - 1;
  auto flex = [&](double friction, double& peak) {
    const std::unique_ptr<ClothSimulator> sim = settled_filled_arm_sleeve(0.06, friction, around, rings);
    peak = peak_torque_over_flexion(*sim);
    // the end ring's move along the forearm's axis, which has turned 30° about z
    const double a = 30.0 * std::numbers::pi / 180;
    const Vec3 axis(std::cos(a), std::sin(a), 0);
    double slide = 0;
    for (int i = 0; i < around; ++i) {
      const int node = tube_node(around, end_ring, i);
      slide += (sim->positions().col(node).dot(axis) - sim->model().mesh.positions(0, node)) / around;
    }
    return slide;
  };
  double peak_high = 0, peak_low = 0;
  const double high = flex(0.5, peak_high), low = flex(0.1, peak_low);
  std::cout << "tight sleeve on the filled arm, 30°: end slides " << high * 1e3 << " mm (mu 0.5) / " << low * 1e3
            << " mm (mu 0.1), peak torque " << peak_high << " / " << peak_low << " N·m\n";
  EXPECT_LT(low, 0.0);  // down the forearm, toward the elbow
  // 208 nodes, 3° steps: measured 1.37× as far and half the torque
  EXPECT_LT(low, 1.2 * high);
  EXPECT_GT(peak_high, 1.5 * peak_low);
}

// The pinch torque (ClothSimulator::pinch_torque) is the part of the resisting torque from nodes
// that two bodies press from opposite sides: all of it for a patch caught in the lens where two
// spheres overlap, none of it for a patch lying on one sphere under gravity.
TEST(ClothContact, PinchTorqueIsThePartFromFabricPressedByTwoBodies) {
  auto patch = [](const Vec3& origin, const Vec3& v_axis, bool second_body, const Vec3& gravity) {
    ClothModel model;
    model.mesh = make_sheet(origin, Vec3::UnitY(), v_axis, 0.02, 0.02, 2, 2);
    model.bodies.push_back({"a", Vec3::Constant(0.05), RigidPose{}});
    if (second_body) model.bodies.push_back({"b", Vec3::Constant(0.05), RigidPose{Eigen::Matrix3d::Identity(), Vec3(0.08, 0, 0)}});
    model.gravity = gravity;
    model.contact.stiffness_per_area = 1e6;
    model.contact.friction = 0.5;  // holds the resting patch on the sphere's curved top
    model.solver.force_tolerance = 1e-7;
    auto sim = std::make_unique<ClothSimulator>(model);
    for (int k = 0; k < 20; ++k) sim->step_to(0.0);
    return sim;
  };
  // in the lens (x = 0.03 .. 0.05 between spheres at x = 0 and 0.08), off the axis so that A's
  // push (+x) has a moment about z
  const auto caught = patch(Vec3(0.04, 0.005, -0.01), Vec3::UnitZ(), true, Vec3::Zero());
  const double total = caught->resisting_torque(0, Vec3::Zero(), Vec3::UnitZ());
  const double pinched = caught->pinch_torque(0, Vec3::Zero(), Vec3::UnitZ());
  // on top of sphere A only, offset in y so that the weight has a moment about x
  const auto resting = patch(Vec3(-0.01, 0.005, 0.0499), Vec3::UnitX(), false, Vec3(0, 0, -9.81));
  const double on_top = resting->resisting_torque(0, Vec3::Zero(), Vec3::UnitX());
  std::cout << "lens patch: torque " << total << ", pinched part " << pinched << " N·m; resting patch: torque " << on_top
            << ", pinched part " << resting->pinch_torque(0, Vec3::Zero(), Vec3::UnitX()) << " N·m\n";
  EXPECT_GT(std::abs(total), 1e-4);
  EXPECT_NEAR(pinched, total, 1e-12 * std::abs(total));
  EXPECT_GT(std::abs(on_top), 1e-6);
  EXPECT_EQ(resting->pinch_torque(0, Vec3::Zero(), Vec3::UnitX()), 0.0);
}

// Static friction with a fixed slip smoothing ε creeps: re-anchored every step, a node that a
// sub-critical load F holds slides by 0.29 ε per step at F = μλ/2, so the creep grows with
// the number of steps. With contact.slip_speed (ε = slip_speed × h) its rate does not depend on
// the step. A sheet on a nearly flat body (a 10 m sphere) under gravity tilted to half the
// friction limit, 1 s of quasi-static steps at rest.
TEST(ClothFriction, SlipSpeedMakesStaticFrictionCreepIndependentOfTheStep) {
  auto creep = [](int steps, double slip_speed) {
    ClothModel model;
    model.mesh = make_sheet(Vec3(-0.05, -0.05, -1e-4), Vec3::UnitX(), Vec3::UnitY(), 0.1, 0.1, 2, 2);
    model.bodies.push_back({"ground", Vec3::Constant(10.0), RigidPose{Eigen::Matrix3d::Identity(), Vec3(0, 0, -10)}});
    const double mu = 0.5;
    model.gravity = Vec3(0.5 * mu * 9.81, 0, -9.81);
    model.contact.friction = mu;
    model.contact.stiffness_per_area = 1e6;
    model.contact.slip_smoothing = 1e-3;
    model.contact.slip_speed = slip_speed;
    model.solver.force_tolerance = 1e-9;
    ClothSimulator sim(model);
    for (int k = 0; k < 10; ++k) sim.step_to(0.0);
    const double x0 = sim.positions().row(0).mean();
    for (int k = 1; k <= steps; ++k) sim.step_to(double(k) / steps);
    return sim.positions().row(0).mean() - x0;
  };
  const double fixed10 = creep(10, 0.0), fixed40 = creep(40, 0.0);
  const double speed10 = creep(10, 1e-3), speed40 = creep(40, 1e-3);
  std::cout << "creep over 1 s, 10 / 40 steps: fixed eps " << fixed10 * 1e3 << " / " << fixed40 * 1e3
            << " mm, slip_speed " << speed10 * 1e3 << " / " << speed40 * 1e3 << " mm\n";
  EXPECT_GT(fixed10, 0.0);
  EXPECT_NEAR(fixed40 / fixed10, 4.0, 0.4);  // the creep the option removes
  EXPECT_GT(speed10, 0.0);
  EXPECT_NEAR(speed40 / speed10, 1.0, 0.05);
  EXPECT_LT(speed40, 1e-3 * 1.0);  // at most slip_speed × the duration
}

// The solver options that change the Newton path, not the answer — CG preconditioned with a stale
// factor (krylov_iterations), loose early lag passes, step expansion, the projected predictor —
// on the capstan band (a unique steady sliding state with a closed form): the same pull within
// 0.1 %, the capstan law within 5 %, and the Krylov path factorizes less. (A drape is no test here:
// a sheet draped over a tilting body has several equilibria and different paths find different ones.)
TEST(ClothFriction, KrylovAndPredictorOptionsKeepTheCapstanLaw) {
  const double mu = 0.4, t1 = 1.0;
  StepReport plain, fast;
  const double t2_plain = capstan_pull(mu, t1, false, &plain), t2_fast = capstan_pull(mu, t1, true, &fast);
  std::cout << "capstan mu 0.4: chord " << plain.newton_iterations << " iterations / " << plain.factorizations
            << " factorizations, options " << fast.newton_iterations << " / " << fast.factorizations << "\n";
  EXPECT_NEAR(t2_fast / t2_plain, 1.0, 1e-3);
  EXPECT_NEAR(t2_fast / t1 / std::exp(mu * std::numbers::pi), 1.0, 0.05);
  EXPECT_LT(fast.factorizations, plain.factorizations);
}
