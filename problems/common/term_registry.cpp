#include "problems/common/term_registry.hpp"

#include <fmt/format.h>
#include <fnmatch.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "ocp/terms.hpp"
#include "problems/common/body_terms.hpp"
#include "problems/common/terms/contact_terms.hpp"
#include "problems/common/terms/cost_terms.hpp"
#include "problems/common/terms/point_terms.hpp"
#include "problems/common/terms/torque_terms.hpp"
#include "problems/common/terms/whole_body_terms.hpp"

namespace predyn {

std::string join_names(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

namespace {
/// "X deg" (X a finite number; blanks before "deg" allowed, as in model files): X·π/180 into
/// `radians`. False for every other node, which the caller reads as a number.
bool read_degrees(const YAML::Node& n, double& radians) {
  if (!n.IsDefined() || !n.IsScalar()) return false;  // (an absent key's node throws on IsScalar)
  const std::string& s = n.Scalar();
  const auto pos = s.rfind("deg");
  if (pos == std::string::npos || pos + 3 != s.size()) return false;
  std::istringstream in(s.substr(0, pos));
  double v = 0.0;
  std::string rest;
  if (!(in >> v) || (in >> rest) || !std::isfinite(v)) return false;
  radians = v * M_PI / 180.0;
  return true;
}

/// Why component `name` of unit `u` (not Angle) takes no degrees.
std::string not_an_angle(ComponentUnit u, const std::string& name) {
  if (u == ComponentUnit::Length)
    return fmt::format("component '{}' is a prismatic joint, in metres (m/s, m/s^2 for its rates): write a number",
                       name);
  return fmt::format(
      "component '{}' is not an angle ('deg' is for the revolute joints of a from_model phase and the "
      "brachistochrone's theta): write a number",
      name);
}
}  // namespace

Eigen::VectorXd component_values(const YamlReader& r, const YAML::Node& n, const std::string& what,
                                 const std::vector<ComponentUnit>& units, const std::vector<std::string>& names,
                                 bool allow_infinite) {
  const int size = static_cast<int>(names.size());
  const auto unit = [&](int i) { return units.empty() ? ComponentUnit::Plain : units.at(i); };
  // component i (−1: one number for all components)
  const auto one = [&](const YAML::Node& e, int i) {
    double rad = 0.0;
    if (!read_degrees(e, rad)) return allow_infinite ? r.bound(e, what) : r.number(e, what);
    const int first = i < 0 ? 0 : i, last = i < 0 ? size - 1 : i;
    for (int j = first; j <= last; ++j)
      if (unit(j) != ComponentUnit::Angle)
        r.fail(e, fmt::format("{}: '{}' is in degrees, but {}", what, e.Scalar(), not_an_angle(unit(j), names[j])));
    if (!(std::abs(rad) < kSolverInfinity))
      r.fail(e, fmt::format("{}: expected an angle of magnitude below {:g} rad (the solver's infinity), got {}", what,
                            kSolverInfinity, e.Scalar()));
    return rad;
  };
  if (n.IsScalar()) return Eigen::VectorXd::Constant(size, one(n, -1));
  if (!n.IsSequence() || static_cast<int>(n.size()) != size)
    return r.vector(n, what, size, true, allow_infinite);  // fails with the expected shape
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) v[i] = one(n[i], i);
  return v;
}

void reject_degrees(const YamlReader& r, const YAML::Node& n, const std::string& what) {
  double rad = 0.0;
  if (read_degrees(n, rad))
    r.fail(n, fmt::format("{}: '{}' is in degrees, but this number is not an angle ('deg' is for the angles and "
                          "angular rates of revolute joints): write a number in its own unit",
                          what, n.Scalar()));
}

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTauTol = 1e-12;  // a τ this close to a node is that node
}  // namespace

// ============================== TermContext ==============================

TermContext::TermContext(const YamlReader& reader, const YAML::Node& term, ocp::OcpProblem& problem,
                         const std::vector<PhaseInfo>& phases, const Model* model,
                         std::vector<TermArtifact>* artifacts)
    : reader_(reader), node_(term), problem_(problem), phases_(phases), model_(model), artifacts_(artifacts) {
  type_ = reader_.str(reader_.require(term, "type", "term"), "term type");
  name_ = YamlReader::present(term["name"]) ? reader_.str(term["name"], "term name") : type_;
}

void TermContext::fail(const YAML::Node& n, const std::string& message) const {
  reader_.fail(n.IsDefined() ? n : node_, fmt::format("term '{}' ({}): {}", name_, type_, message));
}

YAML::Node TermContext::parameters(const std::vector<std::string>& allowed) const {
  const YAML::Node p = node_["parameters"];
  if (!YamlReader::present(p)) return YAML::Node(YAML::NodeType::Map);
  if (!p.IsMap()) fail(p, "parameters: expected a mapping");
  std::vector<std::string> seen;
  for (const auto& kv : p) {
    const std::string k = kv.first.Scalar();
    if (std::find(seen.begin(), seen.end(), k) != seen.end()) fail(kv.first, fmt::format("duplicate parameter '{}'", k));
    seen.push_back(k);
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
      fail(kv.first, allowed.empty() ? fmt::format("unknown parameter '{}' (this term type takes no parameters)", k)
                                     : fmt::format("unknown parameter '{}' (expected one of: {})", k, join_names(allowed)));
  }
  return p;
}

YAML::Node TermContext::require(const YAML::Node& params, const std::string& key) const {
  const YAML::Node n = params[key];
  if (!YamlReader::present(n)) {
    const YAML::Node p = node_["parameters"];
    fail(p.IsDefined() ? p : node_, fmt::format("missing required parameter '{}'", key));
  }
  return n;
}

