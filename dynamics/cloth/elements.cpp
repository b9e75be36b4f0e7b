#include "dynamics/cloth/elements.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <stdexcept>

namespace predyn::cloth {

double FabricMaterial::bending_stiffness() const {
  const double e = std::sqrt(young_warp * young_weft);
  return bending_scale * e * thickness * thickness * thickness / (12.0 * (1.0 - poisson_warp_weft * poisson_weft_warp()));
}

void FabricMaterial::validate() const {
  auto positive = [](double v, const char* what) {
    if (!(v > 0) || !std::isfinite(v)) throw std::invalid_argument(fmt::format("material: {} must be > 0, got {}", what, v));
  };
  positive(young_warp, "young_warp");
  positive(young_weft, "young_weft");
  positive(shear, "shear");
  positive(thickness, "thickness");
  if (!(density >= 0) || !std::isfinite(density))
    throw std::invalid_argument(fmt::format("material: density must be >= 0, got {}", density));
  if (!(bending_scale >= 0)) throw std::invalid_argument(fmt::format("material: bending_scale must be >= 0, got {}", bending_scale));
  if (!(poisson_warp_weft * poisson_weft_warp() < 1.0) || !std::isfinite(poisson_warp_weft))
    throw std::invalid_argument(fmt::format(
        "material: poisson {} with E_warp {} and E_weft {} gives ν₁₂ν₂₁ = {} ≥ 1 (stiffness not positive definite)",
        poisson_warp_weft, young_warp, young_weft, poisson_warp_weft * poisson_weft_warp()));
}

MembraneElement make_membrane_element(const Eigen::Matrix<double, 2, 3>& uv) {
  Eigen::Matrix2d dm;
  dm << uv.col(1) - uv.col(0), uv.col(2) - uv.col(0);
  const Eigen::Matrix2d bm = dm.inverse();
  MembraneElement e;
  // F = [x1−x0, x2−x0] Bm  ⇒  g1 = Bm row 0, g2 = Bm row 1, g0 = −(g1 + g2)
  e.shape_gradients.col(1) = bm.row(0).transpose();
  e.shape_gradients.col(2) = bm.row(1).transpose();
  e.shape_gradients.col(0) = -(e.shape_gradients.col(1) + e.shape_gradients.col(2));
  e.rest_area = 0.5 * std::abs(dm.determinant());
  return e;
}

Mat32 deformation_gradient(const MembraneElement& e, const Vec3& x0, const Vec3& x1, const Vec3& x2) {
  const auto& g = e.shape_gradients;
  return x0 * g.col(0).transpose() + x1 * g.col(1).transpose() + x2 * g.col(2).transpose();
}

Eigen::Vector3d green_strain(const Mat32& F) {
  const Eigen::Matrix2d c = F.transpose() * F;
  return {0.5 * (c(0, 0) - 1.0), 0.5 * (c(1, 1) - 1.0), c(0, 1)};
}

double membrane_energy(const MembraneElement& e, const Eigen::Matrix3d& q, double thickness, const Vec3& x0,
                       const Vec3& x1, const Vec3& x2, Vec9* gradient, Mat9* hessian, MembraneHessian kind) {
  const Mat32 F = deformation_gradient(e, x0, x1, x2);
  const Eigen::Vector3d eps = green_strain(F);
  const Eigen::Vector3d s = q * eps;  // [S11, S22, S12]
  const double vol = e.rest_area * thickness;
  const double energy = 0.5 * vol * eps.dot(s);
  if (!gradient && !hessian) return energy;
  Eigen::Matrix2d S;
  S << s[0], s[2], s[2], s[1];
  const auto& g = e.shape_gradients;
  if (gradient) {
    const Mat32 P = F * S;  // first Piola–Kirchhoff (per unit thickness·area)
    for (int a = 0; a < 3; ++a) gradient->segment<3>(3 * a) = vol * P * g.col(a);
  }
  if (hessian) {
    // B (3×9): rows ∂ε/∂x_a
    Eigen::Matrix<double, 3, 9> B;
    const Vec3 f0 = F.col(0), f1 = F.col(1);
    for (int a = 0; a < 3; ++a) {
      B.block<1, 3>(0, 3 * a) = g(0, a) * f0.transpose();
      B.block<1, 3>(1, 3 * a) = g(1, a) * f1.transpose();
      B.block<1, 3>(2, 3 * a) = g(0, a) * f1.transpose() + g(1, a) * f0.transpose();
    }
    *hessian = vol * B.transpose() * q * B;
    if (kind == MembraneHessian::projected) {
      // exact Hessian (geometric stiffness with the full S), negative eigenvalues clamped to 0
      for (int a = 0; a < 3; ++a)
        for (int c = 0; c < 3; ++c) hessian->block<3, 3>(3 * a, 3 * c).diagonal().array() += vol * g.col(a).dot(S * g.col(c));
      Eigen::SelfAdjointEigenSolver<Mat9> es9(*hessian);
      if (es9.eigenvalues()[0] < 0.0)
        *hessian = es9.eigenvectors() * es9.eigenvalues().cwiseMax(0.0).asDiagonal() * es9.eigenvectors().transpose();
      return energy;
    }
    // geometric stiffness with the tensile part of S only (PSD)
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es;
    es.computeDirect(S);
    const Eigen::Vector2d lam = es.eigenvalues().cwiseMax(0.0);
    const Eigen::Matrix2d s_plus = es.eigenvectors() * lam.asDiagonal() * es.eigenvectors().transpose();
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        const double k = vol * g.col(a).dot(s_plus * g.col(b));
        hessian->block<3, 3>(3 * a, 3 * b).diagonal().array() += k;
      }
  }
  return energy;
}

