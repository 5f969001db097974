// The packwave configuration: one typed struct per section, filled from TOML
// through the declared schema in config.cpp (see schema.hpp). Units are SI;
// lengths given "in diameters" are multiplied by material.diameter.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "config/schema.hpp"
#include "contact/hertz_mindlin.hpp"
#include "core/material.hpp"
#include "dynamics/equilibrium.hpp"
#include "io/state_file.hpp"

namespace packwave {

struct ContactConfig {
  double friction = 0.3;        ///< mu for loading (and procedures C, D) [-]
  double damping_ratio = 0.98;  ///< zeta [-]
  LeverArm lever_arm = LeverArm::ContactPoint;
};

struct IntegrationConfig {
  double dt_factor = 0.15;      ///< dt = dt_factor sqrt(m_min / K_N(F_max)) [-]
  double force_factor = 5.0;    ///< F_max / <F> used for the stiffest contact [-]
  double skin = 0.1;            ///< Verlet skin [diameters]
  double max_step_displacement = 0.05;  ///< blow-up guard [radii per step]
  /// Damping rate of grains that touch nothing, in units of 1 / t_i with the
  /// inertial time t_i = a sqrt(rho_s / P) at the target pressure [-].
  double free_grain_damping = 1.0;
  /// Damping rate of every grain, same units; a numerical accelerator (choice).
  double global_damping = 0.3;
};

struct CellConfig {
  double max_inertia_number = 1e-3;  ///< I_max [-]
  double mass_factor = 1.0;          ///< cell inertia / sample inertia [-]
  double damping_ratio = 1.0;        ///< fraction of critical damping of the cell [-]
};

struct PreparationConfig {
  std::int64_t grains = 500;
  std::int64_t seed = 1;
  double initial_solid_fraction = 0.45;  ///< Phi0 [-]
  double polydispersity = 0.0;           ///< relative radius spread [-]
  double pressure = 1e4;                 ///< P0 [Pa]
  double lubricated_friction = 0.02;     ///< mu0 of procedure B [-]
  std::int64_t max_steps = 3'000'000;
  std::int64_t check_interval = 200;
};

struct MixingConfig {
  double dilation = 1.005;       ///< lambda of procedure C [-]
  double velocity = 1.0;         ///< r.m.s. agitation velocity per component [m/s]
  double msd_target = 1.0;       ///< mean square displacement to reach [a^2]
  std::int64_t max_steps = 2'000'000;
  std::int64_t plateau_window = 100000;  ///< steps; 0 disables the plateau criterion
};

struct RunConfig {
  std::int64_t threads = 1;
  std::int64_t progress_interval = 2000;  ///< steps between progress reports
  std::int64_t checkpoint_interval = 100000;  ///< steps between checkpoints of long runs; 0: none
};

struct Config {
  Material material;
  ContactConfig contact;
  IntegrationConfig integration;
  CellConfig cell;
  EquilibriumTolerances equilibrium;
  PreparationConfig preparation;
  MixingConfig mixing;
  RunConfig run;
  StateValidation validation;

  /// The contact law the configuration describes.
  [[nodiscard]] HertzMindlinParams contact_law() const;
};

[[nodiscard]] const std::vector<SchemaField<Config>>& config_schema();
/// Parse a TOML document; throws InputErrors naming `source`.
[[nodiscard]] Config parse_config(const std::string& text, const std::string& source);
[[nodiscard]] Config load_config(const std::filesystem::path& path);
/// The commented default configuration (`packwave config --defaults`).
[[nodiscard]] std::string default_config_toml();
/// The TOML of the current values.
[[nodiscard]] std::string config_toml(const Config& config);

}  // namespace packwave
