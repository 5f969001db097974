// The packwave configuration: one typed struct per section, filled from TOML
// through the declared schema in config.cpp (see schema.hpp). Units are SI;
// lengths given "in diameters" are multiplied by material.diameter.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

// What the configuration holds, and nothing of the engine that runs it: the
// library's parameter structs (their own light headers) and the contact law.
#include "contact/hertz_mindlin.hpp"
#include "core/material.hpp"
#include "core/types.hpp"
#include "dynamics/capillary_params.hpp"
#include "dynamics/cell_control.hpp"
#include "dynamics/equilibrium_tolerances.hpp"
#include "elasticity/elasticity_params.hpp"
#include "io/state_validation.hpp"
#include "protocols/laboratory_params.hpp"
#include "protocols/protocol_params.hpp"
#include "wave/pulse_params.hpp"

namespace packwave {

template <class Target>
struct SchemaField;

// Each section's struct lists its keys once (core/parameter.hpp): the schema,
// `packwave config --defaults` and the checks of the command line's and the
// Python package's overrides all read these lists.

struct ContactConfig {
  double friction = 0.3;        ///< mu for loading (and procedures C, D) [-]
  double damping_ratio = 0.98;  ///< zeta [-]
  LeverArm lever_arm = LeverArm::ContactPoint;
  TangentialUnloading tangential_unloading = TangentialUnloading::Rescaled;

  template <class Self, class Visit>
  static void parameters(Self& p, Visit&& visit) {
    visit(p.friction,
          ParameterSpec{"friction", "-", "Coulomb friction coefficient mu of loaded states", 0.0, 100.0});
    visit(p.damping_ratio,
          ParameterSpec{
              "damping_ratio", "-",
              "normal viscous damping zeta, as a fraction of the critical damping of the contact (choice)",
              0.0, 10.0});
    visit(p.lever_arm,
          ParameterSpec{
              "lever_arm", "-",
              "lever arm of the contact point: mid-overlap (objective under rigid rotations) or the radius"});
    visit(
        p.tangential_unloading,
        ParameterSpec{"tangential_unloading", "-",
                      "F_T where K_T decreases: rescaled by K_T(new) / K_T(old), the law (no energy created "
                      "on unloading), or kept, a diagnostic of what the rescaling does (docs/physics.md)"});
  }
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

  template <class Self, class Visit>
  static void parameters(Self& p, Visit&& visit) {
    visit(p.dt_factor,
          ParameterSpec{"dt_factor", "-",
                        "time step dt = dt_factor sqrt(m_min / K_N(F_max)); above 0.5 the damped "
                        "contact is unstable",
                        0.0, 0.5, true});
    visit(p.force_factor,
          ParameterSpec{"force_factor", "-",
                        "largest contact force expected, in units of the mean force at the target pressure",
                        1.0, 1e3});
    visit(p.skin, ParameterSpec{"skin", "diameters", "Verlet list skin", 0.0, 2.0, true});
    visit(p.max_step_displacement,
          ParameterSpec{"max_step_displacement", "radii",
                        "a grain moving farther than this in one step stops the run as unstable", 0.0, 1.0,
                        true});
    visit(p.free_grain_damping,
          ParameterSpec{"free_grain_damping", "-",
                        "viscous damping of grains with no contact (gas, rattlers), rate in units of 1/t_i, "
                        "t_i = a sqrt(rho_s/P); 0 disables (choice)",
                        0.0});
    visit(p.global_damping,
          ParameterSpec{
              "global_damping", "-",
              "viscous damping of every grain's fluctuating velocity and spin, rate in units of 1/t_i "
              "(numerical accelerator of the approach to rest; choice)",
              0.0});
  }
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

