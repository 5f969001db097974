// Implementation of schema.hpp (templates). Uses toml++ (Debian libtomlplusplus-dev).
#pragma once

#include <fmt/format.h>

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "config/schema.hpp"
#include "core/errors.hpp"

namespace packwave {

namespace schema_detail {

inline std::string format_number(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // keep TOML floats floats
  return s;
}

inline std::string format_value(ValueType type, const ConfigValue& v) {
  switch (type) {
    case ValueType::Real:
      return format_number(v.real);
    case ValueType::Integer:
      return fmt::format("{}", v.integer);
    case ValueType::Boolean:
      return v.boolean ? "true" : "false";
    case ValueType::Choice:
      return "\"" + v.text + "\"";
    case ValueType::RealList: {
      std::string out = "[";
      for (size_t k = 0; k < v.reals.size(); ++k) out += (k ? ", " : "") + format_number(v.reals[k]);
      return out + "]";
    }
    case ValueType::TextList: {
      std::string out = "[";
      for (size_t k = 0; k < v.texts.size(); ++k) out += (k ? ", \"" : "\"") + v.texts[k] + "\"";
      return out + "]";
    }
  }
  return {};
}

inline bool in_range(double x, double min, double max, bool min_exclusive, bool max_exclusive) {
  return !(x < min || (min_exclusive && x == min) || x > max || (max_exclusive && x == max));
}

}  // namespace schema_detail

template <class Target>
std::string SchemaField<Target>::expected() const {
  const std::string u = unit.empty() || unit == "-" ? "" : " [" + unit + "]";
  switch (type) {
    case ValueType::Real:
    case ValueType::Integer:
    case ValueType::RealList: {
      const char* what = type == ValueType::Real      ? "a number"
                         : type == ValueType::Integer ? "an integer"
                                                      : "a non-empty array of numbers, each";
      const bool has_min = std::isfinite(min), has_max = std::isfinite(max);
      std::string range;
      if (has_min && has_max)
        range = fmt::format(" in {}{}, {}{}", min_exclusive ? "(" : "[", schema_detail::format_number(min),
                            schema_detail::format_number(max), max_exclusive ? ")" : "]");
      else if (has_min)
        range = fmt::format(" {} {}", min_exclusive ? ">" : ">=", schema_detail::format_number(min));
      else if (has_max)
        range = fmt::format(" {} {}", max_exclusive ? "<" : "<=", schema_detail::format_number(max));
      if (type == ValueType::Integer && has_min) {
        range = fmt::format(" >= {}", static_cast<long long>(min));
        if (has_max) range += fmt::format(" and <= {}", static_cast<long long>(max));
      }
      return what + range + u;
    }
    case ValueType::Boolean:
      return "true or false";
    case ValueType::Choice: {
      std::string s = "one of";
      for (size_t k = 0; k < choices.size(); ++k) s += (k ? ", \"" : " \"") + choices[k] + "\"";
      return s;
    }
    case ValueType::TextList: {
      if (choices.empty()) return "an array of strings";
      std::string s = "a non-empty array, each of";
      for (size_t k = 0; k < choices.size(); ++k) s += (k ? ", \"" : " \"") + choices[k] + "\"";
      return s;
    }
  }
  return {};
}

template <class Target>
void parse_with_schema(const std::vector<SchemaField<Target>>& fields, const std::string& text,
                       const std::string& source, Target& target, std::vector<std::string>* given) {
  toml::table doc;
  try {
    doc = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: TOML syntax error: {}", source, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  std::map<std::string, const SchemaField<Target>*> by_key;
  for (const auto& f : fields) by_key[f.key] = &f;

  std::vector<std::string> errors;
  Target result = target;
  std::vector<std::string> set_keys;
  auto where = [&](const toml::node& n) { return fmt::format("{}:{}", source, n.source().begin.line); };
  std::function<void(const toml::table&, const std::string&)> walk = [&](const toml::table& t,
                                                                         const std::string& prefix) {
    for (auto&& [k, node] : t) {
      const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
      const auto it = by_key.find(key);
      if (it == by_key.end()) {
        if (const auto* sub = node.as_table()) {
          bool known_section = false;
          for (const auto& f : fields)
            if (f.key.rfind(key + ".", 0) == 0) known_section = true;
          if (known_section) {
            walk(*sub, key);
            continue;
          }
        }
        errors.push_back(
            fmt::format("{}: unknown key '{}' (run 'packwave config --defaults' for "
                        "the known keys)",
                        where(node), key));
        continue;
      }
      const SchemaField<Target>& f = *it->second;
      ConfigValue v;
      bool ok = true;
      switch (f.type) {
        case ValueType::Real:
          if (auto d = node.as_floating_point())
            v.real = d->get();
          else if (auto i = node.as_integer())
            v.real = double(i->get());
          else
            ok = false;
          if (ok && !std::isfinite(v.real)) ok = false;
          break;
        case ValueType::Integer:
          if (auto i = node.as_integer())
            v.integer = i->get();
          else
            ok = false;
          v.real = double(v.integer);
          break;
        case ValueType::Boolean:
          if (auto b = node.as_boolean())
            v.boolean = b->get();
          else
            ok = false;
          break;
        case ValueType::Choice:
          if (auto s = node.as_string()) {
            v.text = s->get();
            ok = std::find(f.choices.begin(), f.choices.end(), v.text) != f.choices.end();
          } else {
            ok = false;
          }
          break;
        case ValueType::RealList:
          if (auto a = node.as_array(); a && !a->empty()) {
            for (auto&& e : *a) {
              double x = 0.0;
              if (auto d = e.as_floating_point())
                x = d->get();
              else if (auto i = e.as_integer())
                x = double(i->get());
              else
                ok = false;
              if (!ok || !std::isfinite(x) ||
                  !schema_detail::in_range(x, f.min, f.max, f.min_exclusive, f.max_exclusive)) {
                ok = false;
                break;
              }
              v.reals.push_back(x);
            }
          } else {
            ok = false;
          }
          break;
        case ValueType::TextList:
          if (auto a = node.as_array(); a && (!a->empty() || f.choices.empty())) {
            for (auto&& e : *a) {
              const auto t = e.as_string();
              if (!t || (!f.choices.empty() &&
                         std::find(f.choices.begin(), f.choices.end(), t->get()) == f.choices.end())) {
                ok = false;
                break;
              }
              v.texts.push_back(t->get());
            }
          } else {
            ok = false;
          }
          break;
      }
      if (ok && (f.type == ValueType::Real || f.type == ValueType::Integer) &&
          !schema_detail::in_range(v.real, f.min, f.max, f.min_exclusive, f.max_exclusive))
        ok = false;
      if (!ok) {
        std::ostringstream got;
        if (auto d = node.as_floating_point())
          got << fmt::format("{}", d->get());  // shortest form: 0.7, not 0.69999...
        else
          node.visit([&](auto&& v) { got << v; });
        errors.push_back(
            fmt::format("{}: key '{}' expects {}, got {}", where(node), key, f.expected(), got.str()));
        continue;
      }
      f.set(result, v);
      set_keys.push_back(key);
    }
  };
  walk(doc, "");
  if (!errors.empty()) throw InputErrors(errors);
  target = std::move(result);
  if (given) given->insert(given->end(), set_keys.begin(), set_keys.end());
}

template <class Target>
std::string format_defaults(const std::vector<SchemaField<Target>>& fields,
                            const std::vector<std::pair<std::string, std::string>>& sections) {
  const Target defaults{};
  std::string out =
      "# packwave configuration: every key with its default value, unit and range.\n"
      "# Any key may be left out; unknown keys are an error.\n";
  for (const auto& [section, about] : sections) {
    out += fmt::format("\n# {}\n[{}]\n", about, section);
    for (const auto& f : fields) {
      if (f.key.rfind(section + ".", 0) != 0) continue;
      const std::string name = f.key.substr(section.size() + 1);
      out += fmt::format("# {}\n#   expects {}\n{} = {}\n", f.doc, f.expected(), name,
                         schema_detail::format_value(f.type, f.get(defaults)));
    }
  }
  return out;
}

template <class Target>
std::string format_values(const std::vector<SchemaField<Target>>& fields, const Target& target) {
  std::string out;
  std::string current;
  for (const auto& f : fields) {
    const auto dot = f.key.find('.');
    const std::string section = f.key.substr(0, dot);
    if (section != current) {
      out += fmt::format("{}[{}]\n", out.empty() ? "" : "\n", section);
      current = section;
    }
    out +=
        fmt::format("{} = {}\n", f.key.substr(dot + 1), schema_detail::format_value(f.type, f.get(target)));
  }
  return out;
}

}  // namespace packwave
