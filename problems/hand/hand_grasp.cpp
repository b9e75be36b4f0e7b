#include "problems/hand/hand_grasp.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/LU>
#include <Eigen/SVD>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

#include "dynamics/hand/hand_io.hpp"
#include "dynamics/lagrangian.hpp"
#include "ocp/terms.hpp"
#include "problems/common/data_paths.hpp"

namespace predyn::hand {
namespace {
inline Vec3 omega_of(const Mat4& X) { return Vec3(X(2, 1), X(0, 2), X(1, 0)); }
inline Mat3 skew(const Vec3& v) {
  Mat3 S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}
constexpr double kInf = std::numeric_limits<double>::infinity();

// The ranges of a grasp's numbers (docs/hand.md, "Ranges"): objects a hand holds, with a wide margin.
constexpr double kMaxObjectSize = 1.0;       ///< m: a radius, a length, a box side
constexpr double kMaxObjectPosition = 10.0;  ///< m, each coordinate
constexpr double kMaxObjectMass = 100.0;     ///< kg
constexpr double kMaxFriction = 10.0;        ///< μ
constexpr double kMaxForce = 1e4;            ///< N: min_normal_force, the task wrench's force
constexpr double kMaxMoment = 1e3;           ///< N m: the task wrench's moment
constexpr double kMaxDirection = 1e6;        ///< components of an axis (normalized after reading)
}  // namespace

// ------------------------------------------------------------------------------------------------
double GraspObject::distance(const Vec3& x, Vec3& normal, Mat3& dnormal_dx) const {
  const Vec3 d = x - position;
  if (shape == Shape::Sphere) {
    const double rho = std::max(d.norm(), 1e-12);
    normal = d / rho;
    dnormal_dx = (Mat3::Identity() - normal * normal.transpose()) / rho;
    return rho - radius;
  }
  if (shape == Shape::Box) {
    // φ̃ = s log Σ_f exp(φ_f/s) − s log 6, evaluated around the largest φ_f (no overflow)
    double phi[6], zmax = -kInf;
    Vec3 n[6];
    for (int f = 0; f < 6; ++f) zmax = std::max(zmax, phi[f] = face_distance(f, x, n[f]));
    double sum = 0.0, w[6];
    for (int f = 0; f < 6; ++f) sum += (w[f] = std::exp((phi[f] - zmax) / smoothing));
    normal.setZero();
    Mat3 nn = Mat3::Zero();
    for (int f = 0; f < 6; ++f) {
      w[f] /= sum;
      normal += w[f] * n[f];
      nn += w[f] * n[f] * n[f].transpose();
    }
    dnormal_dx = (nn - normal * normal.transpose()) / smoothing;
    return zmax + smoothing * (std::log(sum) - std::log(6.0));
  }
  const Vec3 a = axis();
  const Vec3 radial = d - a * a.dot(d);
  const double rho = std::max(radial.norm(), 1e-12);
  normal = radial / rho;
  dnormal_dx = (Mat3::Identity() - a * a.transpose() - normal * normal.transpose()) / rho;
  return rho - radius;
}

double GraspObject::face_distance(int face, const Vec3& x, Vec3& normal) const {
  assert(shape == Shape::Box && face >= 0 && face < 6);
  const int k = face / 2;
  normal = (face % 2 == 0 ? 1.0 : -1.0) * rotation.col(k);
  return normal.dot(x - position) - half_size[k];
}

double GraspObject::contact_distance(int face, const Vec3& x, Vec3& normal) const {
  if (face >= 0) return face_distance(face, x, normal);
  Mat3 unused;
  return distance(x, normal, unused);
}

int GraspObject::extent(int face, const Vec3& x, double values[2], Vec3 gradients[2]) const {
  if (shape == Shape::Sphere) return 0;
  if (shape == Shape::Cylinder) {
    gradients[0] = axis();
    values[0] = gradients[0].dot(x - position);
    return 1;
  }
  assert(face >= 0 && face < 6);
  for (int i = 0; i < 2; ++i) {
    gradients[i] = rotation.col((face / 2 + 1 + i) % 3);  // the two box axes across the face's normal
    values[i] = gradients[i].dot(x - position);
  }
  return 2;
}

double GraspObject::extent_limit(int face, int i) const {
  if (shape == Shape::Cylinder) return length / 2;
  return half_size[(face / 2 + 1 + i) % 3];
}

const char* GraspObject::shape_name() const {
  return shape == Shape::Sphere ? "sphere" : (shape == Shape::Cylinder ? "cylinder" : "box");
}

namespace {
const char* const kFaceNames[] = {"+x", "-x", "+y", "-y", "+z", "-z"};
}
int box_face_index(const std::string& name) {
  for (int f = 0; f < 6; ++f)
    if (name == kFaceNames[f]) return f;
  return -1;
}
const char* box_face_name(int face) { return face >= 0 && face < 6 ? kFaceNames[face] : "none"; }

// ------------------------------------------------------------------------------------------------
GraspContactTerm::GraspContactTerm(HandPtr hand, int contact, GraspObject object, double friction, double smoothing,
                                   int face)
    : hand_(std::move(hand)), contact_(contact), nq_(hand_->nq()), object_(object), mu_(friction), delta_(smoothing), face_(face), data_(hand_->model()), q_(VecX::Zero(nq_)), pj_(nq_) {
  if ((object_.shape == GraspObject::Shape::Box) != (face_ >= 0 && face_ < 6))
    throw std::invalid_argument(fmt::format("hand_grasp_contact '{}': a box contact needs a face (0..5), other shapes none",
                                            hand_->contacts()[contact_].name));
}

void GraspContactTerm::evaluate(ocp::ConstVec in, ocp::OutVec out) { compute(in, out, nullptr); }
void GraspContactTerm::jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) { compute(in, out, &J); }

