// `packwave prepare --protocol A|B|C|D`: the adapter of session/prepare.hpp
// (the procedures of docs/physics.md section 5, checkpoints and --resume):
// options in, the result printed.
#include <fmt/format.h>

#include <cstdio>
#include <optional>

#include "packwave/commands/commands.hpp"
#include "packwave/progress.hpp"
#include "session/prepare.hpp"

namespace packwave::cli {

namespace {

const std::string kAspectForm = "three positive numbers AX,AY,AZ";

struct PrepareCommand : Command {
  std::string protocol = "A";
  std::optional<long> grains;
  std::optional<long> seed;
  std::optional<double> pressure;
  std::string output;
  std::string aspect;
  std::string from;
  bool resume = false;

  void add_to(CLI::App& app, Common& common) override {
    sub_ = app.add_subcommand("prepare",
                              "assemble a packing from a granular gas and compress it to equilibrium");
    sub_->add_option(
            "--protocol", protocol,
            "A (mu = 0), B (mu0 = 0.02), C (A, dilated, mixed, compressed with mu = 0.3) or D (mu = 0.3)")
        ->check(one_of(enum_names<Protocol>()));
    sub_->add_option("--grains", grains, "number of grains (default: preparation.grains)")
        ->check(declared("preparation.grains"));
    sub_->add_option("--seed", seed, "random seed (default: preparation.seed)")
        ->check(declared("preparation.seed"));
    sub_->add_option("--pressure", pressure, "assembly pressure P0 [Pa] (default: preparation.pressure)")
        ->check(declared("preparation.pressure"));
    sub_->add_option("--aspect", aspect,
                     "relative edge lengths AX,AY,AZ of the cell (default 1,1,1; 1,1,16: a sample 16 times "
                     "longer along z, for pulses: packwave pulse)")
        ->check(CLI::Validator(
            [](std::string& text) {
              Vec3 v;
              return parse_triple(text, v, true, kAspectForm);
            },
            "AX,AY,AZ", ""));
    sub_->add_option("--output", output, "output directory (state.pwstate, summary.json)")->required();
    sub_->add_option("--from", from, "procedure C only: start from this equilibrated A state")
        ->check(existing_file());
    sub_->add_flag("--resume", resume,
                   "continue from DIR/checkpoint.pwstate (written every run.checkpoint_interval steps)");
    add_common(sub_, common);
  }

  int run(const Common& common) override {
    Config cfg = load_common(common);
    if (grains) cfg.preparation.grains = *grains;
    if (seed) cfg.preparation.seed = *seed;
    if (pressure) cfg.preparation.pressure = *pressure;
    if (!aspect.empty()) (void)parse_triple(aspect, cfg.preparation.aspect, true, kAspectForm);
    const session::PrepareRequest request{to_enum<Protocol>(protocol), from, output, resume};
    const EquilibriumTolerances& tol = cfg.equilibrium;
    Progress progress(common.json);
    session::PrepareObserver observer;
    observer.resumed = [&](const session::PrepareResume& r) {
      if (!common.json)
        fmt::print("resuming procedure {} at step {} ({})\n", protocol, r.step, to_string(r.stage));
    };
    observer.progress = [&](const session::PrepareProgress& p) {
      progress.update(
          fmt::format("{} {}  {}  P {:.4g} Pa  Phi {:.4f}  worst residual/tol {:.3g} (force {:.2e}/{:.0e}){}",
                      protocol, to_string(p.stage),
                      p.minimising ? fmt::format("evaluation {}", p.minimiser_evaluations)
                                   : fmt::format("step {}", p.step),
                      p.pressure, p.phi, p.worst_residual, p.residuals.force, tol.force,
                      p.minimising ? std::string() : fmt::format("  {:.3g} steps/s", p.steps_per_second)));
      return true;
    };
    const session::PrepareResult r = session::prepare(cfg, request, observer, session::ArgumentStyle::Cli);
    progress.finish();
    if (r.already_complete) {
      if (!common.json) fmt::print("{}: already complete (summary.json present)\n", output);
      return 0;
    }
    if (common.json)
      print_json(r.summary);
    else
      print_text(r, cfg);
    if (!r.left_domain.empty()) {
      std::fprintf(stderr, "packwave: %s\n", r.left_domain.c_str());
      return 1;
    }
    return exit_code(r.outcome, cfg);
  }

  void print_text(const session::PrepareResult& r, const Config& cfg) const {
    const PreparationOutcome& out = r.outcome;
    const PackingStats& s = r.stats;
    fmt::print("protocol {} (assembly friction {}), {} grains, seed {}, P0 = {:.4g} Pa\n", protocol,
               r.assembly_friction, s.grains, cfg.preparation.seed, cfg.preparation.pressure);
    if (out.mixing)
      fmt::print(
          "mixing              {} steps, mean square displacement {:.3g} a^2 (target {}{}), {} "
          "contacts after dilation\n",
          out.mixing->steps, out.mixing->msd, cfg.mixing.msd_target,
          out.mixing->reached ? ", reached" : (out.mixing->plateau ? ", levelled off" : ", budget spent"),
          out.mixing->contacts_after_dilation);
    print_stats(s);
    fmt::print("equilibrium         {}  ({})\n", out.equilibrium ? "yes" : "NO",
               residual_text(out.residuals, cfg.equilibrium));
    if (out.preload)
      fmt::print("preload             {:.4g} Pa: {} after {} force evaluations\n", out.preload_pressure,
                 to_string(out.preload->status), out.preload->evaluations);
    if (out.minimiser)
      fmt::print("minimiser           {} after {} force evaluations (enthalpy {:.6g} -> {:.6g} J){}\n",
                 to_string(out.minimiser->status), out.minimiser->evaluations, out.minimiser->enthalpy_start,
                 out.minimiser->enthalpy_end,
                 out.minimiser->converged() ? "" : ": the dynamics finished the end game");
    fmt::print("steps               {} in {:.2f} s ({} force evaluations)\n", out.steps, r.wall_seconds,
               out.force_evaluations);
    for (const StageCost& c : out.stages)
      fmt::print("  {:<17} {:>9} force evaluations  {:8.2f} s\n", c.stage, c.evaluations, c.seconds);
    if (!r.state_path.empty())
      fmt::print("wrote               {} and {}{}\n", r.state_path.string(),
                 (r.state_path.parent_path() / "summary.json").string(), r.renumbered ? kRenumberedNote : "");
  }

  [[nodiscard]] static int exit_code(const PreparationOutcome& out, const Config& cfg) {
    const EquilibriumTolerances& tol = cfg.equilibrium;
    if (out.status == RunStatus::NumericalTrouble) {
      std::fprintf(stderr, "packwave: numerical trouble in %s: %s\n", out.failed_stage.c_str(),
                   out.message.c_str());
      return 1;
    }
    if (!out.equilibrium) {
      std::fprintf(stderr, "packwave: no equilibrium in %s within the step budget: %s\n",
                   out.failed_stage.c_str(), residual_text(out.residuals, tol).c_str());
      return 1;
    }
    if (out.mixing && !out.mixing->reached)
      std::fprintf(
          stderr,
          "packwave: note: the mixing ended %s at a mean square displacement of %.3g a^2 (target %.3g)\n",
          out.mixing->plateau ? "on a plateau" : "at mixing.max_steps", out.mixing->msd,
          cfg.mixing.msd_target);
    return 0;
  }
};

}  // namespace

std::unique_ptr<Command> make_prepare_command() { return std::make_unique<PrepareCommand>(); }

}  // namespace packwave::cli
