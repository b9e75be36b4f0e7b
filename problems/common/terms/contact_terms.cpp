#include "problems/common/terms/contact_terms.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "dynamics/lagrangian.hpp"
#include "dynamics/yaml_reader.hpp"
#include "ocp/terms.hpp"
#include "problems/common/body_terms.hpp"
#include "problems/common/dynamics_checks.hpp"
#include "problems/common/passive_torque_file.hpp"
#include "problems/common/term_samples.hpp"
#include "problems/common/terms/point_terms.hpp"

namespace predyn {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTauTol = 1e-12;                ///< a τ this close to a window end is inside it
constexpr double kMaxForceScale = 1.0e7;         ///< N: a force scale beyond is a typo
constexpr double kMaxFriction = 10.0;            ///< a friction coefficient beyond is a typo
constexpr double kMaxLoadMass = 1.0e4;           ///< kg
constexpr double kMaxLoadForce = 1.0e6;          ///< N, per component
constexpr double kMaxZmpMargin = 0.1;            ///< m
constexpr double kMaxVerticalForce = 10.0;       ///< body weights
constexpr double kMaxPolygonCoordinate = 100.0;  ///< m: a fixed support polygon's vertices

}  // namespace

// ============================== FrictionConeTerm ==============================

void FrictionConeTerm::evaluate(ocp::ConstVec in, ocp::OutVec out) {
  out[0] = mu_ * mu_ * in[2] * in[2] - in[0] * in[0] - in[1] * in[1];
}

void FrictionConeTerm::jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) {
  evaluate(in, out);
  J(0, 0) = -2.0 * in[0];
  J(0, 1) = -2.0 * in[1];
  J(0, 2) = 2.0 * mu_ * mu_ * in[2];
}

// ============================== ZmpSupportTerm ==============================

ZmpSupportTerm::ZmpSupportTerm(const Model& model, std::vector<PhaseContact::Point> vertices, double scale,
                               double margin)
    : model_(model),
      vertices_(std::move(vertices)),
      scale_(scale),
      margin_(margin),
      data_(model),
      moments_(model.nq),
      pj_(vertices_.size(), PointJacobians(model.nq)) {
  if (vertices_.size() < 3) throw std::invalid_argument("zmp support term: a polygon needs at least 3 vertices");
  if (!(scale > 0.0)) throw std::invalid_argument(fmt::format("zmp support term: scale {} must be positive", scale));
  for (const auto& v : vertices_)
    if (v.joint < 0 || v.joint >= model.nq)
      throw std::invalid_argument(fmt::format("zmp support term: vertex '{}' joint out of range", v.name));
  q_ = qd_ = qdd_ = VecX::Zero(model.nq);
}

void ZmpSupportTerm::unpack(ocp::ConstVec in) {
  const int n = model_.nq;
  q_ = in.segment(0, n);
  qd_ = in.segment(n, n);
  qdd_ = in.segment(2 * n, n);
}

void ZmpSupportTerm::evaluate(ocp::ConstVec in, ocp::OutVec out) {
  unpack(in);
  inverse_dynamics(model_, data_, q_, qd_, qdd_);
  const Vec3 m = zmp_moments(model_, data_);
  const int E = static_cast<int>(vertices_.size());
  for (int e = 0; e < E; ++e) {
    const PhaseContact::Point &va = vertices_[e], &vb = vertices_[(e + 1) % E];
    const Vec3 a = point_position(data_, va.joint, va.local), b = point_position(data_, vb.joint, vb.local);
    const Eigen::Vector2d u = (b - a).head<2>().normalized();
    const Eigen::Vector2d w(m.x() - a.x() * m.z(), m.y() - a.y() * m.z());
    out[e] = (u.x() * w.y() - u.y() * w.x() - margin_ * m.z()) / scale_;
  }
  out[E] = m.z() / scale_;
}

void ZmpSupportTerm::jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) {
  unpack(in);
  const int n = model_.nq;
  whole_body_sum_derivatives(model_, data_, q_, qd_, qdd_);
  zmp_moments_derivatives(model_, data_, moments_);
  const Vec3& m = moments_.value;
  const int E = static_cast<int>(vertices_.size());
  for (int i = 0; i < E; ++i) point_jacobians(model_, data_, vertices_[i].joint, vertices_[i].local, pj_[i], false);
  const Mat3X* dm[3] = {&moments_.dq, &moments_.dqd, &moments_.dqdd};
  for (int e = 0; e < E; ++e) {
    const int ia = e, ib = (e + 1) % E;
    const Vec3 a = point_position(data_, vertices_[ia].joint, vertices_[ia].local);
    const Vec3 b = point_position(data_, vertices_[ib].joint, vertices_[ib].local);
    const Eigen::Vector2d d = (b - a).head<2>();
    const double L = d.norm();
    const Eigen::Vector2d u = d / L;
    const Eigen::Vector2d w(m.x() - a.x() * m.z(), m.y() - a.y() * m.z());
    out[e] = (u.x() * w.y() - u.y() * w.x() - margin_ * m.z()) / scale_;
    // r = u × w − margin m_z: ∂r/∂u = (w_y, −w_x), ∂u/∂d = (I − u uᵀ)/L, ∂r/∂w = (−u_y, u_x)
    const Eigen::Vector2d gu(w.y(), -w.x());
    const Eigen::Vector2d h = (gu - u * u.dot(gu)) / L;
    for (int b3 = 0; b3 < 3; ++b3)
      for (int k = 0; k < n; ++k) {
        const Mat3X& D = *dm[b3];
        double dwx = D(0, k) - a.x() * D(2, k), dwy = D(1, k) - a.y() * D(2, k), dr = 0.0;
        if (b3 == 0) {  // the vertices move with q only
          dwx -= m.z() * pj_[ia].pos_q(0, k);
          dwy -= m.z() * pj_[ia].pos_q(1, k);
          dr += h.x() * (pj_[ib].pos_q(0, k) - pj_[ia].pos_q(0, k)) + h.y() * (pj_[ib].pos_q(1, k) - pj_[ia].pos_q(1, k));
        }
        dr += u.x() * dwy - u.y() * dwx - margin_ * D(2, k);
        J(e, b3 * n + k) = dr / scale_;
      }
  }
  out[E] = m.z() / scale_;
  for (int b3 = 0; b3 < 3; ++b3)
    for (int k = 0; k < n; ++k) J(E, b3 * n + k) = (*dm[b3])(2, k) / scale_;
}

