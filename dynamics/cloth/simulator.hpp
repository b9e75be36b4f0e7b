#pragma once
/// @file simulator.hpp
/// Garment–body simulation after the paper's "Clothing modeling and simulation": a triangle-mesh
/// garment (membrane + discrete-shell bending, elements.hpp) on rigid ellipsoids moved by a
/// prescribed motion, with penalty non-penetration and Coulomb friction, advanced by implicit
/// (backward Euler) or quasi-static load steps, each solved by Newton's method with a backtracking
/// line search on the incremental potential; the sparse SPD systems are factorized by CHOLMOD
/// (symbolic analysis once, numeric factorization in place each iteration).
///
/// Incremental potential of one step (positions x at t_{n+1}):
///   Π(x) = Σ W_membrane + Σ W_bend + Σ_{i,b} ½ k_i ⟨δ − d_b(x_i)⟩₊²          (non-penetration)
///        + Σ_{i,b} μ λ_ib f₀(|P_ib (x_i − a_ib)|)                              (friction, lagged λ)
///        − Σ f_ext·x + Σ m_i/(2h²) |x_i − x̂_i|²                               (loads, inertia)
/// with k_i = κ A_i (κ the contact stiffness per area), d_b the exact signed distance to ellipsoid b,
/// λ_ib the normal force and P_ib the tangent projector at the lagged state, a_ib the node's previous
/// position carried along by body b's incremental rigid motion (so sticking means moving with the
/// skin), and f₀ the C¹ smoothing of |u| with slip scale ε (f₀(s) = −s³/3ε² + s²/ε + ε/3 for s < ε):
/// below ε the contact sticks elastically (static friction), above it the friction force is μλ
/// opposite to the slip (sliding). λ is re-lagged and the step re-solved until it settles.
/// x̂ = x_n + h v_n for backward Euler; x̂ = x_n with no velocity kept for quasi-static steps (a
/// proximal term that vanishes at equilibrium and makes unloaded garment modes well posed).

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "dynamics/cloth/elements.hpp"
#include "dynamics/cloth/ellipsoid.hpp"
#include "dynamics/cloth/material.hpp"
#include "dynamics/cloth/mesh.hpp"

