#include "dynamics/cloth/elements.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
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
  if (!(compression_stiffness >= 0.0 && compression_stiffness <= 1.0))
    throw std::invalid_argument(
        fmt::format("material: compression_stiffness must be in [0, 1] (1 = no wrinkling), got {}", compression_stiffness));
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

namespace {

/// Voigt vector of n nᵀ (shear doubled) for n = (cos φ, sin φ), written in ψ = 2φ, and its first two
/// derivatives in ψ.
struct WrinkleDirection {
  Eigen::Vector3d v, dv, ddv;
  explicit WrinkleDirection(double psi) {
    const double c = std::cos(psi), s = std::sin(psi);
    v = {0.5 * (1.0 + c), 0.5 * (1.0 - c), s};
    dv = {-0.5 * s, 0.5 * s, c};
    ddv = {-0.5 * c, 0.5 * c, -s};
  }
};

/// The energy a wrinkle across n releases, (vᵀσ)²/(vᵀQv) when vᵀσ < 0 (else none).
double wrinkle_release(const Eigen::Matrix3d& q, const Eigen::Vector3d& sigma, double psi) {
  const WrinkleDirection d(psi);
  const double n = d.v.dot(sigma);
  return n < 0.0 ? n * n / d.v.dot(q * d.v) : 0.0;
}

/// N = vᵀσ, D = vᵀQv and the stationarity function h = 2N'D − N D' of N²/D with h' (primes: d/dψ).
struct WrinkleStationarity {
  double n, dn, den, dden, h, dh;
  WrinkleStationarity(const Eigen::Matrix3d& q, const Eigen::Vector3d& sigma, const WrinkleDirection& d) {
    const Eigen::Vector3d qv = q * d.v;
    n = d.v.dot(sigma), dn = d.dv.dot(sigma);
    const double ddn = d.ddv.dot(sigma);
    den = d.v.dot(qv), dden = 2.0 * d.dv.dot(qv);
    const double ddden = 2.0 * (d.ddv.dot(qv) + d.dv.dot(q * d.dv));
    h = 2.0 * dn * den - n * dden;
    dh = 2.0 * ddn * den + dn * dden - n * ddden;
  }
};

/// Newton on h = 0 from ψ inside (lo, hi); false when a step leaves the bracket or the wrinkle's
/// side (N < 0), does not head for a maximum (h' ≤ 0) or has not converged in 12 steps.
bool newton_wrinkle_angle(const Eigen::Matrix3d& q, const Eigen::Vector3d& sigma, double lo, double hi, double& psi) {
  for (int it = 0; it < 12; ++it) {
    const WrinkleStationarity st(q, sigma, WrinkleDirection(psi));
    if (!(st.n < 0.0) || !(st.dh > 0.0)) return false;
    const double delta = st.h / st.dh;
    psi -= delta;
    if (!(psi > lo && psi < hi)) return false;
    if (std::abs(delta) < 1e-12) return true;
  }
  return false;  // not converged: the certificate and the tangent assume a stationary ψ
}

/// True when ψ is the global optimum: the relaxed stress σ − (N/D) Qv, which has n as a null
/// direction at a stationary ψ, has a non-negative trace, so S_rel ⪰ 0 is the KKT certificate of
/// the convex relaxation (a stationary ψ with a compressive remaining stress is a spurious one).
bool certified_wrinkle_angle(const Eigen::Matrix3d& q, const Eigen::Vector3d& sigma, double psi) {
  const WrinkleDirection d(psi);
  const Eigen::Vector3d qv = q * d.v;
  const Eigen::Vector3d s_rel = sigma - (d.v.dot(sigma) / d.v.dot(qv)) * qv;
  return s_rel[0] + s_rel[1] >= 0.0;
}

/// ψ = 2φ maximizing the released energy. From a hint (the element's last ψ) Newton alone, kept
/// when it converges to a certified optimum. Otherwise the scan covers only the window where a
/// wrinkle releases energy at all: N(ψ) = nᵀSn = m − R cos(ψ − ψ₀) (m the mean principal stress, R
/// half their difference, ψ₀ twice the most compressive direction) is negative for |ψ − ψ₀| < β,
/// cos β = m/R. A scan of the whole circle can step over that window when the compression is slight.
/// Then Newton from the best of 12 samples, and where Newton leaves the bracket around it a
/// golden-section search on the bracket first.
double best_wrinkle_angle(const Eigen::Matrix3d& q, const Eigen::Vector3d& sigma, double hint) {
  constexpr int kScan = 12;
  if (std::isfinite(hint)) {
    constexpr double kHintBracket = std::numbers::pi / 6;
    double psi = hint;
    if (newton_wrinkle_angle(q, sigma, hint - kHintBracket, hint + kHintBracket, psi) &&
        certified_wrinkle_angle(q, sigma, psi))
      return psi;
  }
  const double mean = 0.5 * (sigma[0] + sigma[1]), radius = std::hypot(0.5 * (sigma[0] - sigma[1]), sigma[2]);
  const double psi0 = std::atan2(sigma[2], 0.5 * (sigma[0] - sigma[1])) + std::numbers::pi;
  const double beta = radius > 0.0 ? std::acos(std::clamp(mean / radius, -1.0, 1.0)) : std::numbers::pi;
  const double window_lo = psi0 - beta, step = 2.0 * beta / kScan;
  double best = -1.0, start = psi0;
  for (int k = 0; k < kScan; ++k) {
    const double psi_k = window_lo + (k + 0.5) * step;
    const double f = wrinkle_release(q, sigma, psi_k);
    if (f > best) best = f, start = psi_k;
  }
  double lo = std::max(start - step, window_lo), hi = std::min(start + step, psi0 + beta), psi = start;
  if (newton_wrinkle_angle(q, sigma, lo, hi, psi)) return psi;
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo);
  double fa = wrinkle_release(q, sigma, a), fb = wrinkle_release(q, sigma, b);
  for (int it = 0; it < 40; ++it) {
    if (fa > fb) {
      hi = b, b = a, fb = fa;
      a = hi - golden * (hi - lo), fa = wrinkle_release(q, sigma, a);
    } else {
      lo = a, a = b, fa = fb;
      b = lo + golden * (hi - lo), fb = wrinkle_release(q, sigma, b);
    }
  }
  psi = 0.5 * (lo + hi);
  double polished = psi;
  return newton_wrinkle_angle(q, sigma, psi - 1e-3, psi + 1e-3, polished) ? polished : psi;
}

}  // namespace

