#pragma once
/// @file material.hpp
/// Orthotropic woven-fabric material for thin membranes (plane stress), after the paper's section
/// "Clothing modeling and simulation": Young's moduli along warp (material axis u) and weft (axis v),
/// in-plane shear modulus, Poisson ratio, thickness t and density ρ. Membrane stiffness scales with t,
/// bending stiffness with t³ (Kirchhoff plate law), as the paper states for its thickness study.

#include <Eigen/Core>

namespace predyn::cloth {

struct FabricMaterial {
  double young_warp = 1.2e6;       ///< E₁ (Pa), along the pattern's u axis
  double young_weft = 1.2e6;       ///< E₂ (Pa), along the pattern's v axis
  double shear = 1.0e5;            ///< G₁₂ (Pa)
  double poisson_warp_weft = 0.3;  ///< ν₁₂ (strain in weft per strain in warp under warp load)
  double thickness = 1.0e-3;       ///< t (m)
  double density = 436.0;          ///< ρ (kg/m³)
  /// Bending stiffness multiplier (1 = plate law); lets tests switch bending off (0).
  double bending_scale = 1.0;
  /// Hinge rest angles from the initial mesh shape (true: a sewn tube is unstressed as a tube) or
  /// flat (false: the cut pattern's flat state).
  bool bending_rest_from_initial_shape = true;
  /// Fraction of the membrane's stiffness kept in compression: 1 = Saint Venant–Kirchhoff (the
  /// membrane resists compression fully); r < 1 = tension-field membrane that wrinkles instead,
  /// keeping r of the compressive stiffness (elements.hpp, membrane_response). In [0, 1].
  double compression_stiffness = 1.0;

  double poisson_weft_warp() const { return poisson_warp_weft * young_weft / young_warp; }

  /// Plane-stress stiffness Q (Voigt [E11, E22, 2E12] → [S11, S22, S12]), in Pa:
  /// Q11 = E₁/(1−ν₁₂ν₂₁), Q22 = E₂/(1−ν₁₂ν₂₁), Q12 = ν₁₂E₂/(1−ν₁₂ν₂₁), Q66 = G₁₂.
  Eigen::Matrix3d plane_stress_stiffness() const {
    const double d = 1.0 - poisson_warp_weft * poisson_weft_warp();
    Eigen::Matrix3d q = Eigen::Matrix3d::Zero();
    q(0, 0) = young_warp / d;
    q(1, 1) = young_weft / d;
    q(0, 1) = q(1, 0) = poisson_warp_weft * young_weft / d;
    q(2, 2) = shear;
    return q;
  }

  /// Plate bending stiffness D = Ē t³ / (12 (1 − ν₁₂ν₂₁)) with Ē = √(E₁E₂) (N·m), times bending_scale.
  double bending_stiffness() const;

  /// Mass per unit area ρ t (kg/m²).
  double areal_density() const { return density * thickness; }

  /// Throws std::invalid_argument naming the offending value when the material is not physical
  /// (non-positive moduli or thickness, negative density, Q not positive definite).
  void validate() const;
};

}  // namespace predyn::cloth
