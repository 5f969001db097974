// packwave command line: a thin layer over the library. Each command is one
// file under commands/ (its options, their validation, its run); this file
// builds the app from them and maps outcomes to exit codes:
//   0 success; 1 a run ended without reaching equilibrium or with numerical
//   trouble (its last state is still written); 2 bad input (a command-line
//   value, a configuration, an input file); 3 a file could not be written;
//   4 an internal error (a bug).
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <sys/prctl.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/errors.hpp"
#include "packwave/command.hpp"

namespace {

/// Messages of bad command-line values: one line, under 200 characters.
std::string short_message(std::string text) {
  if (const auto nl = text.find('\n'); nl != std::string::npos) text.resize(nl);
  if (text.size() > 180) text = text.substr(0, 177) + "...";
  return text;
}

void error(const char* kind, const std::string& message) {
  std::fprintf(stderr, "packwave: %s: %s\n", kind, message.c_str());
}

}  // namespace

/// A child of a study (PACKWAVE_PARENT_PID set by its scheduler) dies with the
/// process that started it: a killed study leaves no orphan writing a sample.
void die_with_parent() {
  const char* parent = std::getenv("PACKWAVE_PARENT_PID");
  if (!parent) return;
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (std::to_string(::getppid()) != parent) std::_Exit(1);  // the parent is gone already
}

int main(int argc, char** argv) {
  using namespace packwave;
  die_with_parent();
  CLI::App app{
      "packwave: model granular packings prepared like laboratory ones, and the sound "
      "speeds they carry\n(Agnolin, Roux, Massaad, Jia, Mills, Powders & Grains 2005)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "packwave " PACKWAVE_VERSION);
  cli::Common common;
  auto commands = cli::all_commands();
  for (auto& c : commands) c->add_to(app, common);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    error("error", short_message(e.what()) + " (see packwave --help)");
    return 2;
  }
  try {
    for (auto& c : commands)
      if (c->parsed()) return c->run(common);
  } catch (const InputErrors& e) {
    for (const auto& m : e.messages()) error("error", m);
    return 2;
  } catch (const InputError& e) {
    error("error", e.what());
    return 2;
  } catch (const IoError& e) {
    error("I/O error", e.what());
    return 3;
  } catch (const std::filesystem::filesystem_error& e) {
    error("I/O error", e.what());
    return 3;
  } catch (const std::exception& e) {  // a bug: say so rather than abort
    error("internal error", e.what());
    return 4;
  }
  return 0;
}
