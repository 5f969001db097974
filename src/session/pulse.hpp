// The use case "send a pulse" (`packwave pulse`, `packwave.pulse`): the state
// checked for equilibrium, the pulse run and read (in the periodic sample,
// wave/pulse.hpp, docs/physics.md section 11; between the pistons of a
// laboratory sample, wave/piston_pulse.hpp, section 12), its document
// (pulse.json, made by report/) and, with an output directory, signals.csv,
// stresses.csv (periodic) or pistons.csv (the source and the detector) and
// pulse.json; and the pulses through
// every state of a path table (the study's pulse stage), resumed pulse by pulse.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "config/config.hpp"
#include "io/json.hpp"
#include "session/arguments.hpp"
#include "wave/piston_pulse.hpp"
#include "wave/pulse.hpp"
#include "wave/signal_analysis.hpp"

namespace packwave::session {

struct PulseRequest {
  PulseParams params;  ///< its `threads` is set from run.threads
  bool allow_unrelaxed = false;
  /// signals.csv, stresses.csv and pulse.json; empty: nothing written.
  std::filesystem::path output;
  /// The state's file, for messages and the document's "state"; may be empty.
  std::string state;
};

struct PulseResult {
  PulseRecord record;  ///< a periodic pulse's (wave/pulse.hpp)
  PulseAnalysis analysis;
  /// A pulse between pistons (wave/piston_pulse.hpp): set instead of `record`.
  std::optional<PistonPulseRecord> piston;
  PistonPulseAnalysis piston_analysis;
  /// pulse.json: pulse_json (report/reports.hpp) with wall_seconds,
  /// particle_steps, particle_steps_per_second, threads and the state.
  Json json;
  [[nodiscard]] PulseStatus status() const { return piston ? piston->status : record.status; }
  [[nodiscard]] const std::string& message() const { return piston ? piston->message : record.message; }
  [[nodiscard]] bool ok() const { return status() == PulseStatus::Ok; }
};

/// The pulse's parameters of the configuration's [pulse], for run.threads.
[[nodiscard]] PulseParams pulse_params(const Config& config);

/// Send the pulse through `state` (not changed: the pulse runs on copies).
/// InputError (nothing written) when the state is not in equilibrium (unless
/// allowed) or the sample is too short for the pulse.
[[nodiscard]] PulseResult pulse(const Simulation& state, const Config& config, const PulseRequest& request,
                                const std::function<bool(double fraction)>& progress = {},
                                ArgumentStyle style = ArgumentStyle::Python);

/// The pulses through every state of a path table (`packwave pulse
/// DIR/path.csv`): P and S through each row in equilibrium, each into
/// output/<state>_<wave>/ (a pulse whose pulse.json is there and ok is read,
/// not sent again), and output/pulses.csv, one row per row of the table
/// (speeds empty where the step was not in equilibrium or the pulse failed).
struct PathPulses {
  std::filesystem::path csv;  ///< output/pulses.csv
  int failed = 0;             ///< pulses that did not give a speed
};
struct PathPulseObserver {
  /// After a pulse sent (not one read back): its directory and result.
  std::function<void(const std::filesystem::path& dir, const PulseResult&)> sent;
  std::function<bool(double fraction)> progress;
};
[[nodiscard]] PathPulses pulse_path_table(const std::filesystem::path& table, const Config& config,
                                          const PulseRequest& request, const PathPulseObserver& observer = {},
                                          ArgumentStyle style = ArgumentStyle::Cli);

}  // namespace packwave::session