  template <class Self, class Visit>
  static void parameters(Self& p, Visit&& visit) {
    CellLaw::parameters(p.law, visit);
    visit(
        p.assembly_deviatoric_damping_ratio,
        ParameterSpec{"assembly_deviatoric_damping_ratio", "-",
                      "the same during the assemblies of the procedures (from the gas, and the final "
                      "compression of C), where the packing is near jamming and far softer in shear than in "
                      "compression",
                      0.0});
    visit(p.strain_inertia_number,
          ParameterSpec{
              "strain_inertia_number", "-",
              "inertia number of the axial straining of a triaxial test, eps_dot = I sqrt(a P / m) at "
              "the lateral pressure P; 1e-3 is not quasi-static for loose samples (docs/physics.md, "
              "section 10)",
              0.0, 1.0, true});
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

  template <class Self, class Visit>
  static void parameters(Self& p, Visit&& visit) {
    visit(p.grains, ParameterSpec{"grains", "-", "number of grains N", 2.0, 1e8});
    visit(p.seed, ParameterSpec{"seed", "-", "random seed of the initial gas", 0.0, 9.2e18});
    visit(p.initial_solid_fraction,
          ParameterSpec{"initial_solid_fraction", "-",
                        "solid fraction Phi0 of the initial granular gas (choice)", 0.0, 0.55, true});
    visit(p.polydispersity,
          ParameterSpec{"polydispersity", "-", "radii uniform in a/2 (1 +- p); 0 for equal beads", 0.0, 1.0,
                        false, true});
    visit(p.pressure, ParameterSpec{"pressure", "Pa", "assembly pressure P0", 0.0, kNoBound, true});
    visit(p.lubricated_friction,
          ParameterSpec{
              "lubricated_friction", "-",
              "friction mu0 of the assembly of procedure B (imperfect lubrication); A uses 0, C and D "
              "contact.friction",
              0.0, 100.0});
    visit(p.max_steps,
          ParameterSpec{"max_steps", "-", "step budget of the compression to equilibrium", 1.0, 1e15});
    visit(p.check_interval,
          ParameterSpec{"check_interval", "-", "steps between equilibrium checks", 1.0, 1e9});
    visit(p.end_game,
          ParameterSpec{
              "end_game", "-",
              "how a frictionless assembly (A, the A state of C) comes to rest once at the pressure: "
              "minimise (the enthalpy minimiser of [minimiser], by default L-BFGS from the gas at a "
              "preload of 10 P0, then unloading to P0; the dynamics from rest confirms the criterion) "
              "or dynamics (the damped dynamics alone); docs/performance.md, \"The preload\", compares "
              "their cost and states (choice)"});
  }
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

  template <class Self, class Visit>
  static void parameters(Self& p, Visit&& visit) {
    visit(p.stiffness.tangential,
          ParameterSpec{"tangential", "-", "include the tangential stiffness K_T in the stiffness matrix"});
    visit(p.stiffness.geometric,
          ParameterSpec{"geometric", "-",
                        "include the geometric term of the pre-existing normal forces (relative order h/a)"});
    visit(p.stiffness.floppy_tolerance,
          ParameterSpec{
              "floppy_tolerance", "-",
              "a grain's own stiffness eigenvalue below this fraction of its largest is a floppy mode", 0.0,
              1.0, true, true});
    visit(p.probe.probe.strain,
          ParameterSpec{
              "probe_strain", "-",
              "amplitude of the strain probes (packwave moduli --probe); 0: probe_strain_factor times "
              "the mean contact deflection h/a of the state",
              0.0, 1e-3});
    visit(p.probe.strain_factor,
          ParameterSpec{
              "probe_strain_factor", "-",
              "probe amplitude in units of the state's mean contact deflection h/a (when probe_strain "
              "is 0)",
              0.0, 1.0, true});
    visit(
        p.probe.linearity,
        ParameterSpec{"probe_linearity", "-",
                      "the probes at two amplitudes (a factor 4 apart) are linear when their C agree within "
                      "this",
                      0.0, 1.0, true});
    visit(
        p.probe.reversibility,
        ParameterSpec{"probe_reversibility", "-",
                      "the probes are elastic when each strain, undone, leaves at most this fraction of its "
                      "stress change (contacts sliding, rearrangements along unstable modes)",
                      0.0, 1.0, true});
    visit(
        p.probe.refinements,
        ParameterSpec{"probe_refinements", "-",
                      "when the scaled amplitude is not linear, the probes go down by the factor 4 this many "
                      "more times to find the elastic range",
                      0.0, 10.0});
    visit(p.probe.probe.force_tolerance,
          ParameterSpec{"probe_tolerance", "-",
                        "the probes relax until every net force is below this times a^2 P", 0.0, 1e-2, true});
  }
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
  /// P and S pulses through the first sample of each periodic procedure, and
  /// piston to piston through every laboratory sample (study/plan.hpp).
  bool pulse = false;

  /// The procedures a study runs: the periodic A-D, and the laboratory's
  /// walled samples E1 (poured in layers and tapped) and E2 (lubricated),
  /// made by `packwave laboratory` (study/plan.hpp).
  static std::vector<std::string> procedure_names() {
    std::vector<std::string> names = enum_names<Protocol>();
    names.insert(names.end(), {"E1", "E2"});
    return names;
  }
  /// The paths a study runs (study/plan.hpp runs pressures: not the triaxial test).
  static std::vector<std::string> path_names() {
    return {to_string(Loading::Isotropic), to_string(Loading::Oedometric)};
  }

  template <class Self, class Visit>
  static void parameters(Self& p, Visit&& visit) {
    visit(p.procedures,
          ParameterSpec{"procedures", "-",
                        "procedures of the study (C also prepares the A state of its seed; E1 and "
                        "E2 are the laboratory's samples of [laboratory])",
                        -kNoBound, kNoBound, false, false, &procedure_names});
    visit(p.samples, ParameterSpec{"samples", "-", "independent samples per procedure", 1.0, 1e6});
    visit(p.first_seed,
          ParameterSpec{"first_seed", "-", "seed of the first sample; the others follow", 0.0, 1e15});
    visit(p.pressures,
          ParameterSpec{"pressures", "Pa",
                        "pressures of the compression path, increasing (from the state prepared at "
                        "preparation.pressure)",
                        0.0, kNoBound, true});
    visit(p.path,
          ParameterSpec{"path", "-",
                        "loading path of every sample: isotropic (every axis at the pressure) or "
                        "oedometric (the axial stress along z at each of study.pressures, the lateral cell "
                        "lengths fixed; each sample also follows the isotropic path, the reference of the "
                        "report)",
                        -kNoBound, kNoBound, false, false, &path_names});
    visit(p.cycle, ParameterSpec{"cycle", "-", "also come back down the pressures (a cycle)"});
    visit(p.parallel,
          ParameterSpec{"parallel", "-", "samples run at once, one core each (0: the number of cores)", 0.0,
                        1024.0});
    visit(p.lab_data, ParameterSpec{"lab_data", "-",
                                    "laboratory or literature velocities to overlay: CSV files with columns "
                                    "source,sample,pressure,V_P,V_S (relative paths from the study file)"});
    visit(p.pulse,
          ParameterSpec{
              "pulse", "-",
              "also send P and S pulses (packwave pulse along z, the [pulse] parameters) through every "
              "state of the path of the first sample of each procedure: time-of-flight speeds beside the "
              "stiffness-matrix ones; through every sample of E1 and E2, piston to piston at every step "
              "of its path, at the laboratory's frequency and at pulse.wavelength (packwave pulse "
              "DIR/laboratory.csv)"});
  }
};

/// [capillary]: the liquid of wet packings (dynamics/capillary.hpp; off with
/// liquid_content = 0). The surface tension's default is that of a vegetable
/// triglyceride oil near room temperature (docs/physics.md, section 14: not a
/// measurement of the paper's trioleine, for which we found none).
struct CapillaryConfig {
  double liquid_content = 0.0;     ///< volume of liquid per volume of solid [-]
  double surface_tension = 0.032;  ///< gamma [N/m]
  double contact_angle = 0.0;      ///< theta [degrees]
  BridgeLaw law = BridgeLaw::Willett;

