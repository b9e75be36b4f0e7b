#pragma once
/// @file mesh.hpp
/// Triangle-mesh garment: node positions in space, triangles, and for every triangle corner its
/// pattern (material) coordinates (u, v) in metres — u along the warp, v along the weft. The pattern
/// coordinates are the unstressed, flat state of the fabric (the garment's cut pattern); a seam is
/// where one node carries different (u, v) in different triangles (e.g. a tube's longitudinal seam).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

namespace predyn::cloth {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;
using Mat3X = Eigen::Matrix<double, 3, Eigen::Dynamic>;

struct ClothMesh {
  Mat3X positions;                                     ///< 3 × n, initial placement (m)
  std::vector<std::array<int, 3>> triangles;           ///< node indices, counter-clockwise in (u, v)
  std::vector<Eigen::Matrix<double, 2, 3>> corner_uv;  ///< per triangle: (u, v) of its three corners

  int num_nodes() const { return static_cast<int>(positions.cols()); }
  int num_triangles() const { return static_cast<int>(triangles.size()); }

  /// Throws std::invalid_argument naming the triangle and its nodes when an index is out of range, a
  /// node repeats, or a triangle is degenerate (pattern area below `min_area`) or inverted (clockwise
  /// in (u, v)); also for a node used by no triangle or a non-finite coordinate.
  void validate(double min_area = 1e-12) const;
};

/// One interior edge shared by two triangles: nodes e0, e1 on the edge, a opposite in the first
/// triangle (which runs e0 → e1 → a), b opposite in the second (which runs e1 → e0 → b).
struct Hinge {
  int e0, e1, a, b;
  int tri_a, tri_b;
};

/// Interior edges with exactly two consistently oriented triangles (edges of more triangles, or of
/// inconsistent orientation, are rejected with std::invalid_argument naming the nodes).
std::vector<Hinge> build_hinges(const ClothMesh& mesh);

/// Rectangular sheet: origin + s·u_axis + r·v_axis for s ∈ [0, size_u], r ∈ [0, size_v], with
/// `cells_u × cells_v` cells, each split into two triangles with alternating diagonals. Pattern
/// coordinates (s, r): warp along u_axis.
ClothMesh make_sheet(const Vec3& origin, const Vec3& u_axis, const Vec3& v_axis, double size_u, double size_v,
                     int cells_u, int cells_v);

/// Closed cylindrical tube of radius R and length L around `axis` from `start`, with `around` nodes
/// per ring and `rings` rings. Warp along the axis (u = axial distance), weft around (v = R·φ, φ from
/// `radial0`); the seam is at φ = 0.
ClothMesh make_tube(const Vec3& start, const Vec3& axis, const Vec3& radial0, double radius, double length,
                    int around, int rings);

/// Node index of a tube node (ring j, position i around) as laid out by make_tube.
inline int tube_node(int around, int ring, int i) { return ring * around + i; }

/// Lumped nodal areas (one third of each incident triangle's pattern area), m².
Eigen::VectorXd nodal_areas(const ClothMesh& mesh);

}  // namespace predyn::cloth
