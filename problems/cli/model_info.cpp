#include "problems/cli/model_info.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "dynamics/lagrangian.hpp"
#include "dynamics/points.hpp"

namespace predyn {
namespace {

std::string range(const Joint& j, double lo, double hi) {
  const bool rev = j.type == JointType::Revolute;
  auto one = [&](double v) {
    if (!std::isfinite(v)) return std::string(v < 0 ? "-inf" : "inf");
    return rev ? fmt::format("{:.1f}", v * 180.0 / M_PI) : fmt::format("{:.3f}", v);
  };
  return fmt::format("[{}, {}]", one(lo), one(hi));
}

std::string limit(double v) { return std::isfinite(v) ? fmt::format("{:.1f}", v) : std::string("-"); }

void tree(const Model& m, int j, const std::string& prefix, bool last, std::string& s) {
  const Joint& jt = m.joints[j];
  s += fmt::format("{}{}{} ({}{})\n", prefix, j < 0 ? "" : (last ? "└─ " : "├─ "), jt.name,
                   jt.type == JointType::Revolute ? "revolute" : "prismatic", jt.actuated ? "" : ", virtual");
  const auto& ch = m.children[j];
  for (size_t c = 0; c < ch.size(); ++c) tree(m, ch[c], prefix + (last ? "   " : "│  "), c + 1 == ch.size(), s);
}

}  // namespace

std::string describe_model(const Model& m) {
  Data d(m);
  const VecX q0 = VecX::Zero(m.nq);
  forward_kinematics(m, d, q0);
  std::string s = fmt::format("model {} ({})\n{} DOF ({} actuated), total mass {:.3f} kg, gravity [{}, {}, {}] m/s²\n\n",
                              m.name, m.source_file, m.nq,
                              std::count_if(m.joints.begin(), m.joints.end(), [](const Joint& j) { return j.actuated; }),
                              m.total_mass, m.gravity[0], m.gravity[1], m.gravity[2]);
  s += "joint tree (world at the top):\n";
  for (int j = 0; j < m.nq; ++j)
    if (m.joints[j].parent < 0) tree(m, j, "", true, s);

  s += "\ndegrees of freedom (revolute limits in degrees, prismatic in metres; torques in N m, forces in N;\n"
       "axis and axis point in the world at q = 0):\n";
  s += fmt::format("{:>3} {:<28} {:<5} {:>18} {:>8} {:>9} {:>9}  {:<24} {}\n", "#", "joint", "type", "position",
                   "|q̇|max", "tau_min", "tau_max", "axis (world)", "axis point (world)");
  for (int j = 0; j < m.nq; ++j) {
    const Joint& jt = m.joints[j];
    const Mat4 P = (jt.parent < 0 ? Mat4::Identity() : d.A[jt.parent]) * jt.origin;
    const Vec3 a = P.block<3, 1>(0, 2), p = P.block<3, 1>(0, 3);
    s += fmt::format("{:>3} {:<28} {:<5} {:>18} {:>8} {:>9} {:>9}  [{:6.3f} {:6.3f} {:6.3f}]   [{:7.4f} {:7.4f} {:7.4f}]\n", j,
                     jt.name, jt.type == JointType::Revolute ? "R" : "P", range(jt, jt.q_min, jt.q_max),
                     std::isfinite(jt.qd_max) ? fmt::format("{:.1f}", jt.qd_max) : std::string("-"), limit(jt.tau_min),
                     limit(jt.tau_max), a.x(), a.y(), a.z(), p.x(), p.y(), p.z());
  }

  s += "\nsegments (centre of mass in the world at q = 0; principal moments of inertia about it):\n";
  s += fmt::format("{:<28} {:>8} {:>6}  {:<27} {}\n", "joint", "mass kg", "%", "com (world) m", "principal inertia kg m²");
  for (int j = 0; j < m.nq; ++j) {
    const Joint& jt = m.joints[j];
    if (!jt.has_segment) continue;
    const Vec3 c = point_position(d, j, jt.segment.com);
    const Eigen::SelfAdjointEigenSolver<Mat3> es(jt.segment.inertia);
    const Vec3 ev = es.eigenvalues();
    s += fmt::format("{:<28} {:>8.3f} {:>6.2f}  [{:7.4f} {:7.4f} {:7.4f}]   {:.5f} {:.5f} {:.5f}\n", jt.name,
                     jt.segment.mass, 100.0 * jt.segment.mass / m.total_mass, c.x(), c.y(), c.z(), ev[0], ev[1], ev[2]);
  }
  Vec4 e = Vec4::Zero();
  for (int j = 0; j < m.nq; ++j)
    if (m.joints[j].has_segment) e += d.A[j] * m.pseudo_inertia[j].col(3);
  s += fmt::format("whole-body centre of mass at q = 0: [{:.4f} {:.4f} {:.4f}] m\n", e[0] / e[3], e[1] / e[3], e[2] / e[3]);

  if (!m.points.empty()) {
    s += "\nnamed points (world at q = 0):\n";
    for (const NamedPoint& p : m.points) {
      const Vec3 w = point_position(d, p.joint, p.position);
      s += fmt::format("  {:<24} {:<10} on {:<28} [{:7.4f} {:7.4f} {:7.4f}]\n", p.name, p.kind.empty() ? "-" : p.kind,
                       m.joints[p.joint].name, w.x(), w.y(), w.z());
    }
  }
  return s;
}

}  // namespace predyn
