// `packwave compress STATE`: a loading path (protocols/pressure_path.hpp:
// isotropic, oedometric or triaxial), each step to equilibrium, its moduli, one
// row of DIR/path.csv (io/path_table.hpp) and one state per step; --resume
// continues after the last completed step.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include "elasticity/christoffel.hpp"
#include "io/atomic_file.hpp"
#include "io/directory_lock.hpp"
#include "io/path_table.hpp"
#include "io/state_file.hpp"
#include "packwave/commands/commands.hpp"
#include "packwave/progress.hpp"
#include "session/compress.hpp"
#include "session/setup.hpp"

namespace packwave::cli {

namespace {

namespace fs = std::filesystem;

struct CompressCommand : Command {
  std::string file;
  std::vector<double> pressures;
  bool cycle = false;
  std::string output;
  bool resume = false;
  bool no_moduli = false;
  std::string path = "isotropic";
  std::string axis_name = "z";
  double axial_strain = 0.0;
  int strain_steps = 20;

  void add_to(CLI::App& app, Common& common) override {
    sub_ = app.add_subcommand("compress", "follow a loading path from a state, each step to equilibrium");
    sub_->add_option("STATE", file, "starting equilibrium state")->required()->check(existing_file());
    sub_->add_option(
            "--path", path,
            "isotropic (every axis at the pressure), oedometric (the axial stress at the target, the "
            "lateral cell lengths fixed) or triaxial (the lateral stresses at the one pressure, the axial "
            "strain in steps to --axial-strain)")
        ->check(one_of(enum_names<Loading>()));
    sub_->add_option("--axis", axis_name, "loading axis of an oedometric or triaxial path (default z)")
        ->check(one_of({"x", "y", "z"}));
    sub_->add_option("--axial-strain", axial_strain,
                     "triaxial: the final axial strain, compression positive (0 < E <= 0.5)")
        ->check(positive_number(""));
    sub_->add_option("--strain-steps", strain_steps,
                     "triaxial: the number of equal strain steps (default 20)")
        ->check(integer_in(1, 100000));
    sub_->add_option(
            "--pressures", pressures,
            "comma-separated pressures [Pa], isotropic or axial (default: 1e4,3.16e4,...,1e8, the paper's "
            "half-decades)")
        ->delimiter(',')
        ->check(positive_number("Pa"));
    sub_->add_flag("--cycle", cycle, "come back down the same pressures after the last one");
    sub_->add_option("--output", output, "output directory (path.csv, one state per pressure)")->required();
    sub_->add_flag("--resume", resume, "continue a path from the last completed step in --output");
    sub_->add_flag("--no-moduli", no_moduli,
                   "do not compute the elastic moduli of each state (columns B ... left empty)");
    add_common(sub_, common);
  }

  int run(const Common& common) override {
    const Config cfg = load_common(common);
    session::CompressRequest request;
    request.loading = to_enum<Loading>(path);  // one of the names, by the option's check
    if (sub_->count("--axis")) request.axis = axis_name[0] - 'x';
    request.pressures = pressures;
    request.cycle = cycle;
    if (sub_->count("--axial-strain")) request.axial_strain = axial_strain;
    if (sub_->count("--strain-steps")) request.strain_steps = strain_steps;
    request.moduli = !no_moduli;
    request.output = output;
    request.resume = resume;
    request.state = file;
    session::check_compress_request(request, session::ArgumentStyle::Cli);
    Simulation sim = read_packing(file, cfg, static_cast<int>(cfg.run.threads));
    Progress progress(common.json);
    session::CompressObserver observer;
    observer.checked = [&](const Simulation& s, const EquilibriumResiduals& r) {
      progress.update(fmt::format("step {}  P {:.4g} Pa  Phi {:.4f}  worst residual/tol {:.3g}", s.step(),
                                  s.pressure(), s.solid_fraction(), r.worst_ratio(cfg.equilibrium)));
      return true;
    };
    observer.step = [&](const session::CompressStep& step) {
      progress.finish();
      if (!common.json) print_step(step.result, step.row, request.loading, step.moduli);
      return true;
    };
    const session::CompressResult r =
        session::compress(sim, cfg, request, observer, session::ArgumentStyle::Cli);
    progress.finish();
    if (common.json)
      print_json(Json{{"table", r.table.string()},
                      {"completed", r.completed},
                      {"left_domain", r.left_domain},
                      {"renumbered", r.renumbered}});
    else
      fmt::print("wrote {}{}\n", r.table.string(), r.renumbered ? kRenumberedNote : "");
    if (!r.completed) {
      const std::string why =
          r.left_domain.empty()
              ? fmt::format("the path stopped at a step without equilibrium (see {})", r.table.string())
              : r.left_domain;
      std::fprintf(stderr, "packwave: %s\n", why.c_str());
      return 1;
    }
    return 0;
  }

  static void print_step(const PathResult& r, const PathRow& row, Loading loading,
                         const std::optional<Moduli>& moduli) {
    std::string mod;
    if (moduli)
      mod = has_moduli(moduli->status) ? fmt::format("  B {:.4g} G {:.4g} Pa  V_P {:.1f} V_S {:.1f} m/s",
                                                     moduli->bulk, moduli->shear, moduli->v_p, moduli->v_s)
                                       : fmt::format("  moduli: {}", moduli->message);
    if (loading == Loading::Triaxial) {
      fmt::print(
          "{:>2} eps_a {:.4f}  p {:>10.4g} Pa  q/p {:.4f}  angle {:.2f} deg  eps_v {:+.5f}  z* {:.4f}  "
          "sliding {:.3f}  equilibrium {}  {} steps  {:.1f} s{}\n",
          r.point.index, r.point.axial_strain, row.p, row.q_over_p, row.friction_angle, row.eps_v,
          r.stats.z_star, r.stats.sliding_fraction, r.outcome.equilibrium ? "yes" : "NO", r.outcome.steps,
          r.wall_seconds, mod);
      return;
    }
    fmt::print(
        "{:>2} {:>9} P {:>10.4g} Pa  Phi {:.5f}  z* {:.4f}  x0 {:.4f}  equilibrium {}  {} steps  {:.1f} "
        "s{}\n",
        r.point.index, r.point.unloading ? "unloading" : "loading", r.stats.pressure, r.stats.phi,
        r.stats.z_star, r.stats.x0, r.outcome.equilibrium ? "yes" : "NO", r.outcome.steps, r.wall_seconds,
        mod);
  }
};

}  // namespace

std::unique_ptr<Command> make_compress_command() { return std::make_unique<CompressCommand>(); }

}  // namespace packwave::cli
