#include "dynamics/cloth/simulator.hpp"

#include "dynamics/cloth/helper_thread.hpp"

#include <cholmod.h>
#include <fmt/format.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <system_error>

namespace predyn::cloth {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Friction smoothing f₀ and its derivatives (IPC-style C¹ mollifier of |u|).
struct Mollifier {
  double eps;
  double f0(double s) const { return s < eps ? -s * s * s / (3 * eps * eps) + s * s / eps + eps / 3 : s; }
  double f1(double s) const { return s < eps ? -s * s / (eps * eps) + 2 * s / eps : 1.0; }
  double f1_over_s(double s) const { return s < eps ? -s / (eps * eps) + 2 / eps : 1.0 / s; }
  double df1(double s) const { return s < eps ? -2 * s / (eps * eps) + 2 / eps : 0.0; }
};

}  // namespace

double BodyMotion::angle_at(double t) const {
  if (times.empty()) return 0.0;
  if (t <= times.front()) return angles.front();
  if (t >= times.back()) return angles.back();
  const auto it = std::upper_bound(times.begin(), times.end(), t);
  const std::size_t k = static_cast<std::size_t>(it - times.begin());
  const double w = (t - times[k - 1]) / (times[k] - times[k - 1]);
  return (1 - w) * angles[k - 1] + w * angles[k];
}

double BodyMotion::angular_velocity_at(double t) const {
  if (times.size() < 2 || t < times.front() || t >= times.back()) return 0.0;
  const auto it = std::upper_bound(times.begin(), times.end(), t);
  const std::size_t k = static_cast<std::size_t>(it - times.begin());
  return (angles[k] - angles[k - 1]) / (times[k] - times[k - 1]);
}

RigidPose SampledBodyMotion::pose_at(double t) const {
  if (t <= times.front()) return poses.front();
  if (t >= times.back()) return poses.back();
  const auto it = std::upper_bound(times.begin(), times.end(), t);
  const std::size_t k = static_cast<std::size_t>(it - times.begin());
  const double w = (t - times[k - 1]) / (times[k] - times[k - 1]);
  const Eigen::Quaterniond q0(poses[k - 1].rotation), q1(poses[k].rotation);
  RigidPose p;
  p.rotation = q0.slerp(w, q1).toRotationMatrix();
  p.translation = (1 - w) * poses[k - 1].translation + w * poses[k].translation;
  return p;
}

void ClothModel::validate() const {
  mesh.validate();
  material.validate();
  const int n = mesh.num_nodes();
  for (const auto& b : bodies) b.validate();
  // a motion's body exists and has no other motion of the same kind
  auto claim = [&](std::vector<char>& taken, int body, const char* kind, const char* twice) {
    if (body < 0 || body >= static_cast<int>(bodies.size()))
      throw std::invalid_argument(fmt::format("{}: body index {} out of range", kind, body));
    if (taken[body]) throw std::invalid_argument(fmt::format("{}: body '{}' {}", kind, bodies[body].name, twice));
    taken[body] = 1;
  };
  std::vector<char> has_motion(bodies.size(), 0);
  for (const auto& m : motions) {
    claim(has_motion, m.body, "motion", "has two motions");
    if (m.times.size() != m.angles.size() || m.times.empty())
      throw std::invalid_argument(fmt::format("motion of '{}': needs as many angles as times (≥ 1)", bodies[m.body].name));
    for (std::size_t k = 1; k < m.times.size(); ++k)
      if (!(m.times[k] > m.times[k - 1]))
        throw std::invalid_argument(fmt::format("motion of '{}': times must increase (t[{}] = {} after {})",
                                                bodies[m.body].name, k, m.times[k], m.times[k - 1]));
    if (!(m.axis.norm() > 0)) throw std::invalid_argument(fmt::format("motion of '{}': zero axis", bodies[m.body].name));
  }
  std::vector<char> has_sampled(bodies.size(), 0);
  for (const auto& m : sampled_motions) {
    claim(has_sampled, m.body, "sampled motion", "has two");
    if (m.times.empty() || m.times.size() != m.poses.size())
      throw std::invalid_argument(fmt::format("sampled motion of '{}': needs one pose per time (>= 1)", bodies[m.body].name));
    for (std::size_t k = 1; k < m.times.size(); ++k)
      if (!(m.times[k] > m.times[k - 1]))
        throw std::invalid_argument(fmt::format("sampled motion of '{}': times must increase (t[{}] = {} after {})",
                                                bodies[m.body].name, k, m.times[k], m.times[k - 1]));
  }
  if (!constraints.empty() && static_cast<int>(constraints.size()) != n)
    throw std::invalid_argument(fmt::format("constraints: {} entries for {} nodes", constraints.size(), n));
  for (int i = 0; i < static_cast<int>(constraints.size()); ++i)
    if (constraints[i].rule == NodeRule::attached &&
        (constraints[i].body < 0 || constraints[i].body >= static_cast<int>(bodies.size())))
      throw std::invalid_argument(fmt::format("node {}: attached to a body index {} out of range", i, constraints[i].body));
  for (int i = 0; i < static_cast<int>(constraints.size()); ++i)
    if (constraints[i].rule == NodeRule::in_plane && !(std::abs(constraints[i].normal.norm() - 1.0) < 1e-9))
      throw std::invalid_argument(fmt::format("node {}: in_plane needs a unit normal, got |n| = {}", i, constraints[i].normal.norm()));
  for (std::size_t b = 0; b < belts.size(); ++b) {
    const Belt& belt = belts[b];
    if (!(belt.tension >= 0.0) || !std::isfinite(belt.tension))
      throw std::invalid_argument(fmt::format("belt {}: tension must be a finite value >= 0, got {}", b, belt.tension));
    if (belt.nodes.size() < 3) throw std::invalid_argument(fmt::format("belt {}: needs at least 3 nodes, got {}", b, belt.nodes.size()));
    for (int i : belt.nodes)
      if (i < 0 || i >= n) throw std::invalid_argument(fmt::format("belt {}: node {} out of range (0..{})", b, i, n - 1));
    for (std::size_t k = 0; k < belt.nodes.size(); ++k) {
      const int a = belt.nodes[k], c = belt.nodes[(k + 1) % belt.nodes.size()];
      const bool edge = std::any_of(mesh.triangles.begin(), mesh.triangles.end(), [&](const auto& t) {
        const bool has_a = t[0] == a || t[1] == a || t[2] == a, has_c = t[0] == c || t[1] == c || t[2] == c;
        return has_a && has_c && a != c;
      });
      if (!edge)
        throw std::invalid_argument(fmt::format("belt {}: nodes {} and {} are not joined by a mesh edge (a belt runs along a ring of edges)", b, a, c));
    }
  }
  if (applied_forces.cols() != 0 && applied_forces.cols() != n)
    throw std::invalid_argument(fmt::format("applied forces: {} columns for {} nodes", applied_forces.cols(), n));
  if (!(contact.stiffness_per_area > 0)) throw std::invalid_argument(fmt::format("contact: stiffness must be > 0, got {}", contact.stiffness_per_area));
  if (!(contact.friction >= 0)) throw std::invalid_argument(fmt::format("contact: friction must be >= 0, got {}", contact.friction));
  if (!(contact.slip_smoothing > 0)) throw std::invalid_argument(fmt::format("contact: slip_smoothing must be > 0, got {}", contact.slip_smoothing));
  if (!(contact.slip_speed >= 0))
    throw std::invalid_argument(fmt::format("contact: slip_speed must be >= 0, got {}", contact.slip_speed));
  if (solver.max_newton_iterations < 1 || !(solver.force_tolerance > 0))
    throw std::invalid_argument("solver: need max_newton_iterations >= 1 and force_tolerance > 0");
  if (solver.threads < 1 || solver.threads > 2)
    throw std::invalid_argument(fmt::format("solver: threads must be 1 or 2, got {}", solver.threads));
  if (!(solver.proximal_scale > 0))
    throw std::invalid_argument(fmt::format("solver: proximal_scale must be > 0, got {}", solver.proximal_scale));
}

// ---------------------------------------------------------------------------------------------

