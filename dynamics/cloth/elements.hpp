#pragma once
/// @file elements.hpp
/// The garment's two energies, per element, with gradients and Newton Hessians (all fixed-size, no
/// heap). Both follow the paper's continuum-surface approach ("Clothing modeling and simulation"):
///
/// Membrane (constant-strain triangle, total Lagrangian, large displacements and rotations):
///   F = [x₁−x₀, x₂−x₀] D⁻¹ (3×2, D = pattern edge matrix), Green strain E = ½(FᵀF − I),
///   2nd Piola–Kirchhoff S = Q : E (orthotropic plane stress, material axes = warp/weft),
///   W = A₀ t ½ εᵀ Q ε,  ε = [E₁₁, E₂₂, 2E₁₂]  (Saint Venant–Kirchhoff; frame invariant).
///   ∂W/∂x_a = A₀ t F S g_a with F = Σ_a x_a g_aᵀ.
///   Hessian = material part A₀ t Bᵀ Q B (PSD) + geometric part A₀ t (g_aᵀ S₊ g_b) I₃, where S₊ is
///   S with negative principal values dropped, so the element Hessian is positive semi-definite and
///   exact whenever the element is in tension (the usual projected-Newton treatment of compression).
///
/// Bending (discrete-shell hinge energy on each interior edge, plate law):
///   W = (D/2) (θ − θ₀)² |ē|² / (Ā₁ + Ā₂),  D = Ē t³ / (12(1 − ν₁₂ν₂₁)),
///   θ the signed dihedral angle between the two triangles, barred quantities from the pattern.
///   The constant is calibrated so that a sheet of the structured meshes of mesh.hpp rolled to
///   curvature κ stores the plate energy ½ D κ² × area (ratio 0.975 at 40 cells, → 1 under
///   refinement, the same along warp and weft; hinge energies are mesh dependent in general).
///   Newton uses the Gauss–Newton Hessian 2k ∇θ ∇θᵀ (PSD).
///   A triangle squeezed flat has no normal, and ∇θ grows as 1/h (h its height over the hinge
///   edge): with the tension-field membrane's small compressive stiffness the pants' triangles
///   caught in a flexed knee collapsed (h ~ 10⁻¹² m by the gradient) and the residual reached 10⁸ N. So the
///   energy fades out with each triangle's height ratio q = (h/|e|)/(h̄/|ē|) (current over rest):
///   W = k d² φ(q_a) φ(q_b), φ a C¹ smoothstep from 0 at q ≤ q₀ to 1 at q ≥ q₁ (bending_fade_*), so
///   |∇W| stays bounded and W continuous where a triangle inverts. Unchanged for q ≥ q₁.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>

#include "dynamics/cloth/material.hpp"
#include "dynamics/cloth/mesh.hpp"

