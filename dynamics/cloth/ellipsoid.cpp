#include "dynamics/cloth/ellipsoid.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace predyn::cloth {

RigidPose rotation_about(const Eigen::Vector3d& point, const Eigen::Vector3d& axis, double angle) {
  RigidPose p;
  p.rotation = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  p.translation = point - p.rotation * point;
  return p;
}

void Ellipsoid::validate() const {
  for (int i = 0; i < 3; ++i)
    if (!(semi_axes[i] > 0) || !std::isfinite(semi_axes[i]))
      throw std::invalid_argument(fmt::format("ellipsoid '{}': semi-axes must be positive, got [{}, {}, {}]", name,
                                              semi_axes[0], semi_axes[1], semi_axes[2]));
  if (!reference.rotation.allFinite() || !reference.translation.allFinite())
    throw std::invalid_argument(fmt::format("ellipsoid '{}': non-finite pose", name));
}

SurfaceProjection project_onto_ellipsoid(const Eigen::Vector3d& a, const Eigen::Vector3d& y_in) {
  // Work with |y| (the problem is symmetric in each axis); a zero component along the smallest
  // axis is nudged so that the secular function has its pole there (keeps the bracket valid).
  Eigen::Vector3d y = y_in.cwiseAbs();
  int imin = 0;
  a.minCoeff(&imin);
  const double amin = a[imin], amax = a.maxCoeff();
  y[imin] = std::max(y[imin], 1e-12 * amin);
  const Eigen::Vector3d a2 = a.cwiseProduct(a);
  auto secular = [&](double t, double* derivative) {
    double f = -1.0, df = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double r = a[i] * y[i] / (t + a2[i]);
      f += r * r;
      df -= 2.0 * r * r / (t + a2[i]);
    }
    if (derivative) *derivative = df;
    return f;
  };
  // root bracket: the smallest-axis term alone is ≥ 1 at lo; all terms together are ≤ 1 at hi
  double lo = -a2[imin] + amin * y[imin];
  double hi = std::max(lo, amax * y.norm());
  // secular is decreasing and convex on (−a²min, ∞): Newton from the left converges monotonically
  double t = lo;
  for (int it = 0; it < 100; ++it) {
    double df = 0.0;
    const double f = secular(t, &df);
    if (f > 0) lo = t;
    else hi = t;
    double next = (df < 0) ? t - f / df : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - t) <= 1e-15 * (std::abs(t) + a2.maxCoeff())) {
      t = next;
      break;
    }
    t = next;
  }
  SurfaceProjection out;
  Eigen::Vector3d c;
  for (int i = 0; i < 3; ++i) c[i] = a2[i] * y[i] / (t + a2[i]);
  Eigen::Vector3d n = c.cwiseQuotient(a2);
  for (int i = 0; i < 3; ++i)
    if (y_in[i] < 0) {
      c[i] = -c[i];
      n[i] = -n[i];
    }
  out.closest = c;
  out.normal = n.normalized();
  const double inside = (y_in.cwiseQuotient(a)).squaredNorm() - 1.0;
  out.distance = (inside < 0 ? -1.0 : 1.0) * (y_in - c).norm();
  return out;
}

}  // namespace predyn::cloth