std::vector<bool> ZmpSupportTerm::linear_inputs() const {
  std::vector<bool> lin(num_inputs(), false);  // the moments are linear in q̈, the vertices independent of it
  for (int i = 2 * model_.nq; i < num_inputs(); ++i) lin[i] = true;
  return lin;
}

std::string ZmpSupportTerm::output_name(int r) const {
  const int E = static_cast<int>(vertices_.size());
  if (r == E) return "vertical ground force";
  return fmt::format("zmp inside {}-{}", vertices_[r].name, vertices_[(r + 1) % E].name);
}

std::vector<int> convex_hull_order(const std::vector<Eigen::Vector2d>& p) {
  // Andrew's monotone chain: lower then upper hull, counter-clockwise, collinear points dropped
  std::vector<int> idx(p.size());
  for (size_t i = 0; i < p.size(); ++i) idx[i] = static_cast<int>(i);
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return p[a].x() < p[b].x() || (p[a].x() == p[b].x() && p[a].y() < p[b].y()); });
  if (idx.size() < 3) return idx;
  const auto cross = [&](int o, int a, int b) {
    return (p[a] - p[o]).x() * (p[b] - p[o]).y() - (p[a] - p[o]).y() * (p[b] - p[o]).x();
  };
  constexpr double kCollinear = 1e-12;  // m²
  std::vector<int> hull(2 * idx.size());
  size_t k = 0;
  for (int i : idx) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], i) <= kCollinear) --k;
    hull[k++] = i;
  }
  for (size_t t = k + 1, s = idx.size() - 1; s-- > 0;) {
    const int i = idx[s];
    while (k >= t && cross(hull[k - 2], hull[k - 1], i) <= kCollinear) --k;
    hull[k++] = i;
  }
  hull.resize(k - 1);
  return hull;
}

// ============================== the phase's declaration ==============================

