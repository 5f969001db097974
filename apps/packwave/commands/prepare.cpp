// `packwave prepare --protocol A|B|C|D`: a granular gas assembled by one of the
// procedures of docs/physics.md, section 5 (protocols/preparation.hpp), with
// checkpoints (io/checkpoint.hpp) and --resume.
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <optional>

#include "config/setup.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/directory_lock.hpp"
#include "io/state_file.hpp"
#include "packwave/commands/commands.hpp"
#include "packwave/progress.hpp"

namespace packwave::cli {

namespace {

namespace fs = std::filesystem;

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
        ->check(integer_in(2, 100000000));
    sub_->add_option("--seed", seed, "random seed (default: preparation.seed)")
        ->check(integer_in(0, 9000000000000000000L));
    sub_->add_option("--pressure", pressure, "assembly pressure P0 [Pa] (default: preparation.pressure)")
        ->check(positive_number("Pa"));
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
    const Protocol proto = to_enum<Protocol>(protocol);
    if (!from.empty() && proto != Protocol::C)
      throw InputError("--from: only procedure C starts from an existing (A) state");
    const PreparationPlan plan = preparation_plan(cfg, proto);
    const fs::path dir(output);
    fs::create_directories(dir);
    const DirectoryLock lock(dir);
    const int threads = static_cast<int>(cfg.run.threads);

    PreparationStart start;
    std::optional<Simulation> loaded;
    long first_step = 0;         // step counter when the procedure began (C: that of its A state)
    long prior_evaluations = 0;  // the minimiser's evaluations before the checkpoint
    const fs::path state_path = dir / (std::string("state") + kStateExtension);
    if (resume) {
      if (auto ck = load_checkpoint(dir, threads, cfg.validation)) {
        if (ck->record.protocol != protocol)
          throw InputError(fmt::format("{}: the checkpoint is of procedure {}, not {}",
                                       checkpoint_path(dir).string(), ck->record.protocol, protocol));
        first_step = ck->record.first_step;
        prior_evaluations = ck->record.evaluations;
        start = {checkpoint_stage(ck->record.stage, checkpoint_path(dir).string()), true};
        if (!common.json)
          fmt::print("resuming procedure {} at step {} ({})\n", protocol, ck->record.step,
                     to_string(start.stage));
        loaded.emplace(std::move(ck->sim));
      } else if (fs::exists(dir / "summary.json") && fs::exists(state_path)) {
        if (!common.json) fmt::print("{}: already complete (summary.json present)\n", dir.string());
        return 0;
      }
    }
    if (!loaded && !from.empty()) {
      loaded.emplace(read_packing(from, cfg, threads));
      if (loaded->law().friction != 0.0)
        throw InputError(
            fmt::format("{}: --from needs a frictionless (procedure A) state, this one has friction {}", from,
                        loaded->law().friction));
      start = {PreparationStage::Mixing, false};
      first_step = loaded->step();
    }
    Simulation sim = loaded ? std::move(*loaded) : make_gas_simulation(cfg, assembly_friction(plan));
    sim.set_threads(threads);
    // auto: measured on the start when that is a packing (--from, --resume);
    // from the gas, the grain count's (set_threads(0)): the dilute gas of step 0
    // is not the run, whose steps (or the minimiser's evaluations) are on a
    // denser and denser packing. At 4000 grains the trial on the gas kept one
    // thread for procedure A, whose preparation two threads run 1.32x faster,
    // and D 1.44x (docs/performance.md, "Two threads", December 18, 2026).
    if (threads == 0 && loaded) sim.set_threads(measured_auto_threads(sim));