struct ClothSimulator::Impl {
  // elements
  std::vector<MembraneElement> membrane;
  std::vector<double> wrinkle_angle;  ///< per triangle: the last wrinkle direction ψ (a Newton start)
  Eigen::Matrix3d q;
  std::vector<Hinge> hinges;
  std::vector<BendingElement> bending;
  std::vector<char> constrained;
  Mat3X initial;  // x at t = 0 (also the reference of attached / path nodes)
  int n = 0, nb = 0;
  // step data
  std::vector<RigidPose> pose_now, pose_prev;
  Mat3X x_hat, f_ext;
  bool drag_fallback = false;   // this step retried with the proximal term at its start
  double inertia_weight = 0.0;  // 1/h² (0: none)
  double slip_scale = 0.0;      // ε of this step's friction smoothing (ContactParameters::slip_speed)
  double last_dt = 0.02;
  // lagged contact data per (node, body), index i * nb + b
  std::vector<char> lag_active;
  std::vector<double> lag_lambda;
  Mat3X lag_normal, anchor, pair_force;
  // sparse Hessian (upper triangle, CSC) and element → value slots
  std::vector<int> col_ptr, row_idx;
  std::vector<int> membrane_slots, hinge_slots, node_slots, belt_slots;
  cholmod_common common{};
  cholmod_sparse* matrix = nullptr;
  cholmod_factor* factor = nullptr;
  cholmod_dense *rhs = nullptr, *sol = nullptr, *work_y = nullptr, *work_e = nullptr;
  bool analyzed = false;
  // Newton workspace
  Mat3X gradient, trial, direction, direction_trial;
  // retry backups per halving depth, self-contact grid, per-node flags
  std::vector<Mat3X> backup_x, backup_v;
  std::vector<char> touching;
  std::vector<std::pair<std::int64_t, int>> cells;
  double self_contact_distance = 0.0;
  // Levenberg–Marquardt damping λ (N/m per dof) carried between iterations and steps, and the
  // value it starts from once a step needs damping (a small fraction of the membrane stiffness E t)
  double damping = 0.0, damping_floor = 0.0;
  double seam_stiffness = 0.0;  // N/m, penalty of in_plane nodes
  // timings of the current step
  double t_assembly = 0, t_factor = 0, t_solve = 0;
  // the second thread (SolverOptions::threads) and the kernels' ring slots of its pipelines
  std::unique_ptr<HelperThread> helper;
  struct MembraneSlot {
    double energy;
    Vec9 g;
    Mat9 h;
  };
  struct HingeSlot {
    double energy;
    Vec12 g;
    Mat12 h;
  };
  using KernelPipeline = OrderedPipeline<16, 8>;
  KernelPipeline membrane_pipeline, hinge_pipeline;
  std::vector<MembraneSlot> membrane_ring = std::vector<MembraneSlot>(KernelPipeline::slots);
  std::vector<HingeSlot> hinge_ring = std::vector<HingeSlot>(KernelPipeline::slots);
  // per node, the node terms' energies (summed on one thread in node order afterwards)
  struct NodeEnergies {
    double gravity, restraint, inertia;
  };
  std::vector<NodeEnergies> node_energy;
  std::vector<double> pair_contact_energy, pair_friction_energy;  // per (node, body), i * nb + b

  ~Impl() {
    if (factor) cholmod_free_factor(&factor, &common);
    if (matrix) cholmod_free_sparse(&matrix, &common);
    if (rhs) cholmod_free_dense(&rhs, &common);
    if (sol) cholmod_free_dense(&sol, &common);
    if (work_y) cholmod_free_dense(&work_y, &common);
    if (work_e) cholmod_free_dense(&work_e, &common);
    cholmod_finish(&common);
  }

  int slot(int gi, int gj) const {  // value index of (gi, gj), gi ≤ gj, in the pattern
    const auto b = row_idx.begin() + col_ptr[gj], e = row_idx.begin() + col_ptr[gj + 1];
    const auto it = std::lower_bound(b, e, gi);
    return static_cast<int>(it - row_idx.begin());
  }

  template <int K>
  void element_slots(const std::array<int, K>& nodes, std::vector<int>& out) const {
    for (int p = 0; p < 3 * K; ++p)
      for (int r = 0; r < 3 * K; ++r) {
        const int ni = nodes[p / 3], nj = nodes[r / 3];
        const int gi = perm_of[3 * ni + p % 3], gj = perm_of[3 * nj + r % 3];
        out.push_back((constrained[ni] || constrained[nj] || gi > gj) ? -1 : slot(gi, gj));
      }
  }

  std::vector<int> perm_of;  // dof → row/column of the (fill-reducing) permuted system