namespace {

/// The model's named point named by `n`, as a PhaseContact::Point (InputError listing the points).
PhaseContact::Point named_point(const YamlReader& r, const YAML::Node& n, const Model& model, const std::string& what) {
  const std::string name = r.str(n, what);
  const int p = model.point_index(name);
  if (p < 0) {
    std::vector<std::string> valid;
    for (const NamedPoint& q : model.points) valid.push_back(q.name);
    r.fail(n, fmt::format("{}: model '{}' has no point '{}' (points: {})", what, model.name, name,
                          valid.empty() ? std::string("none") : join_names(valid)));
  }
  return {name, model.points[p].joint, model.points[p].position};
}

/// The body weight m |g| (N).
double body_weight(const Model& model) { return model.total_mass * model.gravity.head<3>().norm(); }

void load_phase_window(const YamlReader& r, const YAML::Node& cn, const std::string& what, const PhaseInfo& ph,
                       const ocp::OcpProblem& P, PhaseContact& pc);
void load_point_windows(const YamlReader& r, const YAML::Node& cn, const std::string& what, const PhaseInfo& ph,
                        const ocp::OcpProblem& P, bool zero_at_switches, bool periodic, PhaseContact& pc);
void add_force_variables(const PhaseInfo& ph, const Model& model, ocp::OcpProblem& P, PhaseContact& pc);

void load_contact(const YamlReader& r, const YAML::Node& cn, const std::string& w, const PhaseInfo& ph,
                  const Model& model, ocp::OcpProblem& P, PhaseContact& pc) {
  const std::string what = w + " contact";
  r.allow_keys(cn,
               {"points", "window", "windows", "force_scale", "friction", "zero_at_ends", "zero_at_switches", "periodic",
                "normal_force", "samples_between_nodes"},
               what);
  const YAML::Node pts = r.require(cn, "points", what);
  if (!pts.IsSequence() || pts.size() == 0) r.fail(pts, what + " points: expected a non-empty list of the model's named points");
  for (const YAML::Node& e : pts) {
    PhaseContact::Point p = named_point(r, e, model, what + " points");
    for (const auto& q : pc.points)
      if (q.name == p.name) r.fail(e, fmt::format("{} points: '{}' listed twice", what, p.name));
    pc.points.push_back(p);
  }
  if (YamlReader::present(cn["window"])) {
    const YAML::Node win = cn["window"];
    const VecX ab = r.vector(win, what + " window", 2, false, false);
    if (!(ab[0] >= 0.0 && ab[0] <= ab[1] && ab[1] <= 1.0))
      r.fail(win, fmt::format("{} window: expected [a, b] with 0 <= a <= b <= 1 (normalized time), got [{}, {}]", what,
                              ab[0], ab[1]));
    pc.window_begin = ab[0];
    pc.window_end = ab[1];
  }
  const double weight = body_weight(model);
  if (YamlReader::present(cn["force_scale"])) {
    reject_degrees(r, cn["force_scale"], what + " force_scale");
    pc.force_scale = r.number(cn["force_scale"], what + " force_scale");
    if (!(pc.force_scale > 0.0 && pc.force_scale <= kMaxForceScale))
      r.fail(cn["force_scale"], fmt::format("{} force_scale: expected newtons in (0, {:g}], got {}", what,
                                            kMaxForceScale, pc.force_scale));
  } else {
    if (!(weight > 0.0))
      r.fail(cn, fmt::format("{}: model '{}' has no weight (mass or gravity zero): give force_scale (N)", what, model.name));
    pc.force_scale = weight;
  }
  if (YamlReader::present(cn["friction"])) {
    const YAML::Node fn = cn["friction"];
    r.allow_keys(fn, {"model", "coefficient", "margin", "rows"}, what + " friction");
    if (YamlReader::present(fn["margin"])) {
      reject_degrees(r, fn["margin"], what + " friction margin");
      pc.friction_margin = r.number(fn["margin"], what + " friction margin");
      if (!(pc.friction_margin >= 0.0 && pc.friction_margin < 1.0))
        r.fail(fn["margin"], fmt::format("{} friction margin: expected a fraction in [0, 1), got {}", what, pc.friction_margin));
    }
    if (YamlReader::present(fn["rows"])) {
      const std::string rows = r.str(fn["rows"], what + " friction rows");
      if (rows == "terms") pc.friction_rows_in_terms = true;
      else if (rows != "phase")
        r.fail(fn["rows"], fmt::format("{} friction rows: expected phase (the default) or terms, got '{}'", what, rows));
    }
    if (YamlReader::present(fn["model"])) {
      const std::string m = r.str(fn["model"], what + " friction model");
      if (m == "cone") pc.friction = PhaseContact::Friction::Cone;
      else if (m != "pyramid")
        r.fail(fn["model"], fmt::format("{} friction model: expected pyramid or cone, got '{}'", what, m));
    }
    if (YamlReader::present(fn["coefficient"])) {
      reject_degrees(r, fn["coefficient"], what + " friction coefficient");
      pc.friction_coefficient = r.number(fn["coefficient"], what + " friction coefficient");
      if (!(pc.friction_coefficient >= 0.0 && pc.friction_coefficient <= kMaxFriction))
        r.fail(fn["coefficient"], fmt::format("{} friction coefficient: expected a number in [0, {:g}], got {}", what,
                                              kMaxFriction, pc.friction_coefficient));
    }
  }
  if (YamlReader::present(cn["zero_at_ends"])) pc.zero_at_ends = r.boolean(cn["zero_at_ends"], what + " zero_at_ends");
  const bool zero_at_switches =
      YamlReader::present(cn["zero_at_switches"]) && r.boolean(cn["zero_at_switches"], what + " zero_at_switches");
  const bool periodic = YamlReader::present(cn["periodic"]) && r.boolean(cn["periodic"], what + " periodic");
  if (YamlReader::present(cn["normal_force"])) {
    const YAML::Node nf = cn["normal_force"];
    reject_degrees(r, nf, what + " normal_force");
    const VecX b = r.vector(nf, what + " normal_force", 2, false, true);
    if (!(b[0] >= 0.0 && b[0] <= b[1] && std::isfinite(b[0]) && b[1] > 0.0))
      r.fail(nf, fmt::format("{} normal_force: expected [min, max] with 0 <= min <= max, max > 0 (units of force_scale), "
                             "got [{}, {}]",
                             what, b[0], b[1]));
    pc.min_normal_force = b[0];
    pc.max_normal_force = b[1];
  }
  const int K = P.num_nodes(ph.id);
  if (YamlReader::present(cn["samples_between_nodes"])) {
    const YAML::Node sn = cn["samples_between_nodes"];
    pc.samples = r.integer(sn, what + " samples_between_nodes", 0, 100);
    if (pc.samples > 0 && !ph.bspline)
      r.fail(sn, fmt::format("{} samples_between_nodes: phase '{}' is a collocation phase, whose values between nodes "
                             "are not decision variables: use 0 (or a B-spline phase)",
                             what, ph.name));
    pc.sample_tau.assign(K, {});
    for (int k = 0; k + 1 < K; ++k)
      for (int b = 0; b < pc.samples; ++b)  // evenly inside the interval of uniform nodes
        pc.sample_tau[k].push_back((k + (b + 1.0) / (pc.samples + 1.0)) / (K - 1.0));
  }
  if (YamlReader::present(cn["windows"])) {
    load_point_windows(r, cn, what, ph, P, zero_at_switches, periodic, pc);
  } else {
    if (YamlReader::present(cn["zero_at_switches"]) || YamlReader::present(cn["periodic"]))
      r.fail(YamlReader::present(cn["periodic"]) ? cn["periodic"] : cn["zero_at_switches"],
             what + ": zero_at_switches and periodic go with per-point windows");
    load_phase_window(r, cn, what, ph, P, pc);
  }
  add_force_variables(ph, model, P, pc);
  if (!pc.friction_rows_in_terms) add_friction_rows(pc, ph, P);
}

/// `window` (one for all points, default the whole phase) and `zero_at_ends`: pc.loaded and the
/// per-point contact flags.
void load_phase_window(const YamlReader& r, const YAML::Node& cn, const std::string& what, const PhaseInfo& ph,
                       const ocp::OcpProblem& P, PhaseContact& pc) {
  const int K = P.num_nodes(ph.id), C = static_cast<int>(pc.points.size());
  std::vector<int> window;
  for (int k = 0; k < K; ++k) {
    const double t = P.node_tau(ph.id, k);
    if (t >= pc.window_begin - kTauTol && t <= pc.window_end + kTauTol) window.push_back(k);
  }
  const YAML::Node at = YamlReader::present(cn["window"]) ? cn["window"] : cn;
  if (window.empty())
    r.fail(at, fmt::format("{} window [{}, {}] contains no node of phase '{}' ({} nodes)", what, pc.window_begin,
                           pc.window_end, ph.name, K));
  if (pc.zero_at_ends && window.size() < 3)
    r.fail(cn["zero_at_ends"], fmt::format("{}: zero_at_ends on a window of {} node(s) leaves no node with a force: "
                                           "widen the window",
                                           what, window.size()));
  pc.loaded.assign(K, false);
  for (size_t i = 0; i < window.size(); ++i)
    pc.loaded[window[i]] = !(pc.zero_at_ends && (i == 0 || i + 1 == window.size()));
  pc.in_contact.assign(K, std::vector<bool>(C, false));
  pc.point_loaded.assign(K, std::vector<bool>(C, false));
  for (int k : window) pc.in_contact[k].assign(C, true);
  for (int k = 0; k < K; ++k) pc.point_loaded[k].assign(C, static_cast<bool>(pc.loaded[k]));
}

/// `windows: {point: [[a, b], ...], ...}` (every contact point named; [] for never): each point in
/// contact on the nodes inside its windows. `zero_at_switches`: its force is zero on a node where its
/// contact begins or ends (a neighbouring node out of contact; `periodic`: node K − 1 is node 0's
/// image, so node 0 follows node K − 2 and node K − 1 precedes node 1).
void load_point_windows(const YamlReader& r, const YAML::Node& cn, const std::string& what, const PhaseInfo& ph,
                        const ocp::OcpProblem& P, bool zero_at_switches, bool periodic, PhaseContact& pc) {
  const YAML::Node wn = cn["windows"];
  for (const char* key : {"window", "zero_at_ends"})
    if (YamlReader::present(cn[key]))
      r.fail(cn[key], fmt::format("{}: '{}' is for one window of all points; with per-point windows use "
                                  "zero_at_switches",
                                  what, key));
  if (!wn.IsMap()) r.fail(wn, what + " windows: expected a mapping point: [[a, b], ...] naming every contact point");
  const int K = P.num_nodes(ph.id), C = static_cast<int>(pc.points.size());
  if (periodic && K < 3) r.fail(cn["periodic"], fmt::format("{} periodic: needs at least 3 nodes, phase '{}' has {}", what, ph.name, K));
  std::vector<std::string> names;
  for (const auto& p : pc.points) names.push_back(p.name);
  r.allow_keys(wn, names, what + " windows");
  pc.in_contact.assign(K, std::vector<bool>(C, false));
  for (int c = 0; c < C; ++c) {
    const YAML::Node list = wn[pc.points[c].name];
    if (!YamlReader::present(list))
      r.fail(wn, fmt::format("{} windows: no entry for contact point '{}' (give [] if it never touches)", what,
                             pc.points[c].name));
    if (!list.IsSequence()) r.fail(list, fmt::format("{} windows {}: expected a list of [a, b]", what, pc.points[c].name));
    for (const YAML::Node& e : list) {
      const VecX ab = r.vector(e, fmt::format("{} windows {}", what, pc.points[c].name), 2, false, false);
      if (!(ab[0] >= 0.0 && ab[0] <= ab[1] && ab[1] <= 1.0))
        r.fail(e, fmt::format("{} windows {}: expected [a, b] with 0 <= a <= b <= 1 (normalized time), got [{}, {}]",
                              what, pc.points[c].name, ab[0], ab[1]));
      bool any = false;
      for (int k = 0; k < K; ++k) {
        const double t = P.node_tau(ph.id, k);
        if (t >= ab[0] - kTauTol && t <= ab[1] + kTauTol) pc.in_contact[k][c] = any = true;
      }
      if (!any)
        r.fail(e, fmt::format("{} windows {}: [{}, {}] contains no node of phase '{}' ({} nodes)", what,
                              pc.points[c].name, ab[0], ab[1], ph.name, K));
    }
  }
  pc.per_point_windows = true;
  pc.point_loaded = pc.in_contact;
  pc.loaded.assign(K, false);
  for (int k = 0; k < K; ++k)
    for (int c = 0; c < C; ++c) {
      if (zero_at_switches && pc.in_contact[k][c]) {
        const int before = k > 0 ? k - 1 : (periodic ? K - 2 : -1);
        const int after = k < K - 1 ? k + 1 : (periodic ? 1 : -1);
        if ((before >= 0 && !pc.in_contact[before][c]) || (after >= 0 && !pc.in_contact[after][c]))
          pc.point_loaded[k][c] = false;
      }
      if (pc.point_loaded[k][c]) pc.loaded[k] = true;
    }
}

/// The bounds of a loaded point's force at offset o: F_z in [min, max] and, with a finite max, the
/// pyramid's box |F_x|, |F_y| <= μ max.
void loaded_force_box(const PhaseContact& pc, VecX& lo, VecX& hi, int o) {
  const double fz_max = pc.max_normal_force, mu = pc.friction_coefficient;
  const double box = std::isfinite(fz_max) ? mu * fz_max : kInf;
  lo.segment<3>(o) << -box, -box, pc.min_normal_force;
  hi.segment<3>(o) << box, box, fz_max;
}

/// The force node variables: on the nodes (zero where a point is not loaded) and, with samples, at
/// the samples of each interval (zero where a point is not loaded inside); initial guess: the weight
/// (and the loads' weights) shared equally by the points loaded (one window for all) or in contact
/// (per-point windows).
void add_force_variables(const PhaseInfo& ph, const Model& model, ocp::OcpProblem& P, PhaseContact& pc) {
  const int K = P.num_nodes(ph.id), C = static_cast<int>(pc.points.size());
  double carried = body_weight(model);
  for (const auto& l : pc.loads) carried += l.mass * model.gravity.head<3>().norm();
  const int m = 3 * C;
  VecX lo = VecX::Zero(K * m), hi = VecX::Zero(K * m), guess = VecX::Zero(K * m);
  for (int k = 0; k < K; ++k) {
    int active = 0;
    for (int c = 0; c < C; ++c) active += pc.in_contact[k][c] ? 1 : 0;
    for (int c = 0; c < C; ++c) {
      if (!pc.point_loaded[k][c]) continue;
      const int o = k * m + 3 * c;
      loaded_force_box(pc, lo, hi, o);
      guess[o + 2] = pc.per_point_windows ? carried / pc.force_scale / active : carried / pc.force_scale / C;
    }
  }
  pc.forces = P.add_node_variable(ph.id, ph.name + " ground force", m, VecX::Constant(m, -kInf), VecX::Constant(m, kInf),
                                  VecX::Zero(m));
  P.set_bounds(pc.forces, lo, hi);
  P.set_initial(pc.forces, guess);
  if (pc.samples == 0) return;
  const int mb = m * pc.samples;
  VecX blo = VecX::Zero(K * mb), bhi = VecX::Zero(K * mb), b0 = VecX::Zero(K * mb);
  for (int k = 0; k + 1 < K; ++k) {
    int active = 0;
    for (int c = 0; c < C; ++c) active += pc.loaded_inside(k, c) ? 1 : 0;
    for (int b = 0; b < pc.samples; ++b)
      for (int c = 0; c < C; ++c) {
        if (!pc.loaded_inside(k, c)) continue;
        const int o = k * mb + (b * C + c) * 3;
        loaded_force_box(pc, blo, bhi, o);
        b0[o + 2] = carried / pc.force_scale / active;
      }
  }
  pc.forces_between = P.add_node_variable(ph.id, ph.name + " ground force between nodes", mb, VecX::Constant(mb, -kInf),
                                          VecX::Constant(mb, kInf), VecX::Zero(mb));
  P.set_bounds(pc.forces_between, blo, bhi);
  P.set_initial(pc.forces_between, b0);
}

}  // namespace

