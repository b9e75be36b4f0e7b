#include "problems/common/dynamics_checks.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>

#include "dynamics/lagrangian.hpp"
#include "dynamics/points.hpp"
#include "dynamics/whole_body.hpp"

namespace predyn {
namespace {

/// Pattern of a joint-space quantity over `blocks` column blocks (q, qd, qdd): each block is the
/// model's joint path matrix m.path.
Pattern joint_path_pattern(const Model& m, int blocks) {
  const int n = m.nq;
  Pattern p(n, blocks * n);
  for (int b = 0; b < blocks; ++b) p.middleCols(b * n, n) = m.path.cast<bool>();
  return p;
}

/// Column mask of a body point on joint j: its ancestors-or-self.
Eigen::Matrix<bool, 1, Eigen::Dynamic> ancestors_mask(const Model& m, int j) {
  Eigen::Matrix<bool, 1, Eigen::Dynamic> mask = Eigen::Matrix<bool, 1, Eigen::Dynamic>::Constant(m.nq, false);
  for (int k = j; k >= 0; k = m.joints[k].parent) mask[k] = true;
  return mask;
}

/// [x; ẋ; ẍ] Jacobian (9 × 3n) of a point-like quantity from its PointJacobians.
void fill_point_layout(const PointJacobians& jac, int n, MatX& J) {
  J.setZero();
  J.block(0, 0, 3, n) = jac.pos_q;
  J.block(3, 0, 3, n) = jac.vel_q;
  J.block(3, n, 3, n) = jac.pos_q;
  J.block(6, 0, 3, n) = jac.acc_q;
  J.block(6, n, 3, n) = jac.acc_qd;
  J.block(6, 2 * n, 3, n) = jac.pos_q;
}

/// The named column blocks of x for a layout, as the checker reports them.
std::vector<std::pair<std::string, int>> blocks(const Model& m, const std::string& layout) {
  if (layout == "q") return {{"q", m.nq}};
  if (layout == "q,qd") return {{"q", m.nq}, {"qd", m.nq}};
  if (layout == "q,qd,qdd") return {{"q", m.nq}, {"qd", m.nq}, {"qdd", m.nq}};
  return {{"q", m.nq}, {"F", 3}, {"n", 3}};
}

/// The state the closures evaluate at. Eigen segments of a const VecX cannot bind to `const VecX&`
/// without a copy: the state vectors live in a workspace owned by the closures.
struct ClosureState {
  VecX q, qd, qdd;
};

/// Copies the first `parts` blocks of x = [q; qd; qdd] into the shared state (segment views, no allocation).
struct Unpack {
  std::shared_ptr<ClosureState> st;
  int n;
  void operator()(const VecX& x, int parts) const {
    st->q = x.segment(0, n);
    if (parts > 1) st->qd = x.segment(n, n);
    if (parts > 2) st->qdd = x.segment(2 * n, n);
  }
};

/// What every quantity's closures share: the model, its Data workspace, n = nq and the state.
struct Workspace {
  const Model& m;
  Data& d;
  int n;
  std::shared_ptr<ClosureState> st;
  Unpack unpack;
};

/// A pattern with every entry structurally non-zero.
Pattern dense_pattern(int rows, int cols) { return Pattern::Constant(rows, cols, true); }

/// tau: the joint torques of Eq. 1 at [q; q̇; q̈], their derivatives from inverse_dynamics_derivatives.
DynamicsQuantity joint_torque_quantity(const Workspace& w) {
  const Model& m = w.m;
  Data& d = w.d;
  const int n = w.n;
  const auto& st = w.st;
  const Unpack& unpack = w.unpack;
  DynamicsQuantity dq;
  auto& f = dq.function;
  f.name = "tau";
  f.nx = 3 * n;
  f.nf = n;
  f.value = [&m, &d, st, unpack](const VecX& x, VecX& y) {
    unpack(x, 3);
    y = inverse_dynamics(m, d, st->q, st->qd, st->qdd);
  };
  f.jacobian = [&m, &d, st, unpack, n](const VecX& x, MatX& J) {
    unpack(x, 3);
    inverse_dynamics_derivatives(m, d, st->q, st->qd, st->qdd);
    J.leftCols(n) = d.dtau_dq;
    J.middleCols(n, n) = d.dtau_dqd;
    J.rightCols(n) = d.M;
  };
  f.pattern = joint_path_pattern(m, 3);
  f.column_blocks = blocks(m, "q,qd,qdd");
  dq.x_layout = "q,qd,qdd";
  return dq;
}

/// point:NAME: a named point's x, ẋ, ẍ; `jac` is the workspace it shares with the point's force quantity.
DynamicsQuantity point_kinematics_quantity(const Workspace& w, const NamedPoint& pt, const std::shared_ptr<PointJacobians>& jac) {
  const Model& m = w.m;
  Data& d = w.d;
  const int n = w.n;
  const auto& st = w.st;
  const Unpack& unpack = w.unpack;
  DynamicsQuantity dq;
  auto& f = dq.function;
  f.name = "point:" + pt.name;
  f.nx = 3 * n;
  f.nf = 9;
  const int j = pt.joint;
  const Vec3 r = pt.position;
  f.value = [&m, &d, st, unpack, j, r](const VecX& x, VecX& y) {
    unpack(x, 3);
    forward_kinematics(m, d, st->q, st->qd, st->qdd);
    const PointState s = point_state(d, j, r);
    y << s.position, s.velocity, s.acceleration;
  };
  f.jacobian = [&m, &d, st, unpack, j, r, jac, n](const VecX& x, MatX& J) {
    unpack(x, 3);
    forward_kinematics(m, d, st->q, st->qd, st->qdd);
    point_jacobians(m, d, j, r, *jac);
    fill_point_layout(*jac, n, J);
  };
  const auto mask = ancestors_mask(m, j);
  f.pattern = Pattern::Constant(9, 3 * n, false);
  for (int row = 0; row < 9; ++row)
    for (int b = 0; b <= row / 3; ++b) f.pattern.block(row, b * n, 1, n) = mask;
  f.column_blocks = blocks(m, "q,qd,qdd");
  dq.x_layout = "q,qd,qdd";
  return dq;
}

/// force_at:NAME: the joint torques of an external force at a named point, τ_ext = J_pᵀ F + J_ωᵀ n, x = [q; F; n].
DynamicsQuantity point_force_quantity(const Workspace& w, const NamedPoint& pt, const std::shared_ptr<PointJacobians>& jac) {
  const Model& m = w.m;
  Data& d = w.d;
  const int n = w.n;
  const auto& st = w.st;
  const int j = pt.joint;
  const Vec3 r = pt.position;
  DynamicsQuantity ef;
  auto& g = ef.function;
  g.name = "force_at:" + pt.name;
  g.nx = n + 6;
  g.nf = n;
  g.value = [&m, &d, st, j, r, n](const VecX& x, VecX& y) {
    st->q = x.head(n);
    forward_kinematics(m, d, st->q);
    y.setZero();
    add_external_force(m, d, j, r, x.segment<3>(n), x.segment<3>(n + 3), y);
  };
  g.jacobian = [&m, &d, st, j, r, jac, n](const VecX& x, MatX& J) {
    st->q = x.head(n);
    forward_kinematics(m, d, st->q);
    J.setZero();
    add_external_force_derivative(m, d, j, r, x.segment<3>(n), x.segment<3>(n + 3), J.leftCols(n));
    point_jacobians(m, d, j, r, *jac, false);
    J.middleCols(n, 3) = jac->pos_q.transpose();
    for (int k = j; k >= 0; k = m.joints[k].parent)
      if (m.joints[k].type == JointType::Revolute)
        J.block<1, 3>(k, n + 3) = Vec3(d.Z[k](2, 1), d.Z[k](0, 2), d.Z[k](1, 0)).transpose();
  };
  const auto mask = ancestors_mask(m, j);
  g.pattern = Pattern::Constant(n, n + 6, false);
  for (int i = 0; i < n; ++i)
    if (mask[i]) {
      g.pattern.block(i, 0, 1, n) = mask;
      g.pattern.block(i, n, 1, 6).setConstant(true);
    }
  g.column_blocks = blocks(m, "q,F,n");
  ef.x_layout = "q,F,n";
  return ef;
}

/// frame:JOINT: the top three rows of a leaf joint's frame A_m as a function of q.
DynamicsQuantity leaf_frame_quantity(const Workspace& w, int leaf) {
  const Model& m = w.m;
  Data& d = w.d;
  const int n = w.n;
  const auto& st = w.st;
  const auto mask = ancestors_mask(m, leaf);
  DynamicsQuantity fa;
  auto& f = fa.function;
  f.name = "frame:" + m.joints[leaf].name;
  f.nx = n;
  f.nf = 12;
  f.value = [&m, &d, st, leaf, n](const VecX& x, VecX& y) {
    st->q = x.head(n);
    forward_kinematics(m, d, st->q);
    Eigen::Map<Eigen::Matrix<double, 3, 4>>(y.data()) = d.A[leaf].topRows<3>();
  };
  f.jacobian = [&m, &d, st, leaf, n](const VecX& x, MatX& J) {
    st->q = x.head(n);
    forward_kinematics(m, d, st->q);
    for (int k = 0; k < n; ++k)
      Eigen::Map<Eigen::Matrix<double, 3, 4>>(J.col(k).data()) = frame_derivative(m, d, leaf, k).topRows<3>();
  };
  f.pattern = mask.replicate(12, 1);
  f.column_blocks = blocks(m, "q");
  fa.x_layout = "q";
  return fa;
}

/// frame_derivative:JOINT: a leaf joint's first partials ∂A_m/∂q_k, checked against the second partials.
DynamicsQuantity leaf_frame_derivative_quantity(const Workspace& w, int leaf) {
  const Model& m = w.m;
  Data& d = w.d;
  const int n = w.n;
  const auto& st = w.st;
  const auto mask = ancestors_mask(m, leaf);
  DynamicsQuantity fd;
  auto& g = fd.function;
  g.name = "frame_derivative:" + m.joints[leaf].name;
  g.nx = n;
  g.nf = 12 * n;
  g.value = [&m, &d, st, leaf, n](const VecX& x, VecX& y) {
    st->q = x.head(n);
    forward_kinematics(m, d, st->q);
    for (int k = 0; k < n; ++k)
      Eigen::Map<Eigen::Matrix<double, 3, 4>>(y.data() + 12 * k) = frame_derivative(m, d, leaf, k).topRows<3>();
  };
  g.jacobian = [&m, &d, st, leaf, n](const VecX& x, MatX& J) {
    st->q = x.head(n);
    forward_kinematics(m, d, st->q);
    for (int k = 0; k < n; ++k)
      for (int l = 0; l < n; ++l) {
        const Mat4 H = frame_second_derivative(m, d, leaf, k, l);
        for (int c = 0; c < 4; ++c)
          for (int r = 0; r < 3; ++r) J(12 * k + 3 * c + r, l) = H(r, c);
      }
  };
  g.pattern = Pattern::Constant(12 * n, n, false);
  for (int k = 0; k < n; ++k)
    if (mask[k]) g.pattern.block(12 * k, 0, 12, n) = mask.replicate(12, 1);
  g.column_blocks = blocks(m, "q");
  fd.x_layout = "q";
  return fd;
}

/// center_of_mass: c, ċ, c̈ from the whole-body sums of inverse_dynamics.
DynamicsQuantity center_of_mass_quantity(const Workspace& w) {
  const Model& m = w.m;
  Data& d = w.d;
  const int n = w.n;
  const auto& st = w.st;
  const Unpack& unpack = w.unpack;
  auto com = std::make_shared<CenterOfMass>(n);
  DynamicsQuantity dq;
  auto& f = dq.function;
  f.name = "center_of_mass";
  f.nx = 3 * n;
  f.nf = 9;
  f.value = [&m, &d, st, unpack](const VecX& x, VecX& y) {
    unpack(x, 3);
    inverse_dynamics(m, d, st->q, st->qd, st->qdd);
    const double mass = d.e_total[3];
    y << d.e_total.head<3>() / mass, d.K_total.block<1, 3>(3, 0).transpose() / mass,
        d.G_total.block<1, 3>(3, 0).transpose() / mass;
  };
  f.jacobian = [&m, &d, st, unpack, com, n](const VecX& x, MatX& J) {
    unpack(x, 3);
    inverse_dynamics_derivatives(m, d, st->q, st->qd, st->qdd);
    center_of_mass_derivatives(m, d, *com);
    fill_point_layout(com->jac, n, J);
  };
  f.pattern = Pattern::Constant(9, 3 * n, false);
  for (int row = 0; row < 9; ++row) f.pattern.block(row, 0, 1, (row / 3 + 1) * n).setConstant(true);
  f.column_blocks = blocks(m, "q,qd,qdd");
  dq.x_layout = "q,qd,qdd";
  return dq;
}

/// A whole-body quantity of [q, q̇, q̈] with a dense Jacobian held as dq, dqd, dqdd blocks (the ZMP
/// and its moments): `value` after inverse_dynamics, `derivatives` after whole_body_sum_derivatives
/// (so the checker proves that cheaper path, which the ZMP terms use).
template <class Derivs, class Value, class Derivatives>
DynamicsQuantity q_qd_qdd_quantity(const Workspace& w, const char* name, int nf, std::shared_ptr<Derivs> derivs,
                                   Value value, Derivatives derivatives) {
  const Model& m = w.m;
  Data& d = w.d;
  const int n = w.n;
  const auto& st = w.st;
  const Unpack& unpack = w.unpack;
  DynamicsQuantity dq;
  auto& f = dq.function;
  f.name = name;
  f.nx = 3 * n;
  f.nf = nf;
  f.value = [&m, &d, st, unpack, value](const VecX& x, VecX& y) {
    unpack(x, 3);
    inverse_dynamics(m, d, st->q, st->qd, st->qdd);
    value(y);
  };
  f.jacobian = [&m, &d, st, unpack, derivs, derivatives, n](const VecX& x, MatX& J) {
    unpack(x, 3);
    whole_body_sum_derivatives(m, d, st->q, st->qd, st->qdd);
    derivatives(*derivs);
    J.leftCols(n) = derivs->dq;
    J.middleCols(n, n) = derivs->dqd;
    J.rightCols(n) = derivs->dqdd;
  };
  f.pattern = dense_pattern(nf, 3 * n);
  f.column_blocks = blocks(m, "q,qd,qdd");
  dq.x_layout = "q,qd,qdd";
  return dq;
}

/// zmp moments: Eq. 6's numerator and denominator (defined everywhere).
DynamicsQuantity zmp_moments_quantity(const Workspace& w) {
  const Model& m = w.m;
  Data& d = w.d;
  return q_qd_qdd_quantity(
      w, "zmp moments", 3, std::make_shared<ZmpMoments>(w.n),
      [&m, &d](VecX& y) {
        const Vec3 v = zmp_moments(m, d);
        for (int r = 0; r < 3; ++r) y[r] = v[r];
      },
      [&m, &d](ZmpMoments& z) { zmp_moments_derivatives(m, d, z); });
}

/// zmp: the zero-moment point of Eq. 6, checked only where it is defined.
DynamicsQuantity zmp_quantity(const Workspace& w) {
  const Model& m = w.m;
  Data& d = w.d;
  const auto& st = w.st;
  const Unpack& unpack = w.unpack;
  DynamicsQuantity dq = q_qd_qdd_quantity(
      w, "zmp", 2, std::make_shared<Zmp>(w.n),
      [&m, &d](VecX& y) {
        const Eigen::Vector2d p = zmp(m, d);
        y[0] = p.x();
        y[1] = p.y();
      },
      [&m, &d](Zmp& z) { zmp_derivatives(m, d, z); });
  // Defined while the ground pushes up with at least 30% of body weight (f_z -> 0 is a pole).
  dq.defined = [&m, &d, st, unpack](const VecX& x) {
    unpack(x, 3);
    inverse_dynamics(m, d, st->q, st->qd, st->qdd);
    const double fz = d.G_total(3, 2) - d.e_total[3] * m.gravity[2];
    return fz > 0.3 * d.e_total[3] * std::abs(m.gravity[2]);
  };
  return dq;
}

/// centroidal_momentum: linear and angular momentum about the centre of mass at [q; q̇] (q̈ = 0).
DynamicsQuantity centroidal_momentum_quantity(const Workspace& w) {
  const Model& m = w.m;
  Data& d = w.d;
  const int n = w.n;
  const auto& st = w.st;
  const Unpack& unpack = w.unpack;
  auto cm = std::make_shared<CentroidalMomentum>(n);
  DynamicsQuantity dq;
  auto& f = dq.function;
  f.name = "centroidal_momentum";
  f.nx = 2 * n;
  f.nf = 6;
  f.value = [&m, &d, st, unpack, cm](const VecX& x, VecX& y) {
    unpack(x, 2);
    st->qdd.setZero();
    inverse_dynamics_derivatives(m, d, st->q, st->qd, st->qdd);
    centroidal_momentum_derivatives(m, d, *cm);
    y << cm->linear, cm->angular;
  };
  f.jacobian = [&m, &d, st, unpack, cm, n](const VecX& x, MatX& J) {
    unpack(x, 2);
    st->qdd.setZero();
    inverse_dynamics_derivatives(m, d, st->q, st->qd, st->qdd);
    centroidal_momentum_derivatives(m, d, *cm);
    J.block(0, 0, 3, n) = cm->linear_dq;
    J.block(0, n, 3, n) = cm->linear_dqd;
    J.block(3, 0, 3, n) = cm->angular_dq;
    J.block(3, n, 3, n) = cm->angular_dqd;
  };
  f.pattern = dense_pattern(6, 2 * n);
  f.column_blocks = blocks(m, "q,qd");
  dq.x_layout = "q,qd";
  return dq;
}

}  // namespace

std::vector<DynamicsQuantity> dynamics_quantities(const Model& model, Data& data) {
  const int n = model.nq;
  auto st = std::make_shared<ClosureState>(ClosureState{VecX::Zero(n), VecX::Zero(n), VecX::Zero(n)});
  const Workspace w{model, data, n, st, Unpack{st, n}};
  std::vector<DynamicsQuantity> out;
  out.push_back(joint_torque_quantity(w));
  for (const NamedPoint& pt : model.points) {  // named points: x, ẋ, ẍ and a force applied there
    auto jac = std::make_shared<PointJacobians>(n);
    out.push_back(point_kinematics_quantity(w, pt, jac));
    out.push_back(point_force_quantity(w, pt, jac));
  }
  for (int leaf = 0; leaf < n; ++leaf) {  // frames of the leaf joints: A_m and its first partials
    if (!model.children[leaf].empty()) continue;
    out.push_back(leaf_frame_quantity(w, leaf));
    out.push_back(leaf_frame_derivative_quantity(w, leaf));
  }
  out.push_back(center_of_mass_quantity(w));
  out.push_back(zmp_moments_quantity(w));
  out.push_back(zmp_quantity(w));
  out.push_back(centroidal_momentum_quantity(w));
  return out;
}

}  // namespace predyn

