// `packwave run FILE --steps N --output OUT`: plain dynamics, under stress,
// strain or mixed control of the cell (dynamics/cell_control.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>
#include <sstream>

#include "core/parse.hpp"
#include "io/packing_file.hpp"
#include "packwave/commands/commands.hpp"
#include "packwave/progress.hpp"
#include "session/run.hpp"
#include "session/setup.hpp"

namespace packwave::cli {

namespace {

struct RunCommand : Command {
  std::string file;
  long steps = 0;
  std::string output;
  std::optional<double> friction, dt, pressure, strain_rate;
  std::string axis_control;
  long checkpoint_interval = 0;

  void add_to(CLI::App& app, Common& common) override {
    sub_ = app.add_subcommand("run", "advance a packing by plain dynamics");
    sub_->add_option("FILE", file, "input packing (state or LAMMPS data file)")
        ->required()
        ->check(existing_file());
    sub_->add_option("--steps", steps, "number of time steps")->required()->check(integer_in(0, 1L << 50));
    sub_->add_option("--output", output, "output packing (.pwstate, .data/.lmp, .vtu)")->required();
    sub_->add_option("--friction", friction, "set the friction coefficient mu")
        ->check(declared("contact.friction"));
    sub_->add_option("--dt", dt, "time step [s]")->check(positive_number("s"));
    auto* p = sub_->add_option("--pressure", pressure, "isotropic stress control at this pressure [Pa]")
                  ->check(number_in(-1e12, 1e12, "Pa"));
    auto* s = sub_->add_option("--strain-rate", strain_rate, "isotropic strain control at this rate [1/s]")
                  ->check(number_in(-1e6, 1e6, "1/s"));
    auto* a = sub_->add_option("--axis-control", axis_control,
                               "per-axis control, e.g. stress:1e4,stress:1e4,strain:-0.1 (x,y,z; Pa or 1/s)")
                  ->check(CLI::Validator(
                      [](std::string& text) {
                        CellDrive d;
                        return session::parse_axis_control(text, d);
                      },
                      "SPEC", ""));
    p->excludes(s)->excludes(a);
    s->excludes(a);
    sub_->add_option("--checkpoint-interval", checkpoint_interval,
                     "also write the output every N steps (atomically)")
        ->check(integer_in(0, 1L << 50));
    add_common(sub_, common);
  }

  int run(const Common& common) override {
    const Config cfg = load_common(common);
    session::RunRequest request;
    request.steps = steps;
    request.friction = friction;
    request.time_step = dt;
    request.output = output;
    request.checkpoint_interval = checkpoint_interval;
    session::check_run_request(request);
    Simulation sim = read_packing(file, cfg, static_cast<int>(cfg.run.threads));
    CellDrive drive = sim.control().drive;
    if (pressure) drive = CellDrive::isotropic_pressure(*pressure);
    if (strain_rate) drive = CellDrive::isotropic_strain_rate(*strain_rate);
    if (!axis_control.empty()) (void)session::parse_axis_control(axis_control, drive);
    request.drive = drive;
    Progress progress(common.json);
    const session::RunResult r = session::run(sim, cfg, request, [&](const session::RunProgress& p) {
      progress.update(fmt::format("step {}/{}  P {:.4g} Pa  Phi {:.4f}  {:.3g} steps/s  ETA {:.0f} s", p.done,
                                  p.steps, p.pressure, p.phi, p.steps_per_second,
                                  (p.steps - p.done) / std::max(p.steps_per_second, 1e-9)));
      return true;
    });
    progress.finish();
    if (common.json) {
      print_json(r.json);
    } else {
      fmt::print("advanced {} steps in {:.3f} s ({:.3g} particle-steps/s on {} thread(s))\n", r.report.steps,
                 r.wall_seconds, r.json["particle_steps_per_second"].get<double>(), sim.threads());
      fmt::print("pressure {:.6g} Pa, Phi {:.5f}; {}{}\n", sim.pressure(), sim.solid_fraction(),
                 r.left_domain.empty() ? "wrote " + output : "nothing written",
                 r.json["renumbered"].get<bool>() ? kRenumberedNote : "");
    }
    if (!r.left_domain.empty()) {
      std::fprintf(stderr, "packwave: %s\n", r.left_domain.c_str());
      return 1;
    }
    if (r.report.status == RunStatus::NumericalTrouble) {
      std::fprintf(stderr, "packwave: numerical trouble: %s\n", r.report.message.c_str());
      return 1;
    }
    return 0;
  }
};

}  // namespace

std::unique_ptr<Command> make_run_command() { return std::make_unique<RunCommand>(); }

}  // namespace packwave::cli