void add_friction_rows(const PhaseContact& pc, const PhaseInfo& ph, ocp::OcpProblem& P, const std::string& prefix) {
  pc.friction_rows_added = true;
  // friction: the pyramid |F_x|, |F_y| ≤ μ' F_z (linear rows) or the cone μ'² F_z² − F_x² − F_y² ≥ 0,
  // μ' = (1 − margin) μ
  const int K = P.num_nodes(ph.id), C = static_cast<int>(pc.points.size());
  const double mu = pc.friction_margin > 0.0 ? pc.friction_coefficient * (1.0 - pc.friction_margin) : pc.friction_coefficient;
  MatX pyramid(4, 3);
  pyramid << 1, 0, -mu, -1, 0, -mu, 0, 1, -mu, 0, -1, -mu;
  std::vector<std::shared_ptr<ocp::Term>> rows(C);
  VecX rlo, rhi;
  for (int c = 0; c < C; ++c) {
    if (pc.friction == PhaseContact::Friction::Pyramid) {
      rows[c] = std::make_shared<ocp::LinearTerm>(pyramid, VecX::Zero(4),
                                                  std::vector<std::string>{pc.points[c].name + " +x friction", pc.points[c].name + " -x friction",
                                                                           pc.points[c].name + " +y friction", pc.points[c].name + " -y friction"});
      rlo = VecX::Constant(4, -kInf);
      rhi = VecX::Zero(4);
    } else {
      rows[c] = std::make_shared<FrictionConeTerm>(mu, pc.points[c].name);
      rlo = VecX::Zero(1);
      rhi = VecX::Constant(1, kInf);
    }
  }
  const auto name = [&](int c, bool between) {
    return fmt::format("{} {}{}", prefix, pc.points[c].name, between ? " between nodes" : "");
  };
  if (pc.samples == 0 && !pc.friction_rows_in_terms) {  // point-major, as phases have always added them
    for (int c = 0; c < C; ++c)
      for (int k = 0; k < K; ++k)
        if (pc.point_loaded[k][c])
          P.add_constraint(name(c, false), rows[c], {P.node_variable(pc.forces, k, 3 * c, 3)}, rlo, rhi, ph.id.index, k);
    return;
  }
  for (int k = 0; k < K; ++k) {
    for (int c = 0; c < C; ++c)
      if (pc.point_loaded[k][c])
        P.add_constraint(name(c, false), rows[c], {P.node_variable(pc.forces, k, 3 * c, 3)}, rlo, rhi, ph.id.index, k);
    if (k + 1 == K) continue;
    for (int b = 0; b < pc.samples; ++b)
      for (int c = 0; c < C; ++c)
        if (pc.loaded_inside(k, c))
          P.add_constraint(name(c, true), rows[c], {P.node_variable(pc.forces_between, k, 3 * (b * C + c), 3)}, rlo, rhi,
                           ph.id.index, k);
  }
}

