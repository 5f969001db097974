// `packwave info FILE`: the measurements of a packing (docs/physics.md, section 6).
#include <fmt/format.h>

#include "io/packing_file.hpp"
#include "packwave/commands/commands.hpp"
#include "session/setup.hpp"

namespace packwave::cli {

namespace {

struct InfoCommand : Command {
  std::string file;

  void add_to(CLI::App& app, Common& common) override {
    sub_ = app.add_subcommand("info", "summarise a packing (state file or LAMMPS data file)");
    sub_->add_option("FILE", file, "packwave state (.pwstate) or LAMMPS data file (atom_style sphere)")
        ->required()
        ->check(existing_file());
    add_common(sub_, common);
  }

  int run(const Common& common) override {
    const Config cfg = load_common(common);
    PackingFormat format;
    const Simulation sim = read_packing(file, cfg, static_cast<int>(cfg.run.threads), &format);
    const PackingStats s = packing_stats(sim);
    if (common.json) {
      Json o = packing_info_json(sim, s);
      o["file"] = file;
      o["format"] = to_string(format);
      print_json(o);
    } else {
      fmt::print("file                {} ({})\n", file,
                 format == PackingFormat::State ? "packwave state" : "LAMMPS data");
      fmt::print("step                {}\n", sim.step());
      print_stats(s);
      for (const Wall& w : sim.walls().walls)
        fmt::print("wall {:<14} {} {}, at {:.6g} m, force ({:.4g}, {:.4g}, {:.4g}) N\n", w.name,
                   to_string(w.shape), to_string(w.drive), w.position, w.force.x(), w.force.y(), w.force.z());
    }
    return 0;
  }
};

}  // namespace

std::unique_ptr<Command> make_info_command() { return std::make_unique<InfoCommand>(); }

}  // namespace packwave::cli