double dihedral_angle(const Vec3& xe0, const Vec3& xe1, const Vec3& xa, const Vec3& xb, Vec12* gradient) {
  const Vec3 e = xe1 - xe0;
  const Vec3 na = e.cross(xa - xe0);        // triangle e0 → e1 → a
  const Vec3 nb = (-e).cross(xb - xe1);     // triangle e1 → e0 → b
  const double le = e.norm();
  const double na2 = na.squaredNorm(), nb2 = nb.squaredNorm();
  const Vec3 ua = na / std::sqrt(na2), ub = nb / std::sqrt(nb2);
  const double theta = std::atan2(ua.cross(ub).dot(e / le), ua.dot(ub));
  if (gradient) {
    // Moving the opposite node a along its triangle's normal by δ turns that triangle by δ/h_a
    // (h_a = |n_a|/|e|); the edge nodes share the counter-forces by lever rule along the edge.
    const Vec3 ga = -le / na2 * na;
    const Vec3 gb = -le / nb2 * nb;
    const double sa = (xa - xe0).dot(e) / (le * le), sb = (xb - xe0).dot(e) / (le * le);
    gradient->segment<3>(0) = -(1.0 - sa) * ga - (1.0 - sb) * gb;
    gradient->segment<3>(3) = -sa * ga - sb * gb;
    gradient->segment<3>(6) = ga;
    gradient->segment<3>(9) = gb;
  }
  return theta;
}

double bending_energy(const BendingElement& e, const Vec3& xe0, const Vec3& xe1, const Vec3& xa, const Vec3& xb,
                      Vec12* gradient, Mat12* hessian) {
  Vec12 dtheta;
  const double theta = dihedral_angle(xe0, xe1, xa, xb, (gradient || hessian) ? &dtheta : nullptr);
  const double d = theta - e.rest_angle;
  if (gradient) *gradient = 2.0 * e.stiffness * d * dtheta;
  if (hessian) *hessian = 2.0 * e.stiffness * dtheta * dtheta.transpose();
  return e.stiffness * d * d;
}

}  // namespace predyn::cloth
