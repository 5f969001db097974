// The tolerances of the static equilibrium criterion (docs/physics.md,
// section 4; the criterion itself: dynamics/equilibrium.hpp), a value type
// the configuration holds without the engine.
#pragma once

#include "core/parameter.hpp"

namespace packwave {

struct EquilibriumTolerances {
  double force = 1e-4;    ///< max |F| / (a^2 P) [-]
  double torque = 1e-4;   ///< max |T| / (a^3 P) [-]
  double stress = 1e-4;   ///< max |sigma_aa - target| / P over stress axes [-]
  double kinetic = 1e-8;  ///< kinetic energy per grain / (P a^3) [-]

  /// The declared parameters (core/parameter.hpp): [equilibrium] of the configuration.
  template <class Self, class Visit>
  static void parameters(Self& t, Visit&& visit) {
    visit(t.force, ParameterSpec{"force", "-", "tolerance on every grain's net force, in units of a^2 P", 0.0,
                                 kNoBound, true});
    visit(t.torque, ParameterSpec{"torque", "-", "tolerance on every grain's net torque, in units of a^3 P",
                                  0.0, kNoBound, true});
    visit(t.stress,
          ParameterSpec{"stress", "-", "tolerance on each controlled stress component, in units of P", 0.0,
                        kNoBound, true});
    visit(t.kinetic,
          ParameterSpec{"kinetic", "-", "tolerance on the kinetic energy per grain, in units of P a^3", 0.0,
                        kNoBound, true});
  }
};

}  // namespace packwave