namespace predyn::cloth {

/// Prescribed motion of one body: a rotation by angle(t) about a world axis through a world point,
/// applied to the body's reference pose; angle(t) piecewise linear in (times, angles).
struct BodyMotion {
  int body = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  std::vector<double> times, angles;  ///< s, rad (strictly increasing times)
  double angle_at(double t) const;
  double angular_velocity_at(double t) const;
};

/// Prescribed motion of one body as sampled rigid poses (e.g. forward kinematics of a body model
/// along a motion file, problems/cloth/cloth_pants.hpp): the body's world pose at each time, translation
/// interpolated linearly and rotation by slerp between samples, held constant outside the samples.
/// Takes precedence over a BodyMotion of the same body.
struct SampledBodyMotion {
  int body = -1;
  std::vector<double> times;          ///< s, strictly increasing
  std::vector<RigidPose> poses;       ///< world pose of the ellipsoid's frame at each time
  RigidPose pose_at(double t) const;  ///< allocation-free (binary search)
};

/// in_plane: the node keeps its rest coordinate along `normal` and moves freely across it — a seam
/// sewn to the body holds the garment's axial position but lets the ring drop, rotate and ovalize
/// (a stiff penalty ½ k ((x − x₀)·n)², k = 10³ × the membrane stiffness Q₁₁ t; not eliminated).
enum class NodeRule { free,
                      fixed,
                      attached,
                      path,
                      in_plane };

struct NodeConstraint {
  NodeRule rule = NodeRule::free;
  int body = -1;                                       ///< attached: moves rigidly with this body
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< path: x(t) = x(0) + velocity · t
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();   ///< in_plane: the held direction (unit)
};

struct ContactParameters {
  double stiffness_per_area = 1e8;  ///< κ (N/m³): normal force per node = κ A_i × penetration
  double friction = 0.3;            ///< μ (static = sliding)
  double slip_smoothing = 2e-4;     ///< ε (m): tangential displacement at which friction saturates
  /// > 0 (m/s): in motion steps ε = slip_speed × the step's length instead (settle steps keep
  /// slip_smoothing). Friction is re-anchored every step, so a node that a sub-critical load holds
  /// creeps by a fraction of ε per step (0.29 ε at half the friction limit): with a fixed ε the
  /// creep grows with the number of steps, with ε ∝ h its rate (< slip_speed) does not depend on
  /// the step (the IPC choice of a velocity scale).
  double slip_speed = 0.0;
  double offset = 0.0;  ///< δ (m): contact starts at this distance from the surface
};

enum class Integration { quasi_static,
                         backward_euler };
/// CHOLMOD factor kind: automatic lets CHOLMOD choose (supernodal once flops per factor entry make
/// dense column blocks pay off), else forced. Default simplicial: it refactorizes in place with no
/// allocation; the supernodal factorization allocates its workspace on each call, but with OpenBLAS
/// it makes the 2,160-node tension-field sleeve ≈ 3.7× faster (33 s against 122 s; sleeve_fine.yaml
/// uses it; a garment run keeps CHOLMOD's OpenMP regions serial, see problems/cloth/garment_run.cpp).
enum class Factorization { automatic,
                           simplicial,
                           supernodal };

/// Where the quasi-static steps' proximal term m/2h²|x − x̂|² is centred.
/// * recentred (default): x̂ is the current Newton iterate, so the term only damps Newton's steps
///   (like Levenberg–Marquardt) and the converged state is the equilibrium of Π.
/// * step_start: x̂ is the state at the step's start. The term then stays in the converged state
///   as a drag m Δx/h² = m v/h on every moving node, which grows as the steps get shorter: on the
///   600-node sleeve it is ~40% of the resisting torque at 20° (0.080 N·m against 0.048) and
///   doubles it from 57 to 228 steps. Kept to reproduce results computed with it.
/// A recentred step that fails is retried once step_start before it is halved
/// (StepReport::drag_fallbacks counts those).
enum class ProximalCentre { recentred,
                            step_start };

struct SolverOptions {
  Integration integration = Integration::quasi_static;
  ProximalCentre proximal_centre = ProximalCentre::recentred;  ///< quasi-static steps only
  /// Multiplies the quasi-static motion steps' proximal weight m/h² (> 0; settle steps and backward
  /// Euler keep theirs). With step_start centring the drag m v/h scales with it, so runs at
  /// decreasing scales show how much of a result is drag (docs/cloth.md, pants).
  double proximal_scale = 1.0;
  int max_newton_iterations = 60;
  double force_tolerance = 1e-6;     ///< N: ‖∂Π/∂x‖∞ over free nodes at convergence
  int max_lag_iterations = 4;        ///< friction normal-force re-lagging passes per step
  double lag_tolerance = 1e-3;       ///< relative change of the normal forces that ends the lagging
  int max_step_halvings = 4;         ///< a failed step is retried as two half steps, this deep
  double max_step_length = 0.02;     ///< m: largest nodal move of one Newton step (0 = no cap)
  double self_contact_distance = 0;  ///< m; 0 = max(2t, ¼ mean edge length)
  Factorization factorization = Factorization::simplicial;
  MembraneHessian membrane_hessian = MembraneHessian::tension_only;  ///< Newton's membrane Hessian (elements.hpp)
  /// Friction-lag passes before the last are solved only to this multiple of force_tolerance (the
  /// lagged normal forces they converge to are provisional anyway); 1 = every pass exact.
  double early_lag_tolerance_factor = 1.0;
  /// Double a full Newton step while Π keeps falling at its linear rate (buckling modes).
  bool step_expansion = false;
  /// Put predicted free nodes that a moving body has swallowed back on its surface.
  bool project_predictor = false;
  /// > 0: Newton systems solved by conjugate gradients preconditioned with the factorization of
  /// an earlier Hessian, at most this many CG iterations before refactorizing (0 = chord steps).
  int krylov_iterations = 0;
  double krylov_tolerance = 1e-3;  ///< CG stops at ‖r‖ ≤ this × ‖b‖
  /// > 0 (m): the predictor moves a free node that touches no body but lies within this distance
  /// of one rigidly with the nearest body (instead of extrapolating its velocity)
  double carry_distance = 0.0;
  /// 1 or 2: the element kernels, the node terms and the CG products of an evaluation on this
  /// many threads. The results do not depend on it, to the bit (helper_thread.hpp).
  int threads = 1;
};

/// Quasi-static steps with the proximal term on the Newton iterate (ProximalCentre::recentred).
inline bool recentres_proximal_term(const SolverOptions& o) {
  return o.integration == Integration::quasi_static && o.proximal_centre == ProximalCentre::recentred;
}

/// A belt: a closed cable of constant tension T threaded through a ring of garment nodes (the
/// waist), energy T · Σ_k |x_{k+1} − x_k| over the closed ring. It pulls the ring in until the body's
/// contact, and friction, hold it: a waistband cinched by a belt or drawstring. Its Hessian blocks
/// (T/ℓ)(I − uuᵀ) per segment are positive semi-definite and sit on mesh edges, so the Newton
/// pattern does not change.
struct Belt {
  std::vector<int> nodes;  ///< around the ring; consecutive nodes (and the last and first) share a mesh edge
  double tension = 0.0;    ///< T (N)
};

/// The immutable description of a simulation.
struct ClothModel {
  ClothMesh mesh;
  FabricMaterial material;
  std::vector<Ellipsoid> bodies;
  std::vector<BodyMotion> motions;                 ///< at most one per body; bodies without one stay put
  std::vector<SampledBodyMotion> sampled_motions;  ///< at most one per body (pants on walking legs)
  std::vector<NodeConstraint> constraints;         ///< per node (empty = all free)
  std::vector<Belt> belts;                         ///< waist belts (constant-tension cables)
  Mat3X applied_forces;                            ///< 3 × n constant nodal forces (N); empty = none
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);
  ContactParameters contact;
  SolverOptions solver;
  /// Throws std::invalid_argument naming the offending item (mesh, material, body, motion, node).
  void validate() const;
};

