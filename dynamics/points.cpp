#include "dynamics/points.hpp"

#include <cassert>
#include <stdexcept>

namespace predyn {
namespace {
inline Vec4 homogeneous(const Vec3& p) { return Vec4(p.x(), p.y(), p.z(), 1.0); }
/// Angular part ω of an se(3) matrix [ω̂ v; 0 0].
inline Vec3 omega_of(const Mat4& X) { return Vec3(X(2, 1), X(0, 2), X(1, 0)); }
}  // namespace

Vec3 point_position(const Data& d, int joint, const Vec3& local) {
  return (d.A[joint] * homogeneous(local)).head<3>();
}

PointState point_state(const Data& d, int joint, const Vec3& local) {
  const Vec4 x = d.A[joint] * homogeneous(local);
  const Vec4 xd = d.V[joint] * x;
  const Vec4 xdd = d.Vd[joint] * x + d.V[joint] * xd;
  return {x.head<3>(), xd.head<3>(), xdd.head<3>()};
}

void point_jacobians(const Model& model, const Data& d, int joint, const Vec3& local, PointJacobians& out,
                     bool with_motion) {
  assert(out.pos_q.cols() == model.nq);
  out.pos_q.setZero();
  const Vec4 x = d.A[joint] * homogeneous(local);
  if (!with_motion) {
    for (int k = joint; k >= 0; k = model.joints[k].parent) out.pos_q.col(k).noalias() = d.Z[k].topRows<3>() * x;
    return;
  }
  out.vel_q.setZero();
  out.acc_q.setZero();
  out.acc_qd.setZero();
  const Vec4 xd = d.V[joint] * x;
  const Vec4 xdd = d.Vd[joint] * x + d.V[joint] * xd;
  for (int k = joint; k >= 0; k = model.joints[k].parent) {
    const auto Zk = d.Z[k].topRows<3>();
    const auto Zdk = d.Zd[k].topRows<3>();
    out.pos_q.col(k).noalias() = Zk * x;
    const Vec3 v = Zdk * x + Zk * xd;
    out.vel_q.col(k) = v;
    out.acc_qd.col(k) = 2.0 * v;
    out.acc_q.col(k).noalias() = d.Zdd[k].topRows<3>() * x + 2.0 * (Zdk * xd) + Zk * xdd;
  }
}

void add_external_force(const Model& model, const Data& d, int joint, const Vec3& local, const Vec3& force,
                        const Vec3& moment, VecX& tau_ext) {
  const Vec4 x = d.A[joint] * homogeneous(local);
  for (int k = joint; k >= 0; k = model.joints[k].parent) {
    tau_ext[k] += force.dot(d.Z[k].topRows<3>() * x);
    if (model.joints[k].type == JointType::Revolute) tau_ext[k] += moment.dot(omega_of(d.Z[k]));
  }
}

void add_external_force_derivative(const Model& model, const Data& d, int joint, const Vec3& local,
                                   const Vec3& force, const Vec3& moment, Eigen::Ref<MatX> dtau_dq) {
  if (force.isZero(0.0) && moment.isZero(0.0)) return;  // a point off the floor: nothing to add
  const Vec4 x = d.A[joint] * homogeneous(local);
  // The chain from the point's joint to the root, with w_b = Z_b x per link and, per ancestor a,
  // g_a = (Z_a)ᵀ₃ F, so that Fᵀ Z_a Z_b x = g_a · w_b is a 4-term dot product per pair (a, b) instead
  // of a 3×4 by 4 product (with that product this function is a sixth of a contact-mode walking solve).
  constexpr int kMaxChain = 64;  // on the stack: no allocation in evaluation
  Vec4 w[kMaxChain];
  int chain[kMaxChain];
  int depth = 0;
  for (int b = joint; b >= 0; b = model.joints[b].parent) {
    if (depth == kMaxChain) throw std::invalid_argument("add_external_force_derivative: chain deeper than 64 joints");
    chain[depth] = b;
    w[depth] = d.Z[b] * x;
    ++depth;
  }
  for (int ia = 0; ia < depth; ++ia) {
    const int a = chain[ia];
    const Vec4 g = d.Z[a].topRows<3>().transpose() * force;
    // Z_a Z_b x is ∂(Z_i x)/∂q_k for both orders of the pair (i, k) = (a, b) and (b, a), with b = a
    // or a descendant of it on the chain.
    for (int ib = 0; ib <= ia; ++ib) {
      const int b = chain[ib];
      const double v = g.dot(w[ib]);
      dtau_dq(a, b) += v;
      if (a != b) {
        dtau_dq(b, a) += v;
        // moment part: ∂ω_b/∂q_a = ω_a × ω_b (a a strict ancestor of b)
        if (model.joints[b].type == JointType::Revolute && model.joints[a].type == JointType::Revolute)
          dtau_dq(b, a) += moment.dot(omega_of(d.Z[a]).cross(omega_of(d.Z[b])));
      }
    }
  }
}

}  // namespace predyn