const PhaseInfo& TermContext::phase_named(const YAML::Node& n) const {
  const std::string name = reader_.str(n, fmt::format("term '{}' ({}): phase", name_, type_));
  for (const PhaseInfo& p : phases_)
    if (p.name == name) return p;
  std::vector<std::string> names;
  for (const PhaseInfo& p : phases_) names.push_back(p.name);
  fail(n, fmt::format("unknown phase '{}' (phases: {})", name, join_names(names)));
}

const PhaseInfo& TermContext::phase() const {
  used_phase_ = true;
  const YAML::Node n = node_["phase"];
  if (!YamlReader::present(n)) {
    std::vector<std::string> names;
    for (const PhaseInfo& p : phases_) names.push_back(p.name);
    fail(node_, fmt::format("missing required field 'phase' (one of: {})", join_names(names)));
  }
  return phase_named(n);
}

double TermContext::weight() const {
  used_weight_ = true;
  const YAML::Node n = node_["weight"];
  if (!YamlReader::present(n)) return 1.0;
  reject_degrees(reader_, n, fmt::format("term '{}' ({}): weight", name_, type_));
  const double w = reader_.number(n, fmt::format("term '{}' ({}): weight", name_, type_));
  // a negative weight turns a minimized cost into a maximized one: unbounded, or silently wrong
  if (!(w >= 0.0)) fail(n, fmt::format("weight: expected a cost weight >= 0, got {}", w));
  return w;
}

Where TermContext::where(std::optional<Where> fallback) const {
  used_where_ = true;
  const YAML::Node n = node_["where"];
  const char* expected = "expected start, end, all, {tau: x} or {window: [a, b]} with 0 <= x, a <= b <= 1";
  if (!YamlReader::present(n)) {
    if (fallback) return *fallback;
    fail(node_, fmt::format("missing required field 'where' ({})", expected));
  }
  Where w;
  if (n.IsScalar()) {
    const std::string s = n.Scalar();
    if (s == "start") w.kind = Where::Kind::Start;
    else if (s == "end") w.kind = Where::Kind::End;
    else if (s == "all") w.kind = Where::Kind::All;
    else fail(n, fmt::format("where: got '{}', {}", s, expected));
    return w;
  }
  if (!n.IsMap() || n.size() != 1) fail(n, fmt::format("where: {}", expected));
  reader_.allow_keys(n, {"tau", "window"}, fmt::format("term '{}' ({}): where", name_, type_));
  if (const YAML::Node t = n["tau"]) {
    w.kind = Where::Kind::Tau;
    w.tau = reader_.number(t, fmt::format("term '{}' ({}): where.tau", name_, type_));
    if (w.tau < 0.0 || w.tau > 1.0) fail(t, fmt::format("where.tau must be in [0, 1] (normalized time), got {}", w.tau));
    return w;
  }
  const YAML::Node win = n["window"];
  const Eigen::VectorXd ab = reader_.vector(win, fmt::format("term '{}' ({}): where.window", name_, type_), 2, false, false);
  if (!(ab[0] >= 0.0 && ab[0] <= ab[1] && ab[1] <= 1.0))
    fail(win, fmt::format("where.window must satisfy 0 <= a <= b <= 1, got [{}, {}]", ab[0], ab[1]));
  w.kind = Where::Kind::Window;
  w.begin = ab[0];
  w.end = ab[1];
  return w;
}

PhasePoint TermContext::point(const PhaseInfo& ph, const Where& w) const {
  const int K = problem_.num_nodes(ph.id);
  const YAML::Node at = node_["where"];
  switch (w.kind) {
    case Where::Kind::Start: return {0, -1.0};
    case Where::Kind::End: return {K - 1, -1.0};
    case Where::Kind::Tau: {
      int nearest = 0;
      for (int k = 0; k < K; ++k)
        if (std::abs(problem_.node_tau(ph.id, k) - w.tau) < std::abs(problem_.node_tau(ph.id, nearest) - w.tau))
          nearest = k;
      if (std::abs(problem_.node_tau(ph.id, nearest) - w.tau) <= kTauTol) return {nearest, -1.0};
      if (ph.bspline) return {-1, w.tau};
      fail(at, fmt::format("phase '{}' is a collocation phase: where.tau must be a node (nearest node: tau = {:.6g})",
                           ph.name, problem_.node_tau(ph.id, nearest)));
    }
    case Where::Kind::All:
    case Where::Kind::Window: break;
  }
  fail(at, "this term applies at one point: where must be start, end or {tau: x}");
}

std::vector<int> TermContext::nodes(const PhaseInfo& ph, const Where& w) const {
  const int K = problem_.num_nodes(ph.id);
  std::vector<int> out;
  if (w.kind == Where::Kind::All || w.kind == Where::Kind::Window) {
    const double a = w.kind == Where::Kind::All ? 0.0 : w.begin, b = w.kind == Where::Kind::All ? 1.0 : w.end;
    for (int k = 0; k < K; ++k) {
      const double t = problem_.node_tau(ph.id, k);
      if (t >= a - kTauTol && t <= b + kTauTol) out.push_back(k);
    }
    if (out.empty())
      fail(node_["where"], fmt::format("the window [{}, {}] contains no node of phase '{}' ({} nodes)", a, b, ph.name, K));
    return out;
  }
  const PhasePoint p = point(ph, w);
  if (p.node < 0) fail(node_["where"], fmt::format("where.tau = {} is not a node of phase '{}'", w.tau, ph.name));
  return {p.node};
}

