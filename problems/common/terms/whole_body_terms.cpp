#include "problems/common/terms/whole_body_terms.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "dynamics/lagrangian.hpp"
#include "ocp/terms.hpp"
#include "problems/common/body_terms.hpp"
#include "problems/common/dynamics_checks.hpp"
#include "problems/common/terms/point_terms.hpp"

namespace predyn {

namespace {
constexpr double kMaxLength = 100.0;    ///< m: centre-of-mass positions
constexpr double kMaxSpeed = 100.0;     ///< m/s: centre-of-mass velocities
constexpr double kMaxMomentum = 1.0e4;  ///< kg m²/s: angular momentum

/// vee(Xᵀ − X) of the top-left 3x3 block: ∫ p × ṗ dm for X = K = ∫ p ṗᵀ dm (a bᵀ − b aᵀ = skew(b × a)).
Vec3 cross_part(const Mat4& X) { return Vec3(X(1, 2) - X(2, 1), X(2, 0) - X(0, 2), X(0, 1) - X(1, 0)); }
}  // namespace

// ============================== CenterOfMassTerm ==============================

CenterOfMassTerm::CenterOfMassTerm(const Model& model, Quantity quantity)
    : model_(model), quantity_(quantity), translations_(root_translations(model)), data_(model), com_(model.nq) {
  if (!(model.total_mass > 0.0)) throw std::invalid_argument("center of mass term: the model has no mass");
  q_ = qd_ = VecX::Zero(model.nq);
}

void CenterOfMassTerm::unpack(ocp::ConstVec in) {
  q_ = in.segment(0, model_.nq);
  qd_ = in.segment(model_.nq, model_.nq);
}

void CenterOfMassTerm::evaluate(ocp::ConstVec in, ocp::OutVec out) {
  unpack(in);
  if (quantity_ == Quantity::Position) {
    out.head<3>() = center_of_mass(model_, data_, q_);
    return;
  }
  // ċ = Σ_j d/dt(A_j e_j)/m = Σ_j V_j A_j e_j / m, e_j = m_j [c̄_j; 1] (the pseudo-inertia's last column)
  forward_kinematics(model_, data_, q_, qd_, data_.zero);
  Vec4 p = Vec4::Zero();
  for (int j = 0; j < model_.nq; ++j)
    if (model_.joints[j].has_segment) p.noalias() += data_.V[j] * (data_.A[j] * model_.pseudo_inertia[j].col(3));
  out.head<3>() = p.head<3>() / model_.total_mass;
}

void CenterOfMassTerm::jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) {
  unpack(in);
  whole_body_sum_derivatives(model_, data_, q_, qd_, data_.zero);
  center_of_mass_derivatives(model_, data_, com_);
  const int n = model_.nq;
  if (quantity_ == Quantity::Position) {
    out.head<3>() = com_.position;
    J.leftCols(n) = com_.jac.pos_q;
    return;
  }
  out.head<3>() = com_.velocity;
  J.middleCols(translations_, n - translations_) = com_.jac.vel_q.rightCols(n - translations_);
  J.middleCols(n, n) = com_.jac.pos_q;
}

ocp::Pattern CenterOfMassTerm::pattern() const {
  const int n = model_.nq;
  ocp::Pattern p = ocp::Pattern::Constant(3, 3 * n, false);
  if (quantity_ == Quantity::Position) {
    p.leftCols(n).setConstant(true);
  } else {
    p.middleCols(translations_, n - translations_).setConstant(true);
    p.middleCols(n, n).setConstant(true);
  }
  return p;
}

std::vector<bool> CenterOfMassTerm::linear_inputs() const {
  const int n = model_.nq;
  std::vector<bool> lin(3 * n, false);
  for (int k = 0; k < translations_; ++k) lin[k] = true;
  for (int k = n; k < 3 * n; ++k) lin[k] = true;
  return lin;
}