MembraneResponse membrane_response(const Eigen::Matrix3d& q, const Eigen::Vector3d& eps, double compression_stiffness,
                                   double* wrinkle_angle) {
  MembraneResponse r;
  const Eigen::Vector3d sigma = q * eps;
  const double full = 0.5 * eps.dot(sigma);
  r.energy_density = full;
  r.stress = sigma;
  r.tangent = q;
  if (compression_stiffness >= 1.0) return r;
  // taut: both principal stresses ≥ 0
  if (sigma[0] >= 0.0 && sigma[1] >= 0.0 && sigma[0] * sigma[1] >= sigma[2] * sigma[2]) return r;
  double relaxed = 0.0;
  Eigen::Vector3d s_rel = Eigen::Vector3d::Zero();
  Eigen::Matrix3d c_rel = Eigen::Matrix3d::Zero();
  if (eps[0] <= 0.0 && eps[1] <= 0.0 && eps[0] * eps[1] >= 0.25 * eps[2] * eps[2]) {
    r.state = MembraneState::slack;  // E ⪯ 0: the fabric shortens freely in every direction
    const double mean = 0.5 * (eps[0] + eps[1]), half_gap = std::hypot(0.5 * (eps[0] - eps[1]), 0.5 * eps[2]);
    r.wrinkle_strain = -(mean - half_gap);
  } else {
    r.state = MembraneState::wrinkled;
    const double psi = best_wrinkle_angle(q, sigma, wrinkle_angle ? *wrinkle_angle : kNoWrinkleAngle);
    if (wrinkle_angle) *wrinkle_angle = psi;
    const WrinkleDirection d(psi);
    const WrinkleStationarity st(q, sigma, d);
    if (!(st.n < 0.0)) {  // cannot happen (ψ lies in the window where N < 0); keep the full law
      r.state = MembraneState::taut;
      return r;
    }
    const Eigen::Vector3d qv = q * d.v;
    const double n = st.n, den = st.den;
    relaxed = full - 0.5 * n * n / den;
    r.wrinkle_strain = -n / den;
    s_rel = sigma - (n / den) * qv;
    // Hessian of min_ψ g(ε, ψ), g = ½εᵀQε − N²/2D: g_εε − g_εψ g_εψᵀ / g_ψψ (the wrinkles turn with ε)
    c_rel = q - qv * qv.transpose() / den;
    const double g_psipsi = -n * st.dh / (2.0 * den * den);
    if (g_psipsi > 0.0) {
      const Eigen::Vector3d g_epspsi = -(st.dn / den - n * st.dden / (den * den)) * qv - (n / den) * (q * d.dv);
      c_rel -= g_epspsi * g_epspsi.transpose() / g_psipsi;
    }
  }
  const double k = compression_stiffness;
  r.energy_density = relaxed + k * (full - relaxed);
  r.stress = s_rel + k * (sigma - s_rel);
  r.tangent = c_rel + k * (q - c_rel);
  return r;
}

