#pragma once
/// @file ellipsoid.hpp
/// Rigid ellipsoid body segments (the paper models the wearer as "an assemblage of rigid
/// ellipsoids") and the exact signed distance from a point to an ellipsoid.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace predyn::cloth {

/// x_world = rotation · x_body + translation.
struct RigidPose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return rotation * x + translation; }
  Eigen::Vector3d apply_inverse(const Eigen::Vector3d& x) const { return rotation.transpose() * (x - translation); }
  RigidPose operator*(const RigidPose& o) const { return {rotation * o.rotation, rotation * o.translation + translation}; }
  RigidPose inverse() const { return {rotation.transpose(), -(rotation.transpose() * translation)}; }
};

/// Rotation by `angle` (rad) about the line through `point` along unit `axis`.
RigidPose rotation_about(const Eigen::Vector3d& point, const Eigen::Vector3d& axis, double angle);

/// Closest point on the ellipsoid Σ yᵢ²/aᵢ² = 1 (body frame) and the signed distance.
struct SurfaceProjection {
  double distance = 0.0;    ///< > 0 outside, < 0 inside (m)
  Eigen::Vector3d closest;  ///< closest surface point (body frame)
  Eigen::Vector3d normal;   ///< outward unit normal there (body frame) = ∇ of the distance
};

/// Exact Euclidean projection (Lagrange parameter t solves Σ (aᵢyᵢ/(t+aᵢ²))² = 1 by safeguarded
/// Newton on a bracket; the closest point is cᵢ = aᵢ² yᵢ/(t + aᵢ²)). `semi_axes` must be > 0.
/// Accurate to ~1e-12 relative; allocation-free.
SurfaceProjection project_onto_ellipsoid(const Eigen::Vector3d& semi_axes, const Eigen::Vector3d& y);

/// A cheap lower bound on the signed distance (body frame): inside (Σ yᵢ²/aᵢ² ≤ 1) −∞, outside
/// max(|y| − a_max, a_min(√f − 1)) with f = Σ yᵢ²/aᵢ² (the ellipsoid lies in the sphere of radius
/// a_max, and scaling by a stretches distances by at least a_min). Lets contact searches skip the
/// exact projection for nodes that are clearly away from a body.
inline double distance_lower_bound(const Eigen::Vector3d& semi_axes, const Eigen::Vector3d& y) {
  const double f = y.cwiseQuotient(semi_axes).squaredNorm();
  if (!(f > 1.0)) return -std::numeric_limits<double>::infinity();
  return std::max(y.norm() - semi_axes.maxCoeff(), semi_axes.minCoeff() * (std::sqrt(f) - 1.0));
}

/// One rigid segment: a name, semi-axes and the pose of its centre/principal axes at the reference
/// configuration (motion applies on top of it).
struct Ellipsoid {
  std::string name;
  Eigen::Vector3d semi_axes = Eigen::Vector3d::Ones();
  RigidPose reference;
  /// Throws std::invalid_argument naming the body when an axis is not positive and finite.
  void validate() const;
};

}  // namespace predyn::cloth
