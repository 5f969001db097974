// Dilation and mixing of procedure C (docs/physics.md, section 5; Agnolin & Roux,
// Phys. Rev. E 76, 061302 (2007), section II.B).
//
// An equilibrated A state is dilated: cell and coordinates are scaled by
// lambda = 1.005 (affinely), which opens every contact (overlaps at 10 kPa are
// ~1e-4 a, far below (lambda - 1) a). The grains are then mixed at constant
// volume "as by thermal agitation" (*choice*): random Maxwellian velocities of
// r.m.s. `velocity` per component, frictionless and perfectly elastic
// collisions (mu = 0, zeta = 0, no damping of any kind), for as long as it
// takes the mean square displacement to reach `msd_target` a^2 (default 1),
// within a step budget, or until it stops growing: at lambda = 1.005 the
// monodisperse mixture is caged (the MSD levels off near 0.1-0.25 a^2 for r.m.s.
// velocities from 1 to 20 m/s, measured on 500 grains), so the mixing also ends
// when the MSD grew by less than `plateau_growth` over the last
// `plateau_window` steps; the outcome says which criterion ended it. The time step is set for the hardest
// collision expected: Hertz impact at 4 times the r.m.s. relative speed.
// Nothing dissipates, so the outcome's total energy at the start and the end
// measures the integration error of that step (docs/model_choices.md, "Mixing
// of procedure C": +1e-4 at the default, +2e-3 to +8e-3 at twice the step).
// Without friction or damping the force pass runs the short elastic law
// (contact/hertz_mindlin.hpp, hertz_mindlin_elastic: the same forces, faster;
// docs/performance.md, "The elastic law"). The agitation's speed is part of the protocol: at twice the
// default the grains are softer than hard spheres and C comes out 0.0011 less
// dense (docs/performance.md, "Where the steps of B, C and D go").
#pragma once

#include <cstdint>
#include <functional>

#include "core/parameter.hpp"
#include "dynamics/simulation.hpp"
#include "protocols/protocol_params.hpp"

namespace packwave {

struct MixingOutcome {
  Index contacts_after_dilation = 0;  ///< touching pairs right after the dilation (0 expected)
  double msd = 0.0;                   ///< mean square displacement reached [a^2]
  bool reached = false;               ///< msd >= msd_target
  bool plateau = false;               ///< ended because the MSD levelled off
  long steps = 0;
  double time_step = 0.0;  ///< dt used for the mixing [s]
  /// Total energy (kinetic + elastic) at the start and at the end [J]: the
  /// collisions are elastic and nothing dissipates, so their relative change
  /// measures the integration error of the time step.
  double energy_start = 0.0, energy_end = 0.0;
  RunStatus status = RunStatus::Completed;
  std::string message;
};

/// Progress: simulation and current mean square displacement [a^2]; return false to stop.
using MixingProgress = std::function<bool(const Simulation&, double msd)>;

/// Dilate and mix `sim` in place. On return the cell is fixed, friction and
/// damping are off; the caller restores the loading parameters (session/setup.hpp).
MixingOutcome dilate_and_mix(Simulation& sim, const MixingParams& params,
                             const MixingProgress& progress = {});

}  // namespace packwave