    const EquilibriumTolerances& tol = plan.settings.compression.tolerances;
    Progress progress(common.json);
    long last_step = sim.step();
    long last_checkpoint = sim.step();
    auto last_time = std::chrono::steady_clock::now();
    double rate = 0.0;
    const long step_at_start = sim.step();
    bool unloading_saved = false;  // the checkpoint at the start of the unloading
    const PreparationProgress cb = [&](PreparationStage stage, const Simulation& s,
                                       const EquilibriumResiduals& r, long evaluations) {
      const auto now = std::chrono::steady_clock::now();
      const double dtw = std::chrono::duration<double>(now - last_time).count();
      if (dtw > 0.5) {
        rate = (s.step() - last_step) / dtw;
        last_step = s.step();
        last_time = now;
      }
      // Checkpoints during compressions (the mixing of C restarts from its A
      // state; the minimisation from the assembly's last one), and once at the
      // start of the unloading, the state at rest at the preload.
      const bool compressing = stage != PreparationStage::Mixing && stage != PreparationStage::Minimisation &&
                               stage != PreparationStage::Unloading;
      const long minimiser_evaluations = evaluations - (s.step() - step_at_start);
      const bool unloading_starts = stage == PreparationStage::Unloading && !unloading_saved;
      if (cfg.run.checkpoint_interval > 0 &&
          (unloading_starts || (compressing && s.step() - last_checkpoint >= cfg.run.checkpoint_interval))) {
        save_checkpoint(
            dir, s,
            {protocol, to_string(stage), s.step(), first_step, prior_evaluations + minimiser_evaluations});
        last_checkpoint = s.step();
        if (unloading_starts) unloading_saved = true;
      }
      const bool minimising = stage == PreparationStage::Minimisation || stage == PreparationStage::Unloading;
      progress.update(fmt::format(
          "{} {}  {}  P {:.4g} Pa  Phi {:.4f}  worst residual/tol {:.3g} (force {:.2e}/{:.0e}){}", protocol,
          to_string(stage),
          minimising ? fmt::format("evaluation {}", minimiser_evaluations) : fmt::format("step {}", s.step()),
          s.pressure(), s.solid_fraction(), r.worst_ratio(tol), r.force, tol.force,
          minimising ? std::string() : fmt::format("  {:.3g} steps/s", rate)));
      return true;
    };
    const auto t0 = std::chrono::steady_clock::now();
    const PreparationOutcome out = prepare_packing(sim, plan, cb, start);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    progress.finish();

    save_state(state_path, sim);
    const PackingStats s = packing_stats(sim);
    const long steps = first_step >= 0 ? sim.step() - first_step : out.steps;
    const long evaluations = steps + prior_evaluations + (out.force_evaluations - out.steps);
    Json j = preparation_summary_json(
        sim, s, out,
        {protocol, static_cast<long long>(cfg.preparation.seed), cfg.preparation.pressure, steps, evaluations,
         start.resumed, wall, plan.settings.time_step});
    j["state"] = state_path.string();
    write_file_atomically(dir / "summary.json", json_text(j) + "\n");
    if (out.equilibrium) remove_checkpoint(dir);  // no longer needed
    if (common.json) {
      print_json(j);
    } else {
      fmt::print("protocol {} (assembly friction {}), {} grains, seed {}, P0 = {:.4g} Pa\n", protocol,
                 assembly_friction(plan), s.grains, cfg.preparation.seed, cfg.preparation.pressure);
      if (out.mixing)
        fmt::print(
            "mixing              {} steps, mean square displacement {:.3g} a^2 (target {}{}), {} "
            "contacts after dilation\n",
            out.mixing->steps, out.mixing->msd, plan.mixing.msd_target,
            out.mixing->reached ? ", reached" : (out.mixing->plateau ? ", levelled off" : ", budget spent"),
            out.mixing->contacts_after_dilation);
      print_stats(s);
      fmt::print("equilibrium         {}  ({})\n", out.equilibrium ? "yes" : "NO",
                 residual_text(out.residuals, tol));
      if (out.preload)
        fmt::print("preload             {:.4g} Pa: {} after {} force evaluations\n", out.preload_pressure,
                   to_string(out.preload->status), out.preload->evaluations);
      if (out.minimiser)
        fmt::print("minimiser           {} after {} force evaluations (enthalpy {:.6g} -> {:.6g} J){}\n",
                   to_string(out.minimiser->status), out.minimiser->evaluations,
                   out.minimiser->enthalpy_start, out.minimiser->enthalpy_end,
                   out.minimiser->converged() ? "" : ": the dynamics finished the end game");
      fmt::print("steps               {} in {:.2f} s ({} force evaluations)\n", out.steps, wall,
                 out.force_evaluations);
      for (const StageCost& c : out.stages)
        fmt::print("  {:<17} {:>9} force evaluations  {:8.2f} s\n", c.stage, c.evaluations, c.seconds);
      fmt::print("wrote               {} and {}\n", state_path.string(), (dir / "summary.json").string());
    }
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
          plan.mixing.msd_target);
    return 0;
  }
};

}  // namespace

std::unique_ptr<Command> make_prepare_command() { return std::make_unique<PrepareCommand>(); }

}  // namespace packwave::cli
