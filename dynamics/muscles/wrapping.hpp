#pragma once
/// @file wrapping.hpp
/// Shortest paths of a muscle action line around one obstacle (sphere or cylinder), the geometry of
/// the Santos paper's "Dynamic muscle wrapping and sliding" section (Fig. 17: floating via points
/// bent around prescribed obstacles). The section gives no formulas, so the ones used are stated
/// here; everything is in closed form, allocation-free and branch-light enough for 134 lines in a
/// few microseconds.
///
/// Sphere (centre c, radius R), end points P and Q with p = P − c, q = Q − c, d_P = |p|, d_Q = |q|,
/// φ = ∠(p, q). The shortest path lies in the plane through P, Q and c and is
///   L = √(d_P² − R²) + √(d_Q² − R²) + R θ,   θ = φ − acos(R/d_P) − acos(R/d_Q)        (W1)
/// when θ > 0 (the straight segment cuts the sphere), else L = |Q − P|. At θ = 0 the two tangent
/// points coincide on the straight line, so L and ∂L/∂(P, Q) are continuous across engagement (C¹).
///
/// Cylinder (axis z of its frame, radius R, wrapping direction s = ±1: the path turns about +z in the
/// right-hand sense from P to Q when s = +1). In the cross-section the 2-D path is (W1) with φ
/// replaced by the turn Δ = s·(arg q − arg p) taken in [−β, 2π − β), β = acos(R/d_P) + acos(R/d_Q);
/// the cylinder develops into a plane, so with Δz = q_z − p_z                                  (W2)
///   L = √(L_2D² + Δz²),   L_2D = √(d_P² − R²) + √(d_Q² − R²) + R θ,  θ = Δ − β > 0, else L = |Q − P|,
/// and the path is a helix of constant pitch over the arc. The wrapping direction keeps the line on
/// one side of a bone: a straight line that would cut the cylinder is always wrapped in direction s,
/// even when the short way round is the other way (then `Status::long_way` is reported: legitimate
/// for a tendon wrapping a condyle in deep flexion, suspicious elsewhere). The one
/// discontinuity of a one-sided obstacle is unavoidable and sits where it is least plausible: when a
/// line on the wrong side touches the cylinder (Δ = −β) it jumps to the long way round.
///
/// Moment arms (action_lines.hpp) need only the tangent points: by the envelope theorem (the path is
/// stationary with respect to sliding its tangent points over the surface), ∂L with respect to any
/// rigid motion is that of the polygon P → T₁ → T₂ → Q with T₁, T₂ frozen on the obstacle and the
/// arc length held constant.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>

namespace predyn::muscles {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// Bit flags describing how a wrap was resolved (several may be set).
namespace Status {
inline constexpr std::uint8_t ok = 0;
inline constexpr std::uint8_t endpoint_inside = 1;   ///< P or Q inside the obstacle: projected radially onto it
inline constexpr std::uint8_t degenerate_plane = 2;  ///< sphere: P, c, Q collinear; plane chosen from the hint axis
inline constexpr std::uint8_t long_way = 4;          ///< cylinder: wrapped over more than half a turn (the short way round is the other way)
inline constexpr std::uint8_t off_cylinder_end = 8;  ///< cylinder: a tangent point lies beyond the finite length
}  // namespace Status

/// The result of wrapping one straight span P → Q over one obstacle (world or obstacle coordinates,
/// whichever the inputs were in).
struct WrapResult {
  bool engaged = false;  ///< the path touches the obstacle (else it is the straight segment)
  std::uint8_t status = Status::ok;
  double length = 0.0;      ///< total length P → T₁ → (arc) → T₂ → Q
  double arc_length = 0.0;  ///< length on the surface (0 when not engaged)
  Vec3 t1 = Vec3::Zero();   ///< first tangent point (= Q when not engaged, so P → t1 is the first segment)
  Vec3 t2 = Vec3::Zero();   ///< second tangent point (= Q when not engaged)
  // Arc parametrisation for display: x(τ) = centre + R (cos(τθ) u + sin(τθ) v) + τ rise, τ ∈ [0, 1].
  Vec3 arc_centre = Vec3::Zero(), arc_u = Vec3::Zero(), arc_v = Vec3::Zero(), arc_rise = Vec3::Zero();
  double arc_angle = 0.0;  ///< θ, radians
  double radius = 0.0;
};

/// Wraps P → Q over the sphere (c, R). `hint` (unit, any direction not along P − Q) chooses the plane
/// when P, c and Q are collinear.
void wrap_sphere(const Vec3& P, const Vec3& Q, const Vec3& c, double R, const Vec3& hint, WrapResult& out);

/// Wraps P → Q over the cylinder whose frame has origin `c` and rotation `axes` (columns: x, y, z
/// axis, z the cylinder axis), radius R, half length h (infinite geometry; a tangent point with
/// |z| > h is reported), direction s = ±1.
///
/// `strict_side`: the line may never lie on the other side of the cylinder (a tendon held in a
/// groove: the quadriceps over the femoral trochlea with the patella frozen). The turn Δ is then
/// taken in [0, 2π) instead of [−β, 2π − β): a straight line that would pass on the wrong side,
/// touching or not, wraps the long way round in direction s, and the one jump of the one-sided
/// obstacle moves to Δ = 0, where P and Q lie on one radius (a full turn; outside a knee's range).
void wrap_cylinder(const Vec3& P, const Vec3& Q, const Vec3& c, const Mat3& axes, double R, double half_length,
                   int direction, WrapResult& out, bool strict_side = false);

/// A point of the wrapped path at parameter τ ∈ [0, 1] along the arc (T₁ at 0, T₂ at 1).
inline Vec3 arc_point(const WrapResult& w, double tau) {
  const double a = tau * w.arc_angle;
  return w.arc_centre + w.radius * (std::cos(a) * w.arc_u + std::sin(a) * w.arc_v) + tau * w.arc_rise;
}

}  // namespace predyn::muscles
