#include "dynamics/lagrangian.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace predyn {

// llt(nq) preallocates the factor of forward_dynamics.
Data::Data(const Model& model) : llt(model.nq) {
  const int n = model.nq;
  for (auto* v : {&A, &Z, &V, &Vd, &Zd, &Zdd, &H, &K, &G, &dG_dq, &dG_dqd, &dG_dqdd}) v->assign(n, Mat4::Zero());
  screws.assign(n, Vec18::Zero());
  anc_row.assign(n, Vec18::Zero());
  desc_col.assign(n, Vec18::Zero());
  e.assign(n, Vec4::Zero());
  de_dq.assign(n, Vec4::Zero());
  H_total = K_total = G_total = Mat4::Zero();
  e_total = Vec4::Zero();
  tau = VecX::Zero(n);
  zero = VecX::Zero(n);
  dtau_dq = dtau_dqd = M = MatX::Zero(n, n);
  fd_rhs = VecX::Zero(n);
  llt.compute(MatX::Identity(n, n));  // sets Eigen's status, which LLT(n) leaves unset (UB to copy a Data)
}

namespace {

/// Lie bracket of se(3) matrices.
inline Mat4 bracket(const Mat4& X, const Mat4& Y) { return X * Y - Y * X; }

/// Frobenius inner product <X, Y> = tr(Xᵀ Y) over the top three rows (se(3) matrices have a zero last row).
inline double inner(const Mat4& X, const Mat4& Y) { return X.topRows<3>().cwiseProduct(Y.topRows<3>()).sum(); }

/// ζ(Z) = (ω, v) of an se(3) matrix Z = [ω̂ v; 0 0].
inline Eigen::Matrix<double, 6, 1> se3_coords(const Mat4& Z) {
  return (Eigen::Matrix<double, 6, 1>() << Z(2, 1), Z(0, 2), Z(1, 0), Z(0, 3), Z(1, 3), Z(2, 3)).finished();
}

/// ξ(X) with <Z, X> = ζ(Z)·ξ(X) for every se(3) matrix Z (Frobenius product over the top rows).
inline Eigen::Matrix<double, 6, 1> se3_dual(const Mat4& X) {
  return (Eigen::Matrix<double, 6, 1>() << X(2, 1) - X(1, 2), X(0, 2) - X(2, 0), X(1, 0) - X(0, 1), X(0, 3), X(1, 3),
          X(2, 3))
      .finished();
}

/// ξ(Aᵀ − g uᵀ) without forming it.
inline Eigen::Matrix<double, 6, 1> se3_dual_transposed(const Mat4& A, const Vec4& g = Vec4::Zero(),
                                                       const Vec4& u = Vec4::Zero()) {
  Mat4 X = A.transpose();
  X.noalias() -= g * u.transpose();
  return se3_dual(X);
}

/// World-frame joint screw of a joint whose axis frame (A_parent · origin) is P.
/// Revolute: [ω̂, −ω × p; 0 0] with ω = P's z axis, p = P's origin. Prismatic: [0, ω; 0 0].
inline void joint_screw(JointType type, const Mat4& P, Mat4& Zj) {
  const Vec3 w = P.block<3, 1>(0, 2);
  Zj.setZero();
  if (type == JointType::Revolute) {
    const Vec3 p = P.block<3, 1>(0, 3);
    Zj(0, 1) = -w.z();
    Zj(0, 2) = w.y();
    Zj(1, 0) = w.z();
    Zj(1, 2) = -w.x();
    Zj(2, 0) = -w.y();
    Zj(2, 1) = w.x();
    Zj.block<3, 1>(0, 3) = -w.cross(p);
  } else {
    Zj.block<3, 1>(0, 3) = w;
  }
}

/// Positions pass shared by every entry point: A_j and Z_j.
inline void positions(const Model& model, Data& d, const VecX& q) {
  for (int j = 0; j < model.nq; ++j) {
    const Joint& jt = model.joints[j];
    if (jt.parent < 0) {
      joint_screw(jt.type, jt.origin, d.Z[j]);
      d.A[j].noalias() = joint_transform(jt, q[j]);
    } else {
      const Mat4 P = d.A[jt.parent] * jt.origin;
      joint_screw(jt.type, P, d.Z[j]);
      d.A[j].noalias() = d.A[jt.parent] * joint_transform(jt, q[j]);
    }
  }
}

/// Backward pass: subtree sums H, K, G (4x4) and e. `with_motion` false computes H and e only.
inline void subtree_sums(const Model& model, Data& d, bool with_motion) {
  const int n = model.nq;
  for (int j = n - 1; j >= 0; --j) {
    Mat4& Hj = d.H[j];
    if (model.joints[j].has_segment) {
      const Mat4 AJ = d.A[j] * model.pseudo_inertia[j];
      Hj.noalias() = AJ * d.A[j].transpose();
      d.e[j].noalias() = AJ.col(3);
      if (with_motion) {
        // K_own = A J Ȧᵀ = H_own V_jᵀ;  G_own = A J Äᵀ = H_own (V̇_j + V_j²)ᵀ
        d.K[j].noalias() = Hj * d.V[j].transpose();
        const Mat4 Acc = d.Vd[j] + d.V[j] * d.V[j];
        d.G[j].noalias() = Hj * Acc.transpose();
      }
    } else {
      Hj.setZero();
      d.e[j].setZero();
      if (with_motion) {
        d.K[j].setZero();
        d.G[j].setZero();
      }
    }
    for (int c : model.children[j]) {
      Hj += d.H[c];
      d.e[j] += d.e[c];
      if (with_motion) {
        d.K[j] += d.K[c];
        d.G[j] += d.G[c];
      }
    }
  }
  d.H_total.setZero();
  d.e_total.setZero();
  if (with_motion) {
    d.K_total.setZero();
    d.G_total.setZero();
  }
  for (int j = 0; j < n; ++j)
    if (model.joints[j].parent < 0) {
      d.H_total += d.H[j];
      d.e_total += d.e[j];
      if (with_motion) {
        d.K_total += d.K[j];
        d.G_total += d.G[j];
      }
    }
}

}  // namespace