namespace {

void load_loads(const YamlReader& r, const YAML::Node& ln, const std::string& w, const Model& model, PhaseContact& pc) {
  const std::string what = w + " loads";
  if (!ln.IsSequence() || ln.size() == 0)
    r.fail(ln, what + ": expected a non-empty list of {point: name, mass: kg} or {point: name, force: [x, y, z]}");
  for (const YAML::Node& e : ln) {
    r.allow_keys(e, {"point", "mass", "force"}, what);
    PhaseContact::Load l;
    l.point = named_point(r, r.require(e, "point", what), model, what + " point");
    const bool has_mass = YamlReader::present(e["mass"]), has_force = YamlReader::present(e["force"]);
    if (has_mass == has_force) r.fail(e, what + ": give either 'mass' (kg) or 'force' ([x, y, z] N, world frame)");
    if (has_mass) {
      reject_degrees(r, e["mass"], what + " mass");
      l.mass = r.number(e["mass"], what + " mass");
      if (!(l.mass > 0.0 && l.mass <= kMaxLoadMass))
        r.fail(e["mass"], fmt::format("{} mass: expected kilograms in (0, {:g}], got {}", what, kMaxLoadMass, l.mass));
    } else {
      l.force = r.vec<3>(e["force"], what + " force");
      r.check_magnitude(e["force"], l.force, what + " force", kMaxLoadForce, " N");
    }
    pc.loads.push_back(l);
  }
}

}  // namespace

std::shared_ptr<const PhaseContact> load_phase_contact(const YamlReader& r, const YAML::Node& pn, const PhaseInfo& ph,
                                                       const Model* model, ocp::OcpProblem& P, const std::string& base_dir) {
  const YAML::Node cn = pn["contact"], ln = pn["loads"], tn = pn["passive_torques"];
  if (!YamlReader::present(cn) && !YamlReader::present(ln) && !YamlReader::present(tn)) return nullptr;
  const std::string w = fmt::format("phase '{}'", ph.name);
  const YAML::Node at = YamlReader::present(cn) ? cn : YamlReader::present(ln) ? ln
                                                                               : tn;
  if (!model) r.fail(at, w + ": contact and loads need a body model: add 'model: path/to/model.yaml' at the top");
  if (!ph.body_state)
    r.fail(at, w + " does not carry the model's state [q, qd, qdd], which contact forces and loads act on: use "
                   "'from_model: true' (B-spline, or collocation with dynamics double_integrator)");
  auto pc = std::make_shared<PhaseContact>();
  if (YamlReader::present(tn)) {  // {laws: [...]} here, or a passive-torque file (passive_torque_file.hpp)
    if (tn.IsScalar()) {
      const std::filesystem::path f(r.str(tn, w + " passive_torques"));
      pc->passive = load_passive_torques(f.is_absolute() || base_dir.empty() ? f.string() : (std::filesystem::path(base_dir) / f).string(), *model);
    } else {
      if (!tn.IsMap()) r.fail(tn, w + " passive_torques: expected {laws: [...]} or a passive-torque file's name");
      r.allow_keys(tn, {"name", "laws"}, w + " passive_torques");
      pc->passive = read_passive_torque_laws(r, r.require(tn, "laws", w + " passive_torques"), *model);
    }
    if (YamlReader::present(ln))
      r.fail(tn, w + " passive_torques: not with loads (the loads' torque term has no passive torques)");
  }
  if (YamlReader::present(ln)) load_loads(r, ln, w, *model, *pc);  // first: the forces' initial guess carries them
  if (YamlReader::present(cn)) {
    if (!cn.IsMap()) r.fail(cn, w + " contact: expected a mapping {points: [...], window, force_scale, friction, zero_at_ends}");
    load_contact(r, cn, w, ph, *model, P, *pc);
  }
  return pc;
}

