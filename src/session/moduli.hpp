// The use case "elastic moduli of an equilibrium packing" (`packwave moduli`,
// `packwave.moduli`): the stiffness matrix (elasticity/stiffness.hpp), the
// velocities along the axes and the directions asked (Christoffel), the strain
// probes when asked (elasticity/strain_probe.hpp), the document (`moduli
// --json`) made by report/; of a laboratory sample, its piston's stiffness
// (elasticity/piston_stiffness.hpp).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "analysis/packing_stats.hpp"
#include "config/config.hpp"
#include "elasticity/christoffel.hpp"
#include "elasticity/piston_stiffness.hpp"
#include "elasticity/strain_probe.hpp"
#include "io/json.hpp"

namespace packwave::session {

struct ModuliRequest {
  std::vector<Vec3> directions;  ///< besides x, y, z (not normalised; not zero)
  bool probe = false;            ///< also the strain probes (slow)
  std::string state;             ///< the state's file, for messages; may be empty
};

struct ModuliResult {
  Moduli moduli;  ///< a periodic packing's
  /// A laboratory sample's (a piston and a floor): its piston's stiffness
  /// instead (elasticity/piston_stiffness.hpp); `moduli` is then unset.
  std::optional<PistonStiffness> piston;
  PackingStats stats;
  std::optional<LinearProbeResult> probe;  ///< when asked and the matrix was solved
  std::vector<WaveVelocities> velocities;  ///< x, y, z, then the directions
  Json json;                               ///< `packwave moduli --json` less the file
  /// 0, or 1 when the matrix could not be solved or the probes did not converge.
  [[nodiscard]] int exit_code() const;
};

/// The options are the configuration's `[elasticity]` (geometric, tangential,
/// probes). A state with a piston and a floor gets the piston's stiffness;
/// the strain probes and directions, the periodic cell's, are then InputError.
[[nodiscard]] ModuliResult moduli(const Simulation& sim, const Config& config, const ModuliRequest& request);

}  // namespace packwave::session