  /// Upper-triangle CSC pattern of the Hessian in permuted numbering, with value slots for every
  /// element. Why permuted by us: CHOLMOD forms a permuted copy of A at every factorization
  /// otherwise (heap allocation); with the AMD ordering applied to the pattern once and a natural
  /// ordering for CHOLMOD, each refactorization works in place.
  void fill_pattern(const ClothMesh& mesh) {
    auto map = [&](int g) { return perm_of.empty() ? g : perm_of[g]; };
    std::vector<std::vector<int>> cols(3 * n);
    auto couple = [&](int a, int b) {
      for (int r = 0; r < 3; ++r)
        for (int s = 0; s < 3; ++s) {
          const int gi = map(3 * a + r), gj = map(3 * b + s);
          if (gi <= gj) cols[gj].push_back(gi);
          else cols[gi].push_back(gj);
        }
    };
    for (int i = 0; i < n; ++i) couple(i, i);
    for (const auto& t : mesh.triangles)
      for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b) couple(t[a], t[b]);
    for (const auto& h : hinges) couple(h.a, h.b);
    col_ptr.assign(3 * n + 1, 0);
    row_idx.clear();
    for (int j = 0; j < 3 * n; ++j) {
      auto& c = cols[j];
      std::sort(c.begin(), c.end());
      c.erase(std::unique(c.begin(), c.end()), c.end());
      row_idx.insert(row_idx.end(), c.begin(), c.end());
      col_ptr[j + 1] = static_cast<int>(row_idx.size());
    }
    if (matrix) cholmod_free_sparse(&matrix, &common);
    matrix = cholmod_allocate_sparse(3 * n, 3 * n, row_idx.size(), 1, 1, 1, CHOLMOD_REAL, &common);
    if (!matrix) throw std::runtime_error("cloth: CHOLMOD could not allocate the system");
    std::copy(col_ptr.begin(), col_ptr.end(), static_cast<int*>(matrix->p));
    std::copy(row_idx.begin(), row_idx.end(), static_cast<int*>(matrix->i));
    std::fill(static_cast<double*>(matrix->x), static_cast<double*>(matrix->x) + row_idx.size(), 1.0);
  }

  void build_pattern(const ClothMesh& mesh, const std::vector<Belt>& belts, int supernodal) {
    cholmod_start(&common);
    common.print = 0;
    common.final_ll = 0;
    fill_pattern(mesh);
    // fill-reducing ordering of the pattern, the best of AMD and nested dissection (METIS, and
    // CHOLMOD's NESDIS) by factor flops — on garment meshes of a few thousand nodes nested
    // dissection has the smaller fill; then the pattern itself is permuted
    common.supernodal = CHOLMOD_SIMPLICIAL;
    common.nmethods = 3;
    common.method[0].ordering = CHOLMOD_AMD;
    common.method[1].ordering = CHOLMOD_METIS;
    common.method[2].ordering = CHOLMOD_NESDIS;
    common.postorder = 1;
    cholmod_factor* symbolic = cholmod_analyze(matrix, &common);
    if (!symbolic) throw std::runtime_error("cloth: CHOLMOD analysis failed");
    const int* p = static_cast<const int*>(symbolic->Perm);
    perm_of.assign(3 * n, 0);
    for (int k = 0; k < 3 * n; ++k) perm_of[p[k]] = k;
    cholmod_free_factor(&symbolic, &common);
    fill_pattern(mesh);
    common.nmethods = 1;
    common.method[0].ordering = CHOLMOD_NATURAL;
    common.postorder = 0;
    // supernodal (dense BLAS kernels on column blocks) once the factor is big enough for its
    // blocks to pay off — CHOLMOD decides by flops per factor entry; small meshes stay simplicial
    common.supernodal = supernodal;
    factor = cholmod_analyze(matrix, &common);
    if (!factor) throw std::runtime_error("cloth: CHOLMOD analysis failed");
    analyzed = true;
    if (factor->is_super) {
      work_e = cholmod_zeros(factor->maxesize, 1, CHOLMOD_REAL, &common);
      if (!work_e) throw std::runtime_error("cloth: CHOLMOD could not allocate the solve workspace");
    }
    for (const auto& t : mesh.triangles) element_slots<3>(t, membrane_slots);
    for (const auto& h : hinges) element_slots<4>({h.e0, h.e1, h.a, h.b}, hinge_slots);
    for (int i = 0; i < n; ++i) element_slots<1>({i}, node_slots);
    for (const Belt& belt : belts)
      for (std::size_t k = 0; k < belt.nodes.size(); ++k)
        element_slots<2>({belt.nodes[k], belt.nodes[(k + 1) % belt.nodes.size()]}, belt_slots);
    build_row_gather();
    diagonal_slots.resize(3 * n);
    for (int g = 0; g < 3 * n; ++g) diagonal_slots[g] = slot(perm_of[g], perm_of[g]);
    rhs = cholmod_zeros(3 * n, 1, CHOLMOD_REAL, &common);
    if (!rhs) throw std::runtime_error("cloth: CHOLMOD could not allocate the system");
  }
  std::vector<int> diagonal_slots;  // value index of each dof's diagonal entry

  /// Solves L D Lᵀ x = b in place on CHOLMOD's simplicial factor (natural ordering: the pattern is
  /// already permuted). Why not cholmod_solve2: it allocates two blocks on every call.
  double* solve_in_place(double* x) {
    if (factor->is_super) {  // L Lᵀ x = b on the supernodal factor, in place in rhs
      cholmod_super_lsolve(factor, rhs, work_e, &common);
      cholmod_super_ltsolve(factor, rhs, work_e, &common);
      return static_cast<double*>(rhs->x);
    }
    if (factor->is_ll) {  // not expected with the settings above
      cholmod_solve2(CHOLMOD_A, factor, rhs, nullptr, &sol, nullptr, &work_y, &work_e, &common);
      return static_cast<double*>(sol->x);
    }
    const int* lp = static_cast<const int*>(factor->p);
    const int* li = static_cast<const int*>(factor->i);
    const int* lnz = static_cast<const int*>(factor->nz);
    const double* lx = static_cast<const double*>(factor->x);
    const int dim = static_cast<int>(factor->n);
    for (int j = 0; j < dim; ++j)  // L y = b (unit diagonal)
      for (int q = lp[j] + 1; q < lp[j] + lnz[j]; ++q) x[li[q]] -= lx[q] * x[j];
    for (int j = 0; j < dim; ++j) x[j] /= lx[lp[j]];  // D z = y
    for (int j = dim - 1; j >= 0; --j)                // Lᵀ x = z
      for (int q = lp[j] + 1; q < lp[j] + lnz[j]; ++q) x[j] -= lx[q] * x[li[q]];
    return x;
  }

  double* values() { return static_cast<double*>(matrix->x); }

  // ---- stale-factor preconditioned conjugate gradients (SolverOptions::krylov_iterations) ----
  bool factor_valid = false;  // the factor holds some earlier Hessian (a preconditioner)
  Eigen::VectorXd cg_x, cg_r, cg_z, cg_p, cg_q;

  /// Both triangles of the pattern by rows (ascending columns): entry k of row r reads the upper
  /// triangle's value full_src[k]. Why: a row gather keeps its sum in a register, where a
  /// symmetric column sweep writes every product through memory (3× slower); each row adds the
  /// sweep's terms in the sweep's order (it differs only where the compiler fuses multiply-adds).
  std::vector<int> full_ptr, full_col, full_src;

  void build_row_gather() {
    const int dim = 3 * n;
    full_ptr.assign(dim + 1, 0);
    for (int j = 0; j < dim; ++j)
      for (int q = col_ptr[j]; q < col_ptr[j + 1]; ++q) {
        ++full_ptr[row_idx[q] + 1];
        if (row_idx[q] != j) ++full_ptr[j + 1];
      }
    for (int r = 0; r < dim; ++r) full_ptr[r + 1] += full_ptr[r];
    full_col.assign(full_ptr[dim], 0);
    full_src.assign(full_ptr[dim], 0);
    std::vector<int> fill(full_ptr.begin(), full_ptr.end() - 1);
    // columns in ascending order: each row receives its entries sorted by column
    for (int j = 0; j < dim; ++j)
      for (int q = col_ptr[j]; q < col_ptr[j + 1]; ++q) {
        const int i = row_idx[q];
        if (i != j) {  // (j, i), i < j, lands in row j before its diagonal
          full_col[fill[j]] = i;
          full_src[fill[j]++] = q;
        }
        full_col[fill[i]] = j;
        full_src[fill[i]++] = q;
      }
  }

  /// y = (A + shift I) v on the free dofs, A the assembled upper-triangle matrix (permuted).
  void multiply(const Eigen::VectorXd& v, double shift, Eigen::VectorXd& y) const {
    const double* a = static_cast<const double*>(matrix->x);
    const int dim = static_cast<int>(v.size());
    for_each_in_halves(helper.get(), dim, [&](int r) {  // each row writes only its own entry
      double sum = 0.0;
      for (int k = full_ptr[r]; k < full_ptr[r + 1]; ++k) sum += a[full_src[k]] * v[full_col[k]];
      y[r] = sum;
      if (shift > 0) y[r] += shift * v[r] * free_dof[r];
    });
  }
  std::vector<double> free_dof;  // 1 for free dofs, 0 for held ones (permuted numbering)

  /// z = M⁻¹ r with the (stale) factor.
  void precondition(const Eigen::VectorXd& r, Eigen::VectorXd& z) {
    double* b = static_cast<double*>(rhs->x);
    std::copy(r.data(), r.data() + r.size(), b);
    const double* s = solve_in_place(b);
    std::copy(s, s + r.size(), z.data());
  }

  /// Solves (A + shift I) x = b (b in cg_r on entry, x into cg_x) to ‖r‖ ≤ η‖b‖ in at most
  /// `max_iterations`; returns the iterations used, or −1 if it did not get there.
  int pcg(double shift, double eta, int max_iterations) {
    cg_x.setZero();
    const double bnorm = cg_r.norm();
    if (bnorm == 0.0) return 0;
    precondition(cg_r, cg_z);
    cg_p = cg_z;
    double rz = cg_r.dot(cg_z);
    for (int k = 1; k <= max_iterations; ++k) {
      multiply(cg_p, shift, cg_q);
      const double pq = cg_p.dot(cg_q);
      if (!(pq > 0)) return -1;
      const double a = rz / pq;
      cg_x += a * cg_p;
      cg_r -= a * cg_q;
      if (cg_r.norm() <= eta * bnorm) return k;
      precondition(cg_r, cg_z);
      const double rz_next = cg_r.dot(cg_z);
      cg_p = cg_z + (rz_next / rz) * cg_p;
      rz = rz_next;
    }
    return -1;
  }

  /// CG on the Newton system (A + λI) d = −g with the stale factor as preconditioner, into cg_x;
  /// returns pcg's iterations (−1: not converged).
  int krylov_solve(double eta, int max_iterations) {
    for (int k = 0; k < 3 * n; ++k) cg_r[perm_of[k]] = -gradient.data()[k];
    return pcg(damping, eta, max_iterations);
  }

  /// The Newton direction from CG's solution (permuted numbering to dofs).
  void direction_from_krylov() {
    for (int k = 0; k < 3 * n; ++k) direction.data()[k] = cg_x[perm_of[k]];
  }

  /// The Newton direction from the factor: the factored system solved for −gradient.
  void direct_direction() {
    double* b = static_cast<double*>(rhs->x);
    for (int k = 0; k < 3 * n; ++k) b[perm_of[k]] = -gradient.data()[k];
    const double* s = solve_in_place(b);
    for (int k = 0; k < 3 * n; ++k) direction.data()[k] = s[perm_of[k]];
  }

  template <int D>
  void scatter(const int* slots, const Eigen::Matrix<double, D, D>& h) {
    double* v = values();
    for (int p = 0; p < D; ++p)
      for (int r = 0; r < D; ++r) {
        const int s = slots[p * D + r];
        if (s >= 0) v[s] += h(p, r);
      }
  }
};