std::string CenterOfMassTerm::output_name(int r) const {
  return fmt::format("{} {}", quantity_ == Quantity::Position ? "com" : "com velocity", "xyz"[r]);
}

// ============================== CentroidalAngularMomentumTerm ==============================

CentroidalAngularMomentumTerm::CentroidalAngularMomentumTerm(const Model& model)
    : model_(model), translations_(root_translations(model)), data_(model), momentum_(model.nq) {
  if (!(model.total_mass > 0.0)) throw std::invalid_argument("angular momentum term: the model has no mass");
  q_ = qd_ = VecX::Zero(model.nq);
}

void CentroidalAngularMomentumTerm::unpack(ocp::ConstVec in) {
  q_ = in.segment(0, model_.nq);
  qd_ = in.segment(model_.nq, model_.nq);
}

void CentroidalAngularMomentumTerm::evaluate(ocp::ConstVec in, ocp::OutVec out) {
  unpack(in);
  inverse_dynamics(model_, data_, q_, qd_, data_.zero);  // fills the whole-body sums K and e
  const Vec3 c = data_.e_total.head<3>() / data_.e_total[3];
  const Vec3 l = data_.K_total.block<1, 3>(3, 0).transpose();  // m ċ
  out.head<3>() = cross_part(data_.K_total) - c.cross(l);      // h_O − c × m ċ
}

void CentroidalAngularMomentumTerm::jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) {
  unpack(in);
  whole_body_sum_derivatives(model_, data_, q_, qd_, data_.zero);
  centroidal_momentum_derivatives(model_, data_, momentum_);
  const int n = model_.nq;
  out.head<3>() = momentum_.angular;
  J.middleCols(translations_, n - translations_) = momentum_.angular_dq.rightCols(n - translations_);
  J.middleCols(n, n) = momentum_.angular_dqd;
}

ocp::Pattern CentroidalAngularMomentumTerm::pattern() const {
  const int n = model_.nq;
  ocp::Pattern p = ocp::Pattern::Constant(3, 3 * n, false);
  p.middleCols(translations_, n - translations_).setConstant(true);
  p.middleCols(n, n).setConstant(true);
  return p;
}

std::vector<bool> CentroidalAngularMomentumTerm::linear_inputs() const {
  const int n = model_.nq;
  std::vector<bool> lin(3 * n, false);
  for (int k = 0; k < translations_; ++k) lin[k] = true;
  for (int k = n; k < 3 * n; ++k) lin[k] = true;
  return lin;
}

std::string CentroidalAngularMomentumTerm::output_name(int r) const { return fmt::format("h_G {}", "xyz"[r]); }

// ============================== DifferenceOfTerm ==============================

DifferenceOfTerm::DifferenceOfTerm(std::shared_ptr<ocp::Term> inner) : inner_(std::move(inner)) {
  if (!inner_) throw std::invalid_argument("difference term: no inner term");
  const int ni = inner_->num_inputs(), no = inner_->num_outputs();
  fb_ = VecX::Zero(no);
  Ja_ = Jb_ = ocp::MatX::Zero(no, ni);
}

std::shared_ptr<ocp::Term> DifferenceOfTerm::clone() const {
  auto inner = inner_->clone();
  return inner ? std::make_shared<DifferenceOfTerm>(std::move(inner)) : nullptr;
}

void DifferenceOfTerm::evaluate(ocp::ConstVec in, ocp::OutVec out) {
  const int ni = inner_->num_inputs();
  inner_->evaluate(in.head(ni), out);
  inner_->evaluate(in.tail(ni), fb_);
  out -= fb_;
}

void DifferenceOfTerm::jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) {
  const int ni = inner_->num_inputs();
  Ja_.setZero();  // entries outside the inner pattern stay 0
  Jb_.setZero();
  inner_->jacobian(in.head(ni), out, Ja_);
  inner_->jacobian(in.tail(ni), fb_, Jb_);
  out -= fb_;
  J.leftCols(ni) = Ja_;
  J.rightCols(ni) = -Jb_;
}

