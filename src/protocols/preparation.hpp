// The preparation procedures A, B, C, D of docs/physics.md, section 5, from a granular
// gas to an equilibrium state at P0:
//   A  compression with mu = 0 (perfect lubrication);
//   B  compression with mu0 = 0.02 (imperfect lubrication);
//   C  an A state, dilated by lambda and mixed at constant volume (mixing.hpp),
//      then compressed with mu = 0.3 and viscous damping ("vibrated" dry grains);
//   D  compression with mu = 0.3 (direct frictional assembly).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/names.hpp"
#include "protocols/compression.hpp"
#include "protocols/enthalpy_minimiser.hpp"
#include "protocols/mixing.hpp"
#include "protocols/protocol_params.hpp"

namespace packwave {

struct PreparationPlan {
  Protocol protocol = Protocol::A;
  double lubricated_friction = 0.02;  ///< mu0 of B [-]
  double loading_friction = 0.3;      ///< mu of C, D and of every loaded state [-]
  double damping_ratio = 0.98;        ///< zeta of the compressions [-]
  StepSettings settings;              ///< time step, damping and compression at P0
  MixingParams mixing;
  EndGame end_game = EndGame::Minimise;  ///< of the frictionless assemblies
  MinimiserParams minimiser;
};

/// What one stage cost: force evaluations (a time step is one) and wall time.
struct StageCost {
  std::string stage;     ///< to_string(PreparationStage)
  long steps = 0;        ///< time steps of the dynamics
  long evaluations = 0;  ///< force evaluations, steps included
  double seconds = 0.0;  ///< wall time [s]
};

struct PreparationOutcome {
  bool equilibrium = false;
  long steps = 0;                  ///< all stages
  EquilibriumResiduals residuals;  ///< of the final stage
  RunStatus status = RunStatus::Completed;
  std::string message;
  std::string failed_stage;             ///< where it stopped, when not in equilibrium
  std::optional<MixingOutcome> mixing;  ///< for C
  /// Force evaluations of all stages of this call: one per time step, and the
  /// minimiser's.
  long force_evaluations = 0;
  std::optional<MinimiserOutcome> minimiser;  ///< when the end game minimised: at P0
  /// The minimisation at minimiser.preload x P0 before the one at P0 (when the
  /// preload is above 1 and this call ran it).
  std::optional<MinimiserOutcome> preload;
  double preload_pressure = 0.0;  ///< of `preload` [Pa]
  std::vector<StageCost> stages;  ///< in the order they ran
  /// Steps of this call's assembly until its controlled stresses first came
  /// within minimiser.handover_stress of P0 (the gas compressed to the target;
  /// what follows is the end game); -1: not reached in this call.
  long steps_to_pressure = -1;
};

/// Stages of a procedure: A, B, D have only the assembly; C has the assembly of
/// its A state, the dilation and mixing, and the final frictional compression.
/// A frictionless assembly with the minimising end game has more: the
/// minimisation (at minimiser.preload x P0; never checkpointed), the unloading
/// (the minimisation at P0 from the preloaded state at rest, which is
/// checkpointed as it starts, when the preload is above 1) and the settling, the
/// dynamics from rest that confirms the criterion (resumed without minimising).
enum class PreparationStage {
  Assembly = 0,
  Mixing = 1,
  FinalCompression = 2,
  Minimisation = 3,
  Settling = 4,
  Unloading = 5
};
/// The stages' names in summary.json, messages and checkpoints (io/checkpoint.hpp;
/// the values above are those of the checkpoints written before the names).
template <>
struct EnumNames<PreparationStage> {
  static constexpr std::string_view what = "preparation stage";
  static constexpr std::array table{std::pair{PreparationStage::Assembly, "assembly"},
                                    std::pair{PreparationStage::Mixing, "mixing"},
                                    std::pair{PreparationStage::FinalCompression, "final compression"},
                                    std::pair{PreparationStage::Minimisation, "minimisation"},
                                    std::pair{PreparationStage::Settling, "settling"},
                                    std::pair{PreparationStage::Unloading, "unloading"}};
};
/// The stage of a checkpoint's record (io/checkpoint.hpp): its name, or the
/// integer of the records of earlier versions. InputError naming `source` for
/// any other text, and for the minimisation, which is never checkpointed (the
/// unloading is, at its start).
[[nodiscard]] PreparationStage checkpoint_stage(const std::string& text, const std::string& source);

/// Where prepare_packing starts. `resumed`: `sim` is a checkpoint taken during
/// `stage` (a compression), which continues without resetting anything.
/// {Mixing, false}: `sim` is an equilibrated A state, C starts at its dilation.
struct PreparationStart {
  PreparationStage stage = PreparationStage::Assembly;
  bool resumed = false;
};

/// The assembly friction of a procedure (A: 0, B: mu0, C: 0 for its A stage, D: mu).
[[nodiscard]] double assembly_friction(const PreparationPlan& plan);

/// Progress of a preparation: the stage, the simulation, its residuals and the
/// force evaluations of this call so far (time steps and the minimiser's),
/// called at every equilibrium check (so a checkpoint taken here resumes on the
/// same chunking), every check_interval evaluations of the minimiser, and once
/// as the unloading starts, with the state at rest at the preload (the one
/// checkpoint of the minimising end game; the residuals those of the preload);
/// return false to stop.
using PreparationProgress =
    std::function<bool(PreparationStage, const Simulation&, const EquilibriumResiduals&, long evaluations)>;

/// Run the procedure on `sim` (at the start: a granular gas at rest, made with
/// the assembly friction).
PreparationOutcome prepare_packing(Simulation& sim, const PreparationPlan& plan,
                                   const PreparationProgress& progress = {}, PreparationStart start = {});

}  // namespace packwave