int TermContext::channel(const PhaseInfo& ph, const YAML::Node& n) const {
  const std::string name = reader_.str(n, fmt::format("term '{}' ({}): channel", name_, type_));
  try {
    return problem_.channel(ph.id, name);
  } catch (const std::invalid_argument& e) {
    fail(n, e.what());
  }
}

std::vector<int> TermContext::components(const PhaseInfo& ph, int ch, const YAML::Node& n) const {
  const int size = problem_.channel_size(ph.id, ch);
  std::vector<int> out;
  if (!YamlReader::present(n)) {
    for (int i = 0; i < size; ++i) out.push_back(i);
    return out;
  }
  const std::vector<std::string>& names = ph.component_names.at(ch);
  if (!n.IsSequence() || n.size() == 0)
    fail(n, fmt::format("components: expected a non-empty list of indices (0..{}) or names ({})", size - 1,
                        join_names(names)));
  for (const YAML::Node& e : n) {
    long long idx = -1;
    int c = -1;
    if (e.IsScalar() && YAML::convert<long long>::decode(e, idx)) {
      if (idx < 0 || idx >= size)
        fail(e, fmt::format("component {} out of range: channel '{}' of phase '{}' has {} components", idx,
                            ph.channels.at(ch), ph.name, size));
      c = static_cast<int>(idx);
    } else if (e.IsScalar() && e.Scalar().find_first_of("*?[") != std::string::npos) {
      // a wildcard pattern (fnmatch: *, ?, [...]) stands for every matching name, in channel order
      bool any = false;
      for (int k = 0; k < size; ++k)
        if (fnmatch(e.Scalar().c_str(), names[static_cast<size_t>(k)].c_str(), 0) == 0) {
          if (std::find(out.begin(), out.end(), k) != out.end())
            fail(e, fmt::format("component '{}' listed twice (pattern '{}')", names[static_cast<size_t>(k)], e.Scalar()));
          out.push_back(k);
          any = true;
        }
      if (!any) fail(e, fmt::format("pattern '{}' matches no component (the components: {})", e.Scalar(), join_names(names)));
      continue;
    } else if (e.IsScalar()) {
      const auto it = std::find(names.begin(), names.end(), e.Scalar());
      if (it == names.end())
        fail(e, fmt::format("unknown component '{}' (expected an index 0..{} or one of: {})", e.Scalar(), size - 1,
                            join_names(names)));
      c = static_cast<int>(it - names.begin());
    } else {
      fail(e, "components: expected an index or a name");
    }
    if (std::find(out.begin(), out.end(), c) != out.end()) fail(e, fmt::format("component '{}' listed twice", names[c]));
    out.push_back(c);
  }
  return out;
}

std::vector<std::string> TermContext::component_names(const PhaseInfo& ph, int ch, const std::vector<int>& comps) const {
  std::vector<std::string> out;
  for (int c : comps) out.push_back(ph.component_names.at(ch).at(c));
  return out;
}

std::vector<ocp::Input> TermContext::channel_inputs(const PhaseInfo& ph, int ch, const std::vector<int>& comps,
                                                    const PhasePoint& pt) const {
  // One Input per run of consecutive components: the same slices the C++ API would take.
  std::vector<ocp::Input> out;
  for (size_t i = 0; i < comps.size();) {
    size_t j = i + 1;
    while (j < comps.size() && comps[j] == comps[j - 1] + 1) ++j;
    const int off = comps[i], len = static_cast<int>(j - i);
    out.push_back(pt.node >= 0 ? problem_.channel_at(ph.id, ch, pt.node, off, len)
                               : problem_.channel_at_tau(ph.id, ch, pt.tau, off, len));
    i = j;
  }
  return out;
}

std::vector<ocp::Input> TermContext::body_inputs(const PhaseInfo& ph, int node) const {
  if (!ph.body_state)
    fail(node_["phase"], fmt::format("phase '{}' does not carry the model's state [q, qd, qdd]: use a phase with "
                                     "'from_model: true' (B-spline, or collocation with dynamics double_integrator)",
                                     ph.name));
  if (ph.bspline)
    return {problem_.channel_at(ph.id, 0, node), problem_.channel_at(ph.id, 1, node), problem_.channel_at(ph.id, 2, node)};
  return {problem_.channel_at(ph.id, 0, node), problem_.channel_at(ph.id, 1, node)};
}

std::vector<ocp::Input> TermContext::body_inputs(const PhaseInfo& ph, const PhasePoint& pt) const {
  if (pt.node >= 0) return body_inputs(ph, pt.node);
  body_inputs(ph, 0);  // the same error for a phase without the model's state
  return {problem_.channel_at_tau(ph.id, 0, pt.tau), problem_.channel_at_tau(ph.id, 1, pt.tau),
          problem_.channel_at_tau(ph.id, 2, pt.tau)};
}

std::shared_ptr<ocp::Term> TermContext::torque_term(const PhaseInfo& ph, const std::vector<int>& joints) const {
  return net_torque_term(require_model(), ph.contact.get(), joints);
}

std::vector<ocp::Input> TermContext::torque_inputs(const PhaseInfo& ph, const PhasePoint& pt,
                                                   const YAML::Node& at) const {
  std::vector<ocp::Input> in = body_inputs(ph, pt);
  if (!ph.contact || !ph.contact->has_forces()) return in;
  if (pt.node < 0)
    fail(at, fmt::format("phase '{}' has contact forces, which are variables at its nodes only: torques between "
                         "nodes cannot be balanced by them (use between_nodes: 0)",
                         ph.name));
  in.push_back(problem_.node_variable(ph.contact->forces, pt.node));
  return in;
}

