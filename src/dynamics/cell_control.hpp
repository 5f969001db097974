// Control of the periodic cell (docs/physics.md, section 3).
//
// The cell deforms with a velocity gradient L (dH/dt = L H). What drives it
// (CellDrive) is kept apart from how it responds (CellLaw):
//   - the drive says, per diagonal component, whether it is strain-controlled
//     (L_aa prescribed) or stress-controlled (sigma_aa driven to a target);
//     off-diagonal components are always prescribed (zero for isotropic work);
//   - the law is the damped equation of the stress axes and its parameters.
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
// (the effective-medium bulk modulus of docs/physics.md, section 9). The last
// factor switches the damping off while the sample is loose (a gas has no
// stiffness to oscillate against, and a damped cell would compress it more
// slowly the larger the cell, as 1 / l_a); it is full once the stress reaches
// the target. The strain rate is capped so that the inertia number never
// exceeds I_max:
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
//
// One step of the law is the pure function cell_velocity_gradient(): the
// stress of the last force pass, the cell and the law in, the new L out.
#pragma once

#include <array>

#include "core/material.hpp"
#include "core/names.hpp"
#include "core/parameter.hpp"
#include "core/types.hpp"
#include "geometry/periodic_cell.hpp"

namespace packwave {

enum class AxisControl { Strain, Stress };
/// The kinds of `packwave run --axis-control` and drive.mode of state files
/// (io/state_file.hpp).
template <>
struct EnumNames<AxisControl> {
  static constexpr std::string_view what = "cell control";
  static constexpr std::array table{std::pair{AxisControl::Strain, "strain"},
                                    std::pair{AxisControl::Stress, "stress"}};
};

/// What drives the cell: per axis, strain or stress control, and the targets.
struct CellDrive {
  std::array<AxisControl, 3> mode{AxisControl::Strain, AxisControl::Strain, AxisControl::Strain};
  Vec3 target_stress = Vec3::Zero();    ///< sigma_target for stress axes [Pa]
  Mat3 prescribed_rate = Mat3::Zero();  ///< L for strain axes and off-diagonals [1/s]

  /// Isotropic pressure control at P [Pa].
  static CellDrive isotropic_pressure(double pressure);
  /// Isotropic strain control at the rate L_aa = rate [1/s] on every axis.
  static CellDrive isotropic_strain_rate(double rate);
  /// Fixed cell (all strain rates zero).
  static CellDrive fixed() { return {}; }
  [[nodiscard]] bool any_stress_axis() const;
  /// Largest |target| over the stress axes [Pa] (0 without any).
  [[nodiscard]] double largest_target() const;
};

/// How the cell responds to its drive: the parameters of the law of the header.
struct CellLaw {
  double max_inertia_number = 1e-3;  ///< I_max [-]
  double mass_factor = 1.0;          ///< cell inertia / sample inertia [-]
  double damping_ratio = 1.0;        ///< damping of the volume changes, fraction of critical [-]
  /// Damping of the shape changes (the rates of the stress axes about their
  /// mean), as a fraction of the same critical damping [-]; see the header.
  double deviatoric_damping_ratio = 1.0;
  /// P_ref for the rate cap and the stiffness estimate [Pa]; 0: the largest |target|.
  double reference_pressure = 0.0;

  [[nodiscard]] double reference_pressure_for(const CellDrive& drive) const {
    return reference_pressure > 0.0 ? reference_pressure : drive.largest_target();
  }

  /// The declared parameters (core/parameter.hpp): [cell] of the configuration
  /// and the cell law of state files.
  template <class Self, class Visit>
  static void parameters(Self& law, Visit&& visit) {
    visit(law.max_inertia_number,
          ParameterSpec{"max_inertia_number", "-",
                        "cap I_max on the strain rate of the cell, eps_dot <= I_max sqrt(a P / m)", 0.0, 1.0,
                        true, false});
    visit(law.mass_factor,
          ParameterSpec{"mass_factor", "-", "inertia of the cell in units of the inertia of the sample", 0.0,
                        kNoBound, true, false});
    visit(law.damping_ratio,
          ParameterSpec{
              "damping_ratio", "-",
              "damping of the cell's changes of volume (the mean strain rate of its stress axes) as a "
              "fraction of critical",
              0.0, kNoBound, false, false});
    visit(law.deviatoric_damping_ratio,
          ParameterSpec{
              "deviatoric_damping_ratio", "-",
              "damping of the changes of shape of the cell (the stress axes' strain rates about their "
              "mean), as a fraction of the same critical damping, on compression paths and runs",
              0.0, kNoBound, false, false});
    visit(
        law.reference_pressure,
        ParameterSpec{"reference_pressure", "Pa",
                      "pressure that sets the rate cap and the stiffness estimate of the law; 0: the largest "
                      "stress target",
                      0.0, kNoBound, false, false});
  }
};

/// The drive and the law together: what a simulation's cell obeys.
struct CellControl {
  CellDrive drive;
  CellLaw law;
};

/// The scales of the law that depend only on the law, the drive and the
/// material (computed when one of them changes, not at every step).
struct CellLawScales {
  double rate_cap = 0.0;       ///< |L_aa| bound from I_max [1/s]
  double bulk_estimate = 0.0;  ///< B_est of the damping [Pa]
};
[[nodiscard]] CellLawScales cell_law_scales(const CellControl& control, const Material& material);

/// One step of the law of the header: the velocity gradient after a step of
/// dt [s], from the stress of the last force pass [Pa], the cell, the sample's
/// mass [kg] and the previous velocity gradient [1/s].
[[nodiscard]] Mat3 cell_velocity_gradient(const CellControl& control, const CellLawScales& scales,
                                          const Mat3& stress, const PeriodicCell& cell, double sample_mass,
                                          const Mat3& previous_rate, double dt);

/// Mean contact force expected at pressure P in a dense packing, pi a^2 P / (z Phi)
/// with z = 6 and Phi = 0.64 [N].
[[nodiscard]] double expected_mean_contact_force(const Material& material, double pressure);

/// EMT estimate of the bulk modulus at pressure P (see header) [Pa].
[[nodiscard]] double expected_bulk_modulus(const Material& material, double pressure);

}  // namespace packwave
