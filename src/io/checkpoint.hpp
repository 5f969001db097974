// The checkpoint of a preparation: its state, with the record of where the
// procedure was (protocol, stage, step, first step of the procedure) kept in
// the state file's metadata (io/state_file.hpp), so that the two cannot
// disagree. `packwave prepare --resume` reads it; checkpoints written by
// earlier versions (a version-3 state beside a checkpoint.txt of the form
// "<protocol> <stage> <step> [<first step>]") are still read.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "dynamics/simulation.hpp"
#include "io/state_file.hpp"

namespace packwave {

struct PreparationCheckpoint {
  std::string protocol;  ///< "A" .. "D"
  int stage = 0;         ///< protocols/preparation.hpp PreparationStage: 0, 1, 2, 4 or 5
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
