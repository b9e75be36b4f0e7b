#pragma once
/// @file hand.hpp
/// Hand statics of the Santos paper ("Hand biomechanics", Eq. 9–16): contact loads → joint torques
/// and joint torques → contact forces, for a whole hand at once.
///
/// Conventions. Loads are world-frame forces F (N) and moments n (N m) that the hand APPLIES to the
/// object at a body point (the equal and opposite load acts on the hand). The static joint torques the
/// hand must produce to hold them (segment weights neglected, as in the paper) are the paper's Eq. 10–11
///   τ = Σ_k J_kᵀ F_k + J_ω,kᵀ n_k,    (J_k)_{:,i} = ω_i × (x_k − p_i)  for i an ancestor-or-self of link k,
/// so a grasp (forces along the outward palmar normals) needs positive flexion torques. A normal contact c
/// with outward unit normal n_c and magnitude f_c ≥ 0 gives the column b_c = J_cᵀ n_c of the contact map
/// B (nq × contacts): τ = B f.
///
/// Torques → forces (Eq. 12–16). Contact c sits on the link of joint j_c (its "pivot"). Because a load on a
/// link only reaches that link's joint and its ancestors, row j_c of τ = B f involves f_c and the forces of
/// contacts distal to it only: with one contact per link the rows {j_c} form a triangular system, solved
/// from the fingertips toward the wrist,
///   f_c = (τ_{j_c} − Σ_{d distal to c} B_{j_c d} f_d) / B_{j_c c}                    (Eq. 15, 16),
/// and the other rows (abduction joints) are checked: τ is exactly reproducible iff their residual is zero.
/// A pivot |B_{j_c c}| (a lever arm, m) below `lever_tolerance` is reported, never divided by.
/// For any other contact set (fewer or more unknowns, forces with tangential parts, full wrenches) see
/// ForceRecovery: a rank-revealing least-squares solve (SVD) or, for unilateral normal forces, a
/// non-negative least-squares solve, that reports the rank (singular postures, e.g. straight fingers
/// for a fingertip force) and whether the torques are exactly reproducible.

#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include "dynamics/data.hpp"
#include "dynamics/nonnegative_least_squares.hpp"

namespace predyn::hand {

/// A named contact point of the hand with its outward surface normal.
struct Contact {
  std::string name;             ///< the model's named point
  int joint = -1;               ///< the link (joint frame) carrying it
  Vec3 local = Vec3::Zero();    ///< position in the link frame, m
  Vec3 normal = Vec3::UnitZ();  ///< outward unit normal in the link frame
};

/// Immutable hand description: a body model, its joints grouped into fingers (the paper's τ^j, j = 1..5,
/// plus the wrist) and its contact points with normals. Keep it at a fixed address: workspaces hold
/// references to it.
class HandModel {
 public:
  /// Validates (std::invalid_argument naming the offender): every joint in exactly one finger, contact
  /// joints in range, normals of unit length (normalized when within 1e-6 of it).
  HandModel(Model model, std::vector<std::string> finger_names, std::vector<int> joint_finger,
            std::vector<Contact> contacts);

  const Model& model() const { return model_; }
  int nq() const { return model_.nq; }
  int num_contacts() const { return static_cast<int>(contacts_.size()); }
  const std::vector<std::string>& finger_names() const { return finger_names_; }
  int finger_of_joint(int j) const { return joint_finger_[j]; }
  int finger_of_contact(int c) const { return joint_finger_[contacts_[c].joint]; }
  const std::vector<Contact>& contacts() const { return contacts_; }
  /// Contacts ordered from distal to proximal (descending joint index; parents precede children).
  const std::vector<int>& distal_to_proximal() const { return distal_to_proximal_; }
  /// True when every contact is on a different link (the paper's triangular case).
  bool one_contact_per_link() const { return one_per_link_; }
  /// Setup-time lookups (−1 when absent).
  int contact_index(const std::string& name) const;
  int finger_index(const std::string& name) const;

