#pragma once
/// @file cloth_pants.hpp
/// The pants-on-walking-legs study of the Santos paper's "Clothing modeling and simulation" (its
/// Fig. 16: the resistance torque of 1 mm and 2 mm cotton pants about the right knee while walking):
///
///  - a **wearer**: ellipsoids attached to segments of a body model (dynamics/models/*.yaml), sized
///    from the model's segment lengths (an ellipsoid can span two landmarks: joint centres or named
///    points), moved by forward kinematics along a motion file (problems/motion_csv.hpp) and handed
///    to the garment solver as sampled rigid poses (cloth::SampledBodyMotion);
///  - a **pants** mesh: a waist tube down to the crotch that splits into two leg tubes, the legs
///    sharing the crotch seam (see make_pants); its pattern is its own generated shape (unstressed
///    as generated), warp along the legs.
///
/// Donning (docs/cloth.md, "Pants on walking legs"): the pants are generated around the standing
/// wearer (q = 0) with ease, so nothing intersects (checked: every node outside every ellipsoid);
/// the waist ring is the belt (its nodes move rigidly with the pelvis); settling steps under
/// gravity let the fabric hang onto the body before the walk starts.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "dynamics/cloth/simulator.hpp"
#include "dynamics/model.hpp"
#include "dynamics/yaml_reader.hpp"
#include "problems/common/motion_csv.hpp"

namespace predyn {

/// One ellipsoid carried by a joint frame of the body model.
struct WearerSegment {
  std::string name;
  int joint = -1;         ///< the model joint whose frame A_j carries the segment
  cloth::Ellipsoid body;  ///< semi-axes and world pose at q = 0 (the reference posture)
};

/// A body model walking through a motion file, dressed in ellipsoids.
struct Wearer {
  Model model;
  Motion motion;
  std::vector<WearerSegment> segments;
  int follow_joint = -1;  ///< ≥ 0: poses are expressed in a frame translating with this joint's origin
};

/// World frame of joint j's rotation (A_parent F_j: its z axis is the joint axis, its origin on the
/// axis) from data filled by forward_kinematics.
Mat4 joint_axis_frame(const Model& model, const std::vector<Mat4>& frames, int j);

/// World pose of segment s at motion sample k: A_j(q_k) A_j(0)⁻¹ · reference, minus the followed
/// joint's displacement when follow_joint ≥ 0.
cloth::SampledBodyMotion sample_segment_motion(const Wearer& wearer, int segment, int body_index);

/// Reads the `wearer:` section of a garment file (paths relative to the file's directory):
///   model: FILE, motion: CSV, follow_joint: NAME (optional), segments: [...]
/// a segment is {name, joint, semi_axes, center, axis, up} (world, at q = 0) or
/// {name, joint, from, to, radii: [r_up, r_side], extend: [at_from, at_to], up, shift} where from/to
/// name joints (their centres) or model points: the first semi-axis spans from → to (plus extend).
Wearer read_wearer(const YamlReader& r, const YAML::Node& node, const std::string& garment_file);

/// Appends the wearer's ellipsoids (reference = pose at the motion's first sample) and their sampled
/// motions to the model.
void add_wearer_bodies(const Wearer& wearer, cloth::ClothModel& model);

/// Geometry of the pants (metres, world at q = 0; z up, x forward, legs at y = ±leg_y).
struct PantsPattern {
  double waist_height = 1.02, crotch_height = 0.82, hem_height = 0.12;
  Eigen::Vector2d waist_radii{0.13, 0.17};  ///< x (front-back), y (side) semi-axes of the waist ellipse
  Eigen::Vector2d seat_radii{0.13, 0.18};   ///< at the crotch level
  double seat_x = 0.0;                      ///< x of the waist/seat centre
  double leg_y = 0.085;                     ///< |y| of the leg centres (the hip joint centres)
  Eigen::Vector2d thigh_radii{0.09, 0.08};  ///< leg ellipse once the crotch transition ends
  Eigen::Vector2d knee_radii{0.07, 0.065};
  Eigen::Vector2d hem_radii{0.075, 0.075};
  double knee_height = 0.50;
  double transition = 0.10;             ///< m below the crotch over which the D-shaped leg top becomes an ellipse
  int around = 24;                      ///< nodes around the waist (even); each leg has around/2 + 1 + seam nodes
  int seam_nodes = 3;                   ///< nodes of each row of the crotch gusset (front/back centres excluded)
  double gusset_width = 0.02;           ///< m, width of the flat crotch strip between the legs' top rings
  int waist_rings = 4, leg_rings = 15;  ///< rings from waist to crotch (incl. both), below the crotch per leg
};

/// Node sets of a generated pants mesh.
struct PantsMesh {
  cloth::ClothMesh mesh;
  std::vector<int> waist, right_hem, left_hem, seam;  ///< seam: the gusset rows with the back/front centres (right, then left)
};

/// Builds the pants: a waist tube (rings of `around` nodes, waist → crotch) whose crotch ring is cut
/// at its front and back centres into a right and a left arc; a flat crotch gusset (a strip between
/// two rows of `seam_nodes` nodes at y = ∓gusset_width/2 from the back to the front centre) joins
/// the legs; each leg's top ring is its arc plus its gusset row, and each leg tube morphs from that
/// D shape into an ellipse over `transition`, then tapers thigh → knee → hem. Every edge is shared
/// by at most two consistently oriented triangles, outward. Pattern coordinates: each triangle's
/// own shape, warp along the legs (down), weft around. Throws std::invalid_argument for a bad pattern.
PantsMesh make_pants(const PantsPattern& pattern);

/// Reads `garment: {pants: {...}}` and builds the mesh; throws InputError at the offending key, and
/// when a node lies inside (or closer than `min_clearance` to) one of `bodies` at their reference.
cloth::ClothMesh read_pants_garment(const YamlReader& r, const YAML::Node& pants, const std::vector<cloth::Ellipsoid>& bodies);

/// Joint `name` of the wearer: its axis point and direction at q = 0 in world (for the resisting
/// torque) and its angle over the motion (degrees at the motion's times); −1 when absent.
int wearer_joint(const Wearer& wearer, const std::string& name, Eigen::Vector3d& point, Eigen::Vector3d& axis);

}  // namespace predyn
