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

#include "protocols/compression.hpp"
#include "protocols/mixing.hpp"

namespace packwave {

enum class Protocol { A, B, C, D };

[[nodiscard]] const char* protocol_name(Protocol p);
/// "A".."D"; throws InputError otherwise.
[[nodiscard]] Protocol parse_protocol(const std::string& name);

struct PreparationPlan {
  Protocol protocol = Protocol::A;
  double lubricated_friction = 0.02;  ///< mu0 of B [-]
  double loading_friction = 0.3;      ///< mu of C, D and of every loaded state [-]
  double damping_ratio = 0.98;        ///< zeta of the compressions [-]
  StepSettings settings;              ///< time step, damping and compression at P0
  MixingParams mixing;
};

struct PreparationOutcome {
  bool equilibrium = false;
  long steps = 0;                  ///< all stages
  EquilibriumResiduals residuals;  ///< of the final stage
  RunStatus status = RunStatus::Completed;
  std::string message;
  std::string failed_stage;             ///< where it stopped, when not in equilibrium
  std::optional<MixingOutcome> mixing;  ///< for C
};

/// Stages of a procedure: A, B, D have only the assembly; C has the assembly of
/// its A state, the dilation and mixing, and the final frictional compression.
enum class PreparationStage { Assembly = 0, Mixing = 1, FinalCompression = 2 };
[[nodiscard]] const char* stage_name(PreparationStage s);

/// Where prepare_packing starts. `resumed`: `sim` is a checkpoint taken during
/// `stage` (a compression), which continues without resetting anything.
/// {Mixing, false}: `sim` is an equilibrated A state, C starts at its dilation.
struct PreparationStart {
  PreparationStage stage = PreparationStage::Assembly;
  bool resumed = false;
};

/// The assembly friction of a procedure (A: 0, B: mu0, C: 0 for its A stage, D: mu).
[[nodiscard]] double assembly_friction(const PreparationPlan& plan);

/// Progress of a preparation: the stage, the simulation and its residuals
/// (called at every equilibrium check, so a checkpoint taken here resumes on
/// the same chunking); return false to stop.
using PreparationProgress =
    std::function<bool(PreparationStage, const Simulation&, const EquilibriumResiduals&)>;

/// Run the procedure on `sim` (at the start: a granular gas at rest, made with
/// the assembly friction).
PreparationOutcome prepare_packing(Simulation& sim, const PreparationPlan& plan,
                                   const PreparationProgress& progress = {}, PreparationStart start = {});

}  // namespace packwave