Mat4 joint_transform(const Joint& jt, double qj) {
  const double th = jt.type == JointType::Revolute ? jt.theta + qj : jt.theta;
  const double dd = jt.type == JointType::Prismatic ? jt.d + qj : jt.d;
  const double ct = std::cos(th), st = std::sin(th), ca = std::cos(jt.alpha), sa = std::sin(jt.alpha);
  Mat4 T;
  T << ct, -st * ca, st * sa, jt.a * ct,
      st, ct * ca, -ct * sa, jt.a * st,
      0.0, sa, ca, dd,
      0.0, 0.0, 0.0, 1.0;
  return jt.origin * T;
}

Mat4 frame_derivative(const Model& model, const Data& d, int m, int k) {
  if (!model.is_ancestor_or_self(k, m)) return Mat4::Zero();
  return d.Z[k] * d.A[m];
}

Mat4 frame_second_derivative(const Model& model, const Data& d, int m, int k, int l) {
  const int a = std::min(k, l), b = std::max(k, l);  // topological order: an ancestor has the smaller index
  if (!model.is_ancestor_or_self(b, m) || !model.is_ancestor_or_self(a, b)) return Mat4::Zero();
  return d.Z[a] * d.Z[b] * d.A[m];
}

void forward_kinematics(const Model& model, Data& d, const VecX& q) {
  assert(q.size() == model.nq);
  positions(model, d, q);
}

