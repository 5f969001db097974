// The checkpoint of a preparation: its state, with the record of where the
// procedure was (protocol, stage, step, first step of the procedure) kept in
// the state file's metadata (io/state_file.hpp), so that the two cannot
// disagree. `packwave prepare --resume` reads it; checkpoints written by
// earlier versions (a version-3 state beside a checkpoint.txt of the form
// "<protocol> <stage> <step> [<first step>]") are still read.
// The stage is kept by its name (protocols/preparation.hpp, EnumNames of
// PreparationStage), which this module does not know: the record holds the
// text, and protocols' checkpoint_stage() reads it, the integers of the
// records written before the names included.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "dynamics/simulation.hpp"
#include "io/state_file.hpp"

namespace packwave {

struct PreparationCheckpoint {
  std::string protocol;  ///< "A" .. "D"
  std::string stage;     ///< the PreparationStage's name, or its integer in older records
  long step = 0;         ///< step counter of the state
  long first_step = -1;  ///< step counter when the procedure began (-1: unknown)
  /// Force evaluations of the procedure that were not time steps (the
  /// minimiser's) before the checkpoint.
  long evaluations = 0;
};

/// DIR/checkpoint.pwstate
[[nodiscard]] std::filesystem::path checkpoint_path(const std::filesystem::path& dir);

/// Atomic; the record goes into the state's metadata.
void save_checkpoint(const std::filesystem::path& dir, const Simulation& sim,
                     const PreparationCheckpoint& record);

/// The checkpoint of DIR, or nothing when there is none. Throws InputError
/// when it is damaged.
struct LoadedCheckpoint {
  Simulation sim;
  PreparationCheckpoint record;
};
[[nodiscard]] std::optional<LoadedCheckpoint> load_checkpoint(const std::filesystem::path& dir, int threads,
                                                              const StateValidation& validation);

/// Remove the checkpoint of DIR (after the procedure has finished).
void remove_checkpoint(const std::filesystem::path& dir);

}  // namespace packwave
