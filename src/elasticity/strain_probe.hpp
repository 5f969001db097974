// Static moduli from strain probes in the dynamic simulation (docs/physics.md
// section 7, last item; Agnolin & Roux, Phys. Rev. E 76, 061304, section III):
// an independent check of the stiffness-matrix moduli.
//
// From an equilibrium state, the cell (held fixed) is strained by +e and by -e
// along each of the six Voigt components, through a prescribed velocity
// gradient over `ramp_steps` steps (the tangential springs see the affine
// motion only through velocities, so a jump of the cell would miss it); the
// grains then relax at fixed cell until every net force is below
// `force_tolerance a^2 P` (torques `a^3 P`). Column k of the static stiffness
// is the central difference
//     C_:k = -(sigma(+e_k) - sigma(-e_k)) / (e_k(+) - e_k(-)),
// stresses positive in compression, strains positive in extension, the
// applied strain read back from the cell matrix. The central difference
// removes the second-order (Hertz) non-linearity; what remains differs from
// the stiffness-matrix C by the pre-stress terms of the Cauchy stress, of
// relative order P / C, and by the residual forces.
#pragma once

#include <string>

#include "dynamics/simulation.hpp"
#include "elasticity/stiffness.hpp"

namespace packwave {

struct StrainProbeParams {
  double strain = 1e-6;           ///< amplitude of each probe [-]
  long ramp_steps = 200;          ///< steps over which the strain is applied
  double force_tolerance = 1e-7;  ///< relaxation bound on |F| / (a^2 P), |T| / (a^3 P) [-]
  long max_steps = 400000;        ///< step budget of each relaxation
  long check_interval = 100;      ///< steps between checks
  double friction = -1.0;         ///< mu during the probes (< 0: keep the state's); F_T reset when changed
  double global_damping = -1.0;   ///< damping rate during relaxation [1/s] (< 0: keep the state's)
};

struct StrainProbeResult {
  bool converged = false;         ///< every relaxation met the bound
  Mat6 stiffness = Mat6::Zero();  ///< static C [Pa]
  long steps = 0;                 ///< total steps of all relaxations
  double worst_force = 0.0;       ///< largest final |F| / (a^2 P) over the probes [-]
  std::string message;
};

[[nodiscard]] StrainProbeResult strain_probe_moduli(const Simulation& state,
                                                    const StrainProbeParams& params = {});

}  // namespace packwave
