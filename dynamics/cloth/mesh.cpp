#include "dynamics/cloth/mesh.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>

namespace predyn::cloth {

void ClothMesh::validate(double min_area) const {
  const int n = num_nodes();
  if (n < 3 || triangles.empty()) throw std::invalid_argument("mesh: needs at least 3 nodes and 1 triangle");
  if (corner_uv.size() != triangles.size())
    throw std::invalid_argument(fmt::format("mesh: {} triangles but {} pattern-coordinate entries", triangles.size(),
                                            corner_uv.size()));
  for (int i = 0; i < n; ++i)
    if (!positions.col(i).allFinite()) throw std::invalid_argument(fmt::format("mesh: node {} has a non-finite position", i));
  std::vector<char> used(n, 0);
  for (int t = 0; t < num_triangles(); ++t) {
    const auto& tri = triangles[t];
    for (int k = 0; k < 3; ++k)
      if (tri[k] < 0 || tri[k] >= n)
        throw std::invalid_argument(fmt::format("mesh: triangle {} refers to node {} (the mesh has nodes 0..{})", t,
                                                tri[k], n - 1));
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2])
      throw std::invalid_argument(
          fmt::format("mesh: triangle {} (nodes {} {} {}) repeats a node", t, tri[0], tri[1], tri[2]));
    const auto& uv = corner_uv[t];
    if (!uv.allFinite()) throw std::invalid_argument(fmt::format("mesh: triangle {} has non-finite (u, v)", t));
    const Vec2 d1 = uv.col(1) - uv.col(0), d2 = uv.col(2) - uv.col(0);
    const double area = 0.5 * (d1.x() * d2.y() - d1.y() * d2.x());
    if (std::abs(area) <= min_area)
      throw std::invalid_argument(fmt::format("mesh: triangle {} (nodes {} {} {}) is degenerate: pattern area {:.3g} m²",
                                              t, tri[0], tri[1], tri[2], area));
    if (area < 0)
      throw std::invalid_argument(fmt::format(
          "mesh: triangle {} (nodes {} {} {}) is inverted: clockwise in pattern coordinates (area {:.3g} m²)", t,
          tri[0], tri[1], tri[2], area));
    for (int k = 0; k < 3; ++k) used[tri[k]] = 1;
  }
  for (int i = 0; i < n; ++i)
    if (!used[i]) throw std::invalid_argument(fmt::format("mesh: node {} belongs to no triangle", i));
}

std::vector<Hinge> build_hinges(const ClothMesh& mesh) {
  // directed edge (from, to) → (triangle, opposite node)
  std::map<std::pair<int, int>, std::pair<int, int>> directed;
  for (int t = 0; t < mesh.num_triangles(); ++t) {
    const auto& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const int from = tri[k], to = tri[(k + 1) % 3], opp = tri[(k + 2) % 3];
      if (!directed.emplace(std::make_pair(from, to), std::make_pair(t, opp)).second)
        throw std::invalid_argument(fmt::format(
            "mesh: edge {}-{} is used twice in the same direction (non-manifold or inconsistently oriented triangles)",
            from, to));
    }
  }
  std::vector<Hinge> hinges;
  for (const auto& [edge, first] : directed) {
    if (edge.first > edge.second) continue;  // each undirected edge once
    const auto other = directed.find({edge.second, edge.first});
    if (other == directed.end()) continue;  // boundary edge
    hinges.push_back({edge.first, edge.second, first.second, other->second.second, first.first, other->second.first});
  }
  return hinges;
}

