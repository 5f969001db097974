#include "session/laboratory.hpp"
#include "session/setup.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <optional>

#include "analysis/packing_stats.hpp"
#include "core/errors.hpp"
#include "core/parse.hpp"
#include "io/atomic_file.hpp"
#include "io/directory_lock.hpp"
#include "io/state_file.hpp"
#include "report/laboratory_report.hpp"

namespace packwave::session {

namespace fs = std::filesystem;

LaboratoryPlan laboratory_plan(const Config& c) {
  LaboratoryPlan plan;
  plan.params = c.laboratory;
  plan.seed = static_cast<std::uint64_t>(c.preparation.seed);
  plan.friction = c.contact.friction;
  plan.damping_ratio = c.contact.damping_ratio;
  plan.dt_factor = c.integration.dt_factor;
  plan.force_factor = c.integration.force_factor;
  plan.max_inertia_number = c.cell.law.max_inertia_number;
  plan.skin = c.integration.skin;
  plan.global_damping = c.integration.global_damping;
  plan.tolerances = c.equilibrium;
  return plan;
}

namespace {

/// Where a run is, in the checkpoint's metadata.
struct Place {
  bool deposited = false;
  DepositionProgress where;
  int next_step = 0;
  Json rows = Json::array();
  std::string profiles;
  Json deposition = Json::object();
};

StateMetadata metadata_of(const Place& p) {
  StateMetadata m;
  m["laboratory.stage"] = p.deposited ? "path" : "deposition";
  m["laboratory.layer"] = std::to_string(p.where.layer);
  m["laboratory.poured"] = std::to_string(p.where.poured);
  m["laboratory.batch"] = std::to_string(p.where.batch);
  m["laboratory.tap"] = std::to_string(p.where.tap);
  m["laboratory.settled"] = p.where.settled ? "1" : "0";
  m["laboratory.stiffened"] = std::to_string(p.where.stiffened);
  m["laboratory.settlings"] = std::to_string(p.where.settlings);
  m["laboratory.unsettled"] = std::to_string(p.where.unsettled);
  m["laboratory.next_step"] = std::to_string(p.next_step);
  m["laboratory.rows"] = p.rows.dump();
  m["laboratory.profiles"] = p.profiles;
  m["laboratory.deposition"] = p.deposition.dump();
  return m;
}

Place place_of(const StateMetadata& m, const std::string& source) {
  auto get = [&](const std::string& key) -> const std::string& {
    const auto it = m.find(key);
    if (it == m.end())
      throw InputError(fmt::format("{}: not a checkpoint of `packwave laboratory` (no '{}')", source, key));
    return it->second;
  };
  auto integer = [&](const std::string& key) {
    const auto v = parse_integer(get(key));
    if (!v) throw InputError(fmt::format("{}: checkpoint entry '{}' is not an integer", source, key));
    return *v;
  };
  Place p;
  p.deposited = get("laboratory.stage") == "path";
  p.where.layer = integer("laboratory.layer");
  p.where.poured = integer("laboratory.poured");
  p.where.batch = integer("laboratory.batch");
  p.where.tap = integer("laboratory.tap");
  p.where.settled = integer("laboratory.settled") != 0;
  p.where.stiffened = integer("laboratory.stiffened");
  // Absent from the checkpoints written before the count was kept.
  p.where.settlings = m.contains("laboratory.settlings") ? integer("laboratory.settlings") : 0;
  p.where.unsettled = m.contains("laboratory.unsettled") ? integer("laboratory.unsettled") : 0;
  p.next_step = static_cast<int>(integer("laboratory.next_step"));
  p.rows = Json::parse(get("laboratory.rows"));
  p.profiles = get("laboratory.profiles");
  p.deposition = Json::parse(get("laboratory.deposition"));
  return p;
}

}  // namespace

LaboratoryResult laboratory(const Config& cfg, const LaboratoryRequest& req,
                            const std::function<bool(const LaboratoryEvent&)>& progress) {
  for (const std::string& e : laboratory_plan_errors(cfg.laboratory)) throw InputError(e);
  if (req.output.empty()) throw InputError("laboratory: an output directory is required");
  fs::create_directories(req.output);
  DirectoryLock lock(req.output);
  const fs::path checkpoint = req.output / "checkpoint.pwstate";
  const LaboratoryPlan plan = laboratory_plan(cfg);
  const auto total = static_cast<Index>(laboratory_diameters(plan.params, cfg.material, plan.seed).size());
  const int threads = cfg.run.threads > 0 ? static_cast<int>(cfg.run.threads) : auto_threads(total);
  const long expected_steps = std::lround(expected_laboratory_steps(cfg.material, plan));

  Place place;
  std::optional<Simulation> loaded;
  if (req.resume && fs::exists(checkpoint)) {
    StateMetadata meta;
    loaded.emplace(load_state(checkpoint, threads, cfg.validation, &meta));
    place = place_of(meta, checkpoint.string());
  }
  Simulation sim = loaded ? std::move(*loaded) : make_container(cfg.material, plan, threads);
  if (!loaded) apply_capillary(sim, cfg);
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  LaboratoryResult result;
  const LaboratoryProgress observe = [&](const std::string& stage, const Simulation& s,
                                         const DepositionProgress& where, bool at_checkpoint) {
    if (at_checkpoint && !place.deposited) {
      place.where = where;
      save_state(checkpoint, s, metadata_of(place));
    }
    if (!progress) return true;
    return progress(
        {stage, s.step(), static_cast<long>(s.grains().size()), s.time(), seconds(), expected_steps});
  };

  if (!place.deposited) {
    const long step0 = sim.step();
    const DepositionOutcome d = deposit(sim, plan, place.where, observe);
    if (!d.completed) {
      result.stopped = d.status == RunStatus::Stopped;
      result.message = d.message;
      return result;
    }
    place.deposited = true;
    const double wall = seconds();
    place.deposition = {{"grains", sim.grains().size()},
                        {"steps", sim.step() - step0},
                        {"time_step", sim.integration().time_step},
                        {"physical_time", sim.time()},
                        {"wall_seconds", wall},
                        {"particle_steps_per_second",
                         double(sim.step() - step0) * double(sim.grains().size()) / std::max(wall, 1e-9)},
                        {"threads", sim.threads()},
                        {"settlings", place.where.settlings},
                        {"unsettled_settlings", place.where.unsettled},
                        {"measures", laboratory_measures_json(measure_laboratory(
                                         sim, plan.params.core_margin * cfg.material.diameter))}};
    place.profiles =
        profile_csv(0, 0.0, laboratory_profile(sim, plan.params.slice * cfg.material.diameter), true);
    save_state(req.output / "deposited.pwstate", sim);
    write_file_atomically(req.output / "profiles.csv", place.profiles);
    save_state(checkpoint, sim, metadata_of(place));
  }

  auto summary = [&](const std::string& status) {
    Json j;
    j["status"] = status;
    j["container"] = to_string(plan.params.container);
    j["deposition"] = to_string(plan.params.deposition);
    j["width"] = plan.params.width;
    j["height"] = plan.params.height;
    j["grains"] = sim.grains().size();
    j["seed"] = plan.seed;
    j["expected_steps"] = expected_steps;
    j["deposited"] = place.deposition;
    j["path"] = place.rows;
    return j;
  };
  std::vector<std::pair<std::string, double>> path;
  for (double s : plan.params.preload) path.emplace_back("preload", s);
  for (double s : plan.params.stresses) path.emplace_back("path", s);
  if (req.deposit_only) path.clear();
  bool all = true, left_domain = false;
  for (const Json& r : place.rows) all = all && r["equilibrium"].get<bool>();
  for (int k = place.next_step; k < static_cast<int>(path.size()); ++k) {
    const double w0 = seconds();
    const long s0 = sim.step();
    const OedometerStep r = oedometer_step(sim, plan, path[k].second, observe);
    if (r.status == RunStatus::Stopped) {
      result.stopped = true;
      result.json = summary("stopped");
      return result;
    }
    // A state beyond the small overlaps Hertz's law vouches for is neither
    // saved nor in the table (config/domain.hpp), as in `compress`.
    if (const double h = mean_overlap_over_diameter(sim); h > cfg.validation.max_mean_overlap) {
      result.message = fmt::format(
          "the oedometer stopped at step {} ({:.4g} Pa), which left the model's domain: mean overlap {:.3g} "
          "diameters, beyond validation.max_mean_overlap {:g} (config/domain.hpp); the step is neither saved "
          "nor in the table",
          k + 1, path[k].second, h, cfg.validation.max_mean_overlap);
      left_domain = true;
      break;
    }
    LaboratoryRow row{k + 1, path[k].first, r, seconds() - w0,
                      (sim.step() - s0) * static_cast<long>(sim.grains().size())};
    place.rows.push_back(laboratory_row_json(row));
    all = all && r.equilibrium;
    place.profiles += profile_csv(k + 1, path[k].second,
                                  laboratory_profile(sim, plan.params.slice * cfg.material.diameter), false);
    place.next_step = k + 1;
    save_state(req.output / fmt::format("step_{:02d}.pwstate", k + 1), sim);
    write_file_atomically(req.output / "profiles.csv", place.profiles);
    save_state(checkpoint, sim, metadata_of(place));
    if (r.status == RunStatus::NumericalTrouble) {
      result.message = r.message;
      break;
    }
  }
  // laboratory.csv from every row, this call's and the resumed ones'.
  const std::string csv = laboratory_csv(place.rows);
  write_file_atomically(req.output / "laboratory.csv", csv);
  result.completed = all && result.message.empty();
  // "completed": every step at equilibrium; "no_equilibrium": some step's
  // budget ran out (its row says which); "numerical_trouble" and
  // "left_domain": the message says.
  result.json = summary(left_domain               ? "left_domain"
                        : !result.message.empty() ? "numerical_trouble"
                                                  : (all ? "completed" : "no_equilibrium"));
  if (!result.message.empty()) result.json["message"] = result.message;
  write_file_atomically(req.output / "summary.json", result.json.dump(2) + "\n");
  if (result.message.empty()) fs::remove(checkpoint);
  return result;
}

}  // namespace packwave::session
