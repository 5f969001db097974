#include "session/prepare.hpp"

#include <fmt/format.h>

#include <chrono>

#include "config/domain.hpp"
#include "dynamics/grain_order.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/directory_lock.hpp"
#include "io/state_file.hpp"
#include "report/reports.hpp"
#include "session/resources.hpp"
#include "session/setup.hpp"

namespace packwave::session {

namespace {

namespace fs = std::filesystem;

/// Where the run starts: a fresh gas, an A state (C --from) or a checkpoint.
struct Start {
  std::optional<Simulation> sim;  ///< empty: the gas
  PreparationStart stage;
  long first_step = 0;         ///< step counter when the procedure began (C: that of its A state)
  long prior_evaluations = 0;  ///< the minimiser's evaluations before the checkpoint
  std::optional<PrepareResume> resumed;
  bool already_complete = false;
};

/// The option of `from` as each door spells it.
std::string from_name(ArgumentStyle style) { return style == ArgumentStyle::Cli ? "--from" : "from_state"; }

Start find_start(const Config& cfg, const PrepareRequest& req, int threads, ArgumentStyle style) {
  Start s;
  const std::string protocol = to_string(req.protocol);
  if (req.resume && !req.output.empty()) {
    if (auto ck = load_checkpoint(req.output, threads, cfg.validation)) {
      if (ck->record.protocol != protocol)
        throw InputError(fmt::format("{}: the checkpoint is of procedure {}, not {}",
                                     checkpoint_path(req.output).string(), ck->record.protocol, protocol));
      s.first_step = ck->record.first_step;
      s.prior_evaluations = ck->record.evaluations;
      s.stage = {checkpoint_stage(ck->record.stage, checkpoint_path(req.output).string()), true};
      s.resumed = PrepareResume{s.stage.stage, ck->record.step};
      s.sim.emplace(std::move(ck->sim));
      return s;
    }
    if (fs::exists(req.output / "summary.json") &&
        fs::exists(req.output / (std::string("state") + kStateExtension))) {
      s.already_complete = true;
      return s;
    }
  }
  if (!req.from.empty()) {
    s.sim.emplace(read_packing(req.from, cfg, threads));
    if (s.sim->law().friction != 0.0)
      throw InputError(
          fmt::format("{}: {} needs a frictionless (procedure A) state, this one has friction {}",
                      req.from.string(), from_name(style), s.sim->law().friction));
    s.stage = {PreparationStage::Mixing, false};
    s.first_step = s.sim->step();
  }
  return s;
}

/// The checkpoint policy: during compressions every run.checkpoint_interval
/// steps (the mixing of C restarts from its A state, the minimisation from the
/// assembly's last checkpoint), and once as the unloading starts, the state at
/// rest at the preload.
class Checkpoints {
 public:
  Checkpoints(const fs::path& dir, long interval, std::string protocol, long first_step,
              long prior_evaluations, long step_at_start)
      : dir_(dir),
        interval_(dir.empty() ? 0 : interval),
        protocol_(std::move(protocol)),
        first_step_(first_step),
        prior_evaluations_(prior_evaluations),
        last_(step_at_start) {}

  void offer(PreparationStage stage, const Simulation& s, long minimiser_evaluations) {
    if (interval_ <= 0) return;
    const bool compressing = stage != PreparationStage::Mixing && stage != PreparationStage::Minimisation &&
                             stage != PreparationStage::Unloading;
    const bool unloading_starts = stage == PreparationStage::Unloading && !unloading_saved_;
    if (!unloading_starts && !(compressing && s.step() - last_ >= interval_)) return;
    save_checkpoint(
        dir_, s,
        {protocol_, to_string(stage), s.step(), first_step_, prior_evaluations_ + minimiser_evaluations});
    last_ = s.step();
    if (unloading_starts) unloading_saved_ = true;
  }