void forward_kinematics(const Model& model, Data& d, const VecX& q, const VecX& qd, const VecX& qdd) {
  assert(q.size() == model.nq && qd.size() == model.nq && qdd.size() == model.nq);
  positions(model, d, q);
  for (int j = 0; j < model.nq; ++j) {
    const int p = model.joints[j].parent;
    const Mat4& Zj = d.Z[j];
    if (p < 0) {
      // The world is at rest: Ż = Z̈ = 0.
      d.Zd[j].setZero();
      d.Zdd[j].setZero();
      d.V[j] = Zj * qd[j];
      d.Vd[j] = Zj * qdd[j];
    } else {
      d.Zd[j].noalias() = bracket(d.V[p], Zj);
      d.Zdd[j].noalias() = bracket(d.Vd[p], Zj) + bracket(d.V[p], d.Zd[j]);
      d.V[j] = d.V[p] + Zj * qd[j];
      d.Vd[j] = d.Vd[p] + d.Zd[j] * qd[j] + Zj * qdd[j];
    }
  }
}

const VecX& inverse_dynamics(const Model& model, Data& d, const VecX& q, const VecX& qd, const VecX& qdd) {
  forward_kinematics(model, d, q, qd, qdd);
  subtree_sums(model, d, true);
  // τ_i = tr[Z_i G_i] − gᵀ Z_i e_i   (Eq. 1 in world-frame form)
  for (int i = 0; i < model.nq; ++i) {
    const Mat4& Zi = d.Z[i];
    d.tau[i] = (Zi.topRows<3>() * d.G[i].leftCols<3>()).trace() -
               model.gravity.head<3>().dot(Zi.topRows<3>() * d.e[i]);
  }
  return d.tau;
}

namespace {
/// Column k of the whole-body sums' sensitivities (see inverse_dynamics_derivatives), P = Z_k G_k.
void whole_body_sum_column(Data& d, int k, const Mat4& P) {
  const Mat4& Zk = d.Z[k];
  const Mat4 ZkT = Zk.transpose();
  const Mat4 ZdT = d.Zd[k].transpose();
  d.dG_dq[k].noalias() = P + d.G[k] * ZkT + 2.0 * d.K[k] * ZdT + d.H[k] * d.Zdd[k].transpose();
  d.dG_dqd[k].noalias() = 2.0 * (d.H[k] * ZdT + d.K[k] * ZkT);
  d.dG_dqdd[k].noalias() = d.H[k] * ZkT;
  d.de_dq[k].noalias() = Zk * d.e[k];
}
}  // namespace

void whole_body_sum_derivatives(const Model& model, Data& d, const VecX& q, const VecX& qd, const VecX& qdd) {
  inverse_dynamics(model, d, q, qd, qdd);
  for (int k = 0; k < model.nq; ++k) {
    const Mat4 P = d.Z[k] * d.G[k];
    whole_body_sum_column(d, k, P);
  }
}

