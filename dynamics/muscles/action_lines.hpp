#pragma once
/// @file action_lines.hpp
/// Muscle action lines attached to a body model (the Santos paper's "Dynamic muscle wrapping and
/// sliding": origin, floating via points, insertion, obstacles on the skeleton; 134 lines on the
/// limbs), their lengths L(q), directions of pull and analytic moment arms r_k = −∂L/∂q_k.
///
/// An action line is a chain of fixed path points (origin, via points, insertion), each fixed in a
/// segment's frame; each span between two consecutive path points may wrap over one obstacle
/// (sphere or cylinder, fixed in a segment's frame). One obstacle per span keeps every span an exact
/// shortest path, so the envelope theorem holds and the moment arms below are exact.
///
/// Moment arms. Write the path as a polygon of anchors x_a (path points and the tangent points T₁,
/// T₂ frozen on their obstacle's segment) joined by straight pieces with unit vectors u, plus arcs of
/// constant length (wrapping.hpp). With "forces" f_a = Σ_(pieces ending at a) u − Σ_(pieces starting
/// at a) u and ∂x_a/∂q_k = Z_k x_a = ω_k × x_a + v_k for the joints k above a's segment (points.hpp),
///   ∂L/∂q_k = Σ_b [k ancestor-or-self of b] (ω_k · M_b + v_k · F_b),
///   F_b = Σ_(a on b) f_a,   M_b = Σ_(a on b) x_a × f_a,                                      (W3)
/// summed over the segments b that carry anchors of the line. Joints above every segment of the line
/// give exactly zero (Σ f = 0 and Σ x × f = 0 for a closed balance) and are skipped: each line lists
/// the degrees of freedom it spans.

#include <cstdint>
#include <string>
#include <vector>

#include "dynamics/data.hpp"
#include "dynamics/muscles/wrapping.hpp"

namespace predyn::muscles {

enum class ObstacleShape { Sphere,
                           Cylinder };

/// A point fixed in the frame of `joint` (−1: the world).
struct PathPoint {
  int joint = -1;
  Vec3 local = Vec3::Zero();
};

struct Obstacle {
  std::string name;
  ObstacleShape shape = ObstacleShape::Sphere;
  int joint = -1;                ///< segment carrying it (−1: world)
  Vec3 centre = Vec3::Zero();    ///< in the joint frame
  Mat3 axes = Mat3::Identity();  ///< in the joint frame; column 2 is the cylinder axis / sphere hint
  double radius = 0.0;
  double half_length = 0.0;  ///< cylinder only
  int direction = 1;         ///< cylinder only: +1 turns about +axis from origin to insertion
  bool strict_side = false;  ///< cylinder only: the line never passes on the other side (wrapping.hpp)
};

struct ActionLine {
  std::string name;                ///< e.g. "glut_max1_r"
  std::string muscle;              ///< the muscle it belongs to (several lines per wide muscle)
  std::vector<PathPoint> points;   ///< origin, via points, insertion (≥ 2)
  std::vector<int> span_obstacle;  ///< per span (points.size() − 1): obstacle index or −1

  // ---- derived by MuscleSet::finalize ----
  std::vector<int> bodies;              ///< distinct segments (joints, −1 world) carrying anchors
  std::vector<int> point_body;          ///< index into bodies of each point
  std::vector<int> span_body;           ///< index into bodies of each span's obstacle (−1 if none)
  std::vector<int> dofs;                ///< spanned degrees of freedom (moment arms reported for these)
  std::vector<std::uint32_t> dof_mask;  ///< per dof: bit b set if it moves bodies[b]
  int span_offset = 0;                  ///< first wrap slot in MuscleData::wraps
  int point_offset = 0;                 ///< first slot in MuscleData::points
  int arm_offset = 0;                   ///< first slot in MuscleData::moment_arm
};

/// An immutable set of action lines for one model.
class MuscleSet {
 public:
  std::string name, source_file;
  std::vector<Obstacle> obstacles;
  std::vector<ActionLine> lines;

  // ---- derived ----
  int nq = 0;
  int total_spans = 0, total_points = 0, total_arms = 0;

  /// Validates indices against the model and builds the per-line dof lists. Throws std::invalid_argument.
  void finalize(const Model& model);
  int line_index(const std::string& line_name) const;  ///< −1 when absent (setup use only)
  /// Position of line `l`'s moment arm about dof k in MuscleData::moment_arm, −1 if it does not span k.
  int arm_slot(int l, int k) const;
};

/// Preallocated results of one evaluation.
struct MuscleData {
  explicit MuscleData(const MuscleSet& set);

  VecX length;                                    ///< L per line, m
  VecX moment_arm;                                ///< r = −∂L/∂q_k per (line, spanned dof), flat (see ActionLine)
  std::vector<Vec3> points;                       ///< world positions of every path point
  std::vector<WrapResult> wraps;                  ///< per span (engaged = false when it has no obstacle)
  std::vector<Vec3> origin_pull, insertion_pull;  ///< unit directions of pull on origin / insertion segment
  std::vector<std::uint8_t> status;               ///< per line: OR of the Status flags of its wraps
  std::vector<Vec3> obstacle_centre;              ///< world
  std::vector<Mat3> obstacle_axes;                ///< world
};

/// Paths, lengths, directions of pull and moment arms of every line. Needs forward_kinematics
/// (positions) of `data` at the posture. Allocation-free.
void evaluate(const Model& model, const Data& data, const MuscleSet& set, MuscleData& out);

/// The moment arms as a dense (lines × nq) matrix (zeros for dofs a line does not span).
void moment_arm_matrix(const MuscleSet& set, const MuscleData& md, MatX& out);

/// The whole path of line l for display: path points with `per_arc` floating via points spaced
/// evenly along each engaged arc (tangent points included). Appends to `out` (setup / output use).
void path_polyline(const MuscleSet& set, const MuscleData& md, int l, int per_arc, std::vector<Vec3>& out);

}  // namespace predyn::muscles
