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
#include "elasticity/stiffness.hpp"
#include "elasticity/strain_probe.hpp"
#include "io/state_file.hpp"
#include "protocols/mixing.hpp"
#include "protocols/preparation.hpp"
#include "protocols/pressure_path.hpp"
#include "wave/pulse.hpp"

namespace packwave {

struct ContactConfig {
  double friction = 0.3;        ///< mu for loading (and procedures C, D) [-]
  double damping_ratio = 0.98;  ///< zeta [-]
  LeverArm lever_arm = LeverArm::ContactPoint;
};

struct IntegrationConfig {
  double dt_factor = 0.15;              ///< dt = dt_factor sqrt(m_min / K_N(F_max)) [-]
  double force_factor = 5.0;            ///< F_max / <F> used for the stiffest contact [-]
  double skin = 0.1;                    ///< Verlet skin [diameters]
  double max_step_displacement = 0.05;  ///< blow-up guard [radii per step]
  /// Damping rate of grains that touch nothing, in units of 1 / t_i with the
  /// inertial time t_i = a sqrt(rho_s / P) at the target pressure [-].
  double free_grain_damping = 1.0;
  /// Damping rate of every grain, same units; a numerical accelerator (choice).
  double global_damping = 0.3;
};

/// [cell]: the library's cell law (paths and runs), and the damping of the
/// shape changes during the assemblies of the procedures (near jamming).
struct CellConfig {
  CellLaw law;
  double assembly_deviatoric_damping_ratio = 0.1;  ///< [-]
  /// Inertia number of the prescribed axial straining of a triaxial test [-]
  /// (eps_dot = I sqrt(a P / m), protocols/pressure_path.hpp).
  double strain_inertia_number = 1e-4;
  /// The law of the assemblies: `law` with the assembly damping of the shape changes.
  [[nodiscard]] CellLaw assembly_law() const {
    CellLaw l = law;
    l.deviatoric_damping_ratio = assembly_deviatoric_damping_ratio;
    return l;
  }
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
  /// How the frictionless assemblies end (protocols/preparation.hpp): by the
  /// minimiser at a preload of 10 P0 (issue 18; docs/performance.md, "The preload").
  EndGame end_game = EndGame::Minimise;
  /// Relative edge lengths of the cell of the gas (`packwave prepare --aspect`;
  /// protocols/granular_gas.hpp); not a key of the configuration file.
  Vec3 aspect = Vec3::Ones();
};

/// [mixing]: the library's MixingParams, with the configuration's default step
/// budget (its time-step factor and seed come from [integration] and
/// [preparation] in preparation_plan()).
inline MixingParams default_mixing() {
  MixingParams m;
  m.max_steps = 2'000'000;
  return m;
}

/// The probes of `packwave moduli --probe`: the amplitude scaled to the state
/// (probe.strain 0) unless given.
inline LinearProbeParams default_probes() {
  LinearProbeParams p;
  p.probe.strain = 0.0;
  return p;
}

/// [elasticity]: the library's stiffness options (its thread count comes from
/// [run]) and strain-probe parameters (friction from [contact]).
struct ElasticityConfig {
  StiffnessOptions stiffness;
  LinearProbeParams probe = default_probes();
};

/// `packwave study` (a configuration file with a [study] section).
struct StudyConfig {
  std::vector<std::string> procedures{"A", "B", "C", "D"};
  std::int64_t samples = 1;     ///< independent samples per procedure
  std::int64_t first_seed = 1;  ///< seeds first_seed, first_seed + 1, ...
  std::vector<double> pressures{1e4, 3.16227766016838e4, 1e5, 3.16227766016838e5, 1e6, 3.16227766016838e6,
                                1e7, 3.16227766016838e7, 1e8};  ///< [Pa]
  bool cycle = false;                                           ///< come back down the pressures
  /// The loading path of every sample: isotropic or oedometric (along z;
  /// study.pressures are then the axial stresses).
  Loading path = Loading::Isotropic;
  std::int64_t parallel = 0;          ///< samples run at once; 0: the number of cores
  std::vector<std::string> lab_data;  ///< overlay CSV files (columns source,sample,pressure,V_P,V_S)
  bool pulse = false;                 ///< P and S pulses through the first sample of each procedure
};

struct RunConfig {
  std::int64_t threads = 0;                   ///< 0: auto (dynamics/simulation.hpp, auto_threads)
  std::int64_t progress_interval = 2000;      ///< steps between progress reports
  std::int64_t checkpoint_interval = 100000;  ///< steps between checkpoints of long runs; 0: none
};

struct Config {
  Material material;
  ContactConfig contact;
  IntegrationConfig integration;
  CellConfig cell;
  EquilibriumTolerances equilibrium;
  PreparationConfig preparation;
  MixingParams mixing = default_mixing();
  MinimiserParams minimiser;
  ElasticityConfig elasticity;
  PulseParams pulse;
  StudyConfig study;
  RunConfig run;
  StateValidation validation;

  /// The contact law the configuration describes.
  [[nodiscard]] HertzMindlinParams contact_law() const;
};

[[nodiscard]] const std::vector<SchemaField<Config>>& config_schema();
/// Parse a TOML document; throws InputErrors naming `source`.
[[nodiscard]] Config parse_config(const std::string& text, const std::string& source);
/// The same, the keys of `text` applied on top of `base` (the others kept).
[[nodiscard]] Config parse_config(const std::string& text, const std::string& source, const Config& base);
[[nodiscard]] Config load_config(const std::filesystem::path& path);
/// The commented default configuration (`packwave config --defaults`).
[[nodiscard]] std::string default_config_toml();
/// The TOML of the current values.
[[nodiscard]] std::string config_toml(const Config& config);

}  // namespace packwave
