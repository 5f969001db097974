// A declared configuration schema: every parameter is declared once with its
// key, type, default (the value in a default-constructed target struct), range,
// unit and description. A TOML document is parsed once into the typed target
// struct; unknown keys, wrong types and out-of-range values are all collected
// and reported together, each with the file, line, key and expected form.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace packwave {

enum class ValueType { Real, Integer, Boolean, Choice, RealList, TextList };

/// One configuration value after TOML parsing (type-erased).
struct ConfigValue {
  double real = 0.0;
  std::int64_t integer = 0;
  bool boolean = false;
  std::string text;
  std::vector<double> reals;       ///< RealList: each element within [min, max]
  std::vector<std::string> texts;  ///< TextList: each element one of `choices` when given
};

template <class Target>
struct SchemaField {
  std::string key;  ///< "section.name"
  ValueType type = ValueType::Real;
  std::string unit;  ///< SI unit, "-" for dimensionless
  std::string doc;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;
  bool max_exclusive = false;
  std::vector<std::string> choices;  ///< for ValueType::Choice (and TextList, when not empty)
  std::function<void(Target&, const ConfigValue&)> set;
  std::function<ConfigValue(const Target&)> get;

  /// Human-readable expected form, e.g. "a number in (0, 0.5) [-]".
  [[nodiscard]] std::string expected() const;
};

/// Parse `text` (TOML) into `target` with the schema `fields`. `source` names
/// the file in messages. Throws InputErrors with every problem found; on error
/// `target` is unchanged. `given` (if not null) receives the keys the text set.
template <class Target>
void parse_with_schema(const std::vector<SchemaField<Target>>& fields, const std::string& text,
                       const std::string& source, Target& target, std::vector<std::string>* given = nullptr);

/// The commented TOML document of the defaults (values of a default Target).
template <class Target>
std::string format_defaults(const std::vector<SchemaField<Target>>& fields,
                            const std::vector<std::pair<std::string, std::string>>& sections);

/// The TOML document of the current values of `target`.
/// (The templates' definitions, and toml++, are in config/schema_impl.hpp,
/// which only the configuration's own translation unit includes.)
template <class Target>
std::string format_values(const std::vector<SchemaField<Target>>& fields, const Target& target);

}  // namespace packwave
