#include "session/setup.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/errors.hpp"
#include "dynamics/time_step.hpp"
#include "io/atomic_file.hpp"
#include "io/lammps_data.hpp"
#include "io/state_file.hpp"
#include "protocols/granular_gas.hpp"

namespace packwave {

IntegrationParams integration_for(const Config& config, double min_radius, double max_pressure) {
  IntegrationParams ip;
  ip.time_step = stable_time_step(config.material, config.contact_law(), min_radius, max_pressure,
                                  config.integration.dt_factor, config.integration.force_factor);
  ip.skin = config.integration.skin * config.material.diameter;
  ip.max_step_displacement = config.integration.max_step_displacement;
  ip.free_grain_damping = config.integration.free_grain_damping / config.material.inertial_time(max_pressure);
  ip.global_damping = config.integration.global_damping / config.material.inertial_time(max_pressure);
  return ip;
}

Simulation make_gas_simulation(const Config& config, double friction) {
  const PreparationConfig& p = config.preparation;
  GasParams gp;
  gp.grains = static_cast<Index>(p.grains);
  gp.solid_fraction = p.initial_solid_fraction;
  gp.polydispersity = p.polydispersity;
  gp.seed = static_cast<std::uint64_t>(p.seed);
  gp.aspect = p.aspect;
  GranularGas gas = make_granular_gas(config.material, gp);
  const double r_min = *std::min_element(gas.radii.begin(), gas.radii.end());
  HertzMindlinParams law = config.contact_law();
  law.friction = friction;
  const CellControl control{CellDrive::isotropic_pressure(p.pressure), config.cell.assembly_law()};
  Simulation sim(config.material, law, gas.cell, Grains::make(config.material, gas.radii, gas.reduced),
                 integration_for(config, r_min, p.pressure), control, static_cast<int>(config.run.threads));
  apply_capillary(sim, config);
  return sim;
}

void apply_capillary(Simulation& sim, const Config& config, const std::string& source) {
  const CapillaryParams& has = sim.capillary();
  if (has.active()) {
    // A wet packing keeps its liquid: a key of [capillary] the configuration
    // sets to another value than the packing's is refused, not ignored (the
    // defaults of the keys it leaves out ask nothing).
    const CapillaryParams asked = config.capillary.params();
    const auto given = [&](const char* key) {
      return std::find(config.given.begin(), config.given.end(), std::string("capillary.") + key) !=
             config.given.end();
    };
    std::string differs;
    if (given("liquid_content") && asked.liquid_content != has.liquid_content)
      differs =
          fmt::format("liquid_content = {:g} is not its {:g}", asked.liquid_content, has.liquid_content);
    else if (given("surface_tension") && asked.bridge.surface_tension != has.bridge.surface_tension)
      differs = fmt::format("surface_tension = {:g} is not its {:g} N/m", asked.bridge.surface_tension,
                            has.bridge.surface_tension);
    else if (given("contact_angle") && asked.bridge.contact_angle != has.bridge.contact_angle)
      differs = fmt::format("contact_angle = {:g} is not its {:g} degrees", config.capillary.contact_angle,
                            has.bridge.contact_angle * 180.0 / std::numbers::pi);
    else if (given("law") && asked.bridge.law != has.bridge.law)
      differs = fmt::format("law = \"{}\" is not its \"{}\"", to_string(asked.bridge.law),
                            to_string(has.bridge.law));
    if (!differs.empty())
      throw InputError(fmt::format("{}: a wet packing keeps its liquid: [capillary] {} (leave the key out)",
                                   source, differs));
    return;
  }
  if (config.capillary.liquid_content > 0.0) {
    sim.set_capillary(config.capillary.params());
    sim.evaluate_forces();  // the bridges' forces and stress in the state's
  }
}

PreparationPlan preparation_plan(const Config& config, Protocol protocol) {
  const double p0 = config.preparation.pressure;
  const double r_min = 0.5 * config.material.diameter * (1.0 - config.preparation.polydispersity);
  PreparationPlan plan;
  plan.protocol = protocol;
  plan.lubricated_friction = config.preparation.lubricated_friction;
  plan.loading_friction = config.contact.friction;
  plan.damping_ratio = config.contact.damping_ratio;
  plan.settings = step_settings(config, r_min, p0);
  // The assemblies damp the shape changes of the cell less than the paths do
  // (docs/model_choices.md, stress control of the cell).
  plan.settings.compression.cell_law = config.cell.assembly_law();
  plan.mixing = config.mixing;
  plan.mixing.dt_factor = config.integration.dt_factor;
  plan.mixing.seed = static_cast<std::uint64_t>(config.preparation.seed);
  plan.end_game = config.preparation.end_game;
  plan.minimiser = config.minimiser;
  return plan;
}

StepSettings step_settings(const Config& config, double min_radius, double pressure) {
  const IntegrationParams ip = integration_for(config, min_radius, pressure);
  StepSettings st;
  st.time_step = ip.time_step;
  st.free_grain_damping = ip.free_grain_damping;
  st.global_damping = ip.global_damping;
  st.compression = compression_for(config, pressure);
  st.strain_rate = config.material.strain_rate_for_inertia(config.cell.strain_inertia_number, pressure);
  return st;
}

CompressionParams compression_for(const Config& config, double pressure) {
  CompressionParams cp;
  cp.pressure = pressure;
  cp.cell_law = config.cell.law;
  cp.tolerances = config.equilibrium;
  cp.max_steps = config.preparation.max_steps;
  cp.check_interval = config.preparation.check_interval;
  return cp;
}

namespace {

/// contact.tangential_unloading = "kept" switches a packing read from a file to
/// the diagnostic law (a packing made with it keeps it: state files hold it);
/// the default leaves the packing's own.
void apply_tangential_unloading(Simulation& sim, const Config& config) {
  if (config.contact.tangential_unloading != TangentialUnloading::Rescaled)
    sim.set_tangential_unloading(config.contact.tangential_unloading);
}

Simulation read_packing_unchecked(const std::filesystem::path& path, const Config& config, int threads,
                                  PackingFormat* format) {
  const std::string bytes = read_file(path);
  // By content, and by name: a .pwstate file that is not one is a damaged
  // state, not a LAMMPS file.
  if (input_format(path, bytes) == PackingFormat::State) {
    if (format) *format = PackingFormat::State;
    Simulation sim = decode_state(bytes, path.string(), threads, config.validation);
    apply_tangential_unloading(sim, config);
    apply_capillary(sim, config, path.string());
    return sim;
  }
  if (format) *format = PackingFormat::LammpsData;
  const LammpsPacking lp = parse_lammps_data(bytes, path.string());
  Material material = config.material;
  double dsum = 0.0;
  for (double r : lp.radius) dsum += 2.0 * r;
  material.diameter = dsum / double(lp.radius.size());
  material.density = lp.density.front();
  Config local = config;
  local.material = material;
  const double r_min = *std::min_element(lp.radius.begin(), lp.radius.end());
  Simulation sim(material, local.contact_law(), lp.cell, grains_from_lammps(lp),
                 integration_for(local, r_min, config.preparation.pressure), CellControl{}, threads);
  // A LAMMPS file has no time step of ours: the step is sized for the larger
  // of preparation.pressure and the packing's own (at 56 MPa, the step for
  // 10 kPa moved grains by more than max_step_displacement in four steps).
  if (const double p = sim.pressure(); p > config.preparation.pressure) {
    const IntegrationParams ip = integration_for(local, r_min, p);
    sim.set_time_step(ip.time_step);
    sim.set_free_grain_damping(ip.free_grain_damping);
    sim.set_global_damping(ip.global_damping);
  }
  validate_packing(sim, path.string(), config.validation);
  apply_capillary(sim, config, path.string());
  return sim;
}

}  // namespace

Simulation read_packing(const std::filesystem::path& path, const Config& config, int threads,
                        PackingFormat* format) {
  try {
    return read_packing_unchecked(path, config, threads, format);
  } catch (const InputError& e) {
    // Messages from deeper layers (e.g. a cell too narrow for the neighbour
    // search) do not know the file: name it.
    const std::string what = e.what();
    if (what.find(path.string()) != std::string::npos) throw;
    throw InputError(path.string() + ": " + what);
  }
}

void apply_path_friction(Simulation& sim, const Config& config) {
  if (sim.law().friction != config.contact.friction) sim.set_friction(config.contact.friction, true);
}

void prepare_pulse_state(Simulation& sim, const Config& config, bool allow_unrelaxed, const std::string& name,
                         const std::string& hint) {
  if (!allow_unrelaxed) {
    const double pressure = equilibrium_scale(sim);
    if (!(pressure > 0.0))
      throw InputError(
          fmt::format("{}: the packing carries no pressure ({:.3g} Pa); a pulse needs a loaded "
                      "sample ({})",
                      name, pressure, hint));
    const EquilibriumResiduals r = equilibrium_residuals(sim, pressure);
    if (!r.satisfied(config.equilibrium))
      throw InputError(fmt::format("{}: not in equilibrium (worst residual {:.3g} x its tolerance): {}", name,
                                   r.worst_ratio(config.equilibrium), hint));
  }
  apply_path_friction(sim, config);
}

StiffnessOptions stiffness_options(const Config& config) {
  StiffnessOptions o = config.elasticity.stiffness;
  o.threads = std::max(1, static_cast<int>(config.run.threads));  // auto: one BLAS thread
  return o;
}

LinearProbeParams probe_params(const Config& config) {
  LinearProbeParams p = config.elasticity.probe;
  p.probe.friction = config.contact.friction;
  return p;
}

}  // namespace packwave