ClothSimulator::ClothSimulator(ClothModel model) : model_(std::move(model)), impl_(std::make_unique<Impl>()) {
  model_.validate();
  Impl& m = *impl_;
  const ClothMesh& mesh = model_.mesh;
  m.n = mesh.num_nodes();
  m.nb = static_cast<int>(model_.bodies.size());
  const int n = m.n;
  if (model_.constraints.empty()) model_.constraints.assign(n, NodeConstraint{});
  if (model_.applied_forces.cols() == 0) model_.applied_forces = Mat3X::Zero(3, n);
  m.q = model_.material.plane_stress_stiffness();
  for (const auto& uv : mesh.corner_uv) m.membrane.push_back(make_membrane_element(uv));
  m.wrinkle_angle.assign(m.membrane.size(), kNoWrinkleAngle);
  m.hinges = build_hinges(mesh);
  const double d_plate = model_.material.bending_stiffness();
  for (const auto& h : m.hinges) {
    const auto& uv = mesh.corner_uv[h.tri_a];
    // the edge e0→e1 in triangle a's corner order
    int ke0 = 0, ke1 = 0;
    for (int k = 0; k < 3; ++k) {
      if (mesh.triangles[h.tri_a][k] == h.e0) ke0 = k;
      if (mesh.triangles[h.tri_a][k] == h.e1) ke1 = k;
    }
    const double le2 = (uv.col(ke1) - uv.col(ke0)).squaredNorm();
    // rest angle from the garment's initial (sewn) shape: a tube is unstressed as a tube
    const double rest = model_.material.bending_rest_from_initial_shape
                            ? dihedral_angle(mesh.positions.col(h.e0), mesh.positions.col(h.e1), mesh.positions.col(h.a),
                                             mesh.positions.col(h.b), nullptr)
                            : 0.0;
    m.bending.push_back(make_bending_element(d_plate, le2, m.membrane[h.tri_a].rest_area, m.membrane[h.tri_b].rest_area, rest));
  }
  area_ = nodal_areas(mesh);
  mass_ = area_ * model_.material.areal_density();
  m.constrained.assign(n, 0);
  for (int i = 0; i < n; ++i)
    m.constrained[i] = model_.constraints[i].rule != NodeRule::free && model_.constraints[i].rule != NodeRule::in_plane;
  m.seam_stiffness = 1e3 * m.q(0, 0) * model_.material.thickness;
  const Factorization fk = model_.solver.factorization;
  m.build_pattern(mesh, model_.belts, fk == Factorization::automatic ? CHOLMOD_AUTO : fk == Factorization::supernodal ? CHOLMOD_SUPERNODAL
                                                                                                                      : CHOLMOD_SIMPLICIAL);
  m.initial = mesh.positions;
  x_ = mesh.positions;
  x_prev_ = x_;
  v_ = Mat3X::Zero(3, n);
  contact_force_ = Mat3X::Zero(3, n);
  m.x_hat = x_;
  m.f_ext.resize(3, n);
  for (int i = 0; i < n; ++i) m.f_ext.col(i) = mass_[i] * model_.gravity + model_.applied_forces.col(i);
  m.pose_now.resize(m.nb);
  m.pose_prev.resize(m.nb);
  for (int b = 0; b < m.nb; ++b) m.pose_now[b] = m.pose_prev[b] = body_pose(b, 0.0);
  m.slip_scale = model_.contact.slip_smoothing;
  m.lag_active.assign(n * m.nb, 0);
  m.lag_lambda.assign(n * m.nb, 0.0);
  m.lag_normal = Mat3X::Zero(3, n * m.nb);
  m.anchor = Mat3X::Zero(3, n * m.nb);
  m.pair_force = Mat3X::Zero(3, n * m.nb);
  m.gradient.resize(3, n);
  m.trial.resize(3, n);
  m.direction.resize(3, n);
  m.direction_trial.resize(3, n);
  for (auto* v : {&m.cg_x, &m.cg_r, &m.cg_z, &m.cg_p, &m.cg_q}) v->resize(3 * n);
  m.free_dof.assign(3 * n, 1.0);
  for (int i = 0; i < n; ++i)
    if (m.constrained[i])
      for (int r = 0; r < 3; ++r) m.free_dof[m.perm_of[3 * i + r]] = 0.0;
  m.node_energy.resize(n);
  m.pair_contact_energy.assign(n * m.nb, 0.0);
  m.pair_friction_energy.assign(n * m.nb, 0.0);
  if (model_.solver.threads >= 2) {
    try {
      m.helper = std::make_unique<HelperThread>();
    } catch (const std::system_error&) {
      // no thread to be had: the calling thread alone gives the same numbers
    }
  }
  m.cells.resize(n);
  m.touching.assign(n, 0);
  m.backup_x.assign(model_.solver.max_step_halvings + 2, Mat3X::Zero(3, n));
  m.backup_v.assign(model_.solver.max_step_halvings + 2, Mat3X::Zero(3, n));
  double edge_sum = 0.0;
  for (const auto& e : m.membrane) edge_sum += std::sqrt(2.0 * e.rest_area);
  const double mean_edge = edge_sum / std::max<std::size_t>(1, m.membrane.size());
  m.damping_floor = 1e-2 * m.q(0, 0) * model_.material.thickness;
  trace_ = std::getenv("PREDYN_CLOTH_TRACE") != nullptr;  // Newton history on stderr (diagnostics)
  if (trace_)
    std::fprintf(stderr, "cloth: %d unknowns, %zu Hessian entries (upper), factor %zu entries, %.3g flops\n", 3 * n,
                 m.row_idx.size(), static_cast<std::size_t>(m.factor->nzmax), m.common.fl);
  m.self_contact_distance = model_.solver.self_contact_distance > 0
                                ? model_.solver.self_contact_distance
                                : std::max(2.0 * model_.material.thickness, 0.25 * mean_edge);
}

ClothSimulator::~ClothSimulator() = default;

RigidPose ClothSimulator::body_pose(int b, double t) const {
  const Ellipsoid& body = model_.bodies[b];
  for (const auto& mo : model_.sampled_motions)
    if (mo.body == b) return mo.pose_at(t);
  for (const auto& mo : model_.motions)
    if (mo.body == b) return rotation_about(mo.point, mo.axis, mo.angle_at(t)) * body.reference;
  return body.reference;
}

namespace {

/// Π and optionally ∂Π/∂x (3 × n) and the Hessian values (into the CHOLMOD matrix).
struct Energies {
  double membrane = 0, bending = 0, contact = 0, friction = 0, gravity = 0, inertia = 0;
  double restraint = 0;  // in-plane seam penalty
  double belt = 0;       // T × belt length
  double total() const { return membrane + bending + contact + friction + gravity + inertia + restraint + belt; }
};

}  // namespace

