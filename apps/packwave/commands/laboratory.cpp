// `packwave laboratory --config F --output DIR`: the laboratory's sample made
// as the configuration's [laboratory] section says (a container, gravity,
// the deposition) and taken through the laboratory's oedometric path, piston
// to piston (session/laboratory.hpp; docs/laboratory.md).
#include <fmt/format.h>

#include <cstdio>
#include <optional>

#include "packwave/commands/commands.hpp"
#include "packwave/progress.hpp"
#include "session/laboratory.hpp"

namespace packwave::cli {

namespace {

struct LaboratoryCommand : Command {
  std::string output;
  bool resume = false;
  bool deposit_only = false;
  std::string deposition;
  std::optional<long> seed;

  void add_to(CLI::App& app, Common& common) override {
    sub_ =
        app.add_subcommand("laboratory",
                           "make the laboratory's sample (container, gravity, pouring, taps) and load it in "
                           "the oedometer");
    sub_->add_option("--output", output,
                     "output directory (deposited.pwstate, step_NN.pwstate, laboratory.csv, profiles.csv, "
                     "summary.json)")
        ->required();
    sub_->add_flag("--resume", resume, "continue from the directory's checkpoint.pwstate");
    sub_->add_flag("--deposit-only", deposit_only, "stop once the sample is deposited");
    sub_->add_option("--deposition", deposition,
                     "layers (E1), lubricated (E2) or pour: laboratory.deposition")
        ->check(one_of(enum_names<Deposition>()));
    sub_->add_option("--seed", seed, "random seed of the beads and their pouring: preparation.seed")
        ->check(declared("preparation.seed"));
    add_common(sub_, common);
  }

  int run(const Common& common) override {
    Config cfg = load_common(common);
    if (!deposition.empty()) cfg.laboratory.deposition = to_enum<Deposition>(deposition);
    if (seed) cfg.preparation.seed = *seed;
    Progress progress(common.json);
    const session::LaboratoryResult r =
        session::laboratory(cfg, {output, resume, deposit_only}, [&](const session::LaboratoryEvent& e) {
          progress.update(fmt::format("{}  step {} of about {:.2g}  {} grains  t {:.4g} s  wall {:.0f} s",
                                      e.stage, e.step, double(e.expected_steps), e.grains, e.time,
                                      e.wall_seconds));
          return true;
        });
    progress.finish();
    if (common.json) {
      print_json(r.json);
    } else if (!r.json.is_null()) {
      const Json& d = r.json["deposited"];
      fmt::print("{} {} container, {} grains deposited in {:.1f} s ({:.3g} particle-steps/s)\n",
                 r.json["deposition"].get<std::string>(), r.json["container"].get<std::string>(),
                 r.json["grains"].get<long>(), d["wall_seconds"].get<double>(),
                 d["particle_steps_per_second"].get<double>());
      if (const long n = d.value("unsettled_settlings", 0L); n > 0)
        fmt::print(
            "note: {} of the deposition's {} settlings ended at their longest (laboratory.settle_time, "
            "stiffening_time for the stiffening's stages), not at rest\n",
            n, d.value("settlings", 0L));
      fmt::print("{:>4} {:>8} {:>11} {:>11} {:>11} {:>7} {:>7} {:>7} {:>7}  {}\n", "step", "phase",
                 "sigma [Pa]", "top [Pa]", "bottom [Pa]", "K0", "Phi", "Phi_c", "z*_c", "equilibrium");
      for (const Json& row : r.json["path"]) {
        const Json& m = row["measures"];
        auto num = [](const Json& x) {
          return x.is_null() ? std::string("-") : fmt::format("{:.4f}", x.get<double>());
        };
        fmt::print("{:>4} {:>8} {:>11.4g} {:>11.4g} {:>11.4g} {:>7} {:>7} {:>7} {:>7}  {}\n",
                   row["step"].get<int>(), row["phase"].get<std::string>(), row["target"].get<double>(),
                   m["sigma_top"].get<double>(), m["sigma_bottom"].get<double>(), num(m["K0"]), num(m["phi"]),
                   num(m["phi_core"]), num(m["z_star_core"]), row["equilibrium"].get<bool>() ? "yes" : "NO");
      }
      fmt::print("wrote {}\n", output);
    }
    if (r.stopped) return 130;
    if (!r.message.empty()) {
      std::fprintf(stderr, "packwave: %s\n", r.message.c_str());
      return 1;
    }
    return r.completed ? 0 : 3;
  }
};

}  // namespace

std::unique_ptr<Command> make_laboratory_command() { return std::make_unique<LaboratoryCommand>(); }

}  // namespace packwave::cli
