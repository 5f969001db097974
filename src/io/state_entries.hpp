// The keyed entries of a state file's parameters (versions 4 on;
// io/state_file.hpp owns the layout, io/state_file.cpp the list of keys): each
// entry a key and a typed value, and the conversions between the entries and
// the types of the parameters, each value checked on reading.
#pragma once

#include <fmt/format.h>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "contact/hertz_mindlin.hpp"
#include "core/names.hpp"
#include "core/types.hpp"
#include "dynamics/cell_control.hpp"
#include "io/binary.hpp"

namespace packwave::keyed {

enum class Kind : std::uint8_t { Real = 0, Integer = 1, Text = 2, Reals = 3 };

struct Entry {
  Kind kind = Kind::Real;
  double real = 0.0;
  std::int64_t integer = 0;
  std::string text;
  std::vector<double> reals;
};

void put_entry(binary::Writer& w, const std::string& key, const Entry& e);
/// InputError naming the reader's source for an unknown kind or an oversized array.
[[nodiscard]] Entry get_entry(binary::Reader& r);

/// Entry <-> value, for the types of visit_parameters() (io/state_file.cpp).
[[nodiscard]] Entry entry_of(double v);
[[nodiscard]] Entry entry_of(std::int64_t v);
[[nodiscard]] Entry text_entry(const std::string& text);
/// An enum by its name (core/names.hpp); the files written before the names
/// held the lever arm as an integer and the drive's modes as reals 0 and 1,
/// which take() still reads.
template <NamedEnum E>
[[nodiscard]] Entry entry_of(E v) {
  return text_entry(std::string(to_string(v)));
}
/// "strain,strain,stress": the modes of x, y, z.
[[nodiscard]] Entry entry_of(const std::array<AxisControl, 3>& m);
[[nodiscard]] Entry entry_of(const Vec3& v);
[[nodiscard]] Entry entry_of(const Mat3& m);

/// InputError "SOURCE: state file entry 'KEY' is not EXPECTED".
[[noreturn]] void bad_entry(const std::string& source, const std::string& key, const char* expected);
void take(const Entry& e, const std::string& src, const std::string& key, double& v);
void take(const Entry& e, const std::string& src, const std::string& key, std::int64_t& v);
void take(const Entry& e, const std::string& src, const std::string& key, LeverArm& v);
/// An enum written by its name only (the bridge law, the tangential unloading).
template <NamedEnum E>
void take(const Entry& e, const std::string& src, const std::string& key, E& v) {
  std::optional<E> a;
  if (e.kind == Kind::Text) a = parse_enum<E>(e.text);
  if (!a) bad_entry(src, key, fmt::format("a {} ({})", EnumNames<E>::what, expected_names<E>()).c_str());
  v = *a;
}
void take(const Entry& e, const std::string& src, const std::string& key, std::array<AxisControl, 3>& m);
void take(const Entry& e, const std::string& src, const std::string& key, Vec3& v);
void take(const Entry& e, const std::string& src, const std::string& key, Mat3& m);

}  // namespace packwave::keyed