void GraspContactTerm::compute(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat* Jp) {
  const Model& model = hand_->model();
  const Contact& ct = hand_->contacts()[contact_];
  q_ = in.head(nq_);
  const Vec3 F = in.segment<3>(nq_);
  forward_kinematics(model, data_, q_);
  const Vec3 x = point_position(data_, ct.joint, ct.local);
  const Vec3 n = data_.A[ct.joint].topLeftCorner<3, 3>() * ct.normal;
  Vec3 nu;
  Mat3 Dnu;
  double phi;
  if (face_ >= 0) {  // a box face: a plane with a constant normal
    phi = object_.face_distance(face_, x, nu);
    Dnu.setZero();
  } else {
    phi = object_.distance(x, nu, Dnu);
  }
  const double Fnu = F.dot(nu);
  const Vec3 Ft = F - Fnu * nu;  // tangential part
  const double s = std::sqrt(Ft.squaredNorm() + delta_ * delta_);
  out[0] = phi;
  out[1] = n.dot(nu);
  out[2] = mu_ * (-Fnu) - s + delta_;  // smooth friction cone μ f_n ≥ |F_t|
  out[3] = -Fnu;                       // f_n ≥ 0: the hand pushes
  double ext[2];
  Vec3 gext[2];
  const int ne = object_.extent(face_, x, ext, gext);
  for (int e = 0; e < ne; ++e) out[4 + e] = ext[e];
  if (!Jp) return;
  ocp::OutMat& J = *Jp;
  J.setZero();
  point_jacobians(model, data_, ct.joint, ct.local, pj_, false);
  for (int k = ct.joint; k >= 0; k = model.joints[k].parent) {
    const Vec3 dx = pj_.pos_q.col(k);
    const Vec3 dnu = Dnu * dx;
    const Vec3 dn = omega_of(data_.Z[k]).cross(n);
    J(0, k) = nu.dot(dx);
    J(1, k) = dn.dot(nu) + n.dot(dnu);
    const double dFnu = F.dot(dnu);
    const Vec3 dFt = -dFnu * nu - Fnu * dnu;
    J(2, k) = -mu_ * dFnu - Ft.dot(dFt) / s;
    J(3, k) = -dFnu;
    for (int e = 0; e < ne; ++e) J(4 + e, k) = gext[e].dot(dx);
  }
  J.block<1, 3>(2, nq_) = -mu_ * nu.transpose() - Ft.transpose() / s;  // Ft ⟂ ν: Ftᵀ(I − ννᵀ) = Ftᵀ
  J.block<1, 3>(3, nq_) = -nu.transpose();
}

ocp::Pattern GraspContactTerm::pattern() const {
  ocp::Pattern p = ocp::Pattern::Constant(num_outputs(), num_inputs(), false);
  const Model& model = hand_->model();
  for (int k = hand_->contacts()[contact_].joint; k >= 0; k = model.joints[k].parent) p.col(k).setConstant(true);
  p.block(2, nq_, 2, 3).setConstant(true);
  return p;
}

std::string GraspContactTerm::output_name(int r) const {
  static const char* names[] = {"on the surface (phi)", "normals opposed (n.nu)", "friction cone", "normal force",
                                "within the length", "within the face (1st axis)", "within the face (2nd axis)"};
  const int i = r < 4 ? r : (object_.shape == GraspObject::Shape::Cylinder ? 4 : r + 1);
  if (face_ >= 0)
    return fmt::format("{} on face {}: {}", hand_->contacts()[contact_].name, box_face_name(face_), names[i]);
  return fmt::format("{}: {}", hand_->contacts()[contact_].name, names[i]);
}

// ------------------------------------------------------------------------------------------------
ObjectEquilibriumTerm::ObjectEquilibriumTerm(HandPtr hand, std::vector<int> contacts, GraspObject object, Vec3 gravity,
                                             Eigen::Matrix<double, 6, 1> task_wrench)
    : hand_(std::move(hand)), contacts_(std::move(contacts)), nq_(hand_->nq()), object_(object), weight_(object.mass * gravity), task_(task_wrench), data_(hand_->model()), q_(VecX::Zero(nq_)), pj_(nq_) {}

void ObjectEquilibriumTerm::evaluate(ocp::ConstVec in, ocp::OutVec out) { compute(in, out, nullptr); }
void ObjectEquilibriumTerm::jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) { compute(in, out, &J); }

void ObjectEquilibriumTerm::compute(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat* Jp) {
  const Model& model = hand_->model();
  q_ = in.head(nq_);
  forward_kinematics(model, data_, q_);
  Vec3 force = weight_ + task_.head<3>(), moment = task_.tail<3>();
  if (Jp) Jp->setZero();
  for (size_t i = 0; i < contacts_.size(); ++i) {
    const Contact& ct = hand_->contacts()[contacts_[i]];
    const int o = nq_ + 3 * static_cast<int>(i);
    const Vec3 F = in.segment<3>(o);
    const Vec3 r = point_position(data_, ct.joint, ct.local) - object_.position;
    force += F;
    moment += r.cross(F);
    if (!Jp) continue;
    ocp::OutMat& J = *Jp;
    J.block<3, 3>(0, o).setIdentity();
    J.block<3, 3>(3, o) = skew(r);
    point_jacobians(model, data_, ct.joint, ct.local, pj_, false);
    const Mat3 mF = -skew(F);  // ∂(r × F)/∂r
    for (int k = ct.joint; k >= 0; k = model.joints[k].parent) J.block<3, 1>(3, k) += mF * pj_.pos_q.col(k);
  }
  out.head<3>() = force;
  out.tail<3>() = moment;
}

ocp::Pattern ObjectEquilibriumTerm::pattern() const {
  ocp::Pattern p = ocp::Pattern::Constant(6, num_inputs(), false);
  const Model& model = hand_->model();
  for (size_t i = 0; i < contacts_.size(); ++i) {
    for (int k = hand_->contacts()[contacts_[i]].joint; k >= 0; k = model.joints[k].parent)
      p.block(3, k, 3, 1).setConstant(true);
    p.block(0, nq_ + 3 * static_cast<int>(i), 6, 3).setConstant(true);
  }
  return p;
}

std::string ObjectEquilibriumTerm::output_name(int r) const {
  static const char* names[] = {"net force x", "net force y", "net force z", "net moment x", "net moment y", "net moment z"};
  return names[r];
}

// ------------------------------------------------------------------------------------------------
HandTorqueTerm::HandTorqueTerm(HandPtr hand, std::vector<int> contacts)
    : hand_(std::move(hand)), contacts_(std::move(contacts)), nq_(hand_->nq()), data_(hand_->model()), q_(VecX::Zero(nq_)), tau_(VecX::Zero(nq_)), dtau_(MatX::Zero(nq_, nq_)), pj_(nq_) {}

