// Compression to static equilibrium under an isotropic pressure
// (docs/physics.md, sections 4-5).
//
// The cell is put under isotropic stress control at the target pressure P with
// the strain rate capped by the inertia number I_max; the simulation advances in
// chunks of `check_interval` steps, and after each chunk the equilibrium
// residuals of docs/physics.md, section 4 are evaluated. The run ends when all of them
// are below their tolerances (equilibrium = true) or when the step budget is
// spent (equilibrium = false, with the residuals reached): a state is never
// reported as equilibrated unless the criterion holds.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "dynamics/equilibrium.hpp"
#include "dynamics/simulation.hpp"

namespace packwave {

struct CompressionParams {
  double pressure = 1e4;  ///< target isotropic pressure P [Pa]
  CellLaw cell_law;       ///< the cell's response (dynamics/cell_control.hpp)
  /// What drives the cell; empty: isotropic stress control at `pressure`
  /// (the stress scale of the equilibrium criterion in any case).
  std::optional<CellDrive> drive;
  EquilibriumTolerances tolerances;
  long max_steps = 2'000'000;  ///< step budget
  long check_interval = 200;   ///< steps between equilibrium checks
  /// Steps run before the first check: the settling of a minimised state
  /// (protocols/preparation.hpp), which must stay at rest to be in equilibrium.
  long settle_steps = 0;
};

/// What a compression at pressure P needs that depends on P: the time step, the
/// damping rates (their scales depend on P) and the compression parameters.
struct StepSettings {
  double time_step = 0.0;           ///< [s]
  double free_grain_damping = 0.0;  ///< [1/s]
  double global_damping = 0.0;      ///< [1/s]
  /// Rate of the prescribed straining of a triaxial step [1/s]; 0: the cell
  /// law's rate cap (protocols/pressure_path.hpp).
  double strain_rate = 0.0;
  CompressionParams compression;
};

struct CompressionOutcome {
  bool equilibrium = false;
  long steps = 0;
  EquilibriumResiduals residuals;
  RunStatus status = RunStatus::Completed;
  std::string message;
};

/// Progress callback: the simulation and its residuals after each check; return
/// false to stop (the outcome then says equilibrium = false).
using CompressionProgress = std::function<bool(const Simulation&, const EquilibriumResiduals&)>;

CompressionOutcome compress_to_equilibrium(Simulation& sim, const CompressionParams& params,
                                           const CompressionProgress& progress = {});

}  // namespace packwave
