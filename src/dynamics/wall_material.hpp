// A wall's material and its contact with the grains, as a value without the
// engine (the configuration holds it: protocols/laboratory_params.hpp); the
// walls themselves are in dynamics/walls.hpp.
#pragma once

#include "core/parameter.hpp"

namespace packwave {

/// A wall's material and its contact with the grains. The defaults are the
/// container of the experiments, duralumin (aluminium alloy 2024-T3: E = 73.1
/// GPa, nu = 0.33, ASM Aerospace Specification Metals' data sheet; a *choice*,
/// docs/model_choices.md), with the grains' friction and damping.
struct WallMaterial {
  double young_modulus = 73.1e9;  ///< E_w [Pa]
  double poisson_ratio = 0.33;    ///< nu_w [-]
  double friction = 0.3;          ///< mu_w, grain-wall Coulomb coefficient [-]
  double damping_ratio = 0.98;    ///< zeta_w, fraction of critical damping of a grain-wall contact [-]

  template <class Self, class Visit>
  static void parameters(Self& m, Visit&& visit) {
    visit(m.young_modulus,
          ParameterSpec{"wall_young_modulus", "Pa",
                        "Young modulus E_w of the walls (duralumin 2024-T3: 73.1 GPa)", 0.0, kNoBound, true});
    visit(m.poisson_ratio,
          ParameterSpec{"wall_poisson_ratio", "-", "Poisson ratio nu_w of the walls (duralumin: 0.33)", -1.0,
                        0.5, true, true});
    visit(m.friction,
          ParameterSpec{"wall_friction", "-", "grain-wall friction coefficient mu_w", 0.0, kNoBound, false});
    visit(m.damping_ratio,
          ParameterSpec{"wall_damping_ratio", "-", "grain-wall normal damping, fraction zeta_w of critical",
                        0.0, kNoBound, false});
  }
};

}  // namespace packwave
