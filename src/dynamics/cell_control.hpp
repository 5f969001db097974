// Control of the periodic cell (MODEL.md section 3).
//
// The cell deforms with a velocity gradient L (dH/dt = L H). Each diagonal
// component is either strain-controlled (L_aa prescribed) or stress-controlled;
// off-diagonal components are always prescribed (zero for the isotropic work).
//
// Stress-control law (a *choice*, documented in docs/model_choices.md): a damped
// Parrinello-Rahman-like equation for the strain rate eps_dot_a = L_aa,
//
//     M_a d(eps_dot_a)/dt = (sigma_aa - sigma_target_a) - M_a gamma_a eps_dot_a,
//
// stresses positive in compression, so a sample that pushes harder than the
// target makes the cell expand. The cell "mass" per unit area is
//     M_a = mass_factor * (grain mass / V) * l_a^2       [kg/m],
// l_a the length of cell vector a, so mass_factor = 1 gives the cell the inertia
// of the sample itself; the damping rate is a fraction of the critical one for
// the estimated stiffness of the packing at the reference pressure:
//     gamma_a = 2 damping_ratio sqrt(B_est / M_a) * clamp(sigma_aa / sigma_target_a, 0, 1),
//     B_est   = z Phi K_N(<F>) / (3 pi a),  <F> = pi a^2 P / (z Phi),  z = 6, Phi = 0.64
// (the effective-medium bulk modulus of MODEL.md section 9). The last factor
// switches the damping off while the sample is loose (a gas has no stiffness to
// oscillate against, and a damped cell would compress it more slowly the larger
// the cell, as 1 / l_a); it is full once the stress reaches the target. The strain rate is
// capped so that the inertia number never exceeds I_max:
//     |eps_dot_a| <= I_max sqrt(a P_ref / m).
// The damping term is integrated implicitly, so the law is stable for any gamma.
//
// The shape changes of the cell (each stress axis's rate minus the mean rate of
// the stress axes) may be damped with their own ratio, deviatoric_damping_ratio
// in place of damping_ratio in gamma_a, the mean rate keeping damping_ratio
// (with the mean of the axes' gamma): near jamming a packing is far softer in
// shear than in compression (G / B ~ 1e-2 for a frictionless assembly at 10 kPa),
// so a damping critical for B overdamps the shape changes by ~sqrt(B / G) and the
// last percent of stress anisotropy relaxes over tens of thousands of steps
// (docs/model_choices.md). Equal ratios give the per-axis law above exactly.
#pragma once

#include <array>

#include "core/material.hpp"
#include "core/types.hpp"

namespace packwave {

enum class AxisControl { Strain, Stress };

struct CellControl {
  std::array<AxisControl, 3> mode{AxisControl::Strain, AxisControl::Strain, AxisControl::Strain};
  Vec3 target_stress = Vec3::Zero();          ///< sigma_target for stress axes [Pa]
  Mat3 prescribed_rate = Mat3::Zero();        ///< L for strain axes and off-diagonals [1/s]
  double max_inertia_number = 1e-3;           ///< I_max [-]
  double mass_factor = 1.0;                   ///< cell inertia / sample inertia [-]
  double damping_ratio = 1.0;                 ///< fraction of critical damping of the cell [-]
  /// Damping of the shape changes (the rates of the stress axes about their
  /// mean), as a fraction of the same critical damping [-]; see the header.
  double deviatoric_damping_ratio = 1.0;
  double reference_pressure = 0.0;            ///< P_ref for the cap and the tuning [Pa]; 0: max |target|

  /// Isotropic pressure control at P [Pa].
  static CellControl isotropic_pressure(double pressure, double max_inertia_number = 1e-3);
  /// Fixed cell (all strain rates zero).
  static CellControl fixed() { return {}; }

  [[nodiscard]] bool any_stress_axis() const;
  [[nodiscard]] double effective_reference_pressure() const;
};

/// Mean contact force expected at pressure P in a dense packing, pi a^2 P / (z Phi)
/// with z = 6 and Phi = 0.64 [N].
[[nodiscard]] double expected_mean_contact_force(const Material& material, double pressure);

/// EMT estimate of the bulk modulus at pressure P (see header) [Pa].
[[nodiscard]] double expected_bulk_modulus(const Material& material, double pressure);

}  // namespace packwave
