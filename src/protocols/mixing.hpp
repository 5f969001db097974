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

namespace packwave {

struct MixingParams {
  double dilation = 1.005;       ///< lambda [-]
  double velocity = 1.0;         ///< r.m.s. velocity per component of the agitation [m/s]
  double msd_target = 1.0;       ///< mean square displacement to reach [a^2]
  long max_steps = 5'000'000;    ///< step budget of the mixing
  long check_interval = 500;     ///< steps between displacement updates
  long plateau_window = 100000;  ///< steps over which a levelled-off MSD ends the mixing; 0: never
  double plateau_growth = 0.02;  ///< relative MSD growth below which it has levelled off [-]
  double dt_factor = 0.15;       ///< as integration.dt_factor, for the collision stiffness [-]
  std::uint64_t seed = 1;

  /// The declared parameters (core/parameter.hpp): [mixing] of the configuration
  /// (dt_factor and seed come from [integration] and [preparation]).
  template <class Self, class Visit>
  static void parameters(Self& m, Visit&& visit) {
    visit(m.dilation,
          ParameterSpec{"dilation", "-",
                        "procedure C: factor lambda on the cell and the coordinates of the A state", 1.0, 1.5,
                        true, false});
    visit(m.velocity, ParameterSpec{"velocity", "m/s",
                                    "procedure C: r.m.s. velocity per component of the agitation (elastic "
                                    "frictionless collisions; choice)",
                                    0.0, kNoBound, true});
    visit(m.msd_target,
          ParameterSpec{"msd_target", "-",
                        "procedure C: mix until the mean square displacement reaches this, in a^2", 0.0,
                        kNoBound, true});
    visit(m.max_steps, ParameterSpec{"max_steps", "-", "procedure C: step budget of the mixing", 1.0, 1e15});
    visit(m.plateau_window, ParameterSpec{"plateau_window", "-",
                                          "procedure C: the mixing also ends when the MSD grew by less than "
                                          "plateau_growth over this many steps (0: never)",
                                          0.0, 1e15});
    visit(m.plateau_growth,
          ParameterSpec{"plateau_growth", "-",
                        "procedure C: relative growth of the MSD over plateau_window below which "
                        "it has levelled off",
                        0.0, 1.0, true});
  }
};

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
/// damping are off; the caller restores the loading parameters (see setup.hpp).
MixingOutcome dilate_and_mix(Simulation& sim, const MixingParams& params,
                             const MixingProgress& progress = {});

}  // namespace packwave
