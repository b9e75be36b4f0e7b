#pragma once
/// @file body_verification.hpp
/// The checks of a body-model problem's solution that its nodes cannot show, as strict as the walk's
/// (docs/walking.md, "Verification"): on every node interval of every phase that carries the model's
/// state,
///   - between the nodes, on the scheme's own interpolant (`per_interval` − 1 points inside each
///     interval): the net generalized force left on the phase's passive joints, with the contact
///     forces that balance them best inside their friction pyramids (ContactForceDistribution; the
///     node forces, linear between nodes, are the reference), the excess of the net torques over the
///     bounds of the phase's joint_torque_bounds terms, and the depth of the model's contact points
///     below the floor z = 0;
///   - a forward-dynamics replay under CVODES over each of the `per_interval` parts of every node
///     interval, from the interpolant's state at its start,
///     M q̈ + h = τ_a + Σ_c J_cᵀ F_c + Σ_l J_lᵀ F_l,
///     open loop: τ_a, F_c and F_l are functions of time, taken on the interpolant (τ_a the net
///     torques with the passive joints' zeroed, F_c the balancing forces above, F_l a carried mass's
///     m (g − ẍ_p)), the deviation being the largest |q_replay − q| at the part's end.
/// Where the interpolant solves the equations of motion with admissible forces and its q, q̇ and q̈
/// are one another's derivatives, the replay follows it to the integrator's tolerance. Collocation
/// interpolants are consistent only to the scheme's order (Hermite–Simpson: q's cubic and q̇'s cubic
/// differ between the nodes), so the deviation measures how well the grid resolves the motion. The
/// parts are short because a loaded foot under prescribed forces is an inverted pendulum with a time
/// constant of milliseconds (problems/walking/walk.cpp): over a whole node interval the replay
/// measures that instability, not the motion.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "problems/common/problem_file.hpp"

namespace predyn {

struct BodyPhaseVerification {
  std::string phase;
  int intervals = 0;            ///< node intervals checked and replayed
  int points_per_interval = 0;  ///< between-node points checked in each
  double unbalanced = 0.0;      ///< N or N m: the largest |net force| on a passive joint between nodes
  std::string unbalanced_worst;
  double torque_excess = 0.0;  ///< N m: the largest excess over a torque bound between nodes
  std::string torque_excess_worst;
  double penetration = 0.0;  ///< m: the deepest contact point below the floor between nodes
  std::string penetration_worst;
  double replay_deviation = 0.0;  ///< rad or m: the largest |q_replay − q| at the end of a part
  std::string replay_worst;
  std::string replay_status = "ok";  ///< "ok", or why the integration stopped
};

/// One entry per phase with the model's state, in file order (none without a model). `x` is the
/// NLP point (e.g. SolveResult::x); `per_interval` ≥ 2 subdivisions of each node interval.
std::vector<BodyPhaseVerification> verify_body_solution(const LoadedProblem& problem, const Eigen::VectorXd& x,
                                                        int per_interval = 10);

}  // namespace predyn
