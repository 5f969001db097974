// What the stiffness matrix (elasticity/stiffness.hpp) and the strain probes
// (elasticity/strain_probe.hpp) are asked to do, as values the configuration
// holds without the engine.
#pragma once

#include <algorithm>

namespace packwave {

struct StiffnessOptions {
  bool tangential = true;  ///< include K_T (Mindlin, no micro-slip)
  /// K_T of the contacts at the Coulomb bound (ContactView::sliding), as a
  /// fraction of theirs [-]. 1 (the paper's matrix): no contact slides in the
  /// infinitesimal response; 0: the sliding contacts give no tangential
  /// resistance at all, the softest response they allow (the lower bound of
  /// the pulse's speed, wave/pulse.hpp).
  double sliding_tangential = 1.0;
  bool geometric = true;  ///< include the geometric term of the normal forces
  /// A grain-block eigenvalue below this fraction of the block's largest one
  /// is a floppy mode [-].
  double floppy_tolerance = 1e-8;
  /// Relative residual |K x - b| / |b| of the solve above which the system is
  /// reported as ill-conditioned [-].
  double residual_tolerance = 1e-8;
  int threads = 1;                ///< threads of the factorisation (BLAS)
  double regularization = 1e-10;  ///< diagonal shift after a failed factorisation, x mean diagonal [-]
};

struct StrainProbeParams {
  double strain = 1e-6;           ///< amplitude of each probe [-]
  long ramp_steps = 200;          ///< steps over which the strain is applied
  double force_tolerance = 1e-7;  ///< relaxation bound on |F| / (a^2 P), |T| / (a^3 P) [-]
  long max_steps = 400000;        ///< step budget of each relaxation
  long check_interval = 100;      ///< steps between checks
  double friction = -1.0;         ///< mu during the probes (< 0: keep the state's); F_T reset when changed
  double global_damping = -1.0;   ///< damping rate during relaxation [1/s] (< 0: keep the state's)
  bool reversal = true;           ///< undo each strain and measure the stress left (irreversibility)
};

struct LinearProbeParams {
  StrainProbeParams probe;         ///< relaxation and friction; probe.strain as above
  double strain_factor = 1e-3;     ///< e / (<h>/a) when probe.strain is 0 [-]
  double reference_strain = 1e-6;  ///< amplitude at which probe.force_tolerance holds as given [-]
  double ratio = 4.0;              ///< the second amplitude is e / ratio [-]
  double linearity = 1e-2;         ///< bound on the relative difference of the two C [-]
  double reversibility = 5e-3;     ///< bound on the stress change a probe leaves when undone [-]
  int refinements = 2;             ///< further pairs, each `ratio` smaller, for a scaled amplitude [-]

  /// The probe at amplitude `strain`, its relaxation bound scaled with it
  /// (probe.force_tolerance times strain / reference_strain, capped at
  /// probe.force_tolerance; elasticity/strain_probe.hpp).
  [[nodiscard]] StrainProbeParams at(double strain) const {
    StrainProbeParams p = probe;
    p.strain = strain;
    p.force_tolerance = probe.force_tolerance * std::min(1.0, strain / reference_strain);
    return p;
  }
};

}  // namespace packwave