std::vector<ContactTorqueTerm::Contact> torque_contacts(const PhaseContact& contact) {
  std::vector<ContactTorqueTerm::Contact> cs;
  for (const auto& p : contact.points) cs.push_back({p.joint, p.local});
  return cs;
}

std::vector<ContactTorqueTerm::Load> torque_loads(const PhaseContact& contact) {
  std::vector<ContactTorqueTerm::Load> ls;
  for (const auto& l : contact.loads) ls.push_back({l.point.joint, l.point.local, l.mass, l.force});
  return ls;
}

std::shared_ptr<ocp::Term> net_torque_term(const Model& model, const PhaseContact* contact, const std::vector<int>& joints) {
  if (!contact) return std::make_shared<JointTorqueTerm>(model, joints);
  if (!contact->has_forces() && contact->loads.empty()) return std::make_shared<JointTorqueTerm>(model, joints, contact->passive);
  return std::make_shared<ContactTorqueTerm>(model, torque_contacts(*contact), joints, contact->force_scale,
                                             contact->passive, torque_loads(*contact));
}

// ============================== zmp_in_support ==============================

namespace {

/// `margin` and `min_vertical_force` of zmp_in_support (defaults 0 m and 0.1 body weights).
double zmp_parameter(const TermContext& c, const YAML::Node& p, const char* key, double lo, double hi, double fallback,
                     const char* unit) {
  if (!YamlReader::present(p[key])) return fallback;
  const double v = c.values(p[key], key, 1)[0];
  if (!(v >= lo && v <= hi)) c.fail(p[key], fmt::format("{}: expected {} in [{:g}, {:g}], got {}", key, unit, lo, hi, v));
  return v;
}

/// zmp_in_support with `polygon`: the ZMP inside the convex hull of fixed world points (x, y) of the
/// floor, e.g. footprints where a gait schedule puts the feet. With the ZMP moments
/// m = (m_x, m_y, m_z) in body weights (ZmpMomentsTerm) and the hull's half-planes a_i · p <= c_i,
/// the rows are a_i · m_xy − (c_i − margin) m_z <= 0 and −m_z <= −min_vertical_force: Eq. 6 times
/// its denominator (no pole), linear in m.
void zmp_in_fixed_polygon(const TermContext& c, const YAML::Node& p, const Model& model, const PhaseInfo& ph) {
  const YAML::Node poly = p["polygon"];
  if (!poly.IsSequence() || poly.size() < 3)
    c.fail(poly, "polygon: expected a list of at least 3 floor points [x, y] (world frame, m)");
  std::vector<Eigen::Vector2d> xy;
  for (const YAML::Node& e : poly) {
    const Eigen::VectorXd v = c.values(e, "polygon vertex [x, y]", 2);
    if (v.size() != 2 || !e.IsSequence()) c.fail(e, "polygon: expected each vertex as [x, y]");
    for (int i = 0; i < 2; ++i)
      if (std::abs(v[i]) > kMaxPolygonCoordinate)
        c.fail(e, fmt::format("polygon: expected coordinates within [-{:g}, {:g}] m, got {}", kMaxPolygonCoordinate,
                              kMaxPolygonCoordinate, v[i]));
    xy.emplace_back(v[0], v[1]);
  }
  const double margin = zmp_parameter(c, p, "margin", 0.0, kMaxZmpMargin, 0.0, "metres");
  const double min_fz = zmp_parameter(c, p, "min_vertical_force", 1e-3, kMaxVerticalForce, 0.1, "body weights");
  const double weight = body_weight(model);
  if (!(weight > 0.0)) c.fail(c.node()["type"], fmt::format("model '{}' has no weight: the ZMP is undefined", model.name));
  ocp::MatX H;
  VecX cc;
  try {
    ocp::convex_hull_halfplanes(xy, H, cc);
  } catch (const std::invalid_argument&) {
    c.fail(poly, "polygon: the points are collinear (or repeated): the support polygon has no interior");
  }
  cc.array() -= margin;
  const int E = static_cast<int>(H.rows());
  ocp::MatX A = ocp::MatX::Zero(E + 1, 3);
  A.topLeftCorner(E, 2) = H;
  A.col(2).head(E) = -cc;
  A(E, 2) = -1.0;
  VecX upper = VecX::Zero(E + 1);
  upper[E] = -min_fz;
  auto term = std::make_shared<ocp::AffineOfTerm>(std::make_shared<ZmpMomentsTerm>(model, weight), A, VecX::Zero(E + 1));
  const VecX lower = VecX::Constant(E + 1, -kInf);
  const Where w = c.where(Where::all());
  const std::vector<PhasePoint> at = w.kind == Where::Kind::All || w.kind == Where::Kind::Window
                                         ? c.points(ph, w, c.between_nodes(p), p["between_nodes"])
                                         : std::vector<PhasePoint>{c.point(ph, w)};
  if (!(w.kind == Where::Kind::All || w.kind == Where::Kind::Window) && c.between_nodes(p) > 0)
    c.fail(p["between_nodes"], "between_nodes: this term applies at one point here (where is start, end or {tau: x})");
  for (const PhasePoint& pt : at)
    c.problem().add_constraint(c.name(), term, c.body_inputs(ph, pt), lower, upper, ph.id.index,
                               row_node(c.problem(), ph, pt));
}

/// The ZMP (Eq. 6) inside the convex hull of body points projected on the floor, in the pole-free
/// form of ZmpSupportTerm, at every point of `where` (default all) and `between_nodes`.
void zmp_in_support_term(const TermContext& c) {
  const YAML::Node p = c.parameters({"points", "polygon", "margin", "min_vertical_force", "between_nodes"});
  const Model& model = c.require_model();
  const PhaseInfo& ph = c.phase();
  c.body_inputs(ph, 0);
  if (YamlReader::present(p["polygon"])) {
    if (YamlReader::present(p["points"])) c.fail(p["points"], "give either 'points' or 'polygon', not both");
    zmp_in_fixed_polygon(c, p, model, ph);
    return;
  }
  const YAML::Node pts = c.require(p, "points");
  if (!pts.IsSequence() || pts.size() < 3)
    c.fail(pts, "points: expected a list of at least 3 named points of the model (the support polygon's corners)");
  std::vector<PhaseContact::Point> points;
  for (const YAML::Node& e : pts) {
    const NamedPoint& np = c.model_point(e);
    for (const auto& q : points)
      if (q.name == np.name) c.fail(e, fmt::format("points: '{}' listed twice", np.name));
    points.push_back({np.name, np.joint, np.position});
  }
  const auto ranged = [&](const char* key, double lo, double hi, double fallback, const char* unit) {
    if (!YamlReader::present(p[key])) return fallback;
    const double v = c.values(p[key], key, 1)[0];
    if (!(v >= lo && v <= hi)) c.fail(p[key], fmt::format("{}: expected {} in [{:g}, {:g}], got {}", key, unit, lo, hi, v));
    return v;
  };
  const double margin = ranged("margin", 0.0, kMaxZmpMargin, 0.0, "metres");
  const double min_fz = ranged("min_vertical_force", 1e-3, kMaxVerticalForce, 0.1, "body weights");
  const double weight = body_weight(model);
  if (!(weight > 0.0)) c.fail(c.node()["type"], fmt::format("model '{}' has no weight: the ZMP is undefined", model.name));
  // the polygon's vertex order: the points' convex hull in the model's reference posture q = 0
  Data data(model);
  forward_kinematics(model, data, VecX::Zero(model.nq));
  std::vector<Eigen::Vector2d> xy;
  for (const auto& q : points) xy.push_back(point_position(data, q.joint, q.local).head<2>());
  const std::vector<int> order = convex_hull_order(xy);
  if (order.size() < 3)
    c.fail(pts, "points: their projections on the floor are collinear at q = 0: the support polygon has no interior");
  std::vector<PhaseContact::Point> hull;
  for (int i : order) hull.push_back(points[i]);
  auto term = std::make_shared<ZmpSupportTerm>(model, hull, weight, margin);
  const int E = static_cast<int>(hull.size());
  VecX lo = VecX::Zero(E + 1), hi = VecX::Constant(E + 1, kInf);
  lo[E] = min_fz;
  for (const PhasePoint& at : c.points(ph, c.where(Where::all()), c.between_nodes(p), p["between_nodes"]))
    c.problem().add_constraint(c.name(), term, c.body_inputs(ph, at), lo, hi, ph.id.index, row_node(c.problem(), ph, at));
}

/// The friction rows of the phase's contact points (its `friction: {rows: terms}`) where this term
/// stands in the list, so that they come in the NLP's rows in that order; named "<term name> <point>".
void contact_friction_term(const TermContext& c) {
  c.parameters({});
  const PhaseInfo& ph = c.phase();
  if (!ph.contact || !ph.contact->has_forces())
    c.fail(c.node()["phase"], fmt::format("phase '{}' has no contact forces (its contact: points)", ph.name));
  if (!ph.contact->friction_rows_in_terms)
    c.fail(c.node()["phase"], fmt::format("phase '{}' adds its friction rows itself: give its contact friction "
                                          "'rows: terms' to place them with this term",
                                          ph.name));
  if (ph.contact->friction_rows_added)
    c.fail(c.node()["type"], fmt::format("phase '{}': its friction rows are already placed by another contact_friction "
                                         "term",
                                         ph.name));
  add_friction_rows(*ph.contact, ph, c.problem(), c.name());
}

/// The contact points a term names among its phase's (`points`; default all of them), as indices
/// into PhaseContact::points.
std::vector<int> phase_contact_points(const TermContext& c, const PhaseContact& pc, const YAML::Node& names) {
  std::vector<int> out;
  if (!YamlReader::present(names)) {
    for (int i = 0; i < static_cast<int>(pc.points.size()); ++i) out.push_back(i);
    return out;
  }
  if (!names.IsSequence() || names.size() == 0)
    c.fail(names, "points: expected a non-empty list of the phase's contact points");
  for (const YAML::Node& e : names) {
    const std::string name = e.IsScalar() ? e.Scalar() : "";
    const auto it = std::find_if(pc.points.begin(), pc.points.end(), [&](const auto& q) { return q.name == name; });
    if (it == pc.points.end()) {
      std::vector<std::string> known;
      for (const auto& q : pc.points) known.push_back(q.name);
      c.fail(e, fmt::format("points: '{}' is not a contact point of phase '{}' (its points: {})", name,
                            c.phase().name, join_names(known)));
    }
    const int i = static_cast<int>(it - pc.points.begin());
    if (std::find(out.begin(), out.end(), i) != out.end()) c.fail(e, fmt::format("points: '{}' listed twice", name));
    out.push_back(i);
  }
  return out;
}

/// weight · |I|² with I = ∫ Σ_c F_c dt over the window's nodes (first to last node in it), the
/// ground-force impulse of the listed contact points in units of the contact's force scale × s (body
/// weights × s by default): the trapezoidal rule over the nodes and the force samples between them.
/// The running stage's toe-off and strike impulses of Eq. 8 (docs/running.md). A fixed duration.
void contact_impulse_term(const TermContext& c) {
  const YAML::Node p = c.parameters({"points", "components"});
  const PhaseInfo& ph = c.phase();
  if (!ph.contact || !ph.contact->has_forces())
    c.fail(c.node()["phase"], fmt::format("phase '{}' has no contact forces (its contact: points)", ph.name));
  const PhaseContact& pc = *ph.contact;
  ocp::OcpProblem& P = c.problem();
  if (P.duration_variable(ph.id).index >= 0)
    c.fail(c.node()["phase"], fmt::format("phase '{}' has a free duration: the impulse needs a fixed one", ph.name));
  const double T = P.duration_value(ph.id, VecX());
  const std::vector<int> points = phase_contact_points(c, pc, p["points"]);
  const std::vector<int> comps = xyz_components(c, p["components"]);
  const std::vector<int> ks = c.nodes(ph, c.where(Where::all()));
  if (ks.size() < 2) c.fail(c.node()["where"], "where: the impulse's window needs at least two nodes");
  const std::vector<int> sampled = c.sampled_intervals(ph, ks);
  const int C = static_cast<int>(pc.points.size());
  // the time points of the window in order (a node, its interval's samples, the next node, …) and
  // for each the forces of one point at it
  struct At {
    double tau;
    int node, sample;  // sample −1: the node itself
  };
  std::vector<At> at;
  for (size_t i = 0; i < ks.size(); ++i) {
    at.push_back({P.node_tau(ph.id, ks[i]), ks[i], -1});
    if (i + 1 < ks.size() && std::binary_search(sampled.begin(), sampled.end(), ks[i]))
      for (int b = 0; b < pc.samples; ++b) at.push_back({pc.sample_tau[ks[i]][b], ks[i], b});
  }
  const int M = static_cast<int>(at.size()), m = static_cast<int>(comps.size());
  std::vector<ocp::Input> inputs;
  ocp::MatX A = ocp::MatX::Zero(m, 3 * M * static_cast<int>(points.size()));
  int col = 0;
  for (const int ci : points)
    for (int i = 0; i < M; ++i, col += 3) {
      const double w = 0.5 * T * ((i + 1 < M ? at[i + 1].tau : at[i].tau) - (i > 0 ? at[i - 1].tau : at[i].tau));
      for (int r = 0; r < m; ++r) A(r, col + comps[r]) = w;
      inputs.push_back(at[i].sample < 0 ? P.node_variable(pc.forces, at[i].node, 3 * ci, 3)
                                        : P.node_variable(pc.forces_between, at[i].node, 3 * (at[i].sample * C + ci), 3));
    }
  std::vector<std::string> names;
  for (const int r : comps) names.push_back(fmt::format("{} impulse {}", c.name(), "xyz"[r]));
  auto impulse = std::make_shared<ocp::LinearTerm>(A, VecX::Zero(m), names);
  P.add_cost(c.name(), std::make_shared<ocp::SumOfSquaresTerm>(impulse, VecX::Ones(m)), inputs, c.weight(), -1,
             ph.id.index, ks.front());
}

}  // namespace