std::vector<ocp::Input> TermContext::sample_torque_inputs(const PhaseInfo& ph, int k, int b) const {
  const PhaseContact& contact = *ph.contact;
  const int C = static_cast<int>(contact.points.size());
  std::vector<ocp::Input> in = body_inputs(ph, PhasePoint{-1, contact.sample_tau[k][b]});
  in.push_back(problem_.node_variable(contact.forces_between, k, 3 * C * b, 3 * C));
  return in;
}

std::vector<int> TermContext::sampled_intervals(const PhaseInfo& ph, const std::vector<int>& ks) const {
  std::vector<int> out;
  const PhaseContact* contact = ph.contact.get();
  if (!contact || contact->samples <= 0 || !contact->loads.empty()) return out;
  for (size_t i = 0; i + 1 < ks.size(); ++i)
    if (ks[i + 1] == ks[i] + 1) out.push_back(ks[i]);
  return out;
}

std::vector<PhasePoint> TermContext::points(const PhaseInfo& ph, const Where& w, int between,
                                            const YAML::Node& between_node) const {
  const std::vector<int> ks = nodes(ph, w);
  std::vector<PhasePoint> out;
  if (between > 0 && !ph.bspline)
    fail(between_node, fmt::format("between_nodes: phase '{}' is a collocation phase, whose values between nodes are "
                                   "not decision variables: use 0 (or a B-spline phase)",
                                   ph.name));
  for (size_t i = 0; i < ks.size(); ++i) {
    out.push_back({ks[i], -1.0});
    if (between <= 0 || i + 1 == ks.size()) continue;
    const double a = problem_.node_tau(ph.id, ks[i]), b = problem_.node_tau(ph.id, ks[i + 1]);
    for (int s = 1; s <= between; ++s) out.push_back({-1, a + (b - a) * s / (between + 1.0)});
  }
  return out;
}

int TermContext::between_nodes(const YAML::Node& params) const {
  const YAML::Node n = params["between_nodes"];
  if (!YamlReader::present(n)) return 0;
  return reader_.integer(n, fmt::format("term '{}' ({}): between_nodes", name_, type_), 0, 100);
}

Eigen::VectorXd TermContext::values(const YAML::Node& n, const std::string& what, int size, bool allow_infinite) const {
  const std::string w = fmt::format("term '{}' ({}): {}", name_, type_, what);
  if (n.IsSequence())
    for (const YAML::Node& e : n) reject_degrees(reader_, e, w);
  else
    reject_degrees(reader_, n, w);
  return reader_.vector(n, w, size, true, allow_infinite);
}

Eigen::VectorXd TermContext::channel_values(const PhaseInfo& ph, int ch, const std::vector<int>& comps,
                                            const YAML::Node& n, const std::string& what, bool allow_infinite) const {
  std::vector<ComponentUnit> units;
  if (ch < static_cast<int>(ph.component_units.size()) && !ph.component_units[ch].empty())
    for (int c : comps) units.push_back(ph.component_units[ch].at(c));
  return component_values(reader_, n, fmt::format("term '{}' ({}): {}", name_, type_, what), units,
                          component_names(ph, ch, comps), allow_infinite);
}

/// Per-component cost weights: `values` that must all be >= 0 (a negative one maximizes its part).
Eigen::VectorXd cost_weights(const TermContext& c, const YAML::Node& n, int size) {
  const Eigen::VectorXd w = c.values(n, "weights", size);
  for (int i = 0; i < size; ++i)
    if (!(w[i] >= 0.0))
      c.fail(n.IsSequence() && static_cast<int>(n.size()) == size ? n[i] : n,
             fmt::format("weights: expected weights >= 0, got {}", w[i]));
  return w;
}

namespace {
/// `value` (equality) or `lower` and/or `upper` of params `p`, each read by read(node, key, allow_infinite).
template <class Read>
std::pair<Eigen::VectorXd, Eigen::VectorXd> read_bounds(const TermContext& c, const YAML::Node& p, int size,
                                                        const Read& read) {
  const YAML::Node v = p["value"], lo = p["lower"], hi = p["upper"];
  const bool has_v = YamlReader::present(v), has_lo = YamlReader::present(lo), has_hi = YamlReader::present(hi);
  if (has_v && (has_lo || has_hi)) c.fail(v, "give either 'value' or 'lower'/'upper', not both");
  if (!has_v && !has_lo && !has_hi)
    c.fail(c.node()["parameters"], "missing 'value' (equality) or 'lower' and/or 'upper' (bounds)");
  if (has_v) {
    const Eigen::VectorXd x = read(v, "value", false);
    return {x, x};
  }
  Eigen::VectorXd l = has_lo ? read(lo, "lower", true) : Eigen::VectorXd::Constant(size, -kInf);
  Eigen::VectorXd u = has_hi ? read(hi, "upper", true) : Eigen::VectorXd::Constant(size, kInf);
  for (int i = 0; i < size; ++i)
    if (l[i] > u[i]) c.fail(has_lo ? lo : hi, fmt::format("lower[{}] = {} > upper[{}] = {}", i, l[i], i, u[i]));
  return {l, u};
}
}  // namespace

std::pair<Eigen::VectorXd, Eigen::VectorXd> TermContext::bounds(const YAML::Node& p, int size) const {
  return read_bounds(*this, p, size, [&](const YAML::Node& n, const char* key, bool inf) {
    return values(n, key, size, inf);
  });
}

std::pair<Eigen::VectorXd, Eigen::VectorXd> TermContext::channel_bounds(const YAML::Node& p, const PhaseInfo& ph,
                                                                        int ch, const std::vector<int>& comps) const {
  return read_bounds(*this, p, static_cast<int>(comps.size()), [&](const YAML::Node& n, const char* key, bool inf) {
    return channel_values(ph, ch, comps, n, key, inf);
  });
}