void HandTorqueTerm::evaluate(ocp::ConstVec in, ocp::OutVec out) {
  q_ = in.head(nq_);
  forward_kinematics(hand_->model(), data_, q_);
  tau_.setZero();
  for (size_t i = 0; i < contacts_.size(); ++i) {
    const Contact& ct = hand_->contacts()[contacts_[i]];
    add_external_force(hand_->model(), data_, ct.joint, ct.local, in.segment<3>(nq_ + 3 * static_cast<int>(i)),
                       Vec3::Zero(), tau_);
  }
  out = tau_;
}

void HandTorqueTerm::jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) {
  evaluate(in, out);
  const Model& model = hand_->model();
  J.setZero();
  dtau_.setZero();
  for (size_t i = 0; i < contacts_.size(); ++i) {
    const Contact& ct = hand_->contacts()[contacts_[i]];
    const int o = nq_ + 3 * static_cast<int>(i);
    add_external_force_derivative(model, data_, ct.joint, ct.local, in.segment<3>(o), Vec3::Zero(), dtau_);
    point_jacobians(model, data_, ct.joint, ct.local, pj_, false);
    for (int k = ct.joint; k >= 0; k = model.joints[k].parent) J.block<1, 3>(k, o) = pj_.pos_q.col(k).transpose();
  }
  J.leftCols(nq_) = dtau_;
}

ocp::Pattern HandTorqueTerm::pattern() const {
  ocp::Pattern p = ocp::Pattern::Constant(nq_, num_inputs(), false);
  const Model& model = hand_->model();
  for (size_t i = 0; i < contacts_.size(); ++i) {
    const int j = hand_->contacts()[contacts_[i]].joint;
    for (int a = j; a >= 0; a = model.joints[a].parent) {
      p.block(a, nq_ + 3 * static_cast<int>(i), 1, 3).setConstant(true);
      for (int b = j; b >= 0; b = model.joints[b].parent) p(a, b) = true;
    }
  }
  return p;
}

std::string HandTorqueTerm::output_name(int r) const { return fmt::format("torque {}", hand_->model().joints[r].name); }

std::vector<bool> HandTorqueTerm::linear_inputs() const {
  std::vector<bool> v(num_inputs(), true);
  for (int k = 0; k < nq_; ++k) v[k] = false;
  return v;
}

// ------------------------------------------------------------------------------------------------
ClearanceTerm::ClearanceTerm(HandPtr hand, std::vector<Point> points, GraspObject object)
    : hand_(std::move(hand)), points_(std::move(points)), nq_(hand_->nq()), object_(object), data_(hand_->model()), q_(VecX::Zero(nq_)), pj_(nq_) {}

void ClearanceTerm::evaluate(ocp::ConstVec in, ocp::OutVec out) {
  q_ = in;
  forward_kinematics(hand_->model(), data_, q_);
  Vec3 nu;
  Mat3 D;
  for (size_t i = 0; i < points_.size(); ++i)
    out[static_cast<int>(i)] = object_.distance(point_position(data_, points_[i].joint, points_[i].local), nu, D);
}

void ClearanceTerm::jacobian(ocp::ConstVec in, ocp::OutVec out, ocp::OutMat J) {
  q_ = in;
  const Model& model = hand_->model();
  forward_kinematics(model, data_, q_);
  J.setZero();
  Vec3 nu;
  Mat3 D;
  for (size_t i = 0; i < points_.size(); ++i) {
    const int r = static_cast<int>(i);
    out[r] = object_.distance(point_position(data_, points_[i].joint, points_[i].local), nu, D);
    point_jacobians(model, data_, points_[i].joint, points_[i].local, pj_, false);
    for (int k = points_[i].joint; k >= 0; k = model.joints[k].parent) J(r, k) = nu.dot(pj_.pos_q.col(k));
  }
}

ocp::Pattern ClearanceTerm::pattern() const {
  ocp::Pattern p = ocp::Pattern::Constant(num_outputs(), nq_, false);
  for (size_t i = 0; i < points_.size(); ++i)
    for (int k = points_[i].joint; k >= 0; k = hand_->model().joints[k].parent) p(static_cast<int>(i), k) = true;
  return p;
}

// ------------------------------------------------------------------------------------------------
Eigen::Matrix<double, 6, Eigen::Dynamic> grasp_matrix(const std::vector<Vec3>& x, const Vec3& centre) {
  Eigen::Matrix<double, 6, Eigen::Dynamic> G = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 3 * x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    G.block<3, 3>(0, 3 * i).setIdentity();
    G.block<3, 3>(3, 3 * i) = skew(x[i] - centre);
  }
  return G;
}

MatX friction_cone_wrenches(const std::vector<Vec3>& positions, const std::vector<Vec3>& inward_normals,
                            const Vec3& centre, double friction, double torque_scale, int edges) {
  assert(positions.size() == inward_normals.size() && edges >= 3 && torque_scale > 0);
  MatX W(6, static_cast<int>(positions.size()) * edges);
  for (size_t i = 0; i < positions.size(); ++i) {
    const Vec3 n = inward_normals[i].normalized();
    const Vec3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    const Vec3 r = (positions[i] - centre) / torque_scale;
    for (int j = 0; j < edges; ++j) {
      const double th = 2.0 * M_PI * j / edges;
      const Vec3 f = n + friction * (std::cos(th) * t1 + std::sin(th) * t2);  // an edge on the cone's surface
      const int col = static_cast<int>(i) * edges + j;
      W.block<3, 1>(0, col) = f;
      W.block<3, 1>(3, col) = r.cross(f);
    }
  }
  return W;
}

