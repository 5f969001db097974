// `packwave convert IN OUT [--replicate K|KX,KY,KZ]`: between the packing
// formats of io/packing_file.hpp, optionally repeated periodically
// (dynamics/replicate.hpp).
#include <fmt/format.h>

#include "dynamics/replicate.hpp"
#include "io/packing_file.hpp"
#include "packwave/commands/commands.hpp"
#include "session/setup.hpp"

namespace packwave::cli {

namespace {

struct ConvertCommand : Command {
  std::string in, out;
  std::vector<int> times;

  void add_to(CLI::App& app, Common& common) override {
    sub_ = app.add_subcommand("convert", "convert a packing between state, LAMMPS data and VTK files");
    sub_->add_option("INPUT", in, "state or LAMMPS data file")->required()->check(existing_file());
    sub_->add_option("OUTPUT", out, "output; format from the extension: .pwstate, .data/.lmp, .vtu")
        ->required();
    sub_->add_option(
            "--replicate", times,
            "repeat the periodic packing K or KX,KY,KZ times along the cell vectors (contacts and their "
            "history copied; grains renumbered along a Morton curve)")
        ->delimiter(',')
        ->expected(1, 3)
        ->check(integer_in(1, 1000));
    add_common(sub_, common, false);
  }

  int run(const Common& common) override {
    if (times.size() == 2) throw InputError("--replicate: expects K or KX,KY,KZ, got two numbers");
    const Config cfg = load_common(common);
    check_output_path(out);
    (void)output_format(out);
    const int threads = static_cast<int>(cfg.run.threads);
    Simulation sim = read_packing(in, cfg, threads);
    if (!times.empty()) {
      const std::array<int, 3> k = times.size() == 1 ? std::array<int, 3>{times[0], times[0], times[0]}
                                                     : std::array<int, 3>{times[0], times[1], times[2]};
      try {
        sim = replicate(sim, k, threads);
      } catch (const InputError& e) {  // replicate's own checks (a sample in walls), with the option and file
        throw InputError(fmt::format("--replicate: {}: {}", in, e.what()));
      }
    }
    write_packing(out, sim);
    fmt::print("wrote {} ({} grains)\n", out, sim.grains().size());
    return 0;
  }
};

}  // namespace

std::unique_ptr<Command> make_convert_command() { return std::make_unique<ConvertCommand>(); }

}  // namespace packwave::cli