namespace predyn {

VecX random_state(const Model& m, const std::string& layout, std::mt19937& rng) {
  const int n = m.nq;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int parts = layout == "q" ? 1 : layout == "q,qd" ? 2
                                                         : 3;
  const bool forces = layout == "q,F,n";
  VecX x(forces ? n + 6 : parts * n);
  for (int j = 0; j < n; ++j) {
    const Joint& jt = m.joints[j];
    const double wide = jt.type == JointType::Revolute ? M_PI : 1.0;
    const double lo = std::max(jt.q_min, -wide), hi = std::min(jt.q_max, wide);
    x[j] = lo + (hi - lo) * 0.5 * (u(rng) + 1.0);
  }
  if (forces) {
    for (int i = 0; i < 3; ++i) x[n + i] = 100.0 * u(rng);
    for (int i = 0; i < 3; ++i) x[n + 3 + i] = 10.0 * u(rng);
    return x;
  }
  if (parts > 1)
    for (int j = 0; j < n; ++j) x[n + j] = 2.0 * u(rng);
  if (parts > 2)
    for (int j = 0; j < n; ++j) x[2 * n + j] = 5.0 * u(rng);
  return x;
}

bool GradientCheckSummary::passed() const {
  return std::all_of(worst.begin(), worst.end(), [](const BlockReport& r) { return r.passed(); });
}

namespace {

/// Shared driver: `state_of(quantity, attempt)` yields the next state for a quantity (or an empty vector when done).
GradientCheckSummary run_checks(const Model& model, const std::function<VecX(const DynamicsQuantity&, int)>& state_of,
                                int states, const DerivativeCheckOptions& options) {
  Data data(model);
  const auto quantities = dynamics_quantities(model, data);
  GradientCheckSummary summary;
  summary.states = states;
  std::map<std::pair<std::string, std::string>, size_t> index;
  for (const auto& dq : quantities) {
    int done = 0;
    for (int attempt = 0; done < states && attempt < 20 * states; ++attempt) {
      const VecX x = state_of(dq, attempt);
      if (x.size() == 0) break;
      if (!dq.defined(x)) continue;
      ++done;
      for (const BlockReport& r : check_derivatives(dq.function, x, options)) {
        const auto key = std::make_pair(r.function, r.block);
        auto it = index.find(key);
        if (it == index.end()) {
          index[key] = summary.worst.size();
          summary.worst.push_back(r);
        } else {
          BlockReport& w = summary.worst[it->second];
          const int violations = w.sparsity_violations + r.sparsity_violations;
          if (r.worst_ratio > w.worst_ratio) w = r;
          if (w.sparsity_violations == 0 && r.sparsity_violations > 0) {
            w.sparsity_row = r.sparsity_row;
            w.sparsity_col = r.sparsity_col;
            w.sparsity_value = r.sparsity_value;
          }
          w.sparsity_violations = violations;
        }
      }
    }
    if (done == 0) {
      BlockReport r;
      r.function = dq.function.name;
      r.block = "domain";
      r.worst_ratio = std::numeric_limits<double>::infinity();
      summary.worst.push_back(r);  // no state where it is defined: report it as a failure
    }
  }
  return summary;
}

}  // namespace

GradientCheckSummary check_model_gradients(const Model& model, int states, unsigned seed,
                                           const DerivativeCheckOptions& options) {
  std::mt19937 rng(seed);
  return run_checks(
      model, [&](const DynamicsQuantity& dq, int) { return random_state(model, dq.x_layout, rng); }, states, options);
}

GradientCheckSummary check_model_gradients_at(const Model& model, const std::vector<VecX>& states, unsigned seed,
                                              const DerivativeCheckOptions& options) {
  std::mt19937 rng(seed);
  const int n = model.nq;
  return run_checks(
      model,
      [&](const DynamicsQuantity& dq, int i) -> VecX {
        if (i >= static_cast<int>(states.size())) return VecX();
        const VecX& s = states[i];
        if (dq.x_layout == "q,F,n") {
          VecX x = random_state(model, dq.x_layout, rng);
          x.head(n) = s.head(n);
          return x;
        }
        const int parts = dq.x_layout == "q" ? 1 : dq.x_layout == "q,qd" ? 2
                                                                         : 3;
        return s.head(parts * n);
      },
      static_cast<int>(states.size()), options);
}

}  // namespace predyn