namespace {

/// The rank of W (singular values above a relative tolerance) into rep. A flat hull (rank < d) has the
/// origin on its boundary at best: ε = 0 exactly, the missing direction being the left singular vector
/// of the smallest singular value (rep.direction). Returns whether the hull is flat.
bool flat_wrench_set(const MatX& W, EpsilonReport& rep) {
  const int d = static_cast<int>(W.rows()), m = static_cast<int>(W.cols());
  const Eigen::JacobiSVD<MatX> svd(W, Eigen::ComputeFullU);
  const auto& sv = svd.singularValues();
  const double tol = std::max(d, m) * std::numeric_limits<double>::epsilon() * (sv.size() ? sv[0] : 0.0) * 10;
  for (int i = 0; i < sv.size(); ++i) rep.rank += sv[i] > tol ? 1 : 0;
  if (rep.rank < d) {
    rep.direction = svd.matrixU().col(d - 1);
    return true;
  }
  return false;
}

/// The directions h(u) is sampled on: ±e_k, then `directions` quasi-uniform random unit directions
/// (a fixed seed: reproducible reports); d × (2d + directions).
MatX sampled_directions(int d, int directions) {
  const int nd = 2 * d + std::max(0, directions);
  MatX U(d, nd);
  U.leftCols(d).setIdentity();
  U.block(0, d, d, d) = -MatX::Identity(d, d);
  std::mt19937 rng(12345);
  std::normal_distribution<double> gauss;
  for (int k = 2 * d; k < nd; ++k) {
    for (int i = 0; i < d; ++i) U(i, k) = gauss(rng);
    U.col(k).normalize();
  }
  return U;
}

/// The refinement of ferrari_canny_epsilon from one sampled direction, with its workspaces sized once
/// for all starts. (1) Facet snap: through the d wrenches most extreme along u (greedily linearly
/// independent) passes the hyperplane aᵀw = 1; u ← a/|a| while that lowers h. (2) Once that hyperplane
/// supports the hull (a facet, at distance 1/|a|), walk the facet graph: replace one vertex of the
/// facet's d-set by any other wrench; those giving supporting hyperplanes are the neighbouring facets
/// across that ridge; move to the closest while it is closer (a local minimum of the facet distance).
class FacetSearch {
 public:
  explicit FacetSearch(const MatX& W)
      : W_(W), d_(static_cast<int>(W.rows())), m_(static_cast<int>(W.cols())), S_(d_, d_), scores_(m_), un_(d_), idx_(m_), set_(d_), trial_(d_), a_(d_), a_try_(d_) {}

  /// From u with h(u) = hu: the snap, then the walk when the snap ends on a facet. Returns the lowest
  /// h reached, its direction in u; counts the improving steps in `refined`.
  double refine(VecX& u, double hu, int& refined) {
    const bool have_set = snap(u, hu, refined);
    if (have_set && (W_.transpose() * a_).maxCoeff() <= 1.0 + kSupportTol) walk(u, hu, refined);
    return hu;
  }

 private:
  static constexpr double kSupportTol = 1e-10;

  /// aᵀw_c = 1 for c in cols; false if no such hyperplane.
  bool hyperplane(const std::vector<int>& cols, VecX& a) {
    for (int i = 0; i < d_; ++i) S_.col(i) = W_.col(cols[i]);
    const Eigen::FullPivLU<MatX> lu(S_.transpose());
    if (!lu.isInvertible()) return false;
    a = lu.solve(VecX::Ones(d_));
    return std::isfinite(a.norm()) && a.norm() > 1e-300;
  }

  /// The d wrenches most extreme along u that are linearly independent (greedily) into trial_;
  /// false when fewer than d are.
  bool extreme_set(const VecX& u) {
    scores_.noalias() = W_.transpose() * u;
    for (int i = 0; i < m_; ++i) idx_[i] = i;
    std::sort(idx_.begin(), idx_.end(), [&](int x, int y) { return scores_[x] > scores_[y]; });
    int taken = 0;
    for (int i = 0; i < m_ && taken < d_; ++i) {
      S_.col(taken) = W_.col(idx_[i]);
      if (Eigen::FullPivLU<MatX>(S_.leftCols(taken + 1)).rank() == taken + 1) trial_[taken++] = idx_[i];
    }
    return taken == d_;
  }

  /// (1) The facet snap, at most 60 times; true when it moved u at least once (set_ and a_ then hold
  /// the last hyperplane).
  bool snap(VecX& u, double& hu, int& refined) {
    bool have_set = false;
    for (int it = 0; it < 60; ++it) {
      if (!extreme_set(u) || !hyperplane(trial_, a_try_)) break;
      un_ = a_try_ / a_try_.norm();
      const double hn = (W_.transpose() * un_).maxCoeff();
      if (!(hn < hu - 1e-14 * std::abs(hu))) break;
      u = un_;
      hu = hn;
      set_ = trial_;
      a_ = a_try_;
      have_set = true;
      ++refined;
    }
    return have_set;
  }

  /// The supporting hyperplane across a ridge of the facet set_ closest to the origin, if closer than
  /// `best_adj` (the facet's own distance): its d-set into next, its a into a_next.
  void closest_neighbour(double dist, double& best_adj, std::vector<int>& next, VecX& a_next) {
    for (int j = 0; j < d_; ++j)
      for (int k = 0; k < m_; ++k) {
        if (std::find(set_.begin(), set_.end(), k) != set_.end()) continue;
        trial_ = set_;
        trial_[j] = k;
        if (!hyperplane(trial_, a_try_) || (W_.transpose() * a_try_).maxCoeff() > 1.0 + kSupportTol) continue;
        const double dk = 1.0 / a_try_.norm();
        if (dk < best_adj - 1e-13 * dist) {
          best_adj = dk;
          next = trial_;
          a_next = a_try_;
        }
      }
  }

  /// (2) The facet walk from the facet set_, at most 200 steps.
  void walk(VecX& u, double& hu, int& refined) {
    for (int step = 0; step < 200; ++step) {
      double dist = 1.0 / a_.norm(), best_adj = dist;
      std::vector<int> next;
      VecX a_next;
      closest_neighbour(dist, best_adj, next, a_next);
      if (next.empty()) break;
      set_ = next;
      a_ = a_next;
      u = a_ / a_.norm();
      hu = best_adj;
      ++refined;
    }
  }

  const MatX& W_;
  const int d_, m_;
  MatX S_;
  VecX scores_, un_;
  std::vector<int> idx_, set_, trial_;
  VecX a_, a_try_;
};

}  // namespace