ocp::Pattern DifferenceOfTerm::pattern() const {
  const ocp::Pattern ip = inner_->pattern();
  ocp::Pattern p(ip.rows(), 2 * ip.cols());
  p << ip, ip;
  return p;
}

std::vector<bool> DifferenceOfTerm::linear_inputs() const {
  std::vector<bool> lin = inner_->linear_inputs();
  if (lin.empty()) return {};
  lin.insert(lin.end(), lin.begin(), lin.end());
  return lin;
}

// ============================== term types ==============================

namespace {

/// `quantity`: position (default) or velocity.
CenterOfMassTerm::Quantity com_quantity(const TermContext& c, const YAML::Node& n) {
  if (!YamlReader::present(n)) return CenterOfMassTerm::Quantity::Position;
  const std::string s = c.reader().str(n, fmt::format("term '{}' ({}): quantity", c.name(), c.type()));
  if (s == "velocity") return CenterOfMassTerm::Quantity::Velocity;
  if (s != "position") c.fail(n, fmt::format("quantity: expected position or velocity, got '{}'", s));
  return CenterOfMassTerm::Quantity::Position;
}

/// c(q) or ċ(q, q̇) (components) = value, or within [lower, upper], at the points of `where`.
void center_of_mass_term(const TermContext& c) {
  const YAML::Node p = c.parameters({"quantity", "components", "value", "lower", "upper", "between_nodes"});
  const Model& model = c.require_model();
  const auto quantity = com_quantity(c, p["quantity"]);
  const bool position = quantity == CenterOfMassTerm::Quantity::Position;
  const std::vector<int> comps = xyz_components(c, p["components"]);
  const auto [lo, hi] = checked_bounds(c, p, static_cast<int>(comps.size()), position ? kMaxLength : kMaxSpeed,
                                       position ? " m" : " m/s");
  const PhaseInfo& ph = c.phase();
  auto term = select_xyz(std::make_shared<CenterOfMassTerm>(model, quantity), comps, position ? "com" : "com velocity");
  add_at_points(c, ph, term, false, where_points(c, ph, p), lo, hi);
}

/// weight · s Σ_i w_i c_i at one point of the phase (a Mayer cost on the centre of mass position,
/// or with `quantity: velocity` on ċ; s = −1 with `maximize: true`): e.g. a jump's apex height,
/// the flight phase's last c_z where ċ_z = 0.
void center_of_mass_cost_term(const TermContext& c) {
  const YAML::Node p = c.parameters({"quantity", "components", "weights", "maximize"});
  const Model& model = c.require_model();
  const auto quantity = com_quantity(c, p["quantity"]);
  const std::vector<int> comps = xyz_components(c, p["components"]);
  const int m = static_cast<int>(comps.size());
  const VecX w = YamlReader::present(p["weights"]) ? cost_weights(c, p["weights"], m) : VecX::Ones(m);
  double sign = 1.0;
  if (YamlReader::present(p["maximize"]) &&
      c.reader().boolean(p["maximize"], fmt::format("term '{}' ({}): maximize", c.name(), c.type())))
    sign = -1.0;
  ocp::MatX A = ocp::MatX::Zero(1, 3);
  for (int i = 0; i < m; ++i) A(0, comps[static_cast<size_t>(i)]) += sign * w[i];
  const PhaseInfo& ph = c.phase();
  const PhasePoint at = c.point(ph, c.where(Where{Where::Kind::End}));
  auto term = std::make_shared<ocp::AffineOfTerm>(std::make_shared<CenterOfMassTerm>(model, quantity), A, VecX::Zero(1));
  c.problem().add_cost(c.name(), term, c.body_inputs(ph, at), c.weight(), -1, ph.id.index, at.node);
}

/// h_G(p) − h_G(p_0) = 0 at every point p of the window after its first point p_0.
void add_conservation(const TermContext& c, const PhaseInfo& ph, const std::vector<int>& comps,
                      const std::vector<PhasePoint>& points) {
  if (points.size() < 2)
    c.fail(c.node()["where"].IsDefined() ? c.node()["where"] : c.node(),
           "conserved: true needs a window of at least two points (where: all or {window: [a, b]})");
  auto change = select_xyz(
      std::make_shared<DifferenceOfTerm>(std::make_shared<CentroidalAngularMomentumTerm>(c.require_model())), comps,
      "h_G change");
  const VecX zero = VecX::Zero(static_cast<int>(comps.size()));
  const std::vector<ocp::Input> first = point_inputs(c, ph, points.front(), false);
  for (size_t i = 1; i < points.size(); ++i) {
    std::vector<ocp::Input> in = point_inputs(c, ph, points[i], false);
    in.insert(in.end(), first.begin(), first.end());
    c.problem().add_constraint(c.name(), change, in, zero, zero, ph.id.index, points[i].node);
  }
}

/// h_G (components) = value or within [lower, upper] at the points of `where`; or, with
/// `conserved: true`, constant over the window.
void angular_momentum_term(const TermContext& c) {
  const YAML::Node p =
      c.parameters({"components", "value", "lower", "upper", "between_nodes", "conserved"});
  const Model& model = c.require_model();
  const bool conserved = YamlReader::present(p["conserved"]) &&
                         c.reader().boolean(p["conserved"], fmt::format("term '{}' ({}): conserved", c.name(), c.type()));
  const std::vector<int> comps = xyz_components(c, p["components"]);
  const PhaseInfo& ph = c.phase();
  if (conserved) {
    for (const char* key : {"value", "lower", "upper"})
      if (YamlReader::present(p[key]))
        c.fail(p[key], fmt::format("conserved: true holds h_G at its value at the window's first point: remove '{}'", key));
    const Where w = c.where(Where::all());
    if (w.kind != Where::Kind::All && w.kind != Where::Kind::Window)
      c.fail(c.node()["where"], "conserved: true needs a window (where: all or {window: [a, b]})");
    add_conservation(c, ph, comps, where_points(c, ph, p));
    return;
  }
  const auto [lo, hi] = checked_bounds(c, p, static_cast<int>(comps.size()), kMaxMomentum, " kg m^2/s");
  auto term = select_xyz(std::make_shared<CentroidalAngularMomentumTerm>(model), comps, "h_G");
  add_at_points(c, ph, term, false, where_points(c, ph, p), lo, hi);
}

}  // namespace

