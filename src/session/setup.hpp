// Assembling simulations from a configuration: the bridge between the typed
// configuration and the engine (its units to the engine's), used by the use
// cases of this module, the study's plan, the benchmarks and the tests.
#pragma once

#include <filesystem>

#include "config/config.hpp"
#include "dynamics/simulation.hpp"
#include "elasticity/stiffness.hpp"
#include "elasticity/strain_probe.hpp"
#include "io/packing_file.hpp"
#include "protocols/compression.hpp"
#include "protocols/preparation.hpp"
#include "protocols/pressure_path.hpp"

namespace packwave {

/// Integration parameters (time step for pressures up to max_pressure [Pa], skin).
[[nodiscard]] IntegrationParams integration_for(const Config& config, double min_radius, double max_pressure);

/// A fresh granular gas of `config.preparation`, at rest, as a simulation with
/// friction `friction`, under isotropic control at the assembly pressure.
[[nodiscard]] Simulation make_gas_simulation(const Config& config, double friction);

/// Wet a dry packing with the configuration's liquid ([capillary], when its
/// liquid_content is not 0), its forces and stress evaluated again with the
/// bridges; a packing that carries a liquid keeps its own, and a key of
/// [capillary] the configuration sets to another value is an InputError
/// naming `source` (the packing's file) and the key.
void apply_capillary(Simulation& sim, const Config& config, const std::string& source = "the packing");

/// The plan of procedure `protocol` with the parameters of the configuration.
[[nodiscard]] PreparationPlan preparation_plan(const Config& config, Protocol protocol);

/// Compression parameters of the configuration at pressure P [Pa].
[[nodiscard]] CompressionParams compression_for(const Config& config, double pressure);

/// Settings of a compression-path step at pressure P [Pa] (time step, damping, tolerances).
[[nodiscard]] StepSettings step_settings(const Config& config, double min_radius, double pressure);

/// Options of the stiffness matrix and of the strain probes ([elasticity]).
[[nodiscard]] StiffnessOptions stiffness_options(const Config& config);
[[nodiscard]] LinearProbeParams probe_params(const Config& config);

/// Before a loading path: the configured friction (mu = 0.3 by default).
/// Assemblies with less friction (A, B) then start every contact at F_T = 0
/// (docs/physics.md, sections 2 and 5); states that carry it are unchanged.
void apply_path_friction(Simulation& sim, const Config& config);

/// Before a pulse (wave/pulse.hpp): InputError naming `name` unless the state
/// carries a pressure and is in equilibrium at the scale its own procedure
/// used (equilibrium_scale), or `allow_unrelaxed`; then the friction of the
/// loading paths (apply_path_friction), which the stiffness matrix assumes.
/// `hint` ends the message (how to relax it, or to allow it).
void prepare_pulse_state(Simulation& sim, const Config& config, bool allow_unrelaxed, const std::string& name,
                         const std::string& hint);

/// A state file or a LAMMPS data file (io/packing_file.hpp). LAMMPS grains
/// take the configured elastic constants and friction; the reference diameter
/// becomes their mean diameter. Throws InputError naming the file.
[[nodiscard]] Simulation read_packing(const std::filesystem::path& path, const Config& config, int threads,
                                      PackingFormat* format = nullptr);

}  // namespace packwave
