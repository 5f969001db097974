// Static equilibrium criterion (docs/physics.md, section 4).
//
// A configuration is in equilibrium at pressure P when, with a the reference
// grain diameter,
//   every grain:   |F| < tol_force  a^2 P   and  |T| < tol_torque a^3 P,
//   each stress-controlled component: |sigma_aa - target_a| < tol_stress P,
//   kinetic energy per grain < tol_kinetic P a^3.
// Defaults 1e-4, 1e-4, 1e-4, 1e-8 (a *choice* following the papers' orders of
// magnitude). Residuals are reported normalised by these scales.
#pragma once

#include "core/parameter.hpp"
#include "dynamics/equilibrium_tolerances.hpp"
#include "dynamics/simulation.hpp"

namespace packwave {

struct EquilibriumResiduals {
  double force = 0.0;
  double torque = 0.0;
  double stress = 0.0;
  double kinetic = 0.0;
  [[nodiscard]] bool satisfied(const EquilibriumTolerances& t) const {
    return force < t.force && torque < t.torque && stress < t.stress && kinetic < t.kinetic;
  }
  /// The largest residual relative to its tolerance (1 = just at the bound).
  [[nodiscard]] double worst_ratio(const EquilibriumTolerances& t) const;
};

/// The pressure scale P of the criterion for a saved state: the largest
/// target of its stress-controlled axes (the one the procedure or path that
/// made it used: the axial stress of an oedometric state), else its pressure [Pa].
[[nodiscard]] double equilibrium_scale(const Simulation& sim);

/// Residuals of the current state, normalised with pressure scale P [Pa].
[[nodiscard]] EquilibriumResiduals equilibrium_residuals(const Simulation& sim, double pressure);

/// Its grains' part alone (force and torque; stress and kinetic left 0), for
/// callers that hold the cell otherwise (protocols/enthalpy_minimiser.hpp).
[[nodiscard]] EquilibriumResiduals grain_residuals(const Simulation& sim, double pressure);

}  // namespace packwave