// The whole objective in one place (free function over model + impl to keep the class small).
static Energies evaluate(const ClothModel& model, ClothSimulator::Impl& m, const Eigen::VectorXd& mass,
                         const Eigen::VectorXd& area, const Mat3X& x, Mat3X* g, bool hessian,
                         bool zero_constrained = true) {
  Energies en;
  if (g) g->setZero();
  if (hessian) std::fill(m.values(), m.values() + m.matrix->nzmax, 0.0);
  const ClothMesh& mesh = model.mesh;
  const double t = model.material.thickness;
  HelperThread* helper = m.helper.get();
  // element kernels on both threads, their sums on this one in element order (helper_thread.hpp)
  auto membrane_compute = [&](int e, int s) {
    const auto& tri = mesh.triangles[e];
    auto& slot = m.membrane_ring[s];
    slot.energy = membrane_energy(m.membrane[e], m.q, t, x.col(tri[0]), x.col(tri[1]), x.col(tri[2]),
                                  g ? &slot.g : nullptr, hessian ? &slot.h : nullptr, model.solver.membrane_hessian,
                                  model.material.compression_stiffness, &m.wrinkle_angle[e]);
  };
  auto membrane_consume = [&](int e, int s) {
    const auto& tri = mesh.triangles[e];
    const auto& slot = m.membrane_ring[s];
    en.membrane += slot.energy;
    if (g)
      for (int a = 0; a < 3; ++a) g->col(tri[a]) += slot.g.segment<3>(3 * a);
    if (hessian) m.scatter<9>(&m.membrane_slots[81 * e], slot.h);
  };
  m.membrane_pipeline.run(helper, mesh.num_triangles(), membrane_compute, membrane_consume);
  auto hinge_compute = [&](int k, int s) {
    const Hinge& h = m.hinges[k];
    if (m.bending[k].stiffness == 0.0) return;  // adds nothing (hinge_consume skips it too)
    auto& slot = m.hinge_ring[s];
    slot.energy = bending_energy(m.bending[k], x.col(h.e0), x.col(h.e1), x.col(h.a), x.col(h.b),
                                 g ? &slot.g : nullptr, hessian ? &slot.h : nullptr);
  };
  auto hinge_consume = [&](int k, int s) {
    const Hinge& h = m.hinges[k];
    if (m.bending[k].stiffness == 0.0) return;
    const auto& slot = m.hinge_ring[s];
    en.bending += slot.energy;
    if (g) {
      g->col(h.e0) += slot.g.segment<3>(0);
      g->col(h.e1) += slot.g.segment<3>(3);
      g->col(h.a) += slot.g.segment<3>(6);
      g->col(h.b) += slot.g.segment<3>(9);
    }
    if (hessian) m.scatter<12>(&m.hinge_slots[144 * k], slot.h);
  };
  m.hinge_pipeline.run(helper, static_cast<int>(m.hinges.size()), hinge_compute, hinge_consume);
  // belts: E = T Σ ℓ_k (elements.hpp)
  int segment = 0;
  Eigen::Matrix<double, 6, 1> g6;
  Eigen::Matrix<double, 6, 6> h6;
  for (const Belt& belt : model.belts) {
    const std::size_t nk = belt.nodes.size();
    for (std::size_t k = 0; k < nk; ++k, ++segment) {
      const int a = belt.nodes[k], b = belt.nodes[(k + 1) % nk];
      en.belt += belt_segment_energy(belt.tension, x.col(a), x.col(b), g ? &g6 : nullptr, hessian ? &h6 : nullptr);
      if (g) {
        g->col(a) += g6.head<3>();
        g->col(b) += g6.tail<3>();
      }
      if (hessian) m.scatter<6>(&m.belt_slots[36 * segment], h6);
    }
  }
  // node terms: each node writes only its own gradient column and 3 × 3 block, so the two halves
  // of the nodes run in parallel; their energies are summed afterwards in node order
  const auto& cp = model.contact;
  const Mollifier moll{m.slip_scale};
  auto node_terms = [&](int i) {
    const Vec3 xi = x.col(i);
    Vec3 gi = -m.f_ext.col(i);
    auto& ne = m.node_energy[i];
    ne.gravity = m.f_ext.col(i).dot(xi);
    ne.restraint = ne.inertia = 0.0;
    Eigen::Matrix3d hi = Eigen::Matrix3d::Zero();
    if (model.constraints[i].rule == NodeRule::in_plane) {  // ½ k ((x − x₀)·n)²
      const Vec3& nrm = model.constraints[i].normal;
      const double off = (xi - m.initial.col(i)).dot(nrm);
      ne.restraint = 0.5 * m.seam_stiffness * off * off;
      gi += m.seam_stiffness * off * nrm;
      hi += m.seam_stiffness * nrm * nrm.transpose();
    }
    if (m.inertia_weight > 0 && !m.constrained[i]) {
      const double w = mass[i] * m.inertia_weight;
      const Vec3 d = xi - m.x_hat.col(i);
      ne.inertia = 0.5 * w * d.squaredNorm();
      gi += w * d;
      hi.diagonal().array() += w;
    }
    for (int b = 0; b < m.nb; ++b) {
      const int p = i * m.nb + b;
      m.pair_contact_energy[p] = m.pair_friction_energy[p] = 0.0;
      const RigidPose& pose = m.pose_now[b];
      const Vec3 local = pose.apply_inverse(xi);
      // the exact projection only where contact is possible (it is the costliest part of the sweep)
      if (distance_lower_bound(model.bodies[b].semi_axes, local) < cp.offset) {
        const SurfaceProjection pr = project_onto_ellipsoid(model.bodies[b].semi_axes, local);
        const double pen = cp.offset - pr.distance;
        if (pen > 0) {
          const double k = cp.stiffness_per_area * area[i];
          const Vec3 nw = pose.rotation * pr.normal;
          m.pair_contact_energy[p] = 0.5 * k * pen * pen;
          gi -= k * pen * nw;
          hi += k * nw * nw.transpose();
        }
      }
      if (m.lag_active[p] && cp.friction > 0) {
        const Vec3 nl = m.lag_normal.col(p);
        const Eigen::Matrix3d proj = Eigen::Matrix3d::Identity() - nl * nl.transpose();
        const Vec3 u = proj * (xi - m.anchor.col(p));
        const double s = u.norm();
        const double mu_l = cp.friction * m.lag_lambda[p];
        m.pair_friction_energy[p] = mu_l * moll.f0(s);
        gi += mu_l * moll.f1_over_s(s) * u;
        if (hessian) {
          const double a = moll.f1_over_s(s);
          Eigen::Matrix3d hf = a * proj;
          if (s > 1e-14) {
            const Vec3 uh = u / s;
            hf += (moll.df1(s) - a) * uh * uh.transpose();
          }
          hi += mu_l * hf;
        }
      }
    }
    if (g) g->col(i) += gi;
    if (hessian) m.scatter<3>(&m.node_slots[9 * i], hi);
  };
  for_each_in_halves(helper, m.n, node_terms);
  // adding a term that does not apply (0) leaves a sum unchanged, so these are the serial sums
  for (int i = 0; i < m.n; ++i) {
    const auto& ne = m.node_energy[i];
    en.gravity -= ne.gravity;
    en.restraint += ne.restraint;
    en.inertia += ne.inertia;
    for (int b = 0; b < m.nb; ++b) {
      en.contact += m.pair_contact_energy[i * m.nb + b];
      en.friction += m.pair_friction_energy[i * m.nb + b];
    }
  }
  if (g && zero_constrained)
    for (int i = 0; i < m.n; ++i)
      if (m.constrained[i]) g->col(i).setZero();
  if (hessian) {
    double* v = m.values();
    for (int i = 0; i < m.n; ++i)
      if (m.constrained[i])
        for (int r = 0; r < 3; ++r) v[m.diagonal_slots[3 * i + r]] = 1.0;
  }
  return en;
}

void ClothSimulator::begin_step_for_test(double t) {
  Impl& m = *impl_;
  const double dt = t - time_;
  for (int b = 0; b < m.nb; ++b) {
    m.pose_prev[b] = body_pose(b, time_);
    m.pose_now[b] = body_pose(b, t);
  }
  const double h = dt > 0 ? dt : m.last_dt;
  const bool motion_quasi_static = model_.solver.integration == Integration::quasi_static && dt > 0;
  m.inertia_weight = (motion_quasi_static ? model_.solver.proximal_scale : 1.0) / (h * h);
  const ContactParameters& cp = model_.contact;
  m.slip_scale = cp.slip_speed > 0 && dt > 0 ? cp.slip_speed * dt : cp.slip_smoothing;
  if (model_.solver.integration == Integration::backward_euler && dt > 0) m.x_hat = x_prev_ + dt * v_;
  else m.x_hat = x_prev_;
}

double ClothSimulator::potential_for_test(const Mat3X& x, Mat3X* gradient) {
  return evaluate(model_, *impl_, mass_, area_, x, gradient, false).total();
}

namespace {

/// Lags normal forces and normals at x; returns the largest relative change of λ (1 if the active
/// set changed).
double lag_contacts(const ClothModel& model, ClothSimulator::Impl& m, const Eigen::VectorXd& area, const Mat3X& x) {
  double change = 0.0, largest = 1e-300;
  bool set_changed = false;
  for (int i = 0; i < m.n; ++i)
    for (int b = 0; b < m.nb; ++b) {
      const int p = i * m.nb + b;
      const RigidPose& pose = m.pose_now[b];
      const SurfaceProjection pr = project_onto_ellipsoid(model.bodies[b].semi_axes, pose.apply_inverse(x.col(i)));
      const double pen = model.contact.offset - pr.distance;
      const bool active = pen > 0 && !m.constrained[i];
      const double lambda = active ? model.contact.stiffness_per_area * area[i] * pen : 0.0;
      set_changed = set_changed || (active != static_cast<bool>(m.lag_active[p]));
      change = std::max(change, std::abs(lambda - m.lag_lambda[p]));
      largest = std::max(largest, lambda);
      m.lag_active[p] = active;
      m.lag_lambda[p] = lambda;
      if (active) m.lag_normal.col(p) = pose.rotation * pr.normal;
    }
  return set_changed ? 1.0 : change / largest;
}

}  // namespace

/// What one step's Newton solves add up to over its lag passes (reported once the step succeeds).
struct ClothSimulator::StepTotals {
  int newton_iterations = 0, factorizations = 0;
  double residual = 0;  // the last iterate's ‖∂Π/∂x‖∞ and its node
  int worst = -1;
};

/// What one Newton solve carries between its iterations: the record that decides whether the next
/// step may reuse the last factorization.
struct ClothSimulator::NewtonPass {
  bool have_factor = false, last_full_step = false;
  int reuses = 0;
  bool force_factor = false;  // Krylov mode: the last CG direction failed the line search
  double last_residual = std::numeric_limits<double>::infinity(), fresh_rate = 1.0, factor_damping = 0.0;
};

