#pragma once
/// @file dynamics_checks.hpp
/// The registry of every differentiable body-model quantity, each bound to the library's derivative
/// checker. Adding a quantity here gives it the value/derivative/sparsity/no-allocation tests and a
/// row in `predyn check-gradients` automatically.

#include <random>
#include <vector>

#include "dynamics/data.hpp"
#include "ocp/derivative_checker.hpp"

namespace predyn {

/// A quantity of the body model, evaluated at a state x whose layout `x_layout` names.
struct DynamicsQuantity {
  DifferentiableFunction function;
  /// Layout of x: "q", "q,qd", "q,qd,qdd" or "q,F,n" (point force and moment after q).
  std::string x_layout;
  /// States where the quantity is defined (e.g. the ZMP needs a positive vertical ground force).
  std::function<bool(const VecX& x)> defined = [](const VecX&) { return true; };
};

/// Every registered quantity for `model`. The functions use `data` as their workspace (so they are not
/// thread-safe with each other) and keep references to both: they must outlive the returned vector.
std::vector<DynamicsQuantity> dynamics_quantities(const Model& model, Data& data);

/// A random state inside the joint limits (wide or unbounded ranges are clipped to ±π rad / ±1 m),
/// velocities in ±2, accelerations in ±5, forces in ±100 N and moments in ±10 N m; sized for `layout`.
VecX random_state(const Model& model, const std::string& layout, std::mt19937& rng);

/// Worst report per (quantity, block) over `states` random states.
struct GradientCheckSummary {
  std::vector<BlockReport> worst;
  int states = 0;
  bool passed() const;
};
GradientCheckSummary check_model_gradients(const Model& model, int states, unsigned seed,
                                           const DerivativeCheckOptions& options = {});
/// Same, at given states [q; q̇; q̈] (e.g. the samples of a motion file) instead of random ones;
/// forces and moments for the point-force quantities stay random.
GradientCheckSummary check_model_gradients_at(const Model& model, const std::vector<VecX>& states, unsigned seed,
                                              const DerivativeCheckOptions& options = {});

}  // namespace predyn
