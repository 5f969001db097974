// `packwave config`: print the configuration, its commented defaults, or check a file.
#include <fmt/format.h>

#include "packwave/commands/commands.hpp"

namespace packwave::cli {

namespace {

struct ConfigCommand : Command {
  bool defaults = false;
  std::string check;

  void add_to(CLI::App& app, Common&) override {
    sub_ = app.add_subcommand("config", "print the configuration (defaults with --defaults) or check a file");
    sub_->add_flag("--defaults", defaults, "print the commented default configuration");
    sub_->add_option("--check", check, "validate a configuration file and print its values")
        ->check(existing_file());
  }

  int run(const Common&) override {
    if (!check.empty()) {
      const Config c = load_config(check);
      fmt::print("{}: valid\n{}", check, config_toml(c));
    } else {
      fmt::print("{}", defaults ? default_config_toml() : config_toml(Config{}));
    }
    return 0;
  }
};

}  // namespace

std::unique_ptr<Command> make_config_command() { return std::make_unique<ConfigCommand>(); }

}  // namespace packwave::cli
