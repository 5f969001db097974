// The use case "make the laboratory's sample and take it through the
// laboratory's path" (`packwave laboratory`, `packwave.laboratory`;
// protocols/laboratory.hpp, docs/laboratory.md): the container filled as the
// configuration's [laboratory] section says, the preload cycle and the
// measured path under the top piston, a state and a profile per stress, the
// table of the path, checkpoints during the deposition and between stresses,
// and resume.
//
// The output directory holds (report/laboratory_report.hpp owns the formats):
//   deposited.pwstate       the sample as deposited, settled
//   step_NN.pwstate         the state at the end of step NN of the path
//   laboratory.csv          one row per step: stresses on the walls, K0,
//                           Phi whole and core, z* of the core, fabric, cost
//   profiles.csv            per step (0: as deposited) and slice: Phi, z, sigma_zz
//   summary.json            the sample, the deposition's cost, the rows
//   checkpoint.pwstate      where a stopped run resumes (removed at the end)
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "config/config.hpp"
#include "io/json.hpp"
#include "protocols/laboratory.hpp"

namespace packwave::session {

struct LaboratoryRequest {
  std::filesystem::path output;  ///< the directory (required)
  bool resume = false;           ///< continue from its checkpoint
  bool deposit_only = false;     ///< stop once the sample is deposited
};

struct LaboratoryEvent {
  std::string stage;  ///< "layer 2/4 pour", "sigma 1e+05 Pa", ...
  long step = 0;
  long grains = 0;
  double time = 0.0;          ///< physical time [s]
  double wall_seconds = 0.0;  ///< since the start of this call
  /// The whole run's steps as the plan expects them (expected_laboratory_steps,
  /// protocols/laboratory.hpp): a guide to how far `step` is, the path's share
  /// a mean per stress.
  long expected_steps = 0;
};

struct LaboratoryResult {
  bool completed = false;  ///< every step at equilibrium (or deposited, with deposit_only)
  bool stopped = false;    ///< by the observer: the checkpoint is kept
  std::string message;     ///< what failed
  Json json;               ///< summary.json
};

/// The plan of the configuration's [laboratory] with its contact law,
/// integration and tolerances (the study's cost uses it too).
[[nodiscard]] LaboratoryPlan laboratory_plan(const Config& config);

/// Throws InputError for a plan that cannot be made (the configuration's rules
/// say why) or a missing output.
[[nodiscard]] LaboratoryResult laboratory(const Config& config, const LaboratoryRequest& request,
                                          const std::function<bool(const LaboratoryEvent&)>& progress = {});

}  // namespace packwave::session
