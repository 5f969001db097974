#include "io/path_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

#include "core/errors.hpp"
#include "core/parse.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_table.hpp"

namespace packwave {

namespace {

struct Column {
  std::string name;
  std::function<std::string(const PathRow&)> write;
  /// Throws std::invalid_argument with the expected form.
  std::function<void(PathRow&, const std::string&)> read;
};

double to_real(const std::string& s) {
  if (const auto v = parse_real(s)) return *v;
  throw std::invalid_argument("a number");
}
long to_integer(const std::string& s) {
  if (const auto v = parse_integer(s)) return *v;
  throw std::invalid_argument("an integer");
}
bool to_bool(const std::string& s) {
  if (s == "true") return true;
  if (s == "false") return false;
  throw std::invalid_argument("true or false");
}

/// A number column written with `spec` (fmt).
Column real(const char* name, double PathRow::*m, const char* spec) {
  return {name, [m, spec](const PathRow& r) { return fmt::format(fmt::runtime(spec), r.*m); },
          [m](PathRow& r, const std::string& s) { r.*m = to_real(s); }};
}
/// A modulus column: empty when the moduli were skipped.
Column modulus(const char* name, double PathRow::*m) {
  return {name, [m](const PathRow& r) { return r.has_moduli ? fmt::format("{:.9g}", r.*m) : std::string(); },
          [m](PathRow& r, const std::string& s) { r.*m = s.empty() ? 0.0 : to_real(s); }};
}

const std::vector<Column>& columns() {
  static const std::vector<Column> c = [] {
    std::vector<Column> v;
    v.push_back({"index", [](const PathRow& r) { return fmt::format("{}", r.index); },
                 [](PathRow& r, const std::string& s) { r.index = static_cast<int>(to_integer(s)); }});
    v.push_back({"branch",
                 [](const PathRow& r) { return std::string(r.unloading ? "unloading" : "loading"); },
                 [](PathRow& r, const std::string& s) {
                   if (s != "loading" && s != "unloading")
                     throw std::invalid_argument("loading or unloading");
                   r.unloading = s == "unloading";
                 }});
    for (auto [name, m] : {std::pair{"target_pressure", &PathRow::target_pressure},
                           {"pressure", &PathRow::pressure},
                           {"phi", &PathRow::phi},
                           {"z", &PathRow::z},
                           {"z_star", &PathRow::z_star},
                           {"x0", &PathRow::x0},
                           {"sliding_fraction", &PathRow::sliding_fraction},
                           {"mean_normal_force", &PathRow::mean_normal_force},
                           {"fabric_xx", &PathRow::fabric_xx},
                           {"fabric_yy", &PathRow::fabric_yy},
                           {"fabric_zz", &PathRow::fabric_zz}})
      v.push_back(real(name, m, "{:.9g}"));
    v.push_back({"equilibrium",
                 [](const PathRow& r) { return std::string(r.equilibrium ? "true" : "false"); },
                 [](PathRow& r, const std::string& s) { r.equilibrium = to_bool(s); }});
    v.push_back({"steps", [](const PathRow& r) { return fmt::format("{}", r.steps); },
                 [](PathRow& r, const std::string& s) { r.steps = to_integer(s); }});
    v.push_back(real("wall_seconds", &PathRow::wall_seconds, "{:.4f}"));
    for (auto [name, m] : {std::pair{"residual_force", &PathRow::residual_force},
                           {"residual_torque", &PathRow::residual_torque},
                           {"residual_stress", &PathRow::residual_stress},
                           {"residual_kinetic", &PathRow::residual_kinetic}})
      v.push_back(real(name, m, "{:.4g}"));
    for (auto [name, m] : {std::pair{"B", &PathRow::B},
                           {"G", &PathRow::G},
                           {"V_P", &PathRow::V_P},
                           {"V_S", &PathRow::V_S},
                           {"rho", &PathRow::rho},
                           {"B_voigt", &PathRow::B_voigt},
                           {"G_voigt", &PathRow::G_voigt},
                           {"B_emt", &PathRow::B_emt},
                           {"G_emt", &PathRow::G_emt}})
      v.push_back(modulus(name, m));
    v.push_back(
        {"floppy_modes",
         [](const PathRow& r) { return r.has_moduli ? fmt::format("{}", r.floppy_modes) : std::string(); },
         [](PathRow& r, const std::string& s) { r.floppy_modes = s.empty() ? 0 : to_integer(s); }});
    v.push_back(
        {"unstable_modes",
         [](const PathRow& r) { return r.has_moduli ? fmt::format("{}", r.unstable_modes) : std::string(); },
         [](PathRow& r, const std::string& s) { r.unstable_modes = s.empty() ? 0 : to_integer(s); }});
    v.push_back({"moduli_status", [](const PathRow& r) { return r.has_moduli ? r.moduli_status : "skipped"; },
                 [](PathRow& r, const std::string& s) {
                   if (s.empty()) throw std::invalid_argument("a moduli status");
                   r.moduli_status = s;
                   r.has_moduli = s != "skipped";
                 }});
    v.push_back({"moduli_seconds",
                 [](const PathRow& r) {
                   return r.has_moduli ? fmt::format("{:.3f}", r.moduli_seconds) : std::string();
                 },
                 [](PathRow& r, const std::string& s) { r.moduli_seconds = s.empty() ? 0.0 : to_real(s); }});
    for (auto [name, m] : {std::pair{"sigma_xx", &PathRow::sigma_xx},
                           {"sigma_yy", &PathRow::sigma_yy},
                           {"sigma_zz", &PathRow::sigma_zz},
                           {"eps_xx", &PathRow::eps_xx},
                           {"eps_yy", &PathRow::eps_yy},
                           {"eps_zz", &PathRow::eps_zz},
                           {"K0", &PathRow::K0},
                           {"p", &PathRow::p},
                           {"q", &PathRow::q},
                           {"target_axial_strain", &PathRow::target_axial_strain},
                           {"eps_v", &PathRow::eps_v},
                           {"q_over_p", &PathRow::q_over_p},
                           {"friction_angle", &PathRow::friction_angle},
                           {"fabric_anisotropy", &PathRow::fabric_anisotropy},
                           {"force_anisotropy", &PathRow::force_anisotropy}})
      v.push_back(real(name, m, "{:.9g}"));
    for (auto [name, m] : {std::pair{"C11", &PathRow::C11},
                           {"C22", &PathRow::C22},
                           {"C33", &PathRow::C33},
                           {"C12", &PathRow::C12},
                           {"C13", &PathRow::C13},
                           {"C23", &PathRow::C23},
                           {"C44", &PathRow::C44},
                           {"C55", &PathRow::C55},
                           {"C66", &PathRow::C66},
                           {"V_P_x", &PathRow::V_P_x},
                           {"V_S_x", &PathRow::V_S_x},
                           {"V_P_z", &PathRow::V_P_z},
                           {"V_S_z", &PathRow::V_S_z}})
      v.push_back(modulus(name, m));
    for (auto [name, m] :
         {std::pair{"bridges", &PathRow::bridges}, {"separated_bridges", &PathRow::separated_bridges}})
      v.push_back({name, [m](const PathRow& r) { return fmt::format("{}", r.*m); },
                   [m](PathRow& r, const std::string& s) { r.*m = to_integer(s); }});
    v.push_back(real("mean_bridge_force", &PathRow::mean_bridge_force, "{:.9g}"));
    v.push_back(real("capillary_pressure", &PathRow::capillary_pressure, "{:.9g}"));
    v.push_back({"contact_numbers",
                 [](const PathRow& r) {
                   std::string out;
                   for (size_t k = 0; k < r.contact_numbers.size(); ++k)
                     out += fmt::format("{}{}", k ? ";" : "", r.contact_numbers[k]);
                   return out;
                 },
                 [](PathRow& r, const std::string& s) {
                   r.contact_numbers.clear();
                   std::stringstream ss(s);
                   std::string item;
                   while (std::getline(ss, item, ';')) r.contact_numbers.push_back(to_integer(item));
                 }});
    v.push_back({"state", [](const PathRow& r) { return r.state; },
                 [](PathRow& r, const std::string& s) {
                   if (s.empty()) throw std::invalid_argument("a file name");
                   r.state = s;
                 }});
    return v;
  }();
  return c;
}

}  // namespace

const std::string& path_table_header() {
  static const std::string h = fmt::format("{}", fmt::join(path_table_columns(), ","));
  return h;
}

std::vector<std::string> path_table_columns() {
  std::vector<std::string> names;
  for (const Column& c : columns()) names.push_back(c.name);
  return names;
}

std::string format_path_row(const PathRow& row) {
  std::string out;
  bool first = true;
  for (const Column& c : columns()) {
    if (!first) out += ',';
    first = false;
    out += c.write(row);
  }
  return out;
}

std::string format_path_table(const std::vector<PathRow>& rows) {
  std::string out = path_table_header() + "\n";
  for (const PathRow& r : rows) out += format_path_row(r) + "\n";
  return out;
}

std::vector<PathRow> parse_path_table(const std::string& text, const std::string& source) {
  const CsvTable t = CsvTable::parse(text, source);
  // The columns later programs added, oldest first (unstable_modes and the
  // bridges' four, December 24, 2026): a table written before the k-th of
  // them lacks it and every later one, and is read with their defaults.
  static const std::vector<std::string> later = {"unstable_modes", "bridges", "separated_bridges",
                                                 "mean_bridge_force", "capillary_pressure"};
  std::vector<std::string> missing;
  bool known = t.header == path_table_columns();
  for (size_t k = 0; k < later.size() && !known; ++k) {
    std::vector<std::string> before = path_table_columns();
    for (size_t m = k; m < later.size(); ++m) before.erase(std::find(before.begin(), before.end(), later[m]));
    if (t.header == before) {
      known = true;
      missing.assign(later.begin() + static_cast<std::ptrdiff_t>(k), later.end());
    }
  }
  if (!known)
    throw InputError(fmt::format("{}: not a packwave path table (its header differs from '{}')", source,
                                 path_table_header()));
  std::vector<PathRow> rows;
  const auto& cols = columns();
  for (size_t k = 0; k < t.rows.size(); ++k) {
    PathRow r;
    for (size_t c = 0, field = 0; c < cols.size(); ++c) {
      if (std::find(missing.begin(), missing.end(), cols[c].name) != missing.end()) continue;
      const std::string& text_value = t.rows[k][field++];
      try {
        cols[c].read(r, text_value);
      } catch (const std::invalid_argument& e) {
        throw InputError(fmt::format("{}: data row {}: column '{}' expects {}, got '{}'", source, k + 1,
                                     cols[c].name, e.what(), text_value));
      }
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

std::vector<PathRow> read_path_table(const std::filesystem::path& path) {
  return parse_path_table(read_file(path), path.string());
}

}  // namespace packwave