/// Thrown when a step does not converge: time, residual and worst node, for the caller's message.
class StepFailure : public std::runtime_error {
 public:
  StepFailure(const std::string& what, double time, double residual, int worst_node)
      : std::runtime_error(what), time(time), residual(residual), worst_node(worst_node) {}
  double time, residual;
  int worst_node;
};

/// Wrinkle strain above which a triangle counts as wrinkled in StepReport (0.1 %; below it the
/// wrinkles are a trace: a hanging garment is nearly uniaxially stressed almost everywhere).
inline constexpr double kWrinkleReported = 1e-3;

/// What one step reports.
struct StepReport {
  double time = 0.0;
  int newton_iterations = 0, lag_iterations = 0, halvings = 0;
  /// Steps (or half steps) that converged only with the proximal term centred at their start, i.e.
  /// with its drag (ProximalCentre::recentred falls back to it before halving a step)
  int drag_fallbacks = 0;
  int factorizations = 0;  ///< numeric factorizations (Newton steps may reuse one)
  double residual = 0.0;   ///< final ‖∂Π/∂x‖∞ (N)
  double membrane_energy = 0.0, bending_energy = 0.0, contact_energy = 0.0, gravity_energy = 0.0;
  double friction_dissipation_potential = 0.0;
  Eigen::Vector3d normal_force = Eigen::Vector3d::Zero();    ///< Σ normal contact forces on the garment (N)
  Eigen::Vector3d friction_force = Eigen::Vector3d::Zero();  ///< Σ friction forces on the garment (N)
  double max_penetration = 0.0;                              ///< m (≥ 0)
  int contact_nodes = 0, sliding_nodes = 0;
  int self_contact_pairs = 0;            ///< node pairs closer than the self-contact distance
  double self_contact_min_distance = 0;  ///< m, among non-neighbouring node pairs within about twice the threshold (∞: none)
  double belt_length = 0.0;              ///< m: total length of the belts (0 without belts)
  int wrinkled_elements = 0;             ///< tension-field triangles whose wrinkles take up > kWrinkleReported of strain
  double assembly_seconds = 0.0, factorization_seconds = 0.0, solve_seconds = 0.0;
};

