// The command line's shared pieces: one struct per command (its options,
// add_to() that declares them on the CLI11 app, run() that runs it), the
// options every command takes, the validators that turn bad values into
// short messages, and the output helpers (the library never prints; the
// commands do). See main.cpp for the exit codes.
#pragma once

#include <CLI/CLI.hpp>

#include <memory>
#include <string>
#include <vector>

#include "analysis/packing_stats.hpp"
#include "config/config.hpp"
#include "dynamics/equilibrium.hpp"
#include "elasticity/stiffness.hpp"
#include "io/json.hpp"
#include "report/reports.hpp"

namespace packwave::cli {

/// Options every command takes.
struct Common {
  std::string config_path;
  int threads = -1;  // -1: from the configuration; 0: auto (--threads auto)
  bool json = false;
};

/// The configuration of --config, with --threads applied.
[[nodiscard]] Config load_common(const Common& c);
/// --config, --threads (and --json) on a subcommand.
void add_common(CLI::App* app, Common& c, bool with_json = true);

class Command {
 public:
  virtual ~Command() = default;
  /// Declare the subcommand and its options on `app`.
  virtual void add_to(CLI::App& app, Common& common) = 0;
  /// Run it (after a successful parse); returns the exit code.
  virtual int run(const Common& common) = 0;
  [[nodiscard]] bool parsed() const { return sub_ && sub_->parsed(); }

 protected:
  CLI::App* sub_ = nullptr;
};

/// Every command, in the order of `packwave --help`.
[[nodiscard]] std::vector<std::unique_ptr<Command>> all_commands();

// --- validators: each checks the text of a value before CLI11 converts it, and
// --- says what was expected ("--grains: expects an integer in [2, 1e8], got 'x'").
[[nodiscard]] CLI::Validator integer_in(long min, long max);
/// The range of the configuration key an option overrides (`--grains` of
/// preparation.grains): its declaration's, with its words
/// (config/config.hpp, declared_value_error).
[[nodiscard]] CLI::Validator declared(const std::string& key);
[[nodiscard]] CLI::Validator positive_number(const std::string& unit);
[[nodiscard]] CLI::Validator number_in(double min, double max, const std::string& unit);
[[nodiscard]] CLI::Validator one_of(const std::vector<std::string>& choices);
[[nodiscard]] CLI::Validator existing_file();
/// "a,b,c": three finite numbers, not all zero (all positive when `positive`),
/// into v; the error text ("expects " + form + ", got ...") or empty.
[[nodiscard]] std::string parse_triple(const std::string& text, Vec3& v, bool positive,
                                       const std::string& form);

// --- output
/// Said after a command that stepped a packing renumbered along a Morton curve
/// (dynamics/grain_order.hpp): its output numbers the grains in that order.
inline constexpr const char* kRenumberedNote =
    " (its grains renumbered along a Morton curve: the input's order was too scattered for the threads)";
void print_stats(const PackingStats& s);
[[nodiscard]] std::string residual_text(const EquilibriumResiduals& r, const EquilibriumTolerances& t);
/// Print a JSON value on standard output.
void print_json(const Json& j);

}  // namespace packwave::cli