/// Where a line search (and the step expansion after it) ended.
struct ClothSimulator::LineSearch {
  double alpha = 1.0;
  bool accepted = false;
  double p_accepted = 0.0;  // Π at the accepted point
};

/// One step to t_next: the predicted positions, then Newton solves re-lagging the friction's normal
/// forces until they settle; throws StepFailure when a solve does not converge.
void ClothSimulator::one_step(double t_next, StepReport& report) {
  Impl& m = *impl_;
  const double dt = t_next - time_;
  x_prev_ = x_;
  begin_step_for_test(t_next);
  place_prescribed_nodes(t_next);
  predict_free_nodes(dt);
  if (model_.solver.project_predictor) project_predicted_nodes();
  m.t_assembly = m.t_factor = m.t_solve = 0;
  lag_contacts(model_, m, area_, x_);
  StepTotals totals;
  int lags = 0;
  const int max_lags = std::max(1, model_.solver.max_lag_iterations);
  bool final_pass = false;  // an early (loose) pass settled λ: one exact pass to finish
  for (lags = 1; lags <= max_lags + 1; ++lags) {
    // early lag passes only to a looser tolerance: their λ is provisional
    const bool exact = final_pass || lags >= max_lags || model_.contact.friction == 0.0;
    const double tolerance = model_.solver.force_tolerance * (exact ? 1.0 : model_.solver.early_lag_tolerance_factor);
    if (!newton_solve(dt, tolerance, totals))
      throw StepFailure(fmt::format("Newton did not converge at t = {:.6g} s: residual {:.3e} N at node {} (lag pass {})",
                                    t_next, totals.residual, totals.worst, lags),
                        t_next, totals.residual, totals.worst);
    const double change = lag_contacts(model_, m, area_, x_);
    if (exact && (model_.contact.friction == 0.0 || change <= model_.solver.lag_tolerance || lags >= max_lags)) break;
    if (change <= model_.solver.lag_tolerance) final_pass = true;
  }
  if (dt > 0) {
    v_ = (x_ - x_prev_) / dt;
    m.last_dt = dt;
  }
  time_ = t_next;
  report.newton_iterations += totals.newton_iterations;
  report.factorizations += totals.factorizations;
  report.lag_iterations += lags;
  report.residual = totals.residual;
  report.assembly_seconds += m.t_assembly;
  report.factorization_seconds += m.t_factor;
  report.solve_seconds += m.t_solve;
}

/// Puts the fixed, attached and path nodes where their rule holds them at t_next.
void ClothSimulator::place_prescribed_nodes(double t_next) {
  Impl& m = *impl_;
  for (int i = 0; i < m.n; ++i) {
    const NodeConstraint& c = model_.constraints[i];
    if (c.rule == NodeRule::fixed) x_.col(i) = m.initial.col(i);
    else if (c.rule == NodeRule::attached)
      x_.col(i) = body_pose(c.body, t_next).apply(body_pose(c.body, 0.0).apply_inverse(m.initial.col(i)));
    else if (c.rule == NodeRule::path) x_.col(i) = m.initial.col(i) + t_next * c.velocity;
  }
}

/// Newton's starting point and the friction anchors: a node touching a body is carried along by its
/// motion, the other free nodes extrapolate their velocity (or move with a body near them).
void ClothSimulator::predict_free_nodes(double dt) {
  Impl& m = *impl_;
  for (int i = 0; i < m.n; ++i) {
    for (int b = 0; b < m.nb; ++b) {
      const int p = i * m.nb + b;
      const Vec3 carried = m.pose_now[b].apply(m.pose_prev[b].apply_inverse(x_prev_.col(i)));
      m.anchor.col(p) = carried;
      if (!m.constrained[i] && m.lag_active[p]) x_.col(i) = carried;
    }
    // free nodes off the bodies: extrapolate the last step's velocity (both integrations; for
    // quasi-static steps v is the last increment over its step) — on a steady motion this
    // predicts most of the increment and Newton starts next to the solution
    bool carried_node = false;
    for (int b = 0; b < m.nb; ++b) carried_node = carried_node || m.lag_active[i * m.nb + b];
    if (!m.constrained[i] && dt > 0 &&
        (model_.solver.integration == Integration::backward_euler || !carried_node))
      x_.col(i) += dt * v_.col(i);
    // loose garments on fast limbs (pants on walking legs): a free node off the bodies but within
    // carry_distance of one moves with the nearest — a swinging thigh takes its trouser leg along
    if (model_.solver.carry_distance > 0 && !m.constrained[i] && !carried_node && dt > 0) {
      const int nearest = nearest_body_within(i, model_.solver.carry_distance);
      if (nearest >= 0) x_.col(i) = m.anchor.col(i * m.nb + nearest);
    }
  }
}

/// The body nearest to node i's position at the step's start, if closer than `distance` (else −1).
int ClothSimulator::nearest_body_within(int i, double distance) const {
  const Impl& m = *impl_;
  int nearest = -1;
  double best = distance;
  for (int b = 0; b < m.nb; ++b) {
    const double d =
        project_onto_ellipsoid(model_.bodies[b].semi_axes, m.pose_prev[b].apply_inverse(x_prev_.col(i))).distance;
    if (d < best) {
      best = d;
      nearest = b;
    }
  }
  return nearest;
}

/// Puts a predicted node that lies inside a body it was not touching (the forearm rises into the
/// sleeve) back on the body's surface: otherwise its penalty force (κA × the body's whole
/// increment, ~10 N) dominates the first Newton iterations of every step.
void ClothSimulator::project_predicted_nodes() {
  Impl& m = *impl_;
  for (int i = 0; i < m.n; ++i) {
    if (m.constrained[i]) continue;
    for (int b = 0; b < m.nb; ++b) {
      if (m.lag_active[i * m.nb + b]) continue;  // touching b already: carried along by it
      const RigidPose& pose = m.pose_now[b];
      const SurfaceProjection pr = project_onto_ellipsoid(model_.bodies[b].semi_axes, pose.apply_inverse(x_.col(i)));
      if (model_.contact.offset - pr.distance > 0)
        x_.col(i) = pose.apply(pr.closest + model_.contact.offset * pr.normal);
    }
  }
}

/// Newton's method with a backtracking line search on Π from x_ at the lagged friction data, to
/// ‖∂Π/∂x‖∞ ≤ tolerance; false when it stops short (iteration limit, or a fresh factor's step that
/// the line search rejects).
bool ClothSimulator::newton_solve(double dt, double tolerance, StepTotals& totals) {
  Impl& m = *impl_;
  // Factor reuse (chord steps): the Hessian is re-assembled every iteration but refactorized
  // only when the last step was cut by the line search or the stale factor contracts the
  // residual worse than a fresh one did; the factorization dominates an iteration's cost
  // (~10× the assembly), and with PSD (projected) element Hessians Newton converges only
  // linearly near the end, where a stale factor does as well.
  NewtonPass pass;
  // Quasi-static motion steps: the proximal term is centred on the iterate, so that it damps the
  // Newton step without staying in the converged state as a drag (ProximalCentre). Settling
  // steps (dt = 0) keep it at the step's start: there it is the pseudo-time of coming to rest.
  const bool recentre = recentres_proximal_term(model_.solver) && dt > 0 && !m.drag_fallback;
  for (int it = 0; it < model_.solver.max_newton_iterations; ++it) {
    auto t0 = Clock::now();
    if (recentre) m.x_hat = x_;
    const double pi = evaluate(model_, m, mass_, area_, x_, &m.gradient, true).total();
    m.t_assembly += seconds_since(t0);
    Eigen::Index wi = 0;
    totals.residual = m.gradient.colwise().lpNorm<Eigen::Infinity>().maxCoeff(&wi);
    totals.worst = static_cast<int>(wi);
    if (trace_) std::fprintf(stderr, "  it %d residual %.3e node %d\n", it, totals.residual, totals.worst);
    if (totals.residual <= tolerance) return true;
    ++totals.newton_iterations;
    if (!newton_step(pi, totals.residual, pass, totals)) return false;
  }
  return false;
}