namespace predyn::cloth {

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;
using Mat32 = Eigen::Matrix<double, 3, 2>;

/// Precomputed rest data of one membrane triangle.
struct MembraneElement {
  Eigen::Matrix<double, 2, 3> shape_gradients;  ///< columns g₀, g₁, g₂ (1/m)
  double rest_area = 0.0;                       ///< A₀ (m²)
};

MembraneElement make_membrane_element(const Eigen::Matrix<double, 2, 3>& corner_uv);

/// Deformation gradient F (3×2) from the three corner positions.
Mat32 deformation_gradient(const MembraneElement& e, const Vec3& x0, const Vec3& x1, const Vec3& x2);

/// Green strain ε = [E₁₁, E₂₂, 2E₁₂] in the warp/weft axes.
Eigen::Vector3d green_strain(const Mat32& F);

/// Which positive semi-definite Newton Hessian the membrane element returns.
///  - tension_only: material part Bᵀ Q B + geometric part with the tensile part S₊ of S (exact in
///    tension; drops the compressive geometric stiffness entirely).
///  - projected: the exact element Hessian Bᵀ Q B + (g_aᵀ S g_b) I₃ with the full S, its negative
///    eigenvalues clamped to zero (9×9 eigen-decomposition per element): equal to the exact Hessian
///    wherever that is positive semi-definite, so Newton keeps its quadratic rate on compressed,
///    buckling regions that are still stable.
enum class MembraneHessian { tension_only,
                             projected };

/// The three states of a tension-field membrane.
enum class MembraneState { taut,
                           wrinkled,
                           slack };

/// Stress response of the membrane law at one Green strain ε (Voigt), per unit volume.
struct MembraneResponse {
  double energy_density = 0.0;                        ///< w (J/m³)
  Eigen::Vector3d stress = Eigen::Vector3d::Zero();   ///< S = ∂w/∂ε (Pa)
  Eigen::Matrix3d tangent = Eigen::Matrix3d::Zero();  ///< PSD Newton tangent (Pa)
  MembraneState state = MembraneState::taut;
  double wrinkle_strain = 0.0;  ///< the contraction the wrinkles take up (largest eigenvalue of P; 0 when taut)
};

/// Tension-field (wrinkling) relaxation of the Saint Venant–Kirchhoff plane-stress law.
///
/// Woven fabric buckles into wrinkles of a few millimetres under the slightest compression and so
/// shortens at almost no cost; a mesh of centimetre triangles cannot form those wrinkles and would
/// carry compression at the full membrane stiffness. The relaxed energy lets the material be longer
/// than the mid-surface by a wrinkling strain P ⪰ 0 chosen to minimize the energy:
///   w_rel(ε) = min_{P ⪰ 0} ½ (ε + p)ᵀ Q (ε + p),   p = Voigt(P) = w (c², s², 2cs) for P = w n nᵀ.
/// (Convex and C¹; its stress S_rel = Q(ε + p*) ⪰ 0 has no compressive principal value.)
///  - taut: S = Qε ⪰ 0, P = 0;
///  - slack: E ⪯ 0, P = −E, w = 0;
///  - wrinkled: P = w n nᵀ with n the wrinkle-crossing (shortening) direction that maximizes
///    (vᵀQε)²/(vᵀQv) with vᵀQε < 0, w = −vᵀQε/vᵀQv, S_rel uniaxial along n's normal. Found by a
///    12-point scan of the window of ψ = 2φ where vᵀQε < 0 (around the most compressive direction)
///    and Newton on the stationarity condition (golden section when Newton leaves the scan's bracket). Tangent: the exact Hessian of the relaxed energy,
///    Q − Qv vᵀQ / vᵀQv − g_εψ g_εψᵀ / g_ψψ, where the last term is the wrinkles turning with ε
///    (without it, at a fixed wrinkle direction, Newton takes twice the iterations on the sleeve).
/// A residual fraction r of the full law is kept in compression, w = w_rel + r (½εᵀQε − w_rel)
/// (the compressive stiffness of the wrinkles' own bending; r = 1 is Saint Venant–Kirchhoff).
///
/// wrinkle_angle (optional, in/out): ψ = 2φ of the last wrinkled evaluation of this element (or
/// kNoWrinkleAngle); Newton from it replaces the scan when it converges to a certified optimum, so
/// a simulation that keeps one per element rarely scans. The answer does not depend on it (to
/// Newton's convergence tolerance).
inline constexpr double kNoWrinkleAngle = std::numeric_limits<double>::quiet_NaN();
MembraneResponse membrane_response(const Eigen::Matrix3d& q, const Eigen::Vector3d& eps, double compression_stiffness,
                                   double* wrinkle_angle = nullptr);

/// Membrane energy (J); optional gradient (9) and PSD Hessian (9×9). q = material.plane_stress_stiffness();
/// compression_stiffness = material.compression_stiffness (1: Saint Venant–Kirchhoff; < 1: tension
/// field with that residual, see membrane_response).
double membrane_energy(const MembraneElement& e, const Eigen::Matrix3d& q, double thickness, const Vec3& x0,
                       const Vec3& x1, const Vec3& x2, Vec9* gradient, Mat9* hessian,
                       MembraneHessian kind = MembraneHessian::tension_only, double compression_stiffness = 1.0,
                       double* wrinkle_angle = nullptr);

/// One segment of a belt (a constant-tension cable, simulator.hpp's Belt): E = T |x_b − x_a|; optional
/// gradient (6, order a, b) = T (−u, u) and Hessian (T/ℓ)[H −H; −H H], H = I − uuᵀ (exact, PSD).
double belt_segment_energy(double tension, const Vec3& xa, const Vec3& xb, Eigen::Matrix<double, 6, 1>* gradient,
                           Eigen::Matrix<double, 6, 6>* hessian);

/// Height ratios q = (h/|e|)/(h̄/|ē|) between which a hinge fades out (this file's header): a
/// triangle flattened below 2 % of its rest height has all but lost its bending direction. Set
/// low so that only collapsing triangles fade: with 10 % the 2,160-node sleeve's last step does
/// not converge.
inline constexpr double bending_fade_start = 0.02;  ///< q₁: full bending energy at and above
inline constexpr double bending_fade_end = 0.005;   ///< q₀: none at and below

/// Precomputed rest data of one hinge.
struct BendingElement {
  double stiffness = 0.0;   ///< k = (D/2)|ē|²/(Ā₁+Ā₂) (J)
  double rest_angle = 0.0;  ///< θ₀ (0: flat fabric)
  /// |ē|²/(2Ā) of triangles a and b, i.e. |ē|/h̄: q = |n|/|e|² × this (n = the edge × the apex
  /// offset, |n| = 2A). 0 turns off that triangle's factor (φ = 1).
  double inverse_rest_aspect_a = 0.0, inverse_rest_aspect_b = 0.0;
};

/// k = (D/2)|ē|²/(Ā₁+Ā₂) from the plate stiffness D, the rest edge length² and the two rest
/// areas; with both areas the hinge fades where a triangle collapses (see bending_energy).
inline BendingElement make_bending_element(double plate_stiffness, double rest_edge_length2, double rest_area_a,
                                           double rest_area_b, double rest_angle = 0.0) {
  // a zero rest area (a pattern the mesh checks reject) gets no factor rather than an infinite one
  auto inverse_aspect = [&](double area) { return area > 0.0 ? rest_edge_length2 / (2.0 * area) : 0.0; };
  return {0.5 * plate_stiffness * rest_edge_length2 / (rest_area_a + rest_area_b), rest_angle, inverse_aspect(rest_area_a),
          inverse_aspect(rest_area_b)};
}

/// Signed dihedral angle at the hinge (e0, e1, a, b) of mesh.hpp's Hinge, and optionally its
/// gradient with respect to (x_e0, x_e1, x_a, x_b).
double dihedral_angle(const Vec3& xe0, const Vec3& xe1, const Vec3& xa, const Vec3& xb, Vec12* gradient);

/// Bending energy k d² φ(q_a) φ(q_b) (J) with d = θ − θ₀ wrapped into (−π, π], so that it is
/// continuous where the atan2 of dihedral_angle jumps by 2π (a fold closing flat), and faded out
/// where a triangle collapses (the header); optional gradient (12, order e0, e1, a, b) and
/// Gauss–Newton Hessian 2k φ_a φ_b ∇θ∇θᵀ.
double bending_energy(const BendingElement& e, const Vec3& xe0, const Vec3& xe1, const Vec3& xa, const Vec3& xb,
                      Vec12* gradient, Mat12* hessian);

}  // namespace predyn::cloth