const Model& TermContext::require_model() const {
  if (!model_)
    fail(node_["type"], "needs a body model: add 'model: path/to/model.yaml' at the top of the problem file");
  return *model_;
}

std::vector<int> TermContext::joints(const YAML::Node& n) const {
  const Model& m = require_model();
  std::vector<int> out;
  if (!YamlReader::present(n)) {
    for (int j = 0; j < m.nq; ++j)
      if (m.joints[j].actuated) out.push_back(j);
    return out;
  }
  std::vector<std::string> valid;
  for (const Joint& j : m.joints) valid.push_back(j.name);
  if (!n.IsSequence() || n.size() == 0) fail(n, fmt::format("joints: expected a non-empty list of joint names ({})", join_names(valid)));
  for (const YAML::Node& e : n) {
    const std::string name = reader_.str(e, fmt::format("term '{}' ({}): joint", name_, type_));
    const int j = m.joint_index(name);
    if (j < 0) fail(e, fmt::format("model '{}' has no joint '{}' (joints: {})", m.name, name, join_names(valid)));
    if (std::find(out.begin(), out.end(), j) != out.end()) fail(e, fmt::format("joint '{}' listed twice", name));
    out.push_back(j);
  }
  return out;
}

const NamedPoint& TermContext::model_point(const YAML::Node& n) const {
  const Model& m = require_model();
  const std::string name = reader_.str(n, fmt::format("term '{}' ({}): point", name_, type_));
  const int p = m.point_index(name);
  if (p < 0) {
    std::vector<std::string> valid;
    for (const NamedPoint& q : m.points) valid.push_back(q.name);
    fail(n, fmt::format("model '{}' has no point '{}' (points: {})", m.name, name,
                        valid.empty() ? std::string("none") : join_names(valid)));
  }
  return m.points[p];
}

void TermContext::check_unused() const {
  const auto reject = [&](const char* key, bool used, const char* why) {
    const YAML::Node n = node_[key];
    if (n.IsDefined() && !used) fail(n, fmt::format("this term type does not take '{}' ({})", key, why));
  };
  reject("phase", used_phase_, "it names its phases in its parameters");
  reject("where", used_where_, "it applies to a whole phase or a fixed point");
  reject("weight", used_weight_, "it is a constraint, not a cost");
}

// ============================== built-in terms ==============================