EpsilonReport ferrari_canny_epsilon(const MatX& W, int directions) {
  const int d = static_cast<int>(W.rows()), m = static_cast<int>(W.cols());
  EpsilonReport rep;
  rep.direction = VecX::Zero(d);
  if (m == 0 || d == 0) return rep;
  if (flat_wrench_set(W, rep)) return rep;
  // h(u) = max_i w_iᵀ u on the sampled directions; the refinement starts from the best 32
  const MatX U = sampled_directions(d, directions);
  const int nd = static_cast<int>(U.cols());
  const MatX H = W.transpose() * U;  // m × nd
  const VecX h = H.colwise().maxCoeff().transpose();
  std::vector<int> order(nd);
  for (int k = 0; k < nd; ++k) order[k] = k;
  const int starts = std::min(nd, 32);
  std::partial_sort(order.begin(), order.begin() + starts, order.end(), [&](int a, int b) { return h[a] < h[b]; });
  double best = h[order[0]];
  VecX best_u = U.col(order[0]);
  if (best <= 0.0) {  // a direction no wrench reaches: the origin is not inside
    rep.direction = best_u;
    return rep;
  }
  FacetSearch search(W);
  for (int s0 = 0; s0 < starts; ++s0) {
    VecX u = U.col(order[s0]);
    const double hu = search.refine(u, h[order[s0]], rep.refined);
    if (hu < best) {
      best = hu;
      best_u = u;
    }
  }
  rep.epsilon = std::max(0.0, best);
  rep.force_closure = rep.epsilon > 0.0;
  rep.direction = best_u;
  return rep;
}

std::vector<std::shared_ptr<const GraspSetup>> grasp_setups_of(const LoadedProblem& problem) {
  return artifacts_of<GraspSetup>(problem);
}

std::string default_hand_file() { return data_file("dynamics/models/hand_25dof_contacts.yaml"); }

void add_hand_terms(TermRegistry& registry) {
  registry.add("hand_grasp", hand_grasp_term,
               "static grasp of an object: contacts on its surface, friction cones, equilibrium, torque limits "
               "(docs/hand.md)");
}

namespace {

/// The hand description `hand` (relative to the problem file; the shipped one when absent), checked
/// against the problem's model joint by joint: the grasp's posture q is the model's.
HandPtr load_grasp_hand(const TermContext& c, const YAML::Node& p, const Model& model) {
  const YamlReader& r = c.reader();
  std::string hand_path = default_hand_file();
  if (p["hand"]) {
    std::filesystem::path hp = r.str(p["hand"], "hand_grasp hand");
    if (hp.is_relative()) hp = std::filesystem::path(r.file()).parent_path() / hp;
    hand_path = hp.string();
  }
  const std::shared_ptr<const HandModel> hand = load_hand(hand_path);
  if (hand->nq() != model.nq)
    c.fail(p["hand"] ? p["hand"] : c.node(), fmt::format("the hand has {} joints, the problem's model {}", hand->nq(), model.nq));
  for (int j = 0; j < model.nq; ++j)
    if (hand->model().joints[j].name != model.joints[j].name)
      c.fail(c.node(), fmt::format("the hand's joint {} is '{}', the problem's model has '{}' (use the same model file)", j,
                                   hand->model().joints[j].name, model.joints[j].name));
  return hand;
}

/// A direction: three numbers, each of magnitude at most kMaxDirection (normalized by the caller).
Vec3 direction(const YamlReader& r, const YAML::Node& n, const std::string& what) {
  const Vec3 v = r.vector(n, what, 3, false, false);
  r.check_magnitude(n, v, what, kMaxDirection);
  return v;
}

/// A box's size and orientation: its x and y axes in the world (y is made orthogonal to x; z = x × y).
void read_box(const TermContext& c, const YAML::Node& on, GraspObject& obj) {
  const YamlReader& r = c.reader();
  for (const char* k : {"radius", "length", "axis"})
    if (on[k]) c.fail(on[k], fmt::format("object: a box takes 'size' (and 'x_axis', 'y_axis'), not '{}'", k));
  const Vec3 size = r.vector(r.require(on, "size", "hand_grasp object"), "box size [x, y, z] (m)", 3, false, false);
  if (size.minCoeff() <= 0) c.fail(on["size"], fmt::format("box size: expected three lengths > 0, got [{}, {}, {}]",
                                                           size.x(), size.y(), size.z()));
  r.check_magnitude(on["size"], size, "box size [x, y, z]", kMaxObjectSize, " m");
  obj.half_size = size / 2;
  const Vec3 ex = on["x_axis"] ? direction(r, on["x_axis"], "box x_axis") : Vec3::UnitX();
  Vec3 ey = on["y_axis"] ? direction(r, on["y_axis"], "box y_axis") : Vec3::UnitY();
  if (ex.norm() < 1e-9) c.fail(on["x_axis"], "box x_axis: expected a non-zero vector");
  const Vec3 ux = ex.normalized();
  ey -= ux * ux.dot(ey);
  if (ey.norm() < 1e-6) c.fail(on["y_axis"] ? on["y_axis"] : on, "box y_axis: expected a vector not parallel to x_axis");
  obj.rotation.col(0) = ux;
  obj.rotation.col(1) = ey.normalized();
  obj.rotation.col(2) = ux.cross(obj.rotation.col(1));
  obj.radius = obj.half_size.maxCoeff();  // only a scale (torque_scale) for a box
}

/// The radius of a sphere or a cylinder, which take none of a box's keys.
void read_radius(const TermContext& c, const YAML::Node& on, GraspObject& obj) {
  const YamlReader& r = c.reader();
  if (on["size"] || on["x_axis"] || on["y_axis"])
    c.fail(on["size"] ? on["size"] : (on["x_axis"] ? on["x_axis"] : on["y_axis"]),
           "object: 'size', 'x_axis' and 'y_axis' are for a box");
  obj.radius = r.number(r.require(on, "radius", "hand_grasp object"), "object radius (m)");
  if (obj.radius <= 0) c.fail(on["radius"], "object radius: expected > 0");
  if (obj.radius > kMaxObjectSize)
    c.fail(on["radius"], fmt::format("object radius: expected at most {:g} m, got {}", kMaxObjectSize, obj.radius));
}

/// A cylinder's length and axis (the z column of its rotation; default y); a sphere takes neither.
void read_length_and_axis(const TermContext& c, const YAML::Node& on, GraspObject& obj) {
  const YamlReader& r = c.reader();
  if (obj.shape == GraspObject::Shape::Cylinder) {
    obj.length = r.number(r.require(on, "length", "hand_grasp object"), "object length (m)");
    if (obj.length <= 0) c.fail(on["length"], "object length: expected > 0");
    if (obj.length > kMaxObjectSize)
      c.fail(on["length"], fmt::format("object length: expected at most {:g} m, got {}", kMaxObjectSize, obj.length));
    Vec3 a = on["axis"] ? direction(r, on["axis"], "object axis") : Vec3::UnitY();
    if (a.norm() < 1e-9) c.fail(on["axis"], "object axis: expected a non-zero vector");
    a.normalize();
    obj.rotation = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), a).toRotationMatrix();
  } else if (obj.shape == GraspObject::Shape::Sphere && (on["length"] || on["axis"])) {
    c.fail(on, "object: a sphere takes no 'length' or 'axis'");
  }
}