  template <class Self, class Visit>
  static void parameters(Self& p, Visit&& visit) {
    visit(p.liquid_content,
          ParameterSpec{"liquid_content", "-",
                        "volume of liquid per volume of solid on every grain (the paper's lubricated E2: "
                        "0.005); 0: dry. Up to the end of the pendular regime (docs/physics.md, section 14)",
                        0.0, kPendularLiquidContent});
    visit(
        p.surface_tension,
        ParameterSpec{"surface_tension", "N/m",
                      "surface tension of the liquid (default: a vegetable oil's; choice)", 0.0, 1.0, true});
    visit(p.contact_angle,
          ParameterSpec{"contact_angle", "degrees",
                        "contact angle of the liquid on the grains (0: it wets them, as trioleine wets "
                        "glass; choice)",
                        0.0, 90.0});
    visit(p.law, ParameterSpec{"law", "-",
                               "force of a bridge: Willett et al.'s closed form or their numerical fit "
                               "(contact/liquid_bridge.hpp)"});
  }
  /// The engine's parameters (the angle in radians).
  [[nodiscard]] CapillaryParams params() const;
};

struct RunConfig {
  std::int64_t threads = 0;                   ///< 0: auto (dynamics/simulation.hpp, auto_threads)
  std::int64_t progress_interval = 2000;      ///< steps between progress reports
  std::int64_t checkpoint_interval = 100000;  ///< steps between checkpoints of long runs; 0: none