namespace {

using ocp::Input;
using ocp::LinearTerm;
using ocp::VecX;

/// channel = value, or lower <= channel <= upper, at one point (start, end, tau).
void boundary_term(const TermContext& c) {
  const YAML::Node p = c.parameters({"channel", "components", "value", "lower", "upper"});
  const PhaseInfo& ph = c.phase();
  const int ch = c.channel(ph, c.require(p, "channel"));
  const std::vector<int> comps = c.components(ph, ch, p["components"]);
  const int m = static_cast<int>(comps.size());
  const auto [lo, hi] = c.channel_bounds(p, ph, ch, comps);
  const PhasePoint at = c.point(ph, c.where());
  c.problem().add_constraint(c.name(), LinearTerm::identity(m, c.component_names(ph, ch, comps)),
                             c.channel_inputs(ph, ch, comps, at), lo, hi, ph.id.index, at.node);
}

/// lower <= channel <= upper on every node of a window (default: all nodes).
void path_bounds_term(const TermContext& c) {
  const YAML::Node p = c.parameters({"channel", "components", "lower", "upper"});
  const PhaseInfo& ph = c.phase();
  const int ch = c.channel(ph, c.require(p, "channel"));
  const std::vector<int> comps = c.components(ph, ch, p["components"]);
  const int m = static_cast<int>(comps.size());
  const auto [lo, hi] = c.channel_bounds(p, ph, ch, comps);
  auto id = LinearTerm::identity(m, c.component_names(ph, ch, comps));
  for (int k : c.nodes(ph, c.where(Where::all())))
    c.problem().add_constraint(c.name(), id, c.channel_inputs(ph, ch, comps, {k, -1.0}), lo, hi, ph.id.index, k);
}

/// weight · ∫ Σ w_i (c_i − r_i)² dt over the phase, by the phase's quadrature.
void integral_squares_term(const TermContext& c) {
  const YAML::Node p = c.parameters({"channel", "components", "weights", "reference"});
  const PhaseInfo& ph = c.phase();
  const int ch = c.channel(ph, c.require(p, "channel"));
  const std::vector<int> comps = c.components(ph, ch, p["components"]);
  const int m = static_cast<int>(comps.size());
  const VecX w = YamlReader::present(p["weights"]) ? cost_weights(c, p["weights"], m) : VecX::Ones(m);
  const VecX r = YamlReader::present(p["reference"])
                     ? c.channel_values(ph, ch, comps, p["reference"], "reference")
                     : VecX::Zero(m);
  auto sq = std::make_shared<ocp::WeightedSquaresTerm>(w, r);
  c.problem().add_integral_cost(
      c.name(), sq, ph.id, [&](int k) { return c.channel_inputs(ph, ch, comps, {k, -1.0}); }, c.weight());
}

/// The `initial_bound` parameter of the epigraph terms (default 1).
double initial_bound(const TermContext& c, const YAML::Node& p) {
  if (!YamlReader::present(p["initial_bound"])) return 1.0;
  const double z = c.values(p["initial_bound"], "initial_bound", 1)[0];
  if (z < 0.0) c.fail(p["initial_bound"], fmt::format("initial_bound must be >= 0, got {}", z));
  return z;
}

/// weight · max over the window's nodes of max_i |w_i c_i| (epigraph: a bound variable z, −z <= w∘c <= z).
void minmax_term(const TermContext& c) {
  const YAML::Node p = c.parameters({"channel", "components", "weights", "initial_bound"});
  const PhaseInfo& ph = c.phase();
  const int ch = c.channel(ph, c.require(p, "channel"));
  const std::vector<int> comps = c.components(ph, ch, p["components"]);
  const int m = static_cast<int>(comps.size());
  const VecX w = YamlReader::present(p["weights"]) ? cost_weights(c, p["weights"], m) : VecX::Ones(m);
  auto id = LinearTerm::identity(m, c.component_names(ph, ch, comps));
  std::vector<ocp::OcpProblem::EpigraphItem> items;
  for (int k : c.nodes(ph, c.where(Where::all())))
    items.push_back({c.name(), id, c.channel_inputs(ph, ch, comps, {k, -1.0}), ph.id.index, k});
  c.problem().add_minmax_epigraph(c.name(), items, w, c.weight(), initial_bound(c, p));
}

/// weight · T of a phase with a free duration.
void minimum_time_term(const TermContext& c) {
  c.parameters({});
  const PhaseInfo& ph = c.phase();
  if (c.problem().duration_variable(ph.id).index < 0)
    c.fail(c.node()["phase"], fmt::format("phase '{}' has a fixed duration: give it duration: {{free: true, guess, "
                                          "lower, upper}}",
                                          ph.name));
  c.problem().add_cost(c.name(), std::make_shared<LinearTerm>(ocp::MatX::Ones(1, 1), VecX::Zero(1)),
                       {c.problem().duration(ph.id)}, c.weight(), -1, ph.id.index);
}

/// A channel at the end of `phase` equals the same channel at the start of `to` (Eq. 7 linkage).
void continuity_term(const TermContext& c) {
  const YAML::Node p = c.parameters({"channel", "to", "components"});
  const PhaseInfo& a = c.phase();
  const PhaseInfo& b = c.phase_named(c.require(p, "to"));
  const YAML::Node chn = c.require(p, "channel");
  const int ca = c.channel(a, chn), cb = c.channel(b, chn);
  const int n = c.problem().channel_size(a.id, ca);
  if (c.problem().channel_size(b.id, cb) != n)
    c.fail(chn, fmt::format("channel '{}' has {} components in phase '{}' but {} in phase '{}'", chn.Scalar(), n,
                            a.name, c.problem().channel_size(b.id, cb), b.name));
  const std::vector<int> comps = c.components(a, ca, p["components"]);
  const int Ka = c.problem().num_nodes(a.id);
  auto diff = LinearTerm::difference(n, comps, VecX::Zero(static_cast<int>(comps.size())),
                                     c.component_names(a, ca, comps));
  const int m = static_cast<int>(comps.size());
  c.problem().add_constraint(c.name(), diff,
                             {c.problem().channel_at(a.id, ca, Ka - 1), c.problem().channel_at(b.id, cb, 0)},
                             VecX::Zero(m), VecX::Zero(m), a.id.index, Ka - 1);
}

/// channel(end) − channel(start) = offset, leaving out the `except` components.
void periodicity_term(const TermContext& c) {
  const YAML::Node p = c.parameters({"channel", "except", "offset"});
  const PhaseInfo& ph = c.phase();
  const int ch = c.channel(ph, c.require(p, "channel"));
  const int n = c.problem().channel_size(ph.id, ch);
  std::vector<int> excluded;
  if (YamlReader::present(p["except"])) excluded = c.components(ph, ch, p["except"]);
  std::vector<int> kept;
  for (int i = 0; i < n; ++i)
    if (std::find(excluded.begin(), excluded.end(), i) == excluded.end()) kept.push_back(i);
  if (kept.empty()) c.fail(p["except"], "every component is excepted: nothing left to constrain");
  const VecX full = YamlReader::present(p["offset"])
                        ? c.channel_values(ph, ch, c.components(ph, ch, YAML::Node()), p["offset"], "offset")
                        : VecX::Zero(n);
  VecX offset(static_cast<int>(kept.size()));
  for (size_t i = 0; i < kept.size(); ++i) offset[static_cast<int>(i)] = full[kept[i]];
  const int K = c.problem().num_nodes(ph.id);
  const int m = static_cast<int>(kept.size());
  c.problem().add_constraint(c.name(), LinearTerm::difference(n, kept, offset, c.component_names(ph, ch, kept)),
                             {c.problem().channel_at(ph.id, ch, K - 1), c.problem().channel_at(ph.id, ch, 0)},
                             VecX::Zero(m), VecX::Zero(m), ph.id.index, K - 1);
}

/// Per-output weights of the torque terms: explicit `weights`, or `normalize: true` → by each
/// joint's torque limits. For sums of squares (smooth): w_j = 1/L_j² with L_j = max(|τ_min|, |τ_max|).
/// For the epigraph: w⁺_j = 1/τ_max and w⁻_j = 1/|τ_min| (returned in `lower`), so that the bound z
/// is the largest fraction of the limit on the side the torque is on.
VecX torque_weights(const TermContext& c, const YAML::Node& p, const std::vector<int>& joints, bool squared,
                    VecX* lower = nullptr) {
  const int m = static_cast<int>(joints.size());
  const bool has_w = YamlReader::present(p["weights"]);
  const bool normalize = YamlReader::present(p["normalize"]) &&
                         c.reader().boolean(p["normalize"], fmt::format("term '{}' ({}): normalize", c.name(), c.type()));
  if (has_w && normalize) c.fail(p["weights"], "give either 'weights' or 'normalize: true', not both");
  if (has_w) return cost_weights(c, p["weights"], m);
  VecX w = VecX::Ones(m);
  if (!normalize) return w;
  const Model& model = c.require_model();
  if (lower) *lower = VecX::Ones(m);
  for (int r = 0; r < m; ++r) {
    const Joint& j = model.joints[joints[r]];
    const double L = std::max(std::abs(j.tau_min), std::abs(j.tau_max));
    const bool finite = std::isfinite(L) && L > 0.0 && (squared || (j.tau_max > 0.0 && j.tau_min < 0.0 && std::isfinite(j.tau_max) && std::isfinite(j.tau_min)));
    if (!finite)
      c.fail(p["normalize"], fmt::format("normalize: joint '{}' of model '{}' needs finite torque limits{} (has [{}, {}])",
                                         j.name, model.name, squared ? "" : " on both sides of 0", j.tau_min, j.tau_max));
    if (squared) {
      w[r] = 1.0 / (L * L);
    } else {
      w[r] = 1.0 / j.tau_max;
      (*lower)[r] = 1.0 / -j.tau_min;
    }
  }
  return w;
}

/// weight · ∫ Σ_j w_j τ_j² dt with τ = JointTorqueTerm (Eq. 1) over the phase.
void joint_torque_squares_term(const TermContext& c) {
  const YAML::Node p = c.parameters({"joints", "normalize", "weights"});
  c.require_model();
  const PhaseInfo& ph = c.phase();
  const std::vector<int> joints = c.joints(p["joints"]);
  const VecX w = torque_weights(c, p, joints, true);
  c.body_inputs(ph, 0);                  // reject a phase without the model's state before building anything
  auto tau = c.torque_term(ph, joints);  // τ − Σ Jᵀ F on a phase with contact forces or loads
  c.problem().add_integral_cost(
      c.name(), std::make_shared<ocp::SumOfSquaresTerm>(tau, w), ph.id,
      [&](int k) { return c.torque_inputs(ph, {k, -1.0}); }, c.weight());
}

/// weight · max over the window's nodes of the torques' fractions of their limits (epigraph over
/// JointTorqueTerm outputs; with explicit weights: max_j |w_j τ_j|).
void joint_torque_minmax_term(const TermContext& c) {
  const YAML::Node p = c.parameters({"joints", "normalize", "weights", "lower_weights", "initial_bound", "balance"});
  c.require_model();
  const PhaseInfo& ph = c.phase();
  const std::vector<int> joints = c.joints(p["joints"]);
  VecX lower;  // empty: the same weights on both sides
  const VecX w = torque_weights(c, p, joints, false, &lower);
  if (YamlReader::present(p["lower_weights"])) {  // the negative side's own weights: −z <= w⁻_j τ_j
    if (!YamlReader::present(p["weights"]))
      c.fail(p["lower_weights"], "lower_weights: give 'weights' too (the positive side's); normalize sets both");
    lower = cost_weights(c, p["lower_weights"], static_cast<int>(joints.size()));
  }
  c.body_inputs(ph, 0);
  const bool balance =
      YamlReader::present(p["balance"]) && c.reader().boolean(p["balance"], fmt::format("term '{}' ({}): balance", c.name(), c.type()));
  const PhaseContact* contact = ph.contact.get();
  std::shared_ptr<ocp::Term> tau;
  VecX balanced;  // the balance rows' bounds (zero), empty without
  if (balance) {
    // one term for the passive joints' Newton–Euler balance (its first rows, equalities) and the
    // torques in the min-max: the dynamics and their derivatives are evaluated once for both
    const Model& model = c.require_model();
    if (!contact || !contact->has_forces())
      c.fail(p["balance"], fmt::format("balance: phase '{}' has no contact forces to balance the passive joints with",
                                       ph.name));
    std::vector<int> rows;
    for (int j = 0; j < model.nq; ++j)
      if (!model.joints[j].actuated) rows.push_back(j);
    if (rows.empty()) c.fail(p["balance"], fmt::format("balance: model '{}' has no passive (actuated: false) joints", model.name));
    balanced = VecX::Zero(static_cast<int>(rows.size()));
    for (int j : joints)
      if (!model.joints[j].actuated)
        c.fail(p["joints"], fmt::format("balance: joint '{}' is passive, balanced rather than in the min-max", model.joints[j].name));
    rows.insert(rows.end(), joints.begin(), joints.end());
    tau = std::make_shared<ContactTorqueTerm>(model, torque_contacts(*contact), rows, contact->force_scale,
                                              contact->passive, torque_loads(*contact));
    // the verification checks the balance between the nodes as it checks passive_joints'
    rows.resize(balanced.size());
    c.attach(std::make_shared<const TorqueConstraintSet>(TorqueConstraintSet{ph.id.index, rows, {}, {}}));
  } else {
    tau = c.torque_term(ph, joints);  // τ − Σ Jᵀ F on a phase with contact forces or loads
  }
  // on a phase with force samples between the nodes, the min-max (and balance) holds there too
  const std::vector<int> ks = c.nodes(ph, c.where(Where::all()));
  const std::vector<int> sampled = c.sampled_intervals(ph, ks);
  // rows named after what they hold: the balance's and the torques', on a node or between nodes
  const std::string rows_name = balance ? "newton-euler balance and " + c.name() : c.name();
  std::vector<ocp::OcpProblem::EpigraphItem> items;
  for (const int k : ks) {
    items.push_back({rows_name, tau, c.torque_inputs(ph, {k, -1.0}), ph.id.index, k, balanced, balanced});
    if (!std::binary_search(sampled.begin(), sampled.end(), k)) continue;
    for (int b = 0; b < contact->samples; ++b)
      items.push_back({rows_name + " between nodes", tau, c.sample_torque_inputs(ph, k, b), ph.id.index, k, balanced,
                       balanced});
  }
  c.problem().add_minmax_epigraph(c.name(), items, w, c.weight(), initial_bound(c, p), lower);
}

// ------------------------------ ODEs ------------------------------

/// ẋ = v sin θ, ẏ = −v cos θ, v̇ = g cos θ (θ from the downward vertical).
OdeModel double_integrator_ode(const OdeContext& c) {
  c.parameters({});
  if (c.dimension < 1)
    c.reader.fail(c.dimension_node.IsDefined() ? c.dimension_node : c.node,
                  "dynamics double_integrator needs the phase's 'dimension: n' (or 'from_model: true')");
  const int n = c.dimension;
  OdeModel m;
  m.ode = std::make_shared<ocp::DoubleIntegratorOde>(n);
  m.nx = 2 * n;
  m.nu = n;
  if (c.from_model && c.model) {
    for (const Joint& j : c.model->joints) m.x_names.push_back(j.name);
    for (const Joint& j : c.model->joints) m.x_names.push_back(j.name + "_dot");
    for (const Joint& j : c.model->joints) m.u_names.push_back(j.name);
    for (const Joint& j : c.model->joints)
      m.u_units.push_back(j.type == JointType::Revolute ? ComponentUnit::Angle : ComponentUnit::Length);
    m.x_units = m.u_units;  // q then q̇: the same unit per joint
    m.x_units.insert(m.x_units.end(), m.u_units.begin(), m.u_units.end());
    m.body_state = true;
  }
  return m;
}

OdeModel brachistochrone_ode(const OdeContext& c) {
  const YAML::Node p = c.parameters({"gravity"});
  if (c.dimension_node.IsDefined())
    c.reader.fail(c.dimension_node,
                  "dynamics brachistochrone has a fixed size (x = (x, y, v), u = theta): remove "
                  "'dimension'/'from_model'");
  double g = 9.81;
  if (YamlReader::present(p["gravity"])) {
    g = c.reader.number(p["gravity"], "brachistochrone gravity");
    if (g <= 0.0) c.reader.fail(p["gravity"], fmt::format("brachistochrone gravity must be > 0, got {}", g));
    if (g > 100.0) c.reader.fail(p["gravity"], fmt::format("brachistochrone gravity must be <= 100 m/s^2, got {}", g));
  }
  OdeModel m;
  m.ode = std::make_shared<ocp::BrachistochroneOde>(g);
  m.nx = 3;
  m.nu = 1;
  m.x_names = {"x", "y", "v"};
  m.u_names = {"theta"};
  m.u_units = {ComponentUnit::Angle};
  return m;
}

}  // namespace