/// `object`: its shape and size, mass, position and orientation.
GraspObject read_grasp_object(const TermContext& c, const YAML::Node& p) {
  const YamlReader& r = c.reader();
  const YAML::Node on = c.require(p, "object");
  r.allow_keys(on, {"shape", "radius", "length", "size", "mass", "position", "axis", "x_axis", "y_axis"},
               "hand_grasp object");
  GraspObject obj;
  const std::string shape = r.str(r.require(on, "shape", "hand_grasp object"), "object shape");
  if (shape == "sphere") obj.shape = GraspObject::Shape::Sphere;
  else if (shape == "cylinder") obj.shape = GraspObject::Shape::Cylinder;
  else if (shape == "box") obj.shape = GraspObject::Shape::Box;
  else c.fail(on["shape"], fmt::format("object shape: expected sphere, cylinder or box, got '{}'", shape));
  if (obj.shape == GraspObject::Shape::Box) read_box(c, on, obj);
  else read_radius(c, on, obj);
  obj.mass = r.number(r.require(on, "mass", "hand_grasp object"), "object mass (kg)");
  if (obj.mass < 0) c.fail(on["mass"], "object mass: expected >= 0");
  if (obj.mass > kMaxObjectMass)
    c.fail(on["mass"], fmt::format("object mass: expected at most {:g} kg, got {}", kMaxObjectMass, obj.mass));
  obj.position = r.vector(r.require(on, "position", "hand_grasp object"), "object position (m)", 3, false, false);
  r.check_magnitude(on["position"], obj.position, "object position", kMaxObjectPosition, " m");
  read_length_and_axis(c, on, obj);
  return obj;
}

/// The grasp's hand contacts and, per contact, its box face (−1 on a sphere or cylinder).
struct GraspContacts {
  std::vector<int> contacts, faces;
};

/// `contacts`: names, or {contact: name, face: +x|-x|+y|-y|+z|-z} (a box needs the face of each); each
/// contact once, at least one.
GraspContacts read_grasp_contacts(const TermContext& c, const YAML::Node& p, const HandModel& hand, bool box) {
  const YamlReader& r = c.reader();
  const YAML::Node cn = c.require(p, "contacts");
  if (!cn.IsSequence()) c.fail(cn, "contacts: expected a list of hand contact names (or {contact, face} for a box)");
  GraspContacts gc;
  for (const YAML::Node& item : cn) {
    std::string name;
    int face = -1;
    if (item.IsMap()) {
      r.allow_keys(item, {"contact", "face"}, "hand_grasp contact");
      name = r.str(r.require(item, "contact", "hand_grasp contact"), "contact name");
      if (item["face"]) {
        if (!box) c.fail(item["face"], fmt::format("contacts: '{}': a face is only for a box object", name));
        const std::string fname = r.str(item["face"], "box face");
        face = box_face_index(fname);
        if (face < 0) c.fail(item["face"], fmt::format("contacts: '{}': face '{}': expected +x, -x, +y, -y, +z or -z", name, fname));
      }
    } else {
      name = r.str(item, "hand contact name");
    }
    if (box && face < 0)
      c.fail(item, fmt::format("contacts: '{}' on a box needs its face: {{contact: {}, face: +x}} (+x, -x, +y, -y, +z, -z)",
                               name, name));
    const int k = hand.contact_index(name);
    if (k < 0) c.fail(item, fmt::format("contacts: unknown hand contact '{}'", name));
    for (int e : gc.contacts)
      if (e == k) c.fail(item, fmt::format("contacts: '{}' listed twice", name));
    gc.contacts.push_back(k);
    gc.faces.push_back(face);
  }
  if (gc.contacts.empty()) c.fail(cn, "contacts: expected at least one hand contact point");
  return gc;
}

/// The grasp's remaining parameters, with their defaults (docs/hand.md).
struct GraspParameters {
  double friction = 0.5, max_normal_angle = 30.0, min_normal_force = 0.0;  // μ, degrees, N
  Eigen::Matrix<double, 6, 1> task_wrench = Eigen::Matrix<double, 6, 1>::Zero();
  std::string objective = "squares";
  bool clearance = true;
};

/// friction, max_normal_angle, min_normal_force, task_wrench, objective and clearance, each checked.
GraspParameters read_grasp_parameters(const TermContext& c, const YAML::Node& p) {
  const YamlReader& r = c.reader();
  GraspParameters gp;
  gp.friction = p["friction"] ? r.number(p["friction"], "friction") : 0.5;
  if (gp.friction <= 0) c.fail(p["friction"], "friction: expected mu > 0");
  if (gp.friction > kMaxFriction) c.fail(p["friction"], fmt::format("friction: expected mu <= {:g}, got {}", kMaxFriction, gp.friction));
  gp.max_normal_angle = p["max_normal_angle"] ? r.number(p["max_normal_angle"], "max_normal_angle (deg)") : 30.0;
  if (gp.max_normal_angle <= 0 || gp.max_normal_angle >= 90) c.fail(p["max_normal_angle"], "max_normal_angle: expected degrees in (0, 90)");
  // a negative minimum would let the hand pull on the object (f_n >= min_normal_force)
  gp.min_normal_force =
      p["min_normal_force"] ? r.number_in(p["min_normal_force"], "min_normal_force", 0.0, kMaxForce, " N") : 0.0;
  if (p["task_wrench"]) {
    const YAML::Node tw = p["task_wrench"];
    gp.task_wrench = r.vector(tw, "task_wrench [fx, fy, fz, mx, my, mz]", 6, false, false);
    for (int i = 0; i < 6; ++i) {
      const bool force = i < 3;
      const double limit = force ? kMaxForce : kMaxMoment;
      if (!(std::abs(gp.task_wrench[i]) <= limit))
        r.fail(tw[i], fmt::format("task_wrench {}: expected numbers in [-{:g}, {:g}] {}, got {}", force ? "force" : "moment",
                                  limit, limit, force ? "N" : "N m", gp.task_wrench[i]));
    }
  }
  gp.objective = p["objective"] ? r.str(p["objective"], "objective") : std::string("squares");
  if (gp.objective != "squares" && gp.objective != "minmax")
    c.fail(p["objective"], fmt::format("objective: expected squares or minmax, got '{}'", gp.objective));
  gp.clearance = p["clearance"] ? r.boolean(p["clearance"], "clearance") : true;
  return gp;
}

