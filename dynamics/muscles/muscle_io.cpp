#include "dynamics/muscles/muscle_io.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>

#include "dynamics/input_error.hpp"
#include "dynamics/input_file.hpp"
#include "dynamics/lagrangian.hpp"
#include "dynamics/yaml_reader.hpp"

namespace predyn::muscles {
namespace {

// The ranges of a muscle file's numbers (docs/muscles.md, "Ranges"), as the model file's lengths: a
// coordinate of 1e308 passes as finite and makes every line's length infinite.
constexpr double kMaxLength = 100.0;   ///< m: points, centres, radii, cylinder lengths
constexpr double kMaxDirection = 1e6;  ///< components of an axis (normalized after reading)

/// A point: three coordinates within kMaxLength.
Vec3 point(const YamlReader& r, const YAML::Node& n, const std::string& what) {
  const Vec3 v = r.vec<3>(n, what);
  r.check_magnitude(n, v, what, kMaxLength, " m");
  return v;
}

/// A radius or a length in (0, kMaxLength].
double length(const YamlReader& r, const YAML::Node& n, const std::string& what) {
  const double v = r.positive(n, what);
  if (v > kMaxLength) r.fail(n, fmt::format("{}: expected a length <= {:g} m, got {}", what, kMaxLength, v));
  return v;
}

/// A right-handed frame whose z axis is `axis` (unit).
Mat3 frame_from_axis(const Vec3& axis) {
  const Vec3 z = axis.normalized();
  const Vec3 helper = std::abs(z.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 x = (helper - helper.dot(z) * z).normalized();
  Mat3 R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

/// Whether the file's coordinates are the world's at the reference posture (the default) rather
/// than each segment's own frame.
bool reads_reference_posture(const YamlReader& r, const YAML::Node& root) {
  bool reference = true;
  if (const auto c = root["coordinates"]) {
    const std::string s = r.str(c, "coordinates");
    if (s == "segment") reference = false;
    else if (s != "reference_posture") r.fail(c, fmt::format("coordinates: expected reference_posture or segment, got '{}'", s));
  }
  return reference;
}

/// Segments named as the file names them (by the joint carrying it, or 'world') and the joint
/// frames at the reference posture, to convert world coordinates into segment frames.
struct SegmentFrames {
  SegmentFrames(const YamlReader& r, const Model& model, bool reference) : r(r), model(model), reference(reference), data(model) {
    forward_kinematics(model, data, VecX::Zero(model.nq));
  }
  int segment(const YAML::Node& n, const std::string& what) const {
    const std::string s = r.str(n, what);
    if (s == "world") return -1;
    const int j = model.joint_index(s);
    if (j < 0) r.fail(n, fmt::format("{}: no joint named '{}' in model {} (a segment is named by the joint carrying it, or 'world')", what, s, model.name));
    return j;
  }
  Vec3 to_local_point(int j, const Vec3& x) const {
    if (!reference || j < 0) return x;
    const Mat4& A = data.A[j];
    return A.topLeftCorner<3, 3>().transpose() * (x - A.topRightCorner<3, 1>());
  }
  Vec3 to_local_dir(int j, const Vec3& d) const {
    if (!reference || j < 0) return d;
    return data.A[j].topLeftCorner<3, 3>().transpose() * d;
  }

  const YamlReader& r;
  const Model& model;
  bool reference;  // coordinates at the reference posture (else already in segment frames)
  Data data;
};

/// One wrapping obstacle: a sphere or a cylinder (with its length, wrapping direction and side)
/// fixed to a segment; `obstacle_index` holds the names taken.
Obstacle read_obstacle(const YamlReader& r, const YAML::Node& o, const SegmentFrames& frames,
                       const std::map<std::string, int>& obstacle_index) {
  r.allow_keys(o, {"name", "shape", "segment", "centre", "axis", "radius", "length", "direction", "strict_side"}, "obstacle");
  Obstacle ob;
  ob.name = r.str(r.require_key(o, "name", "obstacle"), "obstacle name");
  const std::string where = "obstacle " + ob.name;
  if (obstacle_index.count(ob.name)) r.fail(o["name"], fmt::format("{}: duplicate obstacle name", where));
  const auto shape_node = r.require_key(o, "shape", where);
  const std::string shape = r.str(shape_node, where + ": shape");
  if (shape == "sphere") ob.shape = ObstacleShape::Sphere;
  else if (shape == "cylinder") ob.shape = ObstacleShape::Cylinder;
  else r.fail(shape_node, fmt::format("{}: shape: expected sphere or cylinder, got '{}'", where, shape));
  ob.joint = frames.segment(r.require_key(o, "segment", where), where + ": segment");
  ob.centre = frames.to_local_point(ob.joint, point(r, r.require_key(o, "centre", where), where + ": centre"));
  Vec3 axis = Vec3::UnitZ();
  if (ob.shape == ObstacleShape::Cylinder || o["axis"]) {
    const auto an = r.require_key(o, "axis", where);
    axis = r.vec<3>(an, where + ": axis");
    r.check_magnitude(an, axis, where + ": axis", kMaxDirection);
    if (!(axis.norm() > 1e-9)) r.fail(an, fmt::format("{}: axis must not be zero", where));
  }
  ob.axes = frame_from_axis(frames.to_local_dir(ob.joint, axis.normalized()));
  ob.radius = length(r, r.require_key(o, "radius", where), where + ": radius");
  if (ob.shape == ObstacleShape::Cylinder) {
    ob.half_length = 0.5 * length(r, r.require_key(o, "length", where), where + ": length");
    const auto dn = r.require_key(o, "direction", where);
    const double d = r.number(dn, where + ": direction");
    if (d != 1.0 && d != -1.0) r.fail(dn, fmt::format("{}: direction: expected 1 or -1, got {}", where, d));
    ob.direction = static_cast<int>(d);
    if (const auto st = o["strict_side"]) ob.strict_side = r.boolean(st, where + ": strict_side");
  } else {
    for (const char* k : {"length", "direction", "strict_side"})
      if (o[k]) r.fail(o[k], fmt::format("{}: '{}' applies to cylinders only", where, k));
  }
  return ob;
}

/// The file's obstacles (optional) into `obstacles`; returns their indices by name.
std::map<std::string, int> read_obstacles(const YamlReader& r, const YAML::Node& root, const SegmentFrames& frames,
                                          std::vector<Obstacle>& obstacles) {
  std::map<std::string, int> obstacle_index;
  if (const auto obs = root["obstacles"]) {
    if (!obs.IsSequence()) r.fail(obs, "obstacles: expected a list");
    for (const auto& o : obs) {
      Obstacle ob = read_obstacle(r, o, frames, obstacle_index);
      obstacle_index[ob.name] = static_cast<int>(obstacles.size());
      obstacles.push_back(ob);
    }
  }
  return obstacle_index;
}

/// A line's path: its points in order, each span's obstacle (a wrap between two points), from the
/// origin to the insertion.
void read_path(const YamlReader& r, const YAML::Node& path, const std::string& where, const SegmentFrames& frames,
               const std::map<std::string, int>& obstacle_index, ActionLine& line) {
  if (!path.IsSequence()) r.fail(path, fmt::format("{}: path: expected a list", where));
  int pending = -1;  // obstacle waiting for the next point
  for (const auto& e : path) {
    if (e.IsMap() && e["wrap"]) {
      r.allow_keys(e, {"wrap"}, where + ": path entry");
      const std::string o = r.str(e["wrap"], where + ": wrap");
      const auto it = obstacle_index.find(o);
      if (it == obstacle_index.end()) r.fail(e["wrap"], fmt::format("{}: wrap: no obstacle named '{}'", where, o));
      if (line.points.empty()) r.fail(e, fmt::format("{}: a wrap needs a path point before it (the origin)", where));
      if (pending >= 0) r.fail(e, fmt::format("{}: one obstacle per span: put a via point between two wraps", where));
      pending = it->second;
      continue;
    }
    r.allow_keys(e, {"segment", "at"}, where + ": path point");
    PathPoint p;
    p.joint = frames.segment(r.require_key(e, "segment", where + ": path point"), where + ": segment");
    p.local = frames.to_local_point(p.joint, point(r, r.require_key(e, "at", where + ": path point"), where + ": at"));
    if (!line.points.empty()) line.span_obstacle.push_back(pending);
    pending = -1;
    line.points.push_back(p);
  }
  if (pending >= 0) r.fail(path, fmt::format("{}: the path ends with a wrap; it must end with the insertion", where));
  if (line.points.size() < 2) r.fail(path, fmt::format("{}: path needs at least an origin and an insertion", where));
}

/// The file's action lines (at least one) into `lines`: name (unique), muscle and path.
void read_lines(const YamlReader& r, const YAML::Node& root, const SegmentFrames& frames,
                const std::map<std::string, int>& obstacle_index, std::vector<ActionLine>& lines) {
  const auto list = r.require_key(root, "lines", "muscle file");
  if (!list.IsSequence() || list.size() == 0) r.fail(list, "lines: expected a non-empty list of action lines");
  std::map<std::string, int> line_names;
  for (const auto& ln : list) {
    r.allow_keys(ln, {"name", "muscle", "path"}, "line");
    ActionLine line;
    line.name = r.str(r.require_key(ln, "name", "line"), "line name");
    const std::string where = "line " + line.name;
    if (line_names.count(line.name)) r.fail(ln["name"], fmt::format("{}: duplicate line name", where));
    line_names[line.name] = 1;
    line.muscle = ln["muscle"] ? r.str(ln["muscle"], where + ": muscle") : line.name;
    read_path(r, r.require_key(ln, "path", where), where, frames, obstacle_index, line);
    lines.push_back(std::move(line));
  }
}

/// The muscle file's document for `model`: header, obstacles, action lines; errors name the file,
/// line and column.
MuscleSet parse(const YAML::Node& root, const std::string& file, const Model& model) {
  // Muscle files keep their own number messages (see YamlReader::NumberErrors).
  const YamlReader r(file, YamlReader::NumberErrors::muscle_files);
  r.allow_keys(root, {"name", "model", "coordinates", "sources", "obstacles", "lines"}, "muscle file");
  MuscleSet set;
  set.source_file = file;
  set.name = root["name"] ? r.str(root["name"], "name") : std::string("muscles");
  if (const auto m = root["model"]) {
    const std::string want = r.str(m, "model");
    if (want != model.name) r.fail(m, fmt::format("model: this file is for model '{}', got model '{}'", want, model.name));
  }
  const SegmentFrames frames(r, model, reads_reference_posture(r, root));
  const std::map<std::string, int> obstacle_index = read_obstacles(r, root, frames, set.obstacles);
  read_lines(r, root, frames, obstacle_index, set.lines);
  try {
    set.finalize(model);
  } catch (const std::invalid_argument& e) {
    r.fail(root, e.what());
  }
  return set;
}

}  // namespace

MuscleSet load_muscles_from_string(const std::string& yaml_text, const std::string& name_for_errors,
                                   const Model& model) {
  // a syntax error or a second document is an InputError at its position
  const YAML::Node root = YamlReader(name_for_errors, YamlReader::NumberErrors::muscle_files).parse_document(yaml_text);
  if (!root.IsMap()) throw InputError(name_for_errors, 1, 1, "expected a mapping with 'lines' (and 'obstacles')");
  return parse(root, name_for_errors, model);
}

MuscleSet load_muscles(const std::string& path, const Model& model) {
  return load_muscles_from_string(read_input_file(path, "muscle file"), path, model);
}

}  // namespace predyn::muscles