void add_contact_terms(TermRegistry& registry) {
  registry.add("contact_impulse", contact_impulse_term,
               "weight * |integral of the listed contact points' forces over a window|^2 (the ground-force impulse)");
  registry.add("zmp_in_support", zmp_in_support_term,
               "the ZMP (Eq. 6) inside the convex hull of named points on the floor (or of a fixed polygon), pole-free form");
  registry.add("contact_friction", contact_friction_term,
               "the friction rows of a phase's contact forces (contact friction rows: terms), here in the term order");
}

void add_contact_term_samples(const Model& model, std::vector<ocp::TermSample>& samples) {
  if (model.points.empty()) return;
  auto body_state = [&model](std::mt19937& rng) { return random_state(model, "q,qd,qdd", rng); };
  std::vector<PhaseContact::Point> pts;
  for (const NamedPoint& p : model.points) pts.push_back({p.name, p.joint, p.position});
  std::vector<int> rows(model.nq);
  for (int j = 0; j < model.nq; ++j) rows[j] = j;
  // a point mass at the first point and a constant force at the last, with contact forces at up to
  // two points (scaled like the problem files' default, body weights) and a passive torque on the
  // first actuated joint: every part of ContactTorqueTerm at once
  PhaseContact pc;
  pc.points.assign(pts.begin(), pts.begin() + std::min<size_t>(2, pts.size()));
  pc.loads = {{pts.front(), 5.0, Vec3::Zero()}, {pts.back(), 0.0, Vec3(10.0, -20.0, -30.0)}};
  const std::vector<PassiveJointTorque> passive = sample_passive_law(model);
  const int nc = static_cast<int>(pc.points.size());
  samples.push_back({"contact_torque(loads, passive)",
                     std::make_shared<ContactTorqueTerm>(model, torque_contacts(pc), rows, 700.0, passive, torque_loads(pc)),
                     [body_state, nc](std::mt19937& rng) {
                       std::uniform_real_distribution<double> u(-1.0, 1.0);
                       VecX x = body_state(rng);
                       const auto m = x.size();
                       x.conservativeResize(m + 3 * nc);
                       for (int i = 0; i < 3 * nc; ++i) x[m + i] = u(rng);
                       return x;
                     }});
  samples.push_back({"friction_cone", std::make_shared<FrictionConeTerm>(0.7, pts.front().name), [](std::mt19937& rng) {
                       std::uniform_real_distribution<double> u(-2.0, 2.0);
                       return VecX(VecX::NullaryExpr(3, [&] { return u(rng); }));
                     }});
  if (pts.size() >= 3) {
    std::vector<PhaseContact::Point> polygon(pts.begin(), pts.begin() + 3);
    samples.push_back({"zmp_support", std::make_shared<ZmpSupportTerm>(model, polygon, 700.0, 0.01), body_state});
  }
}

}  // namespace predyn