/// Where the grasp's terms go: the problem, the phase and node, and the posture q there.
struct GraspSite {
  ocp::OcpProblem& problem;
  int phase, node;
  ocp::Input q;
};

/// Per contact: its force F_c (a variable in the world frame, started as an equal share of the weight)
/// and the GraspContactTerm — on the surface, normals opposed within max_normal_angle, inside the
/// friction cone with f_n ≥ min_normal_force, within the surface's extent. Returns the inputs
/// [q; F_1; …; F_C] of the terms over all contacts.
std::vector<ocp::Input> add_contact_constraints(const std::string& term, const GraspSite& at, const HandPtr& hand,
                                                const GraspObject& obj, const GraspContacts& gc,
                                                const GraspParameters& gp, const Vec3& g, GraspSetup& setup) {
  ocp::OcpProblem& prob = at.problem;
  const double share = obj.mass * g.norm() / static_cast<double>(gc.contacts.size());
  std::vector<ocp::Input> all_in{at.q};
  for (size_t i = 0; i < gc.contacts.size(); ++i) {
    const int k = gc.contacts[i];
    const std::string nm = hand->contacts()[k].name;
    // start each force as an equal share of the weight, pushing upward-ish (the solver reorients it)
    const VecX guess = -share * g.normalized();
    const ocp::VariableId F = prob.add_variable(fmt::format("{}.F_{}", term, nm), 3, VecX::Constant(3, -kInf),
                                                VecX::Constant(3, kInf), guess);
    setup.forces.push_back(F);
    all_in.push_back(prob.variable(F));
    auto contact = std::make_shared<GraspContactTerm>(hand, k, obj, gp.friction, 1e-4, gc.faces[i]);
    const int m = contact->num_outputs();
    VecX lo(m), hi(m);
    lo.head<4>() << 0.0, -1.0, 0.0, gp.min_normal_force;
    hi.head<4>() << 0.0, -std::cos(gp.max_normal_angle * M_PI / 180.0), kInf, kInf;
    for (int e = 0; e < obj.num_extents(); ++e) lo[4 + e] = -obj.extent_limit(gc.faces[i], e), hi[4 + e] = -lo[4 + e];
    prob.add_constraint(fmt::format("{}: contact {}", term, nm), contact, {at.q, prob.variable(F)}, lo, hi, at.phase,
                        at.node);
  }
  return all_in;
}

/// The joint torques τ = Σ_c J_cᵀ F_c (Eq. 11) within every joint's limits, and the paper's injury
/// indicator τ_i/τ_max,i as the cost: Σ_i (τ_i/τ_max,i)² or, by the epigraph, max_i |τ_i|/τ_max,i.
void add_torque_limits_and_cost(const TermContext& c, const GraspSite& at, const Model& model, const HandPtr& hand,
                                const std::vector<int>& contacts, const std::vector<ocp::Input>& all_in,
                                const std::string& objective, double w) {
  ocp::OcpProblem& prob = at.problem;
  auto tau = std::make_shared<HandTorqueTerm>(hand, contacts);
  VecX tmin(model.nq), tmax(model.nq), wsq(model.nq), wp(model.nq), wm(model.nq);
  for (int j = 0; j < model.nq; ++j) {
    const Joint& jt = model.joints[j];
    if (!std::isfinite(jt.tau_min) || !std::isfinite(jt.tau_max) || jt.tau_min >= 0 || jt.tau_max <= 0)
      c.fail(c.node(), fmt::format("joint '{}' needs finite torque limits with tau_min < 0 < tau_max", jt.name));
    tmin[j] = jt.tau_min;
    tmax[j] = jt.tau_max;
    const double L = std::max(-jt.tau_min, jt.tau_max);
    wsq[j] = 1.0 / (L * L);
    wp[j] = 1.0 / jt.tau_max;
    wm[j] = 1.0 / -jt.tau_min;
  }
  prob.add_constraint(fmt::format("{}: torque limits", c.name()), tau, all_in, tmin, tmax, at.phase, at.node);
  if (objective == "squares") {
    prob.add_cost(fmt::format("{}: sum (tau/tau_max)^2", c.name()), std::make_shared<ocp::SumOfSquaresTerm>(tau, wsq),
                  all_in, w, -1, at.phase, at.node);
  } else {
    prob.add_minmax_epigraph(fmt::format("{}: max tau/tau_max", c.name()),
                             {{c.name(), tau, all_in, at.phase, at.node}}, wp, w, 1.0, wm);
  }
}

/// No penetration (φ ≥ 0): the hand's contacts outside the grasp and its fingertip markers (`*_tip`).
void add_clearance(const std::string& term, const GraspSite& at, const HandPtr& hand, const GraspObject& obj,
                   const std::vector<int>& contacts) {
  std::vector<ClearanceTerm::Point> pts;
  for (int k = 0; k < hand->num_contacts(); ++k)
    if (std::find(contacts.begin(), contacts.end(), k) == contacts.end())
      pts.push_back({hand->contacts()[k].joint, hand->contacts()[k].local, hand->contacts()[k].name});
  for (const NamedPoint& np : hand->model().points)
    if (np.kind == "marker" && np.name.size() > 4 && np.name.substr(np.name.size() - 4) == "_tip")
      pts.push_back({np.joint, np.position, np.name});
  if (!pts.empty())
    at.problem.add_constraint(fmt::format("{}: no penetration", term), std::make_shared<ClearanceTerm>(hand, pts, obj),
                              {at.q}, VecX::Zero(static_cast<int>(pts.size())),
                              VecX::Constant(static_cast<int>(pts.size()), kInf), at.phase, at.node);
}

}  // namespace