  template <class Self, class Visit>
  static void parameters(Self& p, Visit&& visit) {
    visit(p.threads,
          ParameterSpec{"threads", "-",
                        "OpenMP threads; 0: auto, one per 2000 grains up to the processors (from a packing, "
                        "run, compress, pulse and prepare --from or --resume keep more than one only when a "
                        "trial at the start finds them faster)",
                        0.0, 1024.0});
    visit(p.progress_interval,
          ParameterSpec{"progress_interval", "-", "steps between progress reports", 1.0, 1e12});
    visit(p.checkpoint_interval,
          ParameterSpec{
              "checkpoint_interval", "-",
              "steps between checkpoints of prepare (DIR/checkpoint.pwstate, resumed by --resume); 0: none",
              0.0, 1e15});
  }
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
  LaboratoryParams laboratory;
  CapillaryConfig capillary;
  /// The keys the parsed documents set ("section.key"), the defaults' not:
  /// what a configuration asks for, as against what it leaves to the state
  /// it is applied to (session/setup.hpp, apply_capillary).
  std::vector<std::string> given;

  /// The contact law the configuration describes.
  [[nodiscard]] HertzMindlinParams contact_law() const;
};

/// The schema's fields (config/schema.hpp), one per key, from the
/// declarations; its users include config/schema.hpp, and only config.cpp
/// the parser (schema_impl.hpp, toml++).
[[nodiscard]] const std::vector<SchemaField<Config>>& config_schema();
/// Parse a TOML document; throws InputErrors naming `source`.
[[nodiscard]] Config parse_config(const std::string& text, const std::string& source);
/// The same, the keys of `text` applied on top of `base` (the others kept).
[[nodiscard]] Config parse_config(const std::string& text, const std::string& source, const Config& base);
[[nodiscard]] Config load_config(const std::filesystem::path& path);
/// What is wrong with `text` as a value of the key `key` (a number, or an
/// integer, within the range its declaration gives: config_schema()), in the
/// words of an option's message ("expects an integer in [2, 100000000], got
/// '1'"), or empty when it is a valid value. The command line's overrides of a
/// key (`--grains` of preparation.grains) and the Python package's arguments
/// are checked by this, so a bound is written once, in the declaration.
[[nodiscard]] std::string declared_value_error(const std::string& key, const std::string& text);

/// The commented default configuration (`packwave config --defaults`).
[[nodiscard]] std::string default_config_toml();
/// The TOML of the current values.
[[nodiscard]] std::string config_toml(const Config& config);

}  // namespace packwave
