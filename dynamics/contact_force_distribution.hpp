#pragma once
/// @file contact_force_distribution.hpp
/// Ground forces that balance the unactuated joints: given a motion instant (q, q̇, q̈) and point
/// contacts with Coulomb friction, the forces inside the friction pyramids nearest to reference
/// forces that make the unactuated rows of the equations of motion (Eq. 1 with Σ Jᵀ F, the six
/// virtual joints of the pelvis) hold — or, where no such forces exist, that leave the smallest
/// remainder. The walk's forward-dynamics replay takes its forces from here (problems/walking/walk.cpp).

#include <vector>

#include "dynamics/data.hpp"
#include "dynamics/model.hpp"
#include "dynamics/nonnegative_least_squares.hpp"
#include "dynamics/points.hpp"

namespace predyn {

/// min ‖A F − b‖² + ε² ‖F − F_ref‖² over F_c = E β_c, β_c ≥ 0 for the loaded contacts (F_c = 0 for
/// the others), with b the unactuated rows of Eq. 1 at (q, q̇, q̈), A the unactuated rows of
/// [J_c₁ᵀ … J_cₘᵀ] and E the four edges (±μ, ±μ, 1) of the pyramid |F_x|, |F_y| ≤ μ F_z, so every
/// F_c is a non-negative combination of them (exactly the pyramid). Solved as non-negative least
/// squares. ε (default 1e-4) only picks among the balancing forces: the balance residual it leaves
/// is O(ε²) of the distance to F_ref.
class ContactForceDistribution {
 public:
  struct Contact {
    int joint = -1;
    Vec3 local = Vec3::Zero();
  };
  /// Throws std::invalid_argument on a contact joint out of range, μ ≤ 0 or ε ≤ 0.
  ContactForceDistribution(const Model& model, std::vector<Contact> contacts, double friction,
                           double regularization = 1e-4);
  int num_contacts() const { return static_cast<int>(contacts_.size()); }

  struct Result {
    double unbalanced = 0.0;  ///< largest |τ_u − (A F)_u| over the unactuated rows (N or N m)
    int worst_row = -1;       ///< the joint of it
    bool converged = true;    ///< the NNLS met its optimality conditions
  };
  /// `data` must hold the kinematics of q (e.g. after inverse_dynamics(model, data, q, q̇, q̈)) and
  /// `tau` the inverse-dynamics torques there; `loaded[c]` says whether contact c may push;
  /// `f_ref` and `f` are 3 × num_contacts() stacked (world frame, N). Allocation-free.
  Result solve(const Data& data, const VecX& tau, const std::vector<bool>& loaded, const VecX& f_ref, VecX& f);

 private:
  const Model& model_;
  std::vector<Contact> contacts_;
  std::vector<int> unactuated_;
  double eps_;
  Eigen::Matrix<double, 3, 4> edges_;
  PointJacobians pj_;
  MatX B_, gram_;
  VecX y_, g_, beta_;
  NonnegativeLeastSquares nnls_;
};

}  // namespace predyn