 private:
  fs::path dir_;
  long interval_;
  std::string protocol_;
  long first_step_, prior_evaluations_, last_;
  bool unloading_saved_ = false;
};

}  // namespace

PrepareResult prepare(const Config& cfg, const PrepareRequest& req, const PrepareObserver& observer,
                      ArgumentStyle style) {
  if (!req.from.empty() && req.protocol != Protocol::C)
    throw InputError(from_name(style) + ": only procedure C starts from an existing (A) state");
  // The assembly pressure within the model's domain (config/domain.hpp), named as
  // it comes: the option, or the key of a configuration.
  if (const std::string e = stress_domain_error(cfg, cfg.preparation.pressure,
                                                argument_name("pressure", style) + " (preparation.pressure)");
      !e.empty())
    throw InputError(e);
  const PreparationPlan plan = preparation_plan(cfg, req.protocol);
  const std::string protocol = to_string(req.protocol);
  std::optional<DirectoryLock> lock;
  if (!req.output.empty()) {
    fs::create_directories(req.output);
    lock.emplace(req.output);
  }
  const int threads = static_cast<int>(cfg.run.threads);
  Start start = find_start(cfg, req, threads, style);
  PrepareResult result;
  if (start.already_complete) {
    result.already_complete = true;
    return result;
  }
  result.resumed = start.resumed;
  result.assembly_friction = assembly_friction(plan);
  if (start.resumed && observer.resumed) observer.resumed(*start.resumed);
  const bool from_packing = start.sim.has_value();
  Simulation sim = from_packing ? std::move(*start.sim) : make_gas_simulation(cfg, assembly_friction(plan));
  // A packing in another program's order is threaded badly (dynamics/grain_order.hpp);
  // a resumed preparation keeps the order its start gave it.
  result.renumbered = from_packing && !start.resumed && renumber_if_scattered(sim);
  choose_threads(sim, cfg.run.threads, from_packing ? ThreadTrial::Packing : ThreadTrial::Gas);

  const EquilibriumTolerances& tol = plan.settings.compression.tolerances;
  const long step_at_start = sim.step();
  Checkpoints checkpoints(req.output, cfg.run.checkpoint_interval, protocol, start.first_step,
                          start.prior_evaluations, step_at_start);
  long last_step = sim.step();
  auto last_time = std::chrono::steady_clock::now();
  double rate = 0.0;
  const PreparationProgress cb = [&](PreparationStage stage, const Simulation& s,
                                     const EquilibriumResiduals& r, long evaluations) {
    const auto now = std::chrono::steady_clock::now();
    const double dtw = std::chrono::duration<double>(now - last_time).count();
    if (dtw > 0.5) {
      rate = (s.step() - last_step) / dtw;
      last_step = s.step();
      last_time = now;
    }
    const long minimiser_evaluations = evaluations - (s.step() - step_at_start);
    checkpoints.offer(stage, s, minimiser_evaluations);
    if (!observer.progress) return true;
    PrepareProgress p;
    p.stage = stage;
    p.minimising = stage == PreparationStage::Minimisation || stage == PreparationStage::Unloading;
    p.step = s.step();
    p.evaluations = evaluations;
    p.minimiser_evaluations = minimiser_evaluations;
    p.pressure = s.pressure();
    p.phi = s.solid_fraction();
    p.worst_residual = r.worst_ratio(tol);
    p.residuals = r;
    p.steps_per_second = rate;
    return observer.progress(p);
  };
  const auto t0 = std::chrono::steady_clock::now();
  result.outcome = prepare_packing(sim, plan, cb, start.stage);
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  result.stats = packing_stats(sim);
  const PreparationOutcome& out = result.outcome;
  const long steps = start.first_step >= 0 ? sim.step() - start.first_step : out.steps;
  const long evaluations = steps + start.prior_evaluations + (out.force_evaluations - out.steps);
  result.summary = preparation_summary_json(
      sim, result.stats, out,
      {protocol, static_cast<long long>(cfg.preparation.seed), cfg.preparation.pressure, steps, evaluations,
       start.stage.resumed, result.wall_seconds, plan.settings.time_step});
  if (result.renumbered) result.summary["renumbered"] = true;
  // A state beyond the small overlaps Hertz's law vouches for is not kept
  // (config/domain.hpp): its summary says why, and no state is written.
  // (A run stopped by its observer is checked when it is resumed and finishes.)
  if (const double h = mean_overlap_over_diameter(sim);
      out.status != RunStatus::Stopped && h > cfg.validation.max_mean_overlap) {
    result.left_domain = fmt::format(
        "the prepared state left the model's domain: mean overlap {:.3g} diameters at {:.4g} Pa, beyond "
        "validation.max_mean_overlap {:g} (config/domain.hpp); it is not written",
        h, sim.pressure(), cfg.validation.max_mean_overlap);
    result.summary["left_domain"] = result.left_domain;
    if (!req.output.empty())
      write_file_atomically(req.output / "summary.json", json_text(result.summary) + "\n");
    result.sim.emplace(std::move(sim));
    return result;
  }
  // A run stopped by its observer (Python's callback, Ctrl-C there) is not
  // finished: nothing final is written, so that --resume continues from its
  // last checkpoint (or from the start) instead of taking it for complete.
  if (!req.output.empty() && out.status != RunStatus::Stopped) {
    result.state_path = req.output / (std::string("state") + kStateExtension);
    save_state(result.state_path, sim);
    result.summary["state"] = result.state_path.string();
    write_file_atomically(req.output / "summary.json", json_text(result.summary) + "\n");
    if (out.equilibrium) remove_checkpoint(req.output);  // no longer needed
  }
  result.sim.emplace(std::move(sim));
  return result;
}

}  // namespace packwave::session
