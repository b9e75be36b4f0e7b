#pragma once
// Validation problems with known answers, built through the C++ API of the optimal-control layer.
#include <cmath>
#include <limits>
#include <memory>

#include "ocp/problem.hpp"
#include "ocp/terms.hpp"

namespace predyn::ocp::examples {

inline VecX vec(std::initializer_list<double> v) {
  VecX x(static_cast<int>(v.size()));
  int i = 0;
  for (double d : v) x[i++] = d;
  return x;
}
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Rest-to-rest over distance D in time T, minimize ∫ q̈² dt: optimum 12 D² / T³ (cubic q).
inline std::unique_ptr<OcpProblem> double_integrator_bspline(double D, double T, int degree, int control_points,
                                                             bool free_duration) {
  auto p = std::make_unique<OcpProblem>();
  const Duration dur = free_duration ? Duration::variable(T, T, T) : Duration::fixed(T);
  const PhaseId ph = p->add_bspline_phase("move", 1, degree, control_points, dur, 21);
  const int K = p->num_nodes(ph);
  auto id = LinearTerm::identity(1);
  p->add_constraint("start position", id, {p->channel_at(ph, 0, 0)}, vec({0}), vec({0}));
  p->add_constraint("start velocity", id, {p->channel_at(ph, 1, 0)}, vec({0}), vec({0}));
  p->add_constraint("end position", id, {p->channel_at(ph, 0, K - 1)}, vec({D}), vec({D}));
  p->add_constraint("end velocity", id, {p->channel_at(ph, 1, K - 1)}, vec({0}), vec({0}));
  auto sq = std::make_shared<WeightedSquaresTerm>(vec({1.0}));
  p->add_integral_cost(
      "effort", sq, ph, [&](int k) { return std::vector<Input>{p->channel_at(ph, 2, k)}; }, 1.0);
  VecX guess(control_points);
  for (int j = 0; j < control_points; ++j) guess[j] = D * j / (control_points - 1.0);
  p->set_initial(p->trajectory_variable(ph), guess);
  p->finalize();
  return p;
}

/// Rest at 0 to rest at D for a (q, v) collocation phase, with a straight-line state guess at speed v0.
inline void rest_to_rest(OcpProblem& p, PhaseId ph, double D, double v0) {
  const int K = p.num_nodes(ph);
  auto id2 = LinearTerm::identity(2);
  p.add_constraint("start", id2, {p.channel_at(ph, 0, 0)}, vec({0, 0}), vec({0, 0}));
  p.add_constraint("end", id2, {p.channel_at(ph, 0, K - 1)}, vec({D, 0}), vec({D, 0}));
  VecX xg(2 * K);
  for (int k = 0; k < K; ++k) xg.segment<2>(2 * k) << D * k / (K - 1.0), v0;
  p.set_initial(p.trajectory_variable(ph, 0), xg);
}

/// Same task by collocation: x = (q, v), u = a.
inline std::unique_ptr<OcpProblem> double_integrator_collocation(double D, double T, int intervals,
                                                                 CollocationScheme scheme, bool free_duration) {
  auto p = std::make_unique<OcpProblem>();
  const Duration dur = free_duration ? Duration::variable(T, T, T) : Duration::fixed(T);
  const PhaseId ph = p->add_collocation_phase("move", 2, 1, intervals, dur, scheme,
                                              std::make_shared<DoubleIntegratorOde>(1));
  rest_to_rest(*p, ph, D, D / T);
  auto sq = std::make_shared<WeightedSquaresTerm>(vec({1.0}));
  p->add_integral_cost(
      "effort", sq, ph, [&](int k) { return std::vector<Input>{p->channel_at(ph, 1, k)}; }, 1.0);
  p->finalize();
  return p;
}

/// Rest-to-rest, minimize max |u| through the epigraph: optimum 4 D / T² (bang-bang).
inline std::unique_ptr<OcpProblem> double_integrator_minmax(double D, double T, int intervals) {
  auto p = std::make_unique<OcpProblem>();
  const PhaseId ph = p->add_collocation_phase("move", 2, 1, intervals, Duration::fixed(T),
                                              CollocationScheme::Trapezoidal, std::make_shared<DoubleIntegratorOde>(1));
  const int K = p->num_nodes(ph);
  rest_to_rest(*p, ph, D, D / T);
  std::vector<OcpProblem::EpigraphItem> items;
  auto id1 = LinearTerm::identity(1, {"u"});
  for (int k = 0; k < K; ++k) items.push_back({"max |u|", id1, {p->channel_at(ph, 1, k)}, ph.index, k});
  p->add_minmax_epigraph("max |u|", items, vec({1.0}), 1.0, 4.0 * D / (T * T) * 1.5);
  p->finalize();
  return p;
}

/// Minimum time over distance D with |u| ≤ 1: T* = 2 √D.
inline std::unique_ptr<OcpProblem> double_integrator_minimum_time(double D, int intervals, CollocationScheme scheme) {
  auto p = std::make_unique<OcpProblem>();
  const PhaseId ph = p->add_collocation_phase("move", 2, 1, intervals, Duration::variable(3.0, 0.1, 10.0), scheme,
                                              std::make_shared<DoubleIntegratorOde>(1));
  const int K = p->num_nodes(ph);
  rest_to_rest(*p, ph, D, 0.5);
  p->set_bounds(p->trajectory_variable(ph, 1), VecX::Constant(K, -1.0), VecX::Constant(K, 1.0));
  p->add_cost("time", std::make_shared<LinearTerm>(MatX::Ones(1, 1), VecX::Zero(1)), {p->duration(ph)}, 1.0);
  p->finalize();
  return p;
}

/// Minimum-time slide from (0, 0) at rest to (xf, yf), yf < 0.
inline std::unique_ptr<OcpProblem> brachistochrone(double xf, double yf, int intervals, CollocationScheme scheme,
                                                   double g = 9.81) {
  auto p = std::make_unique<OcpProblem>();
  const PhaseId ph =
      p->add_collocation_phase("slide", 3, 1, intervals, Duration::variable(0.5, 0.05, 5.0), scheme,
                               std::make_shared<BrachistochroneOde>(g));
  const int K = p->num_nodes(ph);
  p->add_constraint("start", LinearTerm::identity(3), {p->channel_at(ph, 0, 0)}, vec({0, 0, 0}), vec({0, 0, 0}));
  p->add_constraint("end", LinearTerm::identity(2), {p->channel_at(ph, 0, K - 1, 0, 2)}, vec({xf, yf}), vec({xf, yf}));
  p->set_bounds(p->trajectory_variable(ph, 1), VecX::Constant(K, 0.0), VecX::Constant(K, M_PI));
  p->add_cost("time", std::make_shared<LinearTerm>(MatX::Ones(1, 1), VecX::Zero(1)), {p->duration(ph)}, 1.0);
  VecX xg(3 * K), ug(K);
  for (int k = 0; k < K; ++k) {
    const double s = k / (K - 1.0);
    xg.segment<3>(3 * k) << xf * s, yf * s, std::sqrt(2 * g * std::abs(yf) * s);
    ug[k] = std::atan2(xf, -yf);
  }
  p->set_initial(p->trajectory_variable(ph, 0), xg);
  p->set_initial(p->trajectory_variable(ph, 1), ug);
  p->finalize();
  return p;
}

/// The cycloid through (0, 0) and (xf, yf): x = R(φ − sin φ), y = −R(1 − cos φ); time φ_f √(R/g).
inline double cycloid_time(double xf, double yf, double g = 9.81) {
  // solve (φ − sin φ)/(1 − cos φ) = xf/|yf| for φ ∈ (0, 2π) by bisection
  const double r = xf / std::abs(yf);
  double lo = 1e-9, hi = 2 * M_PI - 1e-9;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    ((mid - std::sin(mid)) / (1 - std::cos(mid)) < r ? lo : hi) = mid;
  }
  const double phi = 0.5 * (lo + hi), R = std::abs(yf) / (1 - std::cos(phi));
  return phi * std::sqrt(R / g);
}

}  // namespace predyn::ocp::examples
