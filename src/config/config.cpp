#include "config/config.hpp"
#include "protocols/laboratory.hpp"

#include "config/domain.hpp"
#include "config/schema.hpp"
#include "config/schema_impl.hpp"

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <type_traits>

#include "core/parse.hpp"
#include "io/atomic_file.hpp"

namespace packwave {

namespace {

using Field = SchemaField<Config>;

/// The schema's type of a declared member.
template <class T>
constexpr ValueType value_type() {
  if constexpr (std::is_same_v<T, bool>)
    return ValueType::Boolean;
  else if constexpr (std::is_enum_v<T> || std::is_same_v<T, std::string>)
    return ValueType::Choice;
  else if constexpr (std::is_same_v<T, std::vector<double>>)
    return ValueType::RealList;
  else if constexpr (std::is_same_v<T, std::vector<std::string>>)
    return ValueType::TextList;
  else if constexpr (std::is_integral_v<T>)
    return ValueType::Integer;
  else
    return ValueType::Real;
}

/// A member from its ConfigValue, and back (the member's type decides).
template <class M>
void assign(M& m, const ConfigValue& v) {
  if constexpr (std::is_same_v<M, bool>)
    m = v.boolean;
  else if constexpr (NamedEnum<M>)
    m = to_enum<M>(v.text);
  else if constexpr (std::is_same_v<M, std::string>)
    m = v.text;
  else if constexpr (std::is_same_v<M, std::vector<double>>)
    m = v.reals;
  else if constexpr (std::is_same_v<M, std::vector<std::string>>)
    m = v.texts;
  else if constexpr (std::is_integral_v<M>)
    m = static_cast<M>(v.integer);
  else
    m = v.real;
}

template <class M>
void read_back(const M& m, ConfigValue& v) {
  if constexpr (std::is_same_v<M, bool>)
    v.boolean = m;
  else if constexpr (NamedEnum<M>)
    v.text = to_string(m);
  else if constexpr (std::is_same_v<M, std::string>)
    v.text = m;
  else if constexpr (std::is_same_v<M, std::vector<double>>)
    v.reals = m;
  else if constexpr (std::is_same_v<M, std::vector<std::string>>)
    v.texts = m;
  else if constexpr (std::is_integral_v<M>)
    v.integer = static_cast<std::int64_t>(m);
  else
    v.real = m;
}

/// The fields of a struct that declares its parameters (core/parameter.hpp),
/// as keys "section.name" of the struct `acc` maps a Config to: every key of
/// the configuration comes from one of these lists.
template <class Struct, class Acc>
void add_declared(std::vector<Field>& schema, const std::string& section, Acc acc) {
  Struct defaults{};
  Struct::parameters(defaults, [&](auto& member, const ParameterSpec& spec) {
    using T = std::remove_cvref_t<decltype(member)>;
    Field f;
    f.key = section + "." + spec.name;
    f.type = value_type<T>();
    f.unit = spec.unit;
    f.doc = spec.doc;
    f.min = spec.min;
    f.max = spec.max;
    f.min_exclusive = spec.min_exclusive;
    f.max_exclusive = spec.max_exclusive;
    if (spec.choices) f.choices = spec.choices();
    if constexpr (NamedEnum<T>)
      if (!spec.choices) f.choices = enum_names<T>();
    const std::string name = spec.name;
    // Each accessor finds its member by name in the struct's own list.
    auto with_member = [acc, name](auto& config, auto&& use) {
      Struct::parameters(acc(config), [&](auto& m, const ParameterSpec& sp) {
        if (name == sp.name) use(m);
      });
    };
    f.set = [with_member](Config& c, const ConfigValue& v) {
      with_member(c, [&](auto& m) { assign(m, v); });
    };
    f.get = [with_member](const Config& c) {
      ConfigValue v;
      with_member(c, [&](const auto& m) { read_back(m, v); });
      return v;
    };
    schema.push_back(std::move(f));
  });
}

std::vector<Field> make_schema() {
  std::vector<Field> s;
  add_declared<Material>(
      s, "material", [](auto& c) -> auto& { return c.material; });
  add_declared<ContactConfig>(
      s, "contact", [](auto& c) -> auto& { return c.contact; });
  add_declared<IntegrationConfig>(
      s, "integration", [](auto& c) -> auto& { return c.integration; });
  add_declared<CellConfig>(
      s, "cell", [](auto& c) -> auto& { return c.cell; });
  add_declared<EquilibriumTolerances>(
      s, "equilibrium", [](auto& c) -> auto& { return c.equilibrium; });
  add_declared<PreparationConfig>(
      s, "preparation", [](auto& c) -> auto& { return c.preparation; });
  add_declared<MinimiserParams>(
      s, "minimiser", [](auto& c) -> auto& { return c.minimiser; });
  add_declared<MixingParams>(
      s, "mixing", [](auto& c) -> auto& { return c.mixing; });
  add_declared<ElasticityConfig>(
      s, "elasticity", [](auto& c) -> auto& { return c.elasticity; });
  add_declared<PulseParams>(
      s, "pulse", [](auto& c) -> auto& { return c.pulse; });
  add_declared<StudyConfig>(
      s, "study", [](auto& c) -> auto& { return c.study; });
  add_declared<RunConfig>(
      s, "run", [](auto& c) -> auto& { return c.run; });
  add_declared<StateValidation>(
      s, "validation", [](auto& c) -> auto& { return c.validation; });
  add_declared<LaboratoryParams>(
      s, "laboratory", [](auto& c) -> auto& { return c.laboratory; });
  add_declared<CapillaryConfig>(
      s, "capillary", [](auto& c) -> auto& { return c.capillary; });
  return s;
}

/// The rules between keys that no key's own range says, checked after the
/// keys of a document (parse_config, `packwave config --check`). Each returns
/// the message, or empty.
struct ConfigRule {
  std::function<std::string(const Config&)> check;
};

const std::vector<ConfigRule>& config_rules() {
  static const std::vector<ConfigRule> rules{
      // A path goes one way: a cycle comes back down the same pressures.
      {[](const Config& c) {
        const auto& p = c.study.pressures;
        for (size_t k = 1; k < p.size(); ++k)
          if (!(p[k] > p[k - 1]))
            return fmt::format("study.pressures must increase strictly, got {} after {}", p[k], p[k - 1]);
        return std::string();
      }},
      // The equilibrium is checked inside the budget at least once.
      {[](const Config& c) {
        return c.preparation.check_interval <= c.preparation.max_steps
                   ? std::string()
                   : fmt::format("preparation.check_interval ({}) must not exceed preparation.max_steps ({})",
                                 c.preparation.check_interval, c.preparation.max_steps);
      }},
      // Every stress the configuration asks within the model's domain (config/domain.hpp).
      {[](const Config& c) {
        std::string e = stress_domain_error(c, c.preparation.pressure, "preparation.pressure");
        for (double s : c.study.pressures)
          if (e.empty()) e = stress_domain_error(c, s, "study.pressures");
        for (double s : c.laboratory.preload)
          if (e.empty()) e = stress_domain_error(c, s, "laboratory.preload");
        for (double s : c.laboratory.stresses)
          if (e.empty()) e = stress_domain_error(c, s, "laboratory.stresses");
        return e;
      }},
      // The minimiser's enthalpy has no bridge energy (protocols/enthalpy_minimiser.hpp).
      {[](const Config& c) {
        return c.capillary.liquid_content > 0.0 && c.preparation.end_game == EndGame::Minimise
                   ? std::string(
                         "capillary.liquid_content > 0 needs preparation.end_game = \"dynamics\" (the "
                         "minimiser has no bridge energy)")
                   : std::string();
      }},
      // Willett et al.'s fit is made for contact angles up to 50 degrees (contact/liquid_bridge.hpp).
      {[](const Config& c) {
        return c.capillary.liquid_content > 0.0 && c.capillary.law == BridgeLaw::WillettFit &&
                       c.capillary.contact_angle > 50.0
                   ? fmt::format(
                         "capillary.contact_angle must be at most 50 degrees with law = "
                         "\"willett-fit\" (the range of Willett et al.'s fit), got {:g}",
                         c.capillary.contact_angle)
                   : std::string();
      }},
      // A container the beads fit in, a path with a stress (protocols/laboratory.hpp).
      {[](const Config& c) {
        const auto errors = laboratory_plan_errors(c.laboratory);
        return errors.empty() ? std::string() : errors.front();
      }},
  };
  return rules;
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
    {"laboratory", "The laboratory's sample, 'packwave laboratory' (docs/laboratory.md)"},
    {"capillary", "Liquid bridges of wet packings (docs/physics.md, section 14)"},
};

}  // namespace

CapillaryParams CapillaryConfig::params() const {
  CapillaryParams p;
  p.liquid_content = liquid_content;
  p.bridge.surface_tension = surface_tension;
  p.bridge.contact_angle = contact_angle * std::numbers::pi / 180.0;
  p.bridge.law = law;
  return p;
}

HertzMindlinParams Config::contact_law() const {
  HertzMindlinParams law;
  law.plane_strain_modulus = material.plane_strain_modulus();
  law.poisson_ratio = material.poisson_ratio;
  law.friction = contact.friction;
  law.damping_ratio = contact.damping_ratio;
  law.lever_arm = contact.lever_arm;
  law.tangential_unloading = contact.tangential_unloading;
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
  parse_with_schema(config_schema(), text, source, c, &c.given);
  std::vector<std::string> errors;
  for (const ConfigRule& r : config_rules())
    if (std::string e = r.check(c); !e.empty()) errors.push_back(source + ": " + e);
  if (!errors.empty()) throw InputErrors(errors);
  return c;
}

Config load_config(const std::filesystem::path& path) { return parse_config(read_file(path), path.string()); }

std::string declared_value_error(const std::string& key, const std::string& text) {
  const SchemaField<Config>* field = nullptr;
  for (const auto& f : config_schema())
    if (f.key == key) field = &f;
  if (!field || (field->type != ValueType::Real && field->type != ValueType::Integer))
    throw std::logic_error("declared_value_error: no numeric key " + key);
  const bool integer = field->type == ValueType::Integer;
  const auto bound = [integer](double x) {
    return integer ? fmt::format("{}", static_cast<long long>(x)) : fmt::format("{:g}", x);
  };
  const bool has_min = std::isfinite(field->min), has_max = std::isfinite(field->max);
  std::string form = integer ? "an integer" : "a number";
  if (has_min && has_max)
    form += fmt::format(" in {}{}, {}{}", field->min_exclusive ? "(" : "[", bound(field->min),
                        bound(field->max), field->max_exclusive ? ")" : "]");
  else if (has_min)
    form += fmt::format(" {} {}", field->min_exclusive ? ">" : ">=", bound(field->min));
  else if (has_max)
    form += fmt::format(" {} {}", field->max_exclusive ? "<" : "<=", bound(field->max));
  if (!field->unit.empty() && field->unit != "-") form += " [" + field->unit + "]";
  double v = 0.0;
  bool ok = false;
  if (integer) {
    const auto i = parse_integer(text);
    ok = i.has_value();
    if (ok) v = static_cast<double>(*i);
  } else {
    const auto r = parse_real(text);
    ok = r.has_value() && std::isfinite(*r);
    if (ok) v = *r;
  }
  const bool in_range = ok && !(v < field->min || (field->min_exclusive && v == field->min) ||
                                v > field->max || (field->max_exclusive && v == field->max));
  if (in_range) return {};
  const std::string shown = text.size() > 40 ? text.substr(0, 40) + "..." : text;
  return "expects " + form + ", got '" + shown + "'";
}

std::string default_config_toml() { return format_defaults(config_schema(), kSections); }

std::string config_toml(const Config& config) { return format_values(config_schema(), config); }

}  // namespace packwave
