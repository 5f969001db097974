#include "config/config.hpp"

#include <type_traits>

#include "io/atomic_file.hpp"

namespace packwave {

namespace {

using Field = SchemaField<Config>;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Range {
  double min = -kInf;
  double max = kInf;
  bool min_exclusive = false;
  bool max_exclusive = false;
};
constexpr Range kPositive{0.0, kInf, true, false};
constexpr Range kNonNegative{0.0, kInf, false, false};

Field numeric(std::string key, ValueType type, std::string unit, std::string doc, Range r) {
  Field f;
  f.key = std::move(key);
  f.type = type;
  f.unit = std::move(unit);
  f.doc = std::move(doc);
  f.min = r.min;
  f.max = r.max;
  f.min_exclusive = r.min_exclusive;
  f.max_exclusive = r.max_exclusive;
  return f;
}

/// Binds a field to a Config member: `acc` maps a (const or mutable) Config
/// to the member, `slot` is the ConfigValue member of the field's type.
template <class Acc, class T>
Field bound(Field f, Acc acc, T ConfigValue::*slot) {
  f.set = [acc, slot](Config& c, const ConfigValue& v) { acc(c) = v.*slot; };
  f.get = [acc, slot](const Config& c) {
    ConfigValue v;
    v.*slot = acc(c);
    return v;
  };
  return f;
}

Field plain(std::string key, ValueType type, std::string doc, std::vector<std::string> choices = {}) {
  Field f;
  f.key = std::move(key);
  f.type = type;
  f.unit = "-";
  f.doc = std::move(doc);
  f.choices = std::move(choices);
  return f;
}

/// A real-valued field.
template <class Acc>
Field real(std::string key, std::string unit, std::string doc, Range r, Acc acc) {
  return bound(numeric(std::move(key), ValueType::Real, std::move(unit), std::move(doc), r), acc,
               &ConfigValue::real);
}

/// An integer field of any integral member type.
template <class Acc>
Field integer(std::string key, std::string unit, std::string doc, Range r, Acc acc) {
  Field f = numeric(std::move(key), ValueType::Integer, std::move(unit), std::move(doc), r);
  f.set = [acc](Config& c, const ConfigValue& v) {
    using T = std::remove_reference_t<decltype(acc(c))>;
    acc(c) = static_cast<T>(v.integer);
  };
  f.get = [acc](const Config& c) {
    ConfigValue v;
    v.integer = static_cast<std::int64_t>(acc(c));
    return v;
  };
  return f;
}

/// An array of numbers, each within the range.
template <class Acc>
Field real_list(std::string key, std::string unit, std::string doc, Range r, Acc acc) {
  return bound(numeric(std::move(key), ValueType::RealList, std::move(unit), std::move(doc), r), acc,
               &ConfigValue::reals);
}

/// An array of strings, each one of `choices` when not empty.
template <class Acc>
Field text_list(std::string key, std::string doc, std::vector<std::string> choices, Acc acc) {
  return bound(plain(std::move(key), ValueType::TextList, std::move(doc), std::move(choices)), acc,
               &ConfigValue::texts);
}

/// A choice among the names of an enum's table (core/names.hpp), or of the
/// enumerators `only` when given; the schema checks the name before `set`.
template <NamedEnum E, class Acc>
Field enumerated(std::string key, std::string doc, Acc acc, std::vector<E> only = {}) {
  std::vector<std::string> choices = enum_names<E>();
  if (!only.empty()) {
    choices.clear();
    for (E e : only) choices.emplace_back(to_string(e));
  }
  Field f = plain(std::move(key), ValueType::Choice, std::move(doc), std::move(choices));
  f.set = [acc](Config& c, const ConfigValue& v) { acc(c) = to_enum<E>(v.text); };
  f.get = [acc](const Config& c) {
    ConfigValue v;
    v.text = to_string(acc(c));
    return v;
  };
  return f;
}

/// A boolean field.
template <class Acc>
Field boolean(std::string key, std::string doc, Acc acc) {
  return bound(plain(std::move(key), ValueType::Boolean, std::move(doc)), acc, &ConfigValue::boolean);
}

/// The fields of a struct that declares its parameters (core/parameter.hpp),
/// as keys "section.name" of the struct `acc` maps a Config to.
template <class Struct, class Acc>
void add_declared(std::vector<Field>& schema, const std::string& section, Acc acc) {
  Struct defaults{};
  Struct::parameters(defaults, [&](auto& member, const ParameterSpec& spec) {
    using T = std::remove_cvref_t<decltype(member)>;
    const ValueType type = std::is_same_v<T, bool> ? ValueType::Boolean
                           : std::is_integral_v<T> ? ValueType::Integer
                                                   : ValueType::Real;
    Field f = numeric(section + "." + spec.name, type, spec.unit, spec.doc,
                      Range{spec.min, spec.max, spec.min_exclusive, spec.max_exclusive});
    const std::string name = spec.name;
    // Each accessor finds its member by name in the struct's own list.
    auto with_member = [acc, name](auto& config, auto&& use) {
      Struct::parameters(acc(config), [&](auto& m, const ParameterSpec& sp) {
        if (name == sp.name) use(m);
      });
    };
    f.set = [with_member](Config& c, const ConfigValue& v) {
      with_member(c, [&](auto& m) {
        using M = std::remove_cvref_t<decltype(m)>;
        if constexpr (std::is_same_v<M, bool>)
          m = v.boolean;
        else if constexpr (std::is_integral_v<M>)
          m = static_cast<M>(v.integer);
        else
          m = v.real;
      });
    };
    f.get = [with_member](const Config& c) {
      ConfigValue v;
      with_member(c, [&](const auto& m) {
        using M = std::remove_cvref_t<decltype(m)>;
        if constexpr (std::is_same_v<M, bool>)
          v.boolean = m;
        else if constexpr (std::is_integral_v<M>)
          v.integer = static_cast<std::int64_t>(m);
        else
          v.real = m;
      });
      return v;
    };
    schema.push_back(std::move(f));
  });
}

std::vector<Field> make_schema() {
  std::vector<Field> s;
  // [material]
  add_declared<Material>(
      s, "material", [](auto& c) -> auto& { return c.material; });
  // [contact]
  s.push_back(real(
      "contact.friction", "-", "Coulomb friction coefficient mu of loaded states", kNonNegative,
      [](auto& c) -> auto& { return c.contact.friction; }));
  s.push_back(real(
      "contact.damping_ratio", "-",
      "normal viscous damping zeta, as a fraction of the critical damping of the contact (choice)",
      Range{0.0, 10.0}, [](auto& c) -> auto& { return c.contact.damping_ratio; }));
  s.push_back(enumerated<LeverArm>(
      "contact.lever_arm",
      "lever arm of the contact point: mid-overlap (objective under rigid rotations) or the radius",
      [](auto& c) -> auto& { return c.contact.lever_arm; }));
  // [integration]
  s.push_back(real(
      "integration.dt_factor", "-",
      "time step dt = dt_factor sqrt(m_min / K_N(F_max)); above 0.5 the damped contact is unstable",
      Range{0.0, 0.5, true, false}, [](auto& c) -> auto& { return c.integration.dt_factor; }));
  s.push_back(real(
      "integration.force_factor", "-",
      "largest contact force expected, in units of the mean force at the target pressure", Range{1.0, 1e3},
      [](auto& c) -> auto& { return c.integration.force_factor; }));
  s.push_back(real(
      "integration.skin", "diameters", "Verlet list skin", Range{0.0, 2.0, true, false},
      [](auto& c) -> auto& { return c.integration.skin; }));
  s.push_back(real(
      "integration.max_step_displacement", "radii",
      "a grain moving farther than this in one step stops the run as unstable", Range{0.0, 1.0, true, false},
      [](auto& c) -> auto& { return c.integration.max_step_displacement; }));
  s.push_back(real(
      "integration.free_grain_damping", "-",
      "viscous damping of grains with no contact (gas, rattlers), rate in units of 1/t_i, "
      "t_i = a sqrt(rho_s/P); 0 disables (choice)",
      kNonNegative, [](auto& c) -> auto& { return c.integration.free_grain_damping; }));
  s.push_back(real(
      "integration.global_damping", "-",
      "viscous damping of every grain's fluctuating velocity and spin, rate in units of 1/t_i "
      "(numerical accelerator of the approach to rest; choice)",
      kNonNegative, [](auto& c) -> auto& { return c.integration.global_damping; }));
  // [cell]
  add_declared<CellLaw>(
      s, "cell", [](auto& c) -> auto& { return c.cell.law; });
  s.push_back(real(
      "cell.assembly_deviatoric_damping_ratio", "-",
      "the same during the assemblies of the procedures (from the gas, and the final compression of C), "
      "where the packing is near jamming and far softer in shear than in compression",
      kNonNegative, [](auto& c) -> auto& { return c.cell.assembly_deviatoric_damping_ratio; }));
  s.push_back(real(
      "cell.strain_inertia_number", "-",
      "inertia number of the axial straining of a triaxial test, eps_dot = I sqrt(a P / m) at the lateral "
      "pressure P; 1e-3 is not quasi-static for loose samples (docs/physics.md, section 10)",
      Range{0.0, 1.0, true, false}, [](auto& c) -> auto& { return c.cell.strain_inertia_number; }));
  // [equilibrium]
  add_declared<EquilibriumTolerances>(
      s, "equilibrium", [](auto& c) -> auto& { return c.equilibrium; });
  // [preparation]
  s.push_back(integer(
      "preparation.grains", "-", "number of grains N", Range{2.0, 1e8},
      [](auto& c) -> auto& { return c.preparation.grains; }));
  s.push_back(integer(
      "preparation.seed", "-", "random seed of the initial gas", Range{0.0, 9.2e18},
      [](auto& c) -> auto& { return c.preparation.seed; }));
  s.push_back(real(
      "preparation.initial_solid_fraction", "-", "solid fraction Phi0 of the initial granular gas (choice)",
      Range{0.0, 0.55, true, false}, [](auto& c) -> auto& { return c.preparation.initial_solid_fraction; }));
  s.push_back(real(
      "preparation.polydispersity", "-", "radii uniform in a/2 (1 +- p); 0 for equal beads",
      Range{0.0, 1.0, false, true}, [](auto& c) -> auto& { return c.preparation.polydispersity; }));
  s.push_back(real(
      "preparation.pressure", "Pa", "assembly pressure P0", kPositive,
      [](auto& c) -> auto& { return c.preparation.pressure; }));
  s.push_back(real(
      "preparation.lubricated_friction", "-",
      "friction mu0 of the assembly of procedure B (imperfect lubrication); A uses 0, C and D "
      "contact.friction",
      kNonNegative, [](auto& c) -> auto& { return c.preparation.lubricated_friction; }));
  s.push_back(integer(
      "preparation.max_steps", "-", "step budget of the compression to equilibrium", Range{1.0, 1e15},
      [](auto& c) -> auto& { return c.preparation.max_steps; }));
  s.push_back(integer(
      "preparation.check_interval", "-", "steps between equilibrium checks", Range{1.0, 1e9},
      [](auto& c) -> auto& { return c.preparation.check_interval; }));
  s.push_back(enumerated<EndGame>(
      "preparation.end_game",
      "how a frictionless assembly (A, the A state of C) comes to rest once at the pressure: minimise "
      "(the enthalpy minimiser of [minimiser], by default L-BFGS from the gas at a preload of 10 P0, "
      "then unloading to P0; the dynamics from rest confirms the criterion) or dynamics (the damped "
      "dynamics alone, the default before December 2026); at 4000 grains the minimiser takes 4-11 "
      "times fewer force evaluations and ends within the scatter of the dynamics' states "
      "(docs/performance.md, The preload; choice)",
      [](auto& c) -> auto& { return c.preparation.end_game; }));
  // [minimiser]
  s.push_back(enumerated<MinimiserMethod>(
      "minimiser.method",
      "the enthalpy minimiser of the frictionless end game: lbfgs (limited-memory BFGS with a "
      "backtracking line search) or fire (FIRE 2.0 with the cell's stretches; choice)",
      [](auto& c) -> auto& { return c.minimiser.method; }));
  add_declared<MinimiserParams>(
      s, "minimiser", [](auto& c) -> auto& { return c.minimiser; });
  // [mixing]
  add_declared<MixingParams>(
      s, "mixing", [](auto& c) -> auto& { return c.mixing; });
  // [elasticity]
  s.push_back(boolean(
      "elasticity.tangential", "include the tangential stiffness K_T in the stiffness matrix",
      [](auto& c) -> auto& { return c.elasticity.stiffness.tangential; }));
  s.push_back(boolean(
      "elasticity.geometric",
      "include the geometric term of the pre-existing normal forces (relative order h/a)",
      [](auto& c) -> auto& { return c.elasticity.stiffness.geometric; }));
  s.push_back(real(
      "elasticity.floppy_tolerance", "-",
      "a grain's own stiffness eigenvalue below this fraction of its largest is a floppy mode",
      Range{0.0, 1.0, true, true}, [](auto& c) -> auto& { return c.elasticity.stiffness.floppy_tolerance; }));
  s.push_back(real(
      "elasticity.probe_strain", "-",
      "amplitude of the strain probes (packwave moduli --probe); 0: probe_strain_factor times the mean "
      "contact "
      "deflection h/a of the state",
      Range{0.0, 1e-3, false, false}, [](auto& c) -> auto& { return c.elasticity.probe.probe.strain; }));
  s.push_back(real(
      "elasticity.probe_strain_factor", "-",
      "probe amplitude in units of the state's mean contact deflection h/a (when probe_strain is 0)",
      Range{0.0, 1.0, true, false}, [](auto& c) -> auto& { return c.elasticity.probe.strain_factor; }));
  s.push_back(real(
      "elasticity.probe_linearity", "-",
      "the probes at two amplitudes (a factor 4 apart) are linear when their C agree within this",
      Range{0.0, 1.0, true, false}, [](auto& c) -> auto& { return c.elasticity.probe.linearity; }));
  s.push_back(integer(
      "elasticity.probe_refinements", "-",
      "when the scaled amplitude is not linear, the probes go down by the factor 4 this many more times to "
      "find the elastic range",
      Range{0.0, 10.0}, [](auto& c) -> auto& { return c.elasticity.probe.refinements; }));
  s.push_back(real(
      "elasticity.probe_tolerance", "-", "the probes relax until every net force is below this times a^2 P",
      Range{0.0, 1e-2, true, false},
      [](auto& c) -> auto& { return c.elasticity.probe.probe.force_tolerance; }));
  // [study]
  s.push_back(text_list(
      "study.procedures", "procedures of the study (C also prepares the A state of its seed)",
      enum_names<Protocol>(), [](auto& c) -> auto& { return c.study.procedures; }));
  s.push_back(integer(
      "study.samples", "-", "independent samples per procedure", Range{1.0, 1e6},
      [](auto& c) -> auto& { return c.study.samples; }));
  s.push_back(integer(
      "study.first_seed", "-", "seed of the first sample; the others follow", Range{0.0, 1e15},
      [](auto& c) -> auto& { return c.study.first_seed; }));
  s.push_back(real_list(
      "study.pressures", "Pa",
      "pressures of the compression path, increasing (from the state prepared at preparation.pressure)",
      kPositive, [](auto& c) -> auto& { return c.study.pressures; }));
  // The triaxial test is not a study's path (study/plan.hpp runs pressures).
  s.push_back(enumerated<Loading>(
      "study.path",
      "loading path of every sample: isotropic (every axis at the pressure) or oedometric (the "
      "axial stress along z at each of study.pressures, the lateral cell lengths fixed; each sample "
      "also follows the isotropic path, the reference of the report)",
      [](auto& c) -> auto& { return c.study.path; }, {Loading::Isotropic, Loading::Oedometric}));
  s.push_back(boolean(
      "study.cycle", "also come back down the pressures (a cycle)",
      [](auto& c) -> auto& { return c.study.cycle; }));
  s.push_back(integer(
      "study.parallel", "-", "samples run at once, one core each (0: the number of cores)",
      Range{0.0, 1024.0}, [](auto& c) -> auto& { return c.study.parallel; }));
  s.push_back(text_list(
      "study.lab_data",
      "laboratory or literature velocities to overlay: CSV files with columns "
      "source,sample,pressure,V_P,V_S (relative paths from the study file)",
      {}, [](auto& c) -> auto& { return c.study.lab_data; }));
  s.push_back(boolean(
      "study.pulse",
      "also send P and S pulses (packwave pulse along z, the [pulse] parameters) through every state of the "
      "path of the first sample of each procedure: time-of-flight speeds beside the stiffness-matrix ones",
      [](auto& c) -> auto& { return c.study.pulse; }));
  // [pulse]
  add_declared<PulseParams>(
      s, "pulse", [](auto& c) -> auto& { return c.pulse; });
  s.push_back(enumerated<SourceSignal>(
      "pulse.signal",
      "source wavelet: ricker (peak frequency f) or sine-burst (pulse.sine_cycles cycles at f, Hann window)",
      [](auto& c) -> auto& { return c.pulse.signal; }));
  // [run]
  s.push_back(integer(
      "run.threads", "-",
      "OpenMP threads; 0: auto, one per 2000 grains up to the processors (prepare and run keep them only "
      "when a trial at the start finds them faster than one thread)",
      Range{0.0, 1024.0}, [](auto& c) -> auto& { return c.run.threads; }));
  s.push_back(integer(
      "run.progress_interval", "-", "steps between progress reports", Range{1.0, 1e12},
      [](auto& c) -> auto& { return c.run.progress_interval; }));
  s.push_back(integer(
      "run.checkpoint_interval", "-",
      "steps between checkpoints of prepare (DIR/checkpoint.pwstate, resumed by --resume); 0: none",
      Range{0.0, 1e15}, [](auto& c) -> auto& { return c.run.checkpoint_interval; }));
  // [validation]
  s.push_back(real(
      "validation.max_overlap", "-",
      "largest overlap accepted in an input packing, as a fraction of the smaller radius",
      Range{0.0, 1.0, true, false}, [](auto& c) -> auto& { return c.validation.max_overlap; }));
  return s;
}

const std::vector<std::pair<std::string, std::string>> kSections = {
    {"material", "Grain material (docs/physics.md, section 1)"},
    {"contact", "Hertz-Mindlin contact law (docs/physics.md, section 2)"},
    {"integration", "Time integration and neighbour search"},
    {"cell", "Stress control of the periodic cell (docs/physics.md, section 3)"},
    {"equilibrium", "Static equilibrium criterion (docs/physics.md, section 4)"},
    {"preparation", "Initial gas and assembly (docs/physics.md, section 5)"},
    {"mixing", "Dilation and mixing of procedure C (docs/physics.md, section 5)"},
    {"minimiser", "The enthalpy minimiser of the frictionless end game (docs/physics.md, section 5)"},
    {"elasticity", "Stiffness matrix and strain probes (docs/physics.md, section 7)"},
    {"pulse", "Pulses and their time of flight, 'packwave pulse' (docs/physics.md, section 11)"},
    {"study", "The study run by 'packwave study' (procedures, samples, pressures)"},
    {"run", "Execution"},
    {"validation", "Checks on input packings"},
};

}  // namespace

HertzMindlinParams Config::contact_law() const {
  HertzMindlinParams law;
  law.plane_strain_modulus = material.plane_strain_modulus();
  law.poisson_ratio = material.poisson_ratio;
  law.friction = contact.friction;
  law.damping_ratio = contact.damping_ratio;
  law.lever_arm = contact.lever_arm;
  return law;
}

const std::vector<SchemaField<Config>>& config_schema() {
  static const std::vector<SchemaField<Config>> schema = make_schema();
  return schema;
}

Config parse_config(const std::string& text, const std::string& source) {
  return parse_config(text, source, Config{});
}

Config parse_config(const std::string& text, const std::string& source, const Config& base) {
  Config c = base;
  parse_with_schema(config_schema(), text, source, c);
  return c;
}

Config load_config(const std::filesystem::path& path) { return parse_config(read_file(path), path.string()); }

std::string default_config_toml() { return format_defaults(config_schema(), kSections); }

std::string config_toml(const Config& config) { return format_values(config_schema(), config); }

}  // namespace packwave
