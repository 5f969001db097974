#include "io/state_entries.hpp"

#include <cmath>
#include <sstream>

#include "core/errors.hpp"

namespace packwave::keyed {

namespace {

Entry entry(Kind kind) {
  Entry e;
  e.kind = kind;
  return e;
}

double finite(const Entry& e, const std::string& source, const std::string& key) {
  if (e.kind != Kind::Real || !std::isfinite(e.real)) bad_entry(source, key, "a finite number");
  return e.real;
}
std::vector<double> finite_reals(const Entry& e, const std::string& src, const std::string& key, size_t n) {
  if (e.kind != Kind::Reals || e.reals.size() != n) bad_entry(src, key, "an array of the right length");
  for (double x : e.reals)
    if (!std::isfinite(x)) bad_entry(src, key, "an array of finite numbers");
  return e.reals;
}

}  // namespace

void put_entry(binary::Writer& w, const std::string& key, const Entry& e) {
  w.put_text(key);
  w.put(static_cast<std::uint8_t>(e.kind));
  switch (e.kind) {
    case Kind::Real:
      w.put(e.real);
      break;
    case Kind::Integer:
      w.put(e.integer);
      break;
    case Kind::Text:
      w.put_text(e.text);
      break;
    case Kind::Reals:
      w.put(static_cast<std::uint32_t>(e.reals.size()));
      for (double x : e.reals) w.put(x);
      break;
  }
}

/// Entry <-> value, for the types of visit_parameters().
Entry entry_of(double v) {
  Entry e = entry(Kind::Real);
  e.real = v;
  return e;
}
Entry entry_of(std::int64_t v) {
  Entry e = entry(Kind::Integer);
  e.integer = v;
  return e;
}
Entry text_entry(const std::string& text) {
  Entry e = entry(Kind::Text);
  e.text = text;
  return e;
}
/// "strain,strain,stress": the modes of x, y, z.
Entry entry_of(const std::array<AxisControl, 3>& m) {
  return text_entry(std::string(to_string(m[0])) + "," + to_string(m[1]) + "," + to_string(m[2]));
}
Entry entry_of(const Vec3& v) {
  Entry e = entry(Kind::Reals);
  e.reals = {v.x(), v.y(), v.z()};
  return e;
}
Entry entry_of(const Mat3& m) {
  Entry e = entry(Kind::Reals);
  e.reals.assign(m.data(), m.data() + 9);
  return e;
}
[[noreturn]] void bad_entry(const std::string& source, const std::string& key, const char* expected) {
  throw InputError(fmt::format("{}: state file entry '{}' is not {}", source, key, expected));
}
void take(const Entry& e, const std::string& src, const std::string& key, double& v) {
  v = finite(e, src, key);
}
void take(const Entry& e, const std::string& src, const std::string& key, std::int64_t& v) {
  if (e.kind != Kind::Integer) bad_entry(src, key, "an integer");
  v = e.integer;
}
void take(const Entry& e, const std::string& src, const std::string& key, LeverArm& v) {
  std::optional<LeverArm> a;
  if (e.kind == Kind::Text) a = parse_enum<LeverArm>(e.text);
  if (e.kind == Kind::Integer) a = enum_from_integer<LeverArm>(e.integer);
  if (!a) bad_entry(src, key, "a lever arm (contact_point or radius; 0 or 1 in earlier files)");
  v = *a;
}
void take(const Entry& e, const std::string& src, const std::string& key, std::array<AxisControl, 3>& m) {
  constexpr const char* expected = "three cell control modes (strain or stress; 0 or 1 in earlier files)";
  if (e.kind == Kind::Text) {
    std::stringstream ss(e.text);
    std::string name;
    int a = 0;
    for (; std::getline(ss, name, ','); ++a) {
      const auto mode = parse_enum<AxisControl>(name);
      if (a > 2 || !mode) bad_entry(src, key, expected);
      m[a] = *mode;
    }
    if (a != 3) bad_entry(src, key, expected);
    return;
  }
  const auto r = finite_reals(e, src, key, 3);
  for (int a = 0; a < 3; ++a) {
    const auto mode =
        r[a] == 0.0 || r[a] == 1.0 ? enum_from_integer<AxisControl>(std::int64_t(r[a])) : std::nullopt;
    if (!mode) bad_entry(src, key, expected);
    m[a] = *mode;
  }
}
void take(const Entry& e, const std::string& src, const std::string& key, Vec3& v) {
  const auto r = finite_reals(e, src, key, 3);
  v = Vec3(r[0], r[1], r[2]);
}
void take(const Entry& e, const std::string& src, const std::string& key, Mat3& m) {
  const auto r = finite_reals(e, src, key, 9);
  for (int k = 0; k < 9; ++k) m.data()[k] = r[k];
}

Entry get_entry(binary::Reader& r) {
  Entry e;
  const auto kind = r.get<std::uint8_t>("entry kind");
  switch (static_cast<Kind>(kind)) {
    case Kind::Real:
      e.real = r.get<double>("entry value");
      break;
    case Kind::Integer:
      e.integer = r.get<std::int64_t>("entry value");
      break;
    case Kind::Text:
      e.text = r.text("entry value");
      break;
    case Kind::Reals: {
      const auto n = r.get<std::uint32_t>("entry count");
      if (n > 64)
        throw InputError(fmt::format("{}: state file entry of {} numbers (at most 64)", r.source(), n));
      for (std::uint32_t k = 0; k < n; ++k) e.reals.push_back(r.get<double>("entry value"));
      break;
    }
    default:
      throw InputError(fmt::format("{}: state file entry of unknown kind {}", r.source(), int(kind)));
  }
  e.kind = static_cast<Kind>(kind);
  return e;
}

}  // namespace packwave::keyed