/// Preallocated simulation state and workspace; not copyable (owns the CHOLMOD factor).
class ClothSimulator {
 public:
  explicit ClothSimulator(ClothModel model);
  ~ClothSimulator();
  ClothSimulator(const ClothSimulator&) = delete;
  ClothSimulator& operator=(const ClothSimulator&) = delete;

  const ClothModel& model() const { return model_; }
  double time() const { return time_; }
  const Mat3X& positions() const { return x_; }

  /// Advances to t (> time(), or == time() for a settling step at fixed loads). Throws StepFailure.
  StepReport step_to(double t);

  /// Pose of body b at time t.
  RigidPose body_pose(int b, double t) const;

  /// Per-node contact force on the garment from all bodies (normal + friction), 3 × n (N), and the
  /// part from body b only; valid after a step.
  const Mat3X& contact_forces() const { return contact_force_; }
  Mat3X contact_forces_from(int body) const;
  /// Resisting torque of the garment about a joint axis (N·m): with F_i the force of body b on node
  /// i (normal + friction), the garment pushes the body with −F_i, its moment about `axis` through
  /// `point` is M = Σ ((x_i − p) × (−F_i))·â, and the resisting torque is −M, positive when the
  /// garment opposes rotation of the body about +axis.
  double resisting_torque(int body, const Eigen::Vector3d& point, const Eigen::Vector3d& axis) const;
  /// The part of resisting_torque(body, point, axis) from pinched nodes: nodes that another body
  /// pushes against body's push (F_b,i · F_c,i < 0). Those are fabric caught where two rigid
  /// ellipsoids overlap (behind a flexed knee or elbow), pressed from both sides by penalty forces
  /// that κ and the overlap set, not the garment: the body–body contact the ellipsoids leave out,
  /// passed through a node. Reported so that results can be read with and without it.
  double pinch_torque(int body, const Eigen::Vector3d& point, const Eigen::Vector3d& axis) const;
  /// Green strain [E11, E22, 2E12] and 2nd Piola–Kirchhoff stress [S11, S22, S12] (Pa) per triangle.
  void element_strains_stresses(Eigen::Matrix<double, 3, Eigen::Dynamic>& strain,
                                Eigen::Matrix<double, 3, Eigen::Dynamic>& stress) const;
  const Eigen::VectorXd& nodal_area() const { return area_; }
  /// Force that each constrained node's support exerts on the garment's other terms, i.e. ∂Π/∂x_i
  /// without inertia (N; zero for free nodes): the pull needed to hold a fixed or prescribed node.
  Mat3X reactions() const;

  /// Total potential Π(x) and its gradient at x for the step currently being set up (for tests:
  /// exposes the exact objective Newton minimizes). Requires a prior begin_step_for_test(t).
  double potential_for_test(const Mat3X& x, Mat3X* gradient);
  void begin_step_for_test(double t);

  struct Impl;  ///< workspace (defined in simulator.cpp)

 private:
  // the steps of one_step and their records (defined in simulator.cpp)
  struct StepTotals;
  struct NewtonPass;
  struct LineSearch;
  void one_step(double t_next, StepReport& report);
  void place_prescribed_nodes(double t_next);
  void predict_free_nodes(double dt);
  int nearest_body_within(int i, double distance) const;
  void project_predicted_nodes();
  bool newton_solve(double dt, double tolerance, StepTotals& totals);
  bool newton_step(double pi, double residual, NewtonPass& pass, StepTotals& totals);
  bool reuses_factor(NewtonPass& pass, double residual, bool krylov_solved) const;
  void factorize_newton_system(NewtonPass& pass, bool reuse, StepTotals& totals);
  bool cap_step_length();
  LineSearch line_search(double pi, double slope);
  void expand_step(LineSearch& search, double slope);
  void update_damping(const LineSearch& search, bool capped);
  double torque_of_nodes(int body, const Eigen::Vector3d& point, const Eigen::Vector3d& axis, bool pinched_only) const;
  void advance(double t_next, int depth, StepReport& report);
  ClothModel model_;
  std::unique_ptr<Impl> impl_;
  Mat3X x_, x_prev_, v_;
  Mat3X contact_force_;
  Eigen::VectorXd area_, mass_;
  double time_ = 0.0;
  bool trace_ = false;
};

}  // namespace predyn::cloth