/// Element energy, gradient and Hessian from the stress and tangent of the membrane law at F.
static double membrane_energy_from_response(const MembraneElement& e, const Mat32& F, const Eigen::Vector3d& s,
                                            const Eigen::Matrix3d& tangent, double vol, double energy_density,
                                            Vec9* gradient, Mat9* hessian, MembraneHessian kind) {
  const double energy = vol * energy_density;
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
    *hessian = vol * B.transpose() * tangent * B;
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

double membrane_energy(const MembraneElement& e, const Eigen::Matrix3d& q, double thickness, const Vec3& x0,
                       const Vec3& x1, const Vec3& x2, Vec9* gradient, Mat9* hessian, MembraneHessian kind,
                       double compression_stiffness, double* wrinkle_angle) {
  const Mat32 F = deformation_gradient(e, x0, x1, x2);
  const Eigen::Vector3d eps = green_strain(F);
  const double vol = e.rest_area * thickness;
  if (compression_stiffness < 1.0) {
    const MembraneResponse resp = membrane_response(q, eps, compression_stiffness, wrinkle_angle);
    return membrane_energy_from_response(e, F, resp.stress, resp.tangent, vol, resp.energy_density, gradient, hessian, kind);
  }
  return membrane_energy_from_response(e, F, q * eps, q, vol, 0.5 * eps.dot(q * eps), gradient, hessian, kind);
}

double belt_segment_energy(double tension, const Vec3& xa, const Vec3& xb, Eigen::Matrix<double, 6, 1>* gradient,
                           Eigen::Matrix<double, 6, 6>* hessian) {
  const Vec3 d = xb - xa;
  const double len = d.norm();
  if (gradient) gradient->setZero();
  if (hessian) hessian->setZero();
  if (!(len > 0.0)) return 0.0;  // a collapsed segment: no direction, no force
  const Vec3 u = d / len;
  if (gradient) {
    gradient->head<3>() = -tension * u;
    gradient->tail<3>() = tension * u;
  }
  if (hessian) {
    const Eigen::Matrix3d h = (tension / len) * (Eigen::Matrix3d::Identity() - u * u.transpose());
    *hessian << h, -h, -h, h;
  }
  return tension * len;
}

double dihedral_angle(const Vec3& xe0, const Vec3& xe1, const Vec3& xa, const Vec3& xb, Vec12* gradient) {
  const Vec3 e = xe1 - xe0;
  const Vec3 na = e.cross(xa - xe0);     // triangle e0 → e1 → a
  const Vec3 nb = (-e).cross(xb - xe1);  // triangle e1 → e0 → b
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

namespace {

/// C¹ smoothstep of the height ratio q: 0 at q ≤ q₀, 1 at q ≥ q₁; its derivative in *slope.
double bending_fade(double q, double* slope) {
  constexpr double q0 = bending_fade_end, q1 = bending_fade_start;
  if (q >= q1 || q <= q0) {
    *slope = 0.0;
    return q >= q1 ? 1.0 : 0.0;
  }
  const double s = (q - q0) / (q1 - q0);
  *slope = 6.0 * s * (1.0 - s) / (q1 - q0);
  return s * s * (3.0 - 2.0 * s);
}

/// ∂q/∂(x_e0, x_e1, x_apex) of q = c |n|/|e|², n = e × w, e = x_e1 − x_e0, w = x_apex − x_e0 (|n|
/// is twice the triangle's area, for either apex of the hinge).
Eigen::Matrix<double, 9, 1> height_ratio_gradient(double c, const Vec3& e, const Vec3& w) {
  const Vec3 n = e.cross(w);
  const double ln = n.norm(), le2 = e.squaredNorm();
  const Vec3 nh = n / ln;
  const Vec3 d_e = w.cross(nh) / le2 - 2.0 * ln / (le2 * le2) * e;  // ∂/∂e (|n| and |e|² parts)
  const Vec3 d_w = nh.cross(e) / le2;
  Eigen::Matrix<double, 9, 1> g;
  g.segment<3>(0) = -c * (d_e + d_w);
  g.segment<3>(3) = c * d_e;
  g.segment<3>(6) = c * d_w;
  return g;
}

}  // namespace

double bending_energy(const BendingElement& e, const Vec3& xe0, const Vec3& xe1, const Vec3& xa, const Vec3& xb,
                      Vec12* gradient, Mat12* hessian) {
  // how flat each triangle has been squeezed (q = 1 at rest); a collapsed one ends the hinge
  double fa = 1.0, fb = 1.0, sa = 0.0, sb = 0.0;
  const Vec3 edge = xe1 - xe0;
  const double le2 = edge.squaredNorm();
  if (!(le2 > 0.0)) {
    fa = fb = 0.0;  // the hinge edge itself collapsed: no direction to bend about
  } else {
    if (e.inverse_rest_aspect_a > 0.0) fa = bending_fade(e.inverse_rest_aspect_a * edge.cross(xa - xe0).norm() / le2, &sa);
    if (e.inverse_rest_aspect_b > 0.0) fb = bending_fade(e.inverse_rest_aspect_b * edge.cross(xb - xe0).norm() / le2, &sb);
  }
  if (fa * fb == 0.0) {  // also where a normal is undefined: nothing to bend
    if (gradient) gradient->setZero();
    if (hessian) hessian->setZero();
    return 0.0;
  }
  Vec12 dtheta;
  const double theta = dihedral_angle(xe0, xe1, xa, xb, (gradient || hessian) ? &dtheta : nullptr);
  // θ comes from atan2 and jumps by 2π where a fold closes flat (θ = ±π). Measured from θ₀ ≠ 0
  // that jump is a cliff in the energy, k(π − θ₀)² on one side and k(π + θ₀)² on the other:
  // Newton stalls in front of it (a trouser hem folded shut). Wrapped into (−π, π], d is continuous everywhere: the energy is
  // largest, kπ², where the fold is opposite its rest shape, and has a ridge there, not a cliff.
  const double d = std::remainder(theta - e.rest_angle, 2.0 * std::numbers::pi);
  const double fade = fa * fb;
  if (gradient) {
    *gradient = 2.0 * e.stiffness * d * fade * dtheta;
    const double w = e.stiffness * d * d;
    if (sa != 0.0) {  // triangle a: (e0, e1, a)
      const auto ga = height_ratio_gradient(e.inverse_rest_aspect_a, edge, xa - xe0);
      gradient->segment<6>(0) += w * sa * fb * ga.head<6>();
      gradient->segment<3>(6) += w * sa * fb * ga.tail<3>();
    }
    if (sb != 0.0) {  // triangle b: (e0, e1, b), the same edge vector
      const auto gb = height_ratio_gradient(e.inverse_rest_aspect_b, edge, xb - xe0);
      gradient->segment<6>(0) += w * fa * sb * gb.head<6>();
      gradient->segment<3>(9) += w * fa * sb * gb.tail<3>();
    }
  }
  if (hessian) *hessian = 2.0 * e.stiffness * fade * dtheta * dtheta.transpose();
  return e.stiffness * d * d * fade;
}

}  // namespace predyn::cloth