/// The `hand_grasp` term: see docs/hand.md ("Grasp problems"). Reads the hand, the object, the contacts
/// and the parameters, then adds the forces, the contact constraints, the object's equilibrium, the
/// torque limits and cost and the clearance at one node, and attaches the GraspSetup for the report.
void hand_grasp_term(const TermContext& c) {
  const YAML::Node p = c.parameters({"hand", "object", "contacts", "friction", "max_normal_angle", "task_wrench",
                                     "objective", "clearance", "min_normal_force"});
  const Model& model = c.require_model();
  const PhaseInfo& ph = c.phase();
  const HandPtr hand = load_grasp_hand(c, p, model);
  const GraspObject obj = read_grasp_object(c, p);
  const GraspContacts gc = read_grasp_contacts(c, p, *hand, obj.shape == GraspObject::Shape::Box);
  const GraspParameters gp = read_grasp_parameters(c, p);
  const double w = c.weight();
  const PhasePoint point = c.point(ph, c.where(Where{Where::Kind::Start}));
  if (!ph.body_state || point.node < 0) c.fail(c.node(), "hand_grasp needs a from_model B-spline phase and a node (e.g. where: start)");

  ocp::OcpProblem& prob = c.problem();
  const GraspSite at{prob, ph.id.index, point.node, prob.channel_at(ph.id, 0, point.node)};
  auto setup = std::make_shared<GraspSetup>();
  setup->hand = hand;
  setup->object = obj;
  setup->contacts = gc.contacts;
  setup->faces = gc.faces;
  setup->term_name = c.name();
  setup->friction = gp.friction;
  setup->task_wrench = gp.task_wrench;
  setup->phase = ph.id.index;
  setup->node = point.node;
  setup->objective = gp.objective;
  const Vec3 g = model.gravity.head<3>();
  const std::vector<ocp::Input> all_in = add_contact_constraints(c.name(), at, hand, obj, gc, gp, g, *setup);
  prob.add_constraint(fmt::format("{}: object equilibrium", c.name()),
                      std::make_shared<ObjectEquilibriumTerm>(hand, gc.contacts, obj, g, gp.task_wrench), all_in,
                      VecX::Zero(6), VecX::Zero(6), at.phase, at.node);
  add_torque_limits_and_cost(c, at, model, hand, gc.contacts, all_in, gp.objective, w);
  if (gp.clearance) add_clearance(c.name(), at, hand, obj, gc.contacts);
  c.attach<GraspSetup>(setup);
}

std::vector<ocp::TermSample> grasp_term_samples() {
  // random postures inside the limits and random contact forces; a sphere and a cylinder near the fingers
  std::vector<ocp::TermSample> s;
  using ocp::VecX;
  static const std::shared_ptr<const HandModel> hand = load_hand(default_hand_file());
  auto posture_and_forces = [](int nforces) {
    return [nforces](std::mt19937& rng) {
      VecX x(hand->nq() + 3 * nforces);
      for (int j = 0; j < hand->nq(); ++j)
        x[j] = std::uniform_real_distribution<double>(hand->model().joints[j].q_min, hand->model().joints[j].q_max)(rng);
      std::uniform_real_distribution<double> u(-3, 3);
      for (int i = 0; i < 3 * nforces; ++i) x[hand->nq() + i] = u(rng);
      return x;
    };
  };
  GraspObject sphere;
  sphere.position = Vec3(0.09, 0.01, -0.05);
  sphere.radius = 0.01;
  sphere.mass = 0.02;
  GraspObject cylinder = sphere;
  cylinder.shape = GraspObject::Shape::Cylinder;
  cylinder.length = 0.12;
  cylinder.rotation = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()).toRotationMatrix();
  const int tip = hand->contact_index("index_distal_contact"), thumb = hand->contact_index("thumb_distal_contact");
  const std::vector<int> two{thumb, tip};
  s.push_back({"hand_grasp_contact(sphere)", std::make_shared<GraspContactTerm>(hand, tip, sphere, 0.6, 1e-2),
               posture_and_forces(1)});
  s.push_back({"hand_grasp_contact(cylinder)", std::make_shared<GraspContactTerm>(hand, thumb, cylinder, 0.6, 1e-2),
               posture_and_forces(1)});
  s.push_back({"hand_object_equilibrium",
               std::make_shared<ObjectEquilibriumTerm>(hand, two, cylinder, Vec3(0, 0, -9.81),
                                                       Eigen::Matrix<double, 6, 1>::Constant(0.1)),
               posture_and_forces(2)});
  s.push_back({"hand_contact_torque", std::make_shared<HandTorqueTerm>(hand, two), posture_and_forces(2)});
  // a box turned about two axes, a few cm across: a contact on one face and the smooth clearance
  GraspObject box = sphere;
  box.shape = GraspObject::Shape::Box;
  box.half_size = Vec3(0.02, 0.015, 0.01);
  box.rotation = (Eigen::AngleAxisd(0.3, Vec3::UnitZ()) * Eigen::AngleAxisd(-0.2, Vec3::UnitX())).toRotationMatrix();
  box.smoothing = 5e-3;
  s.push_back({"hand_grasp_contact(box)", std::make_shared<GraspContactTerm>(hand, tip, box, 0.6, 1e-2, 5),
               posture_and_forces(1)});
  std::vector<ClearanceTerm::Point> pts;
  for (const auto& c : hand->contacts()) pts.push_back({c.joint, c.local, c.name});
  s.push_back({"hand_clearance", std::make_shared<ClearanceTerm>(hand, pts, sphere), posture_and_forces(0)});
  s.push_back({"hand_clearance(box)", std::make_shared<ClearanceTerm>(hand, pts, box), posture_and_forces(0)});
  return s;
}

}  // namespace predyn::hand
