#include "packwave/command.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "core/parse.hpp"
#include "packwave/commands/commands.hpp"

namespace packwave::cli {

Config load_common(const Common& c) {
  Config cfg = c.config_path.empty() ? Config{} : load_config(c.config_path);
  if (c.threads >= 0) cfg.run.threads = c.threads;
  return cfg;
}

std::vector<std::unique_ptr<Command>> all_commands() {
  std::vector<std::unique_ptr<Command>> c;
  c.push_back(make_config_command());
  c.push_back(make_info_command());
  c.push_back(make_run_command());
  c.push_back(make_prepare_command());
  c.push_back(make_compress_command());
  c.push_back(make_moduli_command());
  c.push_back(make_study_command());
  c.push_back(make_pulse_command());
  c.push_back(make_laboratory_command());
  c.push_back(make_convert_command());
  return c;
}

namespace {

/// The text as a finite number (core/parse.hpp), or false.
bool finite_real(const std::string& text, double& v) {
  const auto parsed = parse_real(text);
  if (!parsed || !std::isfinite(*parsed)) return false;
  v = *parsed;
  return true;
}

std::string shown(const std::string& text) {
  return text.size() > 40 ? "'" + text.substr(0, 40) + "...'" : "'" + text + "'";
}

std::string bound(double x) { return fmt::format("{:g}", x); }

}  // namespace

CLI::Validator integer_in(long min, long max) {
  const std::string form = fmt::format("an integer in [{}, {}]", min, max);
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        const auto v = parse_integer(s);
        if (!v || *v < min || *v > max) return "expects " + form + ", got " + shown(s);
        return {};
      },
      "INT", "");
}

CLI::Validator declared(const std::string& key) {
  (void)declared_value_error(key, "0");  // a key without a numeric declaration is a bug, found at start-up
  return CLI::Validator([key](std::string& s) { return declared_value_error(key, s); }, "NUMBER", "");
}

CLI::Validator positive_number(const std::string& unit) {
  const std::string form = "a number > 0" + (unit.empty() ? "" : " [" + unit + "]");
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        double v = 0.0;
        if (!finite_real(s, v) || !(v > 0.0)) return "expects " + form + ", got " + shown(s);
        return {};
      },
      "NUMBER>0", "");
}

CLI::Validator number_in(double min, double max, const std::string& unit) {
  const std::string form =
      fmt::format("a number in [{}, {}]{}", bound(min), bound(max), unit.empty() ? "" : " [" + unit + "]");
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        double v = 0.0;
        if (!finite_real(s, v) || v < min || v > max) return "expects " + form + ", got " + shown(s);
        return {};
      },
      "NUMBER", "");
}

CLI::Validator one_of(const std::vector<std::string>& choices) {
  std::string form = "one of";
  for (size_t k = 0; k < choices.size(); ++k) form += (k ? ", " : " ") + choices[k];
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        for (const auto& c : choices)
          if (s == c) return {};
        return "expects " + form + ", got " + shown(s);
      },
      "CHOICE", "");
}

std::string parse_triple(const std::string& text, Vec3& v, bool positive, const std::string& form) {
  std::stringstream ss(text);
  std::string item;
  int k = 0;
  while (std::getline(ss, item, ',')) {
    const auto x = parse_real(item);
    if (k > 2 || !x || !std::isfinite(*x) || (positive && *x <= 0.0))
      return "expects " + form + ", got " + shown(text);
    v[k++] = *x;
  }
  if (k != 3 || v.norm() == 0.0) return "expects " + form + ", got " + shown(text);
  return {};
}

CLI::Validator existing_file() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        if (!std::filesystem::is_regular_file(s)) return "expects an existing file, got " + shown(s);
        return {};
      },
      "FILE", "");
}

void add_common(CLI::App* app, Common& c, bool with_json) {
  app->add_option("--config", c.config_path, "TOML configuration file (see 'packwave config --defaults')")
      ->check(existing_file());
  app->add_option(
         "--threads", c.threads,
         "OpenMP threads, or auto: one per 2000 grains up to the processors, of which run, compress, pulse "
         "and prepare from a state keep more than one only when a trial at the start finds them faster "
         "(default: run.threads of the configuration, auto)")
      ->transform(CLI::Validator(
          [](std::string& s) {
            if (s == "auto") {
              s = "0";  // run.threads = 0: auto
              return std::string();
            }
            std::string copy = s;
            return integer_in(1, 1024)(copy).empty()
                       ? std::string()
                       : "expects an integer in [1, 1024] or auto, got " + shown(s);
          },
          "N|auto", ""));
  if (with_json) app->add_flag("--json", c.json, "print machine-readable JSON");
}

void print_stats(const PackingStats& s) {
  fmt::print("grains              {}\n", s.grains);
  fmt::print("solid fraction Phi  {:.5f}\n", s.phi);
  fmt::print("pressure            {:.6g} Pa\n", s.pressure);
  fmt::print("stress (Pa)         [{:.4g} {:.4g} {:.4g}; {:.4g} {:.4g} {:.4g}; {:.4g} {:.4g} {:.4g}]\n",
             s.stress(0, 0), s.stress(0, 1), s.stress(0, 2), s.stress(1, 0), s.stress(1, 1), s.stress(1, 2),
             s.stress(2, 0), s.stress(2, 1), s.stress(2, 2));
  fmt::print("contacts            {} force-carrying\n", s.contacts);
  fmt::print("coordination z      {:.4f}  (z* = {:.4f} without rattlers, x0 = {:.4f})\n", s.z, s.z_star,
             s.x0);
  fmt::print("sliding contacts    {:.4f}\n", s.sliding_fraction);
  fmt::print("mean normal force   {:.6g} N\n", s.mean_normal_force);
}

std::string residual_text(const EquilibriumResiduals& r, const EquilibriumTolerances& t) {
  return fmt::format("force {:.2e}/{:.0e} torque {:.2e}/{:.0e} stress {:.2e}/{:.0e} kinetic {:.2e}/{:.0e}",
                     r.force, t.force, r.torque, t.torque, r.stress, t.stress, r.kinetic, t.kinetic);
}

void print_json(const Json& j) { fmt::print("{}\n", json_text(j)); }

}  // namespace packwave::cli