// ============================== registries ==============================

void TermRegistry::add(const std::string& type, TermFactory factory, std::string summary) {
  if (!entries_.emplace(type, std::make_pair(std::move(factory), std::move(summary))).second)
    throw std::invalid_argument(fmt::format("term type '{}' is registered already", type));
}

const TermFactory* TermRegistry::find(const std::string& type) const {
  const auto it = entries_.find(type);
  return it == entries_.end() ? nullptr : &it->second.first;
}

std::vector<std::string> TermRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : entries_) out.push_back(k);
  return out;
}

const std::string& TermRegistry::summary(const std::string& type) const { return entries_.at(type).second; }

const TermRegistry& TermRegistry::builtin() {
  static const TermRegistry r = [] {
    TermRegistry t;
    t.add("boundary", boundary_term, "channel = value, or within [lower, upper], at start, end or {tau: x}");
    t.add("path_bounds", path_bounds_term, "lower <= channel <= upper on every node of a window");
    t.add("integral_squares", integral_squares_term, "integral of sum_i w_i (c_i - r_i)^2 dt over the phase");
    t.add("minmax", minmax_term, "min-max of |w o channel| over the window's nodes (epigraph)");
    t.add("minimum_time", minimum_time_term, "the phase's (free) duration");
    t.add("continuity", continuity_term, "channel at the end of phase = channel at the start of `to`");
    t.add("periodicity", periodicity_term, "channel(end) - channel(start) = offset, except some components");
    t.add("joint_torque_squares", joint_torque_squares_term, "integral of sum_j w_j tau_j^2 dt (Eq. 1 torques)");
    t.add("joint_torque_minmax", joint_torque_minmax_term, "min-max of |w_j tau_j| over the window's nodes");
    // the body-term vocabulary (docs/body-terms.md), one file per family
    add_torque_terms(t);
    add_point_terms(t);
    add_whole_body_terms(t);
    add_contact_terms(t);
    add_cost_terms(t);
    return t;
  }();
  return r;
}

YAML::Node OdeContext::parameters(const std::vector<std::string>& allowed) const {
  if (node.IsScalar()) return YAML::Node(YAML::NodeType::Map);
  std::vector<std::string> keys = allowed;
  keys.push_back("type");
  reader.allow_keys(node, keys, "dynamics");
  return node;
}

void OdeRegistry::add(const std::string& name, OdeFactory factory) {
  if (!entries_.emplace(name, std::move(factory)).second)
    throw std::invalid_argument(fmt::format("ODE '{}' is registered already", name));
}

const OdeFactory* OdeRegistry::find(const std::string& name) const {
  const auto it = entries_.find(name);
  return it == entries_.end() ? nullptr : &it->second;
}

std::vector<std::string> OdeRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : entries_) out.push_back(k);
  return out;
}

const OdeRegistry& OdeRegistry::builtin() {
  static const OdeRegistry r = [] {
    OdeRegistry o;
    o.add("double_integrator", double_integrator_ode);
    o.add("brachistochrone", brachistochrone_ode);
    return o;
  }();
  return r;
}

}  // namespace predyn