ClothMesh make_sheet(const Vec3& origin, const Vec3& u_axis, const Vec3& v_axis, double size_u, double size_v,
                     int cells_u, int cells_v) {
  if (cells_u < 1 || cells_v < 1 || !(size_u > 0) || !(size_v > 0))
    throw std::invalid_argument(fmt::format("sheet: need positive size ({} × {}) and cells ({} × {})", size_u, size_v,
                                            cells_u, cells_v));
  ClothMesh m;
  const int nu = cells_u + 1, nv = cells_v + 1;
  m.positions.resize(3, nu * nv);
  Eigen::Matrix<double, 2, Eigen::Dynamic> uv(2, nu * nv);
  const Vec3 eu = u_axis.normalized(), ev = v_axis.normalized();
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double s = size_u * i / cells_u, r = size_v * j / cells_v;
      m.positions.col(j * nu + i) = origin + s * eu + r * ev;
      uv.col(j * nu + i) << s, r;
    }
  auto add = [&](int a, int b, int c) {
    m.triangles.push_back({a, b, c});
    Eigen::Matrix<double, 2, 3> c3;
    c3 << uv.col(a), uv.col(b), uv.col(c);
    m.corner_uv.push_back(c3);
  };
  for (int j = 0; j < cells_v; ++j)
    for (int i = 0; i < cells_u; ++i) {
      const int p00 = j * nu + i, p10 = p00 + 1, p01 = p00 + nu, p11 = p01 + 1;
      if ((i + j) % 2 == 0) {
        add(p00, p10, p11);
        add(p00, p11, p01);
      } else {
        add(p00, p10, p01);
        add(p10, p11, p01);
      }
    }
  return m;
}

ClothMesh make_tube(const Vec3& start, const Vec3& axis, const Vec3& radial0, double radius, double length,
                    int around, int rings) {
  if (around < 3 || rings < 2 || !(radius > 0) || !(length > 0))
    throw std::invalid_argument(fmt::format(
        "tube: need radius > 0 ({}), length > 0 ({}), ≥ 3 nodes around ({}) and "
        "≥ 2 rings ({})",
        radius, length, around, rings));
  const Vec3 ea = axis.normalized();
  const Vec3 e1 = (radial0 - radial0.dot(ea) * ea).normalized();
  const Vec3 e2 = ea.cross(e1);
  ClothMesh m;
  m.positions.resize(3, around * rings);
  const double dphi = 2.0 * std::numbers::pi / around;
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < around; ++i) {
      const double z = length * j / (rings - 1), phi = dphi * i;
      m.positions.col(tube_node(around, j, i)) = start + z * ea + radius * (std::cos(phi) * e1 + std::sin(phi) * e2);
    }
  // (u, v) = (z, R φ) is counter-clockwise for the corner order below
  auto uv_of = [&](int j, int i) { return Vec2(length * j / (rings - 1), radius * dphi * i); };
  auto add = [&](std::array<std::pair<int, int>, 3> c) {  // (ring, i-unwrapped)
    std::array<int, 3> tri;
    Eigen::Matrix<double, 2, 3> c3;
    for (int k = 0; k < 3; ++k) {
      tri[k] = tube_node(around, c[k].first, c[k].second % around);
      c3.col(k) = uv_of(c[k].first, c[k].second);
    }
    m.triangles.push_back(tri);
    m.corner_uv.push_back(c3);
  };
  for (int j = 0; j + 1 < rings; ++j)
    for (int i = 0; i < around; ++i) {
      if ((i + j) % 2 == 0) {
        add({{{j, i}, {j + 1, i}, {j + 1, i + 1}}});
        add({{{j, i}, {j + 1, i + 1}, {j, i + 1}}});
      } else {
        add({{{j, i}, {j + 1, i}, {j, i + 1}}});
        add({{{j + 1, i}, {j + 1, i + 1}, {j, i + 1}}});
      }
    }
  return m;
}

Eigen::VectorXd nodal_areas(const ClothMesh& mesh) {
  Eigen::VectorXd a = Eigen::VectorXd::Zero(mesh.num_nodes());
  for (int t = 0; t < mesh.num_triangles(); ++t) {
    const auto& uv = mesh.corner_uv[t];
    const Vec2 d1 = uv.col(1) - uv.col(0), d2 = uv.col(2) - uv.col(0);
    const double area = 0.5 * std::abs(d1.x() * d2.y() - d1.y() * d2.x());
    for (int k = 0; k < 3; ++k) a[mesh.triangles[t][k]] += area / 3.0;
  }
  return a;
}

}  // namespace predyn::cloth