void inverse_dynamics_derivatives(const Model& model, Data& d, const VecX& q, const VecX& qd, const VecX& qdd) {
  inverse_dynamics(model, d, q, qd, qdd);
  const int n = model.nq;
  const Vec4& g = model.gravity;

  // Row i (τ_i), ancestor column k (k a strict ancestor of i):
  //   ∂τ_i/∂q_k  = <Z_k, P_i + P_iᵀ − g s_iᵀ> + <Ż_k, 2 Q_i> + <Z̈_k, R_i>
  //   ∂τ_i/∂q̇_k  = <Z_k, 2 Q_i> + <Ż_k, 2 R_i>
  //   M_ik       = <Z_k, R_i>
  // with P_i = Z_i G_i, Q_i = Z_i K_i, R_i = Z_i H_i, s_i = Z_i e_i (∂G_i/∂q_k follows from
  // ∂Ä_m/∂q_k = Z̈_k A_m + 2 Ż_k Ȧ_m + Z_k Ä_m; the bracket terms of ∂Z_i/∂q_k = [Z_k, Z_i] combine into
  // tr[Z_k Z_i G_i]).
  // Column k in the subtree of i (k = i included), S = sub(k):
  //   ∂τ_i/∂q_k = <Z_i, (∂G_S/∂q_k)ᵀ − g (∂e_S/∂q_k)ᵀ>,  ∂G_S/∂q_k = Z_k G_k + G_k Z_kᵀ + 2 K_k Ż_kᵀ + H_k Z̈_kᵀ,
  //   ∂e_S/∂q_k = Z_k e_k;   ∂G_S/∂q̇_k = 2 (H_k Ż_kᵀ + K_k Z_kᵀ);   ∂G_S/∂q̈_k = H_k Z_kᵀ.
  // These are also the derivatives of the whole-body sums (kept for CoM, ZMP and momentum).
  // Z_k, Ż_k and Z̈_k are se(3) matrices, so every <Z, X> is a 6-vector dot product ζ(Z)·ξ(X):
  // the pair loops below cost 36 multiply-adds per (i, k).
  for (int k = 0; k < n; ++k) {
    const Mat4& Zk = d.Z[k];
    const Mat4 P = Zk * d.G[k];
    whole_body_sum_column(d, k, P);
    const Mat4 R = Zk * d.H[k];
    const Mat4 Q2 = 2.0 * Zk * d.K[k];
    const Mat4 X = P + P.transpose() - g * d.de_dq[k].transpose();
    auto& a = d.anc_row[k];
    a << se3_dual(X), se3_dual(Q2), se3_dual(R);
    auto& s6 = d.screws[k];
    s6 << se3_coords(Zk), se3_coords(d.Zd[k]), se3_coords(d.Zdd[k]);
    auto& c = d.desc_col[k];
    c << se3_dual_transposed(d.dG_dq[k], g, d.de_dq[k]), se3_dual_transposed(d.dG_dqd[k]),
        se3_dual_transposed(d.dG_dqdd[k]);
  }

  d.dtau_dq.setZero();
  d.dtau_dqd.setZero();
  d.M.setZero();
  for (int i = 0; i < n; ++i) {
    const auto zi = d.screws[i].head<6>();
    // columns in the subtree of i: k = i and every descendant (indices > i on a path through i)
    for (int k = i; k < n; ++k) {
      if (!model.path(i, k)) continue;
      const auto& c = d.desc_col[k];
      d.dtau_dq(i, k) = zi.dot(c.segment<6>(0));
      d.dtau_dqd(i, k) = zi.dot(c.segment<6>(6));
      d.M(i, k) = zi.dot(c.segment<6>(12));
    }
    // strict ancestors k of i
    const auto& a = d.anc_row[i];
    const Eigen::Matrix<double, 12, 1> ad = (Eigen::Matrix<double, 12, 1>() << a.segment<6>(6), 2.0 * a.segment<6>(12)).finished();
    for (int k = model.joints[i].parent; k >= 0; k = model.joints[k].parent) {
      const auto& sk = d.screws[k];
      d.dtau_dq(i, k) = sk.dot(a);
      d.dtau_dqd(i, k) = sk.head<12>().dot(ad);
      d.M(i, k) = sk.head<6>().dot(a.segment<6>(12));
    }
  }
}

const MatX& mass_matrix(const Model& model, Data& d, const VecX& q) {
  positions(model, d, q);
  subtree_sums(model, d, false);
  const int n = model.nq;
  d.M.setZero();
  // M_ik = tr[Z_i H_k Z_kᵀ] for k in the subtree of i; symmetric.
  for (int k = 0; k < n; ++k) {
    const Mat4 HZ = d.H[k] * d.Z[k].transpose();
    for (int i = k; i >= 0; i = model.joints[i].parent) {
      const double m = inner(d.Z[i], HZ.transpose());
      d.M(i, k) = m;
      d.M(k, i) = m;
    }
  }
  return d.M;
}

void bias_forces(const Model& model, Data& d, const VecX& q, const VecX& qd, VecX& h) {
  h = inverse_dynamics(model, d, q, qd, d.zero);
}

}  // namespace predyn