void add_whole_body_terms(TermRegistry& registry) {
  registry.add("center_of_mass", center_of_mass_term,
               "whole-body centre of mass position or velocity = value or within bounds, at where");
  registry.add("center_of_mass_cost", center_of_mass_cost_term,
               "weight * sum_i w_i c_i of the centre of mass position or velocity at one point (Mayer); maximize: true");
  registry.add("angular_momentum", angular_momentum_term,
               "centroidal angular momentum h_G = value or within bounds at where, or conserved over a window");
}

void add_whole_body_term_samples(const Model& model, std::vector<ocp::TermSample>& samples) {
  auto body_state = [&model](std::mt19937& rng) { return random_state(model, "q,qd,qdd", rng); };
  samples.push_back({"center_of_mass(velocity)",
                     std::make_shared<CenterOfMassTerm>(model, CenterOfMassTerm::Quantity::Velocity), body_state});
  samples.push_back({"centroidal_angular_momentum", std::make_shared<CentroidalAngularMomentumTerm>(model), body_state});
  samples.push_back({"difference(centroidal_angular_momentum)",
                     std::make_shared<DifferenceOfTerm>(std::make_shared<CentroidalAngularMomentumTerm>(model)),
                     [body_state](std::mt19937& rng) {
                       const VecX a = body_state(rng), b = body_state(rng);
                       VecX x(a.size() + b.size());
                       x << a, b;
                       return x;
                     }});
}

}  // namespace predyn
