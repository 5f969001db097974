// Names as data: the one mapping between an enum's values and the names that
// files, JSON documents, the configuration and the command line use for them.
// Each module specialises EnumNames beside its enum's definition with the table
// of every enumerator and its name, in the order the names are listed to a user
// (the configuration's choices, the command line's validators, messages):
//
//   template <>
//   struct EnumNames<Protocol> {
//     static constexpr std::string_view what = "protocol";  // for messages
//     static constexpr std::array table{std::pair{Protocol::A, "A"}, ...};
//   };
//
// and the generic functions below do the rest, so that a name is written once.
// A name is a C string (a literal of the table) because the callers print it
// with printf-like functions and keep it in std::string members.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/errors.hpp"

namespace packwave {

/// Specialised beside each named enum (see the header); left empty here.
template <class E>
struct EnumNames {};

template <class E>
concept NamedEnum = std::is_enum_v<E> && requires {
  EnumNames<E>::table;
  EnumNames<E>::what;
};

namespace detail {

/// Every name and every enumerator of the table appears once: checked at
/// compile time by each function below.
template <class E>
consteval bool names_are_unique() {
  const auto& t = EnumNames<E>::table;
  for (std::size_t a = 0; a < t.size(); ++a)
    for (std::size_t b = a + 1; b < t.size(); ++b)
      if (t[a].first == t[b].first || std::string_view(t[a].second) == std::string_view(t[b].second))
        return false;
  return t.size() > 0;
}

template <class E>
constexpr void check_table() {
  static_assert(std::is_same_v<typename std::remove_cvref_t<decltype(EnumNames<E>::table)>::value_type,
                               std::pair<E, const char*>>,
                "EnumNames<E>::table holds std::pair<E, const char*> (string literals)");
  static_assert(names_are_unique<E>(), "EnumNames<E>::table repeats a name or an enumerator");
}

}  // namespace detail

/// The name of `value`; "?" for a value that is no enumerator of the table.
template <NamedEnum E>
[[nodiscard]] constexpr const char* to_string(E value) {
  detail::check_table<E>();
  for (const auto& [e, name] : EnumNames<E>::table)
    if (e == value) return name;
  return "?";
}

/// The enumerator named `name` (exactly, case included); empty for any other text.
template <NamedEnum E>
[[nodiscard]] constexpr std::optional<E> parse_enum(std::string_view name) {
  detail::check_table<E>();
  for (const auto& [e, n] : EnumNames<E>::table)
    if (name == n) return e;
  return std::nullopt;
}

/// The enumerator whose underlying value is `value`, for files written before
/// they held names (io/checkpoint.hpp, io/state_file.hpp); empty for any other.
template <NamedEnum E>
[[nodiscard]] constexpr std::optional<E> enum_from_integer(std::int64_t value) {
  detail::check_table<E>();
  for (const auto& entry : EnumNames<E>::table)
    if (static_cast<std::int64_t>(static_cast<std::underlying_type_t<E>>(entry.first)) == value)
      return entry.first;
  return std::nullopt;
}

/// Every name, in the table's order: the choices of a configuration key or a
/// command-line option.
template <NamedEnum E>
[[nodiscard]] std::vector<std::string> enum_names() {
  detail::check_table<E>();
  std::vector<std::string> out;
  for (const auto& entry : EnumNames<E>::table) out.emplace_back(entry.second);
  return out;
}

/// "one of A, B, C, D", for messages.
template <NamedEnum E>
[[nodiscard]] std::string expected_names() {
  std::string s = "one of";
  const std::vector<std::string> names = enum_names<E>();
  for (std::size_t k = 0; k < names.size(); ++k) s += (k ? ", " : " ") + names[k];
  return s;
}

/// The enumerator named `name`; InputError "<what> 'NAME' is not one of ..." otherwise.
template <NamedEnum E>
[[nodiscard]] E to_enum(std::string_view name) {
  if (const auto e = parse_enum<E>(name)) return *e;
  throw InputError(std::string(EnumNames<E>::what) + " '" + std::string(name) + "' is not " +
                   expected_names<E>());
}

}  // namespace packwave