/// One Newton step from x_ (Π = pi, gradient and Hessian assembled): the direction from CG on a
/// stale factor or from a fresh or reused factorization, capped, then a line search along it; x_
/// moves to the accepted point. False when the line search fails on a fresh factor (a stale one's
/// failure leaves x_ and forces a refactorization).
bool ClothSimulator::newton_step(double pi, double residual, NewtonPass& pass, StepTotals& totals) {
  Impl& m = *impl_;
  auto t0 = Clock::now();
  bool krylov_solved = false;
  if (model_.solver.krylov_iterations > 0) {
    // Newton steps solved by CG preconditioned with the factor of an earlier Hessian (kept
    // across iterations, lag passes and steps): exact-Newton directions for a few
    // triangular solves each; refactorize only when CG stops converging quickly
    if (m.factor_valid && !pass.force_factor) {
      const int used = m.krylov_solve(model_.solver.krylov_tolerance, model_.solver.krylov_iterations);
      m.t_solve += seconds_since(t0);
      t0 = Clock::now();
      if (used >= 0) {
        m.direction_from_krylov();
        krylov_solved = true;
      }
      if (trace_) std::fprintf(stderr, "  CG %d iterations\n", used);
    }
  }
  const bool reuse = reuses_factor(pass, residual, krylov_solved);
  factorize_newton_system(pass, reuse, totals);
  m.t_factor += seconds_since(t0);
  t0 = Clock::now();
  if (!krylov_solved) m.direct_direction();
  m.t_solve += seconds_since(t0);
  const bool capped = cap_step_length();
  const double slope = m.gradient.cwiseProduct(m.direction).sum();
  t0 = Clock::now();
  LineSearch search = line_search(pi, slope);
  // Step expansion: where the sleeve buckles the true Hessian is indefinite and the PSD one
  // overestimates the curvature along the buckling mode, so full Newton steps only creep
  // (Π falls by about the linear prediction −slope instead of the quadratic −slope/2). Then
  // the step is doubled while Π keeps falling that way, within the step length cap.
  if (model_.solver.step_expansion && search.accepted && search.alpha == 1.0 && !capped && slope < 0 &&
      pi - search.p_accepted >= -0.75 * slope)
    expand_step(search, slope);
  m.t_assembly += seconds_since(t0);
  pass.last_full_step = search.accepted && search.alpha >= 1.0 && !capped;
  if (!reuse || krylov_solved) update_damping(search, capped);
  if (trace_)
    std::fprintf(stderr, "  step alpha %.3g |dx| %.3e damping %.3g%s\n", search.alpha,
                 m.direction.lpNorm<Eigen::Infinity>(), m.damping, reuse ? " (factor reused)" : "");
  if (!search.accepted && reuse) {  // a stale factor's step failed: refactorize at the same point
    pass.have_factor = false;
    pass.force_factor = true;
    return true;
  }
  if (!search.accepted) return false;
  x_ = m.trial;
  return true;
}

/// Whether this step keeps the last factorization: after a CG solve, or (chord steps) while the
/// stale factor contracts the residual about as well as a fresh one did (rate measured on the step
/// right after the last factorization), never a damped factor. Updates the pass's reuse record.
bool ClothSimulator::reuses_factor(NewtonPass& pass, double residual, bool krylov_solved) const {
  const double rate = residual / pass.last_residual;
  if (pass.reuses == 0 && pass.have_factor) pass.fresh_rate = rate;
  const bool krylov_mode = model_.solver.krylov_iterations > 0;
  const bool reuse = krylov_solved || (!krylov_mode && pass.have_factor && pass.last_full_step &&
                                       pass.factor_damping == 0.0 && pass.reuses < 30 && rate < 1.0 &&
                                       rate <= std::max(0.5, 1.05 * pass.fresh_rate));
  pass.last_residual = residual;
  pass.reuses = reuse ? pass.reuses + 1 : 0;
  return reuse;
}

/// Factorizes the Newton system unless the step reuses the last factor. Levenberg–Marquardt
/// damping (H + λI) d = −g: λ grows when the line search has to cut the step and shrinks after
/// full steps, so nearly free (hanging, buckling) modes take short steps instead of capped
/// metre-long ones; λ → 0 near convergence (Newton's rate). A matrix CHOLMOD finds not positive
/// definite is shifted further until it is.
void ClothSimulator::factorize_newton_system(NewtonPass& pass, bool reuse, StepTotals& totals) {
  Impl& m = *impl_;
  if (!reuse) {
    if (m.damping > 0) {
      double beta[2] = {m.damping, 0.0};
      cholmod_factorize_p(m.matrix, beta, nullptr, 0, m.factor, &m.common);
    } else {
      cholmod_factorize(m.matrix, m.factor, &m.common);
    }
  }
  double shift = std::max(10.0 * m.damping, 1e-8 * (1.0 + m.q(0, 0) * model_.material.thickness));
  if (trace_ && m.common.status == CHOLMOD_NOT_POSDEF) std::fprintf(stderr, "  not positive definite\n");
  if (!reuse) {
    ++totals.factorizations;
    pass.factor_damping = m.damping;
    m.factor_valid = true;
    pass.force_factor = false;
  }
  pass.have_factor = true;
  while (!reuse && m.common.status == CHOLMOD_NOT_POSDEF && shift < 1e12) {
    double beta[2] = {shift, 0.0};
    cholmod_factorize_p(m.matrix, beta, nullptr, 0, m.factor, &m.common);
    shift *= 100;
  }
}

/// Caps the direction's largest nodal move at max_step_length; true when it had to. A Newton step
/// along a nearly free (buckling) mode can be metres long: the cap keeps the direction and spares
/// the line search dozens of halvings.
bool ClothSimulator::cap_step_length() {
  Impl& m = *impl_;
  const double longest = m.direction.lpNorm<Eigen::Infinity>();
  if (model_.solver.max_step_length > 0 && longest > model_.solver.max_step_length)
    m.direction *= model_.solver.max_step_length / longest;
  return model_.solver.max_step_length > 0 && longest > model_.solver.max_step_length;
}

/// Backtracking (Armijo) line search from x_ along the direction, the trial point left in m.trial.
ClothSimulator::LineSearch ClothSimulator::line_search(double pi, double slope) {
  Impl& m = *impl_;
  LineSearch search;
  search.p_accepted = pi;
  for (int ls = 0; ls < 40; ++ls) {
    m.trial = x_ + search.alpha * m.direction;
    const double pt = evaluate(model_, m, mass_, area_, m.trial, nullptr, false).total();
    if (pt <= pi + 1e-4 * search.alpha * slope) {
      search.accepted = true;
      search.p_accepted = pt;
      break;
    }
    // at round-off level of Π a full step is accepted (the gradient test decides convergence)
    if (ls == 0 && std::abs(pt - pi) <= 1e-13 * (std::abs(pi) + 1.0)) {
      search.accepted = true;
      break;
    }
    search.alpha *= 0.5;
  }
  return search;
}

/// Doubles an accepted full step while Π keeps falling at its linear rate, within the step length
/// cap (SolverOptions::step_expansion); the longest step taken is left in m.trial.
void ClothSimulator::expand_step(LineSearch& search, double slope) {
  Impl& m = *impl_;
  const double longest_step = m.direction.lpNorm<Eigen::Infinity>();
  for (int k = 0; k < 20; ++k) {
    const double a2 = 2.0 * search.alpha;
    if (model_.solver.max_step_length > 0 && a2 * longest_step > model_.solver.max_step_length) break;
    m.direction_trial = x_ + a2 * m.direction;
    const double p2 = evaluate(model_, m, mass_, area_, m.direction_trial, nullptr, false).total();
    if (!(p2 < search.p_accepted - 0.5 * (a2 - search.alpha) * (-slope))) break;  // no longer near-linear descent
    search.alpha = a2;
    search.p_accepted = p2;
    m.trial.swap(m.direction_trial);
  }
}

/// Levenberg–Marquardt damping for the next factorization: up after a cut or capped step, down
/// after a full one (to 0 once it is at or below its floor).
void ClothSimulator::update_damping(const LineSearch& search, bool capped) {
  Impl& m = *impl_;
  if (search.alpha < 1.0 || capped) m.damping = std::max(4.0 * m.damping, m.damping_floor);
  else m.damping = m.damping > m.damping_floor ? m.damping / 4.0 : 0.0;
}

