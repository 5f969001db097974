// The use case "prepare a packing" (`packwave prepare`, `packwave.prepare`):
// a granular gas assembled by procedure A, B, C or D (protocols/preparation.hpp,
// docs/physics.md section 5), its threads chosen, checkpointed into the output
// directory and resumed from it, its summary (summary.json) made by report/.
// The CLI and the Python package only adapt it.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "analysis/packing_stats.hpp"
#include "config/config.hpp"
#include "io/json.hpp"
#include "protocols/preparation.hpp"
#include "session/arguments.hpp"

namespace packwave::session {

struct PrepareRequest {
  Protocol protocol = Protocol::A;
  /// Procedure C only: start from this equilibrated (frictionless) A state.
  std::filesystem::path from;
  /// Where state.pwstate, summary.json and the checkpoints go; empty: nothing
  /// is written (the state stays in memory) and there are no checkpoints.
  std::filesystem::path output;
  /// Continue from output/checkpoint.pwstate when there is one; a finished
  /// output (summary.json and the state) is then left as it is.
  bool resume = false;
};

/// Where a resumed preparation took up its checkpoint.
struct PrepareResume {
  PreparationStage stage = PreparationStage::Assembly;
  long step = 0;
};

/// One report of a running preparation (at each equilibrium check, or every
/// check_interval evaluations of the minimiser).
struct PrepareProgress {
  PreparationStage stage = PreparationStage::Assembly;
  bool minimising = false;         ///< the minimisation or the unloading: evaluations count, not steps
  long step = 0;                   ///< the simulation's step counter
  long evaluations = 0;            ///< force evaluations of this call (steps and the minimiser's)
  long minimiser_evaluations = 0;  ///< the minimiser's of this call
  double pressure = 0.0;           ///< [Pa]
  double phi = 0.0;
  double worst_residual = 0.0;  ///< the worst residual over its tolerance
  EquilibriumResiduals residuals;
  double steps_per_second = 0.0;  ///< over the last half second or more
};

struct PrepareObserver {
  /// Called once, before the run, when a checkpoint was taken up.
  std::function<void(const PrepareResume&)> resumed;
  /// Return false to stop (the state is then whole, at the step reached).
  std::function<bool(const PrepareProgress&)> progress;
};

struct PrepareResult {
  /// The output was already finished (resume): nothing ran, `sim` is empty.
  bool already_complete = false;
  std::optional<Simulation> sim;
  PreparationOutcome outcome;
  PackingStats stats;
  std::optional<PrepareResume> resumed;
  double assembly_friction = 0.0;  ///< of the procedure's first stage (A: 0, B: mu0, C: 0, D: mu)
  /// The --from packing was renumbered along a Morton curve (dynamics/grain_order.hpp).
  bool renumbered = false;
  double wall_seconds = 0.0;
  /// summary.json (report/reports.hpp), with "state" when it was written.
  Json summary;
  /// Empty when nothing was written: no output, or a run stopped by the
  /// observer (its checkpoints stay, and a resume continues from the last),
  /// or a state outside the model's domain.
  std::filesystem::path state_path;
  /// Why the prepared state is not kept: its mean overlap beyond
  /// validation.max_mean_overlap (config/domain.hpp; a loose state at a stress
  /// the dense estimate let in); summary.json says so, no state is written.
  std::string left_domain;
};

/// Run the preparation. InputError (nothing written) for a bad request: --from
/// with another procedure than C or with a frictional state, a checkpoint of
/// another procedure. The outcome (equilibrium or not, numerical trouble) is in
/// the result, never thrown.
[[nodiscard]] PrepareResult prepare(const Config& config, const PrepareRequest& request,
                                    const PrepareObserver& observer = {},
                                    ArgumentStyle style = ArgumentStyle::Python);

}  // namespace packwave::session