 private:
  Model model_;
  std::vector<std::string> finger_names_;
  std::vector<int> joint_finger_;
  std::vector<Contact> contacts_;
  std::vector<int> distal_to_proximal_;
  bool one_per_link_ = true;
};

/// A load the hand applies at a body point (world frame).
struct Load {
  int joint = -1;
  Vec3 local = Vec3::Zero();
  Vec3 force = Vec3::Zero();   ///< N
  Vec3 moment = Vec3::Zero();  ///< N m
};

/// Outcome of the paper's distal-to-proximal recursion.
struct RecursionReport {
  bool singular = false;        ///< a pivot lever arm was below tolerance (its force is NaN)
  int singular_contact = -1;    ///< the first such contact
  double smallest_pivot = 0.0;  ///< min_c |B_{j_c c}|, m
  double residual_norm = 0.0;   ///< ‖τ − B f‖ over all joints, N m
  int worst_joint = -1;         ///< joint of the largest residual
  bool reproducible = false;    ///< residual ≤ tolerance · max(1, ‖τ‖)
};

struct StaticsOptions {
  double lever_tolerance = 1e-6;     ///< m: smaller pivots are singular
  double residual_tolerance = 1e-9;  ///< relative to max(1, ‖τ‖)
};

/// Preallocated workspace for one hand: set the posture once, then evaluate any number of load sets.
/// Nothing here allocates after construction.
class HandStatics {
 public:
  explicit HandStatics(const HandModel& hand, StaticsOptions options = {});

  /// Forward kinematics (positions) and the normal-contact map B at q.
  void set_posture(const VecX& q);
  const HandModel& hand() const { return hand_; }
  const Data& data() const { return data_; }
  const VecX& posture() const { return q_; }

  /// World position and outward unit normal of contact c at the current posture.
  Vec3 contact_position(int c) const;
  Vec3 contact_normal(int c) const;
  /// B = [J_1ᵀ n_1, …, J_Cᵀ n_C] (nq × contacts), exact zeros outside each contact's ancestor rows.
  const MatX& normal_map() const { return normal_map_; }

  /// Eq. 11: τ = Σ_k J_kᵀ F_k + J_ω,kᵀ n_k (tau is resized by the caller to nq; it is overwritten).
  void torques(const std::vector<Load>& loads, VecX& tau) const;
  /// τ = B f for normal contact magnitudes f (one per contact).
  void torques_of_normal_forces(const VecX& f, VecX& tau) const;

  /// Eq. 12–16: normal contact magnitudes f (one per contact) from τ by the distal-to-proximal
  /// recursion. Needs one contact per link (HandModel::one_contact_per_link, asserted).
  RecursionReport normal_forces_from_torques(const VecX& tau, VecX& f);

 private:
  const HandModel& hand_;
  StaticsOptions options_;
  Data data_;
  VecX q_;
  MatX normal_map_;
  VecX residual_;
};

/// How a contact's force is unknown in ForceRecovery.
enum class ContactModel {
  Normal,  ///< 1 unknown: magnitude along the outward normal (optionally ≥ 0)
  Force,   ///< 3 unknowns: world-frame force (normal and tangential parts)
  Wrench,  ///< 6 unknowns: world-frame force and moment
};

struct RecoveryContact {
  int joint = -1;
  Vec3 local = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();  ///< link frame (used by Normal)
  ContactModel model = ContactModel::Normal;
  std::string name;
};

struct RecoveryReport {
  int unknowns = 0;
  int rank = 0;             ///< numerical rank of the contact map
  bool determined = false;  ///< rank == unknowns: the forces are unique
  /// Extreme singular values of the contact map — exact from the SVD path or with exact_singular_values;
  /// otherwise those of the block path's pieces (finger blocks and the wrist block after elimination):
  /// σ_min is 0 (or the dropped value) exactly when the map is rank deficient, σ_max within a small factor.
  double sigma_max = 0.0, sigma_min = 0.0;
  bool sigma_exact = false;
  double residual_norm = 0.0;  ///< ‖τ − B x‖, N m
  int worst_joint = -1;
  bool reproducible = false;  ///< residual ≤ tolerance · max(1, ‖τ‖)
  bool nonnegative = false;   ///< solved by NNLS (normal magnitudes ≥ 0)
  int nnls_iterations = 0;
  bool nnls_converged = true;
};

struct RecoveryOptions {
  bool nonnegative = false;          ///< Normal unknowns ≥ 0 (needs every contact Normal)
  double rank_tolerance = 1e-9;      ///< σ_i ≤ tol · σ_max counts as zero (never divided by)
  double residual_tolerance = 1e-9;  ///< relative to max(1, ‖τ‖)
  int max_nnls_iterations = 200;
  /// The joints whose torques are matched (empty: all). The paper solves each finger on its own joints
  /// (τ^j); with the wrist rows included, a fingertip force along a straight finger is observable
  /// through the wrist torques, without them it is not.
  std::vector<int> joints;
  /// Least squares by the per-finger block elimination (see ForceRecovery) when the contact set allows it;
  /// false: one SVD of the whole map (the reference path; the tests compare both).
  bool finger_blocks = true;
  /// Also compute the exact extreme singular values of the whole map (one SVD, ~70 µs: for reports). Without
  /// it the block path reports the extremes of its blocks' singular values (see RecoveryReport).
  bool exact_singular_values = false;
};

/// Torques → forces for an arbitrary contact set. Least squares gives the minimum-norm solution when the
/// map is rank deficient (e.g. a fingertip force on a straight finger: the force along the finger produces
/// no torque), and the report says so. With `nonnegative`, the Lawson–Hanson active-set NNLS on the normal
/// magnitudes. All workspace preallocated; nothing allocates in solve().
///
/// Per-finger block elimination (the default when every contact's ancestors are its own finger's joints
/// and the root group's, e.g. the wrist): the fingers are independent chains below the wrist, so the map is
///   B = [blockdiag(B_f) ; W]  (finger rows; the nw wrist rows W = [W_f …, W_p] also see the palm's unknowns).
/// With each finger's SVD B_f = U_f Σ_f V_fᵀ and y_f = V_fᵀ x_f (orthogonal: norms are kept), the rows
/// become s_i y_i = c_i (c = U_rᵀ τ_f, i over the kept σ) plus the wrist rows C_r y_r + C_0 y_0 = τ_w, y_0 being
/// the finger null-space and palm coordinates. With C_0 = P Λ Qᵀ (rank d_0 ≤ nw) and P_D = I − P_r P_rᵀ,
///   y_r = argmin ‖S y_r − c‖² + ‖P_D (C_r y_r − τ_w)‖²  — (S² + C̃ᵀC̃) y_r = S c + C̃ᵀ τ̃, C̃ = P_D C_r, τ̃ = P_D τ_w,
/// solved by Woodbury with one nw × nw factorization (S² is diagonal), then y_0 = C_0⁺ (τ_w − C_r y_r).
/// That is the exact minimum-norm least-squares solution (rank = #kept σ + d_0), at the cost of small
/// small SVDs (≤ 8 rows × 24 unknowns per finger) instead of one of the whole map.
class ForceRecovery {
 public:
  ForceRecovery(const HandModel& hand, std::vector<RecoveryContact> contacts, RecoveryOptions options = {});
  int num_unknowns() const { return num_unknowns_; }
  const std::vector<RecoveryContact>& contacts() const { return contacts_; }
  /// Offset of contact i's unknowns in x.
  int offset(int i) const { return offsets_[i]; }
  /// The contact map B (nq × unknowns) at the statics' posture, and the solve. x sized num_unknowns().
  const MatX& contact_map(const HandStatics& statics);
  RecoveryReport solve(const HandStatics& statics, const VecX& tau, VecX& x);