void ClothSimulator::advance(double t_next, int depth, StepReport& report) {
  Impl& m = *impl_;
  m.backup_x[depth] = x_;
  m.backup_v[depth] = v_;
  const double ts = time_;
  auto restore = [&] {
    x_ = m.backup_x[depth];
    v_ = m.backup_v[depth];
    time_ = ts;
  };
  try {
    one_step(t_next, report);
  } catch (const StepFailure&) {
    restore();
    // a recentred quasi-static step first gets one retry with the proximal term at its start
    // (whose drag stabilizes nearly free hanging modes), then halvings
    if (recentres_proximal_term(model_.solver) && t_next > ts) {
      m.drag_fallback = true;
      try {
        one_step(t_next, report);
        m.drag_fallback = false;
        ++report.drag_fallbacks;
        return;
      } catch (const StepFailure&) {
        m.drag_fallback = false;
        restore();
      }
    }
    if (depth >= model_.solver.max_step_halvings || t_next <= ts) throw;
    ++report.halvings;
    advance(0.5 * (ts + t_next), depth + 1, report);
    advance(t_next, depth + 1, report);
  }
}

namespace {

/// Green strain of triangle e at positions x and the membrane law's response to it (wrinkle_angle:
/// the triangle's last wrinkle direction as Newton's start, or null).
MembraneResponse triangle_response(const ClothModel& model, const ClothSimulator::Impl& m, const Mat3X& x, int e,
                                   Eigen::Vector3d& strain, double* wrinkle_angle) {
  const auto& tri = model.mesh.triangles[e];
  strain = green_strain(deformation_gradient(m.membrane[e], x.col(tri[0]), x.col(tri[1]), x.col(tri[2])));
  return membrane_response(m.q, strain, model.material.compression_stiffness, wrinkle_angle);
}

}  // namespace

StepReport ClothSimulator::step_to(double t) {
  StepReport report;
  advance(t, 0, report);
  // ---- step outputs at the converged state ----
  Impl& m = *impl_;
  report.time = time_;
  const Energies en = evaluate(model_, m, mass_, area_, x_, nullptr, false);
  report.membrane_energy = en.membrane;
  report.bending_energy = en.bending;
  report.contact_energy = en.contact;
  report.gravity_energy = en.gravity;
  report.friction_dissipation_potential = en.friction;
  contact_force_.setZero();
  const auto& cp = model_.contact;
  const Mollifier moll{m.slip_scale};
  std::vector<char>& touching = m.touching;
  std::fill(touching.begin(), touching.end(), 0);
  for (int i = 0; i < m.n; ++i)
    for (int b = 0; b < m.nb; ++b) {
      const int p = i * m.nb + b;
      const RigidPose& pose = m.pose_now[b];
      const SurfaceProjection pr = project_onto_ellipsoid(model_.bodies[b].semi_axes, pose.apply_inverse(x_.col(i)));
      Vec3 fn = Vec3::Zero(), ff = Vec3::Zero();
      const double pen = cp.offset - pr.distance;
      if (pen > 0 && !m.constrained[i]) {
        fn = cp.stiffness_per_area * area_[i] * pen * (pose.rotation * pr.normal);
        report.max_penetration = std::max(report.max_penetration, -pr.distance);
        touching[i] = 1;
      }
      if (m.lag_active[p] && cp.friction > 0 && !m.constrained[i]) {
        const Vec3 nl = m.lag_normal.col(p);
        const Vec3 u = (Eigen::Matrix3d::Identity() - nl * nl.transpose()) * (x_.col(i) - m.anchor.col(p));
        ff = -cp.friction * m.lag_lambda[p] * moll.f1_over_s(u.norm()) * u;
        if (u.norm() >= m.slip_scale) ++report.sliding_nodes;
      }
      m.pair_force.col(p) = fn + ff;
      contact_force_.col(i) += fn + ff;
      report.normal_force += fn;
      report.friction_force += ff;
    }
  report.contact_nodes = static_cast<int>(std::count(touching.begin(), touching.end(), 1));
  for (const Belt& belt : model_.belts)
    for (std::size_t k = 0; k < belt.nodes.size(); ++k)
      report.belt_length += (x_.col(belt.nodes[(k + 1) % belt.nodes.size()]) - x_.col(belt.nodes[k])).norm();
  if (model_.material.compression_stiffness < 1.0)
    for (int e = 0; e < model_.mesh.num_triangles(); ++e) {
      Eigen::Vector3d strain;
      if (triangle_response(model_, m, x_, e, strain, &m.wrinkle_angle[e]).wrinkle_strain > kWrinkleReported)
        ++report.wrinkled_elements;
    }
  // ---- self-contact detection: non-neighbouring node pairs closer than the threshold ----
  const double hsc = m.self_contact_distance;
  auto cell_key = [](const Vec3& c) {  // spatial hash of an integer cell
    return (static_cast<std::int64_t>(c.x()) * 73856093) ^ (static_cast<std::int64_t>(c.y()) * 19349663) ^
           (static_cast<std::int64_t>(c.z()) * 83492791);
  };
  for (int i = 0; i < m.n; ++i) m.cells[i] = {cell_key((x_.col(i) / hsc).array().floor()), i};
  std::sort(m.cells.begin(), m.cells.end());
  report.self_contact_min_distance = std::numeric_limits<double>::infinity();
  for (int i = 0; i < m.n; ++i) {
    const Vec3 c = (x_.col(i) / hsc).array().floor();
    // the 27 neighbouring cells' keys, each once: two cells whose hashes collide would otherwise
    // count their nodes' pairs twice
    std::array<std::int64_t, 27> keys;
    int nk = 0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          keys[nk++] = cell_key(c + Vec3(dx, dy, dz));
    std::sort(keys.begin(), keys.end());
    for (auto k = keys.begin(); k != keys.end(); k = std::upper_bound(k, keys.end(), *k)) {
      auto it = std::lower_bound(m.cells.begin(), m.cells.end(), std::make_pair(*k, -1));
      for (; it != m.cells.end() && it->first == *k; ++it) {
        const int j = it->second;
        if (j <= i) continue;
        if ((m.initial.col(i) - m.initial.col(j)).norm() <= 3.0 * hsc) continue;  // neighbours in the fabric
        const double d = (x_.col(i) - x_.col(j)).norm();
        report.self_contact_min_distance = std::min(report.self_contact_min_distance, d);
        if (d < hsc) ++report.self_contact_pairs;
      }
    }
  }
  return report;
}

Mat3X ClothSimulator::reactions() const {
  Mat3X g(3, impl_->n);
  evaluate(model_, *impl_, mass_, area_, x_, &g, false, false);
  for (int i = 0; i < impl_->n; ++i)
    if (!impl_->constrained[i]) g.col(i).setZero();
  return g;
}

Mat3X ClothSimulator::contact_forces_from(int body) const {
  Mat3X f(3, impl_->n);
  for (int i = 0; i < impl_->n; ++i) f.col(i) = impl_->pair_force.col(i * impl_->nb + body);
  return f;
}

double ClothSimulator::torque_of_nodes(int body, const Eigen::Vector3d& point, const Eigen::Vector3d& axis,
                                       bool pinched_only) const {
  // the garment pushes on the body with −F (F = force of the body on the garment), whose moment
  // M = Σ (x − p) × (−F) · â; the resisting torque −M is the moment of the F themselves
  const Impl& m = *impl_;
  const Vec3 a = axis.normalized();
  double torque = 0.0;
  for (int i = 0; i < m.n; ++i) {
    const Vec3 f = m.pair_force.col(i * m.nb + body);
    if (pinched_only) {
      bool pinched = false;
      for (int c = 0; c < m.nb && !pinched; ++c) pinched = c != body && m.pair_force.col(i * m.nb + c).dot(f) < 0.0;
      if (!pinched) continue;
    }
    torque += (x_.col(i) - point).cross(f).dot(a);
  }
  return torque;
}

double ClothSimulator::resisting_torque(int body, const Eigen::Vector3d& point, const Eigen::Vector3d& axis) const {
  return torque_of_nodes(body, point, axis, false);
}

double ClothSimulator::pinch_torque(int body, const Eigen::Vector3d& point, const Eigen::Vector3d& axis) const {
  return torque_of_nodes(body, point, axis, true);
}

void ClothSimulator::element_strains_stresses(Eigen::Matrix<double, 3, Eigen::Dynamic>& strain,
                                              Eigen::Matrix<double, 3, Eigen::Dynamic>& stress) const {
  const auto& mesh = model_.mesh;
  strain.resize(3, mesh.num_triangles());
  stress.resize(3, mesh.num_triangles());
  for (int e = 0; e < mesh.num_triangles(); ++e) {
    Eigen::Vector3d eps;
    stress.col(e) = triangle_response(model_, *impl_, x_, e, eps, nullptr).stress;
    strain.col(e) = eps;
  }
}

}  // namespace predyn::cloth