 private:
  void solve_nnls(const VecX& tau, VecX& x, RecoveryReport& report);
  void setup_blocks();
  void solve_blocks(const VecX& tau, VecX& x, RecoveryReport& report);
  void solve_svd(const VecX& tau, VecX& x, RecoveryReport& report);
  void exact_sigmas(RecoveryReport& report);

  static constexpr int kMaxBlockRows = 8, kMaxBlockCols = 24, kMaxRootRows = 6;
  /// One finger's rows (its own joints) and unknowns, with its preallocated SVD.
  struct FingerBlock {
    std::vector<int> rows, cols;
    MatX B;
    Eigen::JacobiSVD<MatX> svd;  ///< sized by its first compute (setup), then allocation-free
    int rank = 0;
  };
  const HandModel& hand_;
  std::vector<RecoveryContact> contacts_;
  std::vector<int> offsets_;
  RecoveryOptions options_;
  int num_unknowns_ = 0;
  MatX map_;
  Eigen::JacobiSVD<MatX> svd_;
  VecX utb_, x_tmp_, residual_, row_mask_, tau_used_;
  // NNLS workspace
  MatX gram_;
  VecX btb_;
  NonnegativeLeastSquares nnls_;
  // block path workspace
  bool blocked_ = false;
  std::vector<FingerBlock> blocks_;
  std::vector<int> root_rows_, root_cols_;  ///< wrist joints; unknowns seen by the wrist rows only (palm)
  MatX Cr_, C0_;                            ///< nw × unknowns (leading columns used)
  VecX sr_, cr_, br_, yr_, y0_;
  // The wrist's nw × nw systems (nw ≤ kMaxRootRows). C_0 C_0ᵀ is decomposed by the same JacobiSVD<MatX>
  // as the blocks (symmetric PSD: U = its eigenvectors, σ = its eigenvalues, descending), which is
  // allocation-free once sized; a fixed-capacity SelfAdjointEigenSolver doubles this file's
  // compile time, and the dynamic one allocates in every compute.
  MatX gram0_, woodbury_;
  Eigen::JacobiSVD<MatX> gram0_svd_;
  Eigen::LDLT<MatX> ldlt0_;
  VecX tw_, e_, t_;
};

}  // namespace predyn::hand
