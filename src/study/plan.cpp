#include "study/plan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_table.hpp"
#include "io/json.hpp"
#include "io/path_table.hpp"
#include "io/state_file.hpp"
#include "protocols/granular_gas.hpp"
#include "session/laboratory.hpp"
#include "session/setup.hpp"
#include "study/cost_model.hpp"
#include "wave/pulse.hpp"

namespace packwave {

namespace fs = std::filesystem;

namespace {

bool wants(const Config& cfg, const std::string& p) {
  const auto& v = cfg.study.procedures;
  return std::find(v.begin(), v.end(), p) != v.end();
}

/// The states of a path: the pressures, and back down with study.cycle.
std::size_t path_points(const Config& cfg) {
  const std::size_t n = cfg.study.pressures.size();
  return cfg.study.cycle ? 2 * n - 1 : n;
}

/// One stiffness matrix of N grains [s] at `rate` (the cost model's
/// moduli_seconds, at 1e7 particle-steps/s, scaled by the rate).
double moduli_seconds(double grains, double rate) {
  return cost_term("moduli_seconds", "all", grains) * (1e7 / rate);
}

std::string join_pressures(const std::vector<double>& p) {
  std::string s;
  for (size_t k = 0; k < p.size(); ++k) s += fmt::format("{}{:.9g}", k ? "," : "", p[k]);
  return s;
}

}  // namespace

bool is_laboratory(const std::string& procedure) { return procedure == "E1" || procedure == "E2"; }

StudyPlan plan_study(const Config& cfg, const fs::path& output, [[maybe_unused]] const std::string& source) {
  const std::vector<double>& pressures = cfg.study.pressures;
  // study.pressures increase strictly: a rule of the configuration (config/config.cpp).
  StudyPlan plan;
  plan.output = fs::absolute(output);
  plan.config_copy = plan.output / "study.toml";
  plan.pressures = pressures;
  plan.cycle = cfg.study.cycle;
  plan.path = cfg.study.path;
  plan.points = path_points(cfg);
  // Longest first: C (0.45-0.57 million steps to equilibrium at 4000 grains
  // after its A) waits for its A, which comes first (0.5-1.4 million steps with
  // the dynamical end game, 0.14-0.23 million with the minimiser's), then B
  // (0.2-0.25 million), then D (0.15-0.19).
  // The laboratory's samples first: their deposition under gravity is the
  // longest stage of all (docs/laboratory.md).
  for (const char* p : {"E1", "E2"}) {
    if (!wants(cfg, p)) continue;
    for (long k = 0; k < cfg.study.samples; ++k) {
      StudySample s;
      s.procedure = p;
      s.seed = cfg.study.first_seed + k;
      s.dir = plan.output / p / fmt::format("s{}", s.seed);
      s.pulse = cfg.study.pulse;
      plan.samples.push_back(s);
    }
  }
  for (const char* p : {"A", "C", "B", "D"}) {
    if (!wants(cfg, p) && !(std::string(p) == "A" && wants(cfg, "C"))) continue;
    for (long k = 0; k < cfg.study.samples; ++k) {
      StudySample s;
      s.procedure = p;
      s.seed = cfg.study.first_seed + k;
      s.dir = plan.output / p / fmt::format("s{}", s.seed);
      s.reported = wants(cfg, p);
      s.reference = s.reported && plan.path != Loading::Isotropic;
      s.pulse = s.reported && cfg.study.pulse && k == 0;
      if (std::string(p) == "C")
        for (size_t a = 0; a < plan.samples.size(); ++a)
          if (plan.samples[a].procedure == "A" && plan.samples[a].seed == s.seed)
            s.depends_on = static_cast<long>(a);
      plan.samples.push_back(s);
    }
  }
  return plan;
}

bool sample_prepared(const StudySample& sample) {
  if (is_laboratory(sample.procedure)) {
    // Deposited and taken through its path, every step at equilibrium.
    const fs::path summary = sample.dir / "laboratory" / "summary.json";
    if (!fs::exists(summary)) return false;
    try {
      const Json j = read_json(summary);
      return j.contains("status") && j["status"] == "completed";
    } catch (const InputError&) {
      return false;
    }
  }
  const fs::path summary = sample.dir / "prepare" / "summary.json";
  if (!fs::exists(summary) || !fs::exists(sample.dir / "prepare" / (std::string("state") + kStateExtension)))
    return false;
  try {
    const Json j = read_json(summary);
    return j.contains("equilibrium") && j["equilibrium"].is_boolean() && j["equilibrium"].get<bool>();
  } catch (const InputError&) {
    return false;  // a damaged summary is not a finished preparation
  }
}

int stage_tier(const StudySample& sample, SampleStage stage) {
  const bool short_path = (stage == SampleStage::Path || stage == SampleStage::Reference) && !sample.pulse;
  return short_path ? 1 : 0;
}

namespace {

bool table_done(const fs::path& table, std::size_t points) {
  if (!fs::exists(table)) return false;
  const std::vector<PathRow> rows = read_path_table(table);
  return rows.size() == points &&
         std::all_of(rows.begin(), rows.end(), [](const PathRow& r) { return r.equilibrium; });
}

}  // namespace

bool sample_path_done(const StudySample& sample, std::size_t points) {
  return table_done(sample.dir / "path" / "path.csv", points);
}

bool sample_reference_done(const StudySample& sample, std::size_t points) {
  return table_done(sample.dir / "isotropic" / "path.csv", points);
}

bool sample_pulses_done(const StudySample& sample, std::size_t points) {
  const fs::path table = sample.dir / "pulse" / "pulses.csv";
  if (!fs::exists(table)) return false;
  try {
    if (is_laboratory(sample.procedure)) {
      // A row per row of the laboratory's table (session/laboratory_pulses.cpp).
      const fs::path steps = sample.dir / "laboratory" / "laboratory.csv";
      points = CsvTable::parse(read_file(steps), steps.string()).rows.size();
    }
    return CsvTable::parse(read_file(table), table.string()).rows.size() == points;
  } catch (const InputError&) {
    return false;
  }
}

SampleStage stage_on_disk(const StudySample& sample, std::size_t points) {
  if (!sample_prepared(sample)) return SampleStage::Prepare;
  if (is_laboratory(sample.procedure))
    return sample.pulse && !sample_pulses_done(sample, points) ? SampleStage::Pulse : SampleStage::Done;
  if (!sample.reported) return SampleStage::Done;
  if (!sample_path_done(sample, points)) return SampleStage::Path;
  if (sample.reference && !sample_reference_done(sample, points)) return SampleStage::Reference;
  if (sample.pulse && !sample_pulses_done(sample, points)) return SampleStage::Pulse;
  return SampleStage::Done;
}

std::vector<std::string> stage_arguments(const StudyPlan& plan, std::size_t k, SampleStage stage) {
  const StudySample& s = plan.samples[k];
  if (stage == SampleStage::Prepare && is_laboratory(s.procedure))
    return {"laboratory",
            "--deposition",
            s.procedure == "E1" ? to_string(Deposition::Layers) : to_string(Deposition::Lubricated),
            "--seed",
            std::to_string(s.seed),
            "--output",
            (s.dir / "laboratory").string(),
            "--config",
            plan.config_copy.string(),
            "--threads",
            std::to_string(plan.threads),
            "--resume"};
  if (stage == SampleStage::Prepare) {
    std::vector<std::string> args{"prepare",
                                  "--protocol",
                                  s.procedure,
                                  "--seed",
                                  std::to_string(s.seed),
                                  "--output",
                                  (s.dir / "prepare").string(),
                                  "--config",
                                  plan.config_copy.string(),
                                  "--threads",
                                  std::to_string(plan.threads),
                                  "--resume"};
    if (s.depends_on >= 0)
      args.insert(args.end(), {"--from", (plan.samples[static_cast<size_t>(s.depends_on)].dir / "prepare" /
                                          (std::string("state") + kStateExtension))
                                             .string()});
    return args;
  }
  if (stage == SampleStage::Pulse)
    return {"pulse",
            (s.dir / (is_laboratory(s.procedure) ? "laboratory/laboratory.csv" : "path/path.csv")).string(),
            "--output",
            (s.dir / "pulse").string(),
            "--config",
            plan.config_copy.string(),
            "--threads",
            std::to_string(plan.threads),
            "--no-figures"};
  const bool reference = stage == SampleStage::Reference;
  std::vector<std::string> args{
      "compress",    (s.dir / "prepare" / (std::string("state") + kStateExtension)).string(),
      "--pressures", join_pressures(plan.pressures),
      "--output",    (s.dir / (reference ? "isotropic" : "path")).string(),
      "--config",    plan.config_copy.string(),
      "--threads",   std::to_string(plan.threads),
      "--resume"};
  if (plan.cycle) args.push_back("--cycle");
  if (plan.path != Loading::Isotropic && !reference)
    args.insert(args.end(), {"--path", to_string(plan.path), "--axis", "z"});
  return args;
}

fs::path stage_log(const StudySample& sample, SampleStage stage) {
  if (stage == SampleStage::Prepare && is_laboratory(sample.procedure)) return sample.dir / "laboratory.log";
  if (stage == SampleStage::Prepare) return sample.dir / "prepare.log";
  if (stage == SampleStage::Pulse) return sample.dir / "pulse.log";
  return sample.dir / (stage == SampleStage::Reference ? "isotropic.log" : "path.log");
}

double expected_preparation_steps(const std::string& procedure, double grains, EndGame end_game, bool wet) {
  if (wet && has_cost_term("preparation_steps", procedure + "_wet"))
    return cost_term("preparation_steps", procedure + "_wet", grains);
  return cost_term("preparation_steps",
                   procedure == "A" && end_game == EndGame::Minimise ? std::string("A_minimised") : procedure,
                   grains);
}

namespace {

/// The laboratory's plan of E1 or E2 (its deposition set) and its grains.
std::pair<LaboratoryPlan, double> laboratory_sample(const Config& cfg, const std::string& procedure) {
  LaboratoryPlan lab = session::laboratory_plan(cfg);
  lab.params.deposition = procedure == "E1" ? Deposition::Layers : Deposition::Lubricated;
  const auto n = static_cast<double>(laboratory_diameters(lab.params, cfg.material, lab.seed).size());
  return {lab, n};
}

/// The seconds of one sample of `procedure` (its preparation, then its path
/// and moduli when `reported`), at `rate`.
double sample_seconds(const Config& cfg, const std::string& procedure, bool reported, double rate) {
  if (is_laboratory(procedure)) {
    const auto [lab, n] = laboratory_sample(cfg, procedure);
    return expected_laboratory_steps(cfg.material, lab) * n / rate;
  }
  const double n = static_cast<double>(cfg.preparation.grains);
  const double points =
      static_cast<double>(cfg.study.pressures.size()) * (cfg.study.cycle ? 2.0 : 1.0) *
      (cfg.study.path == Loading::Isotropic ? 1.0 : 2.0);  // the isotropic reference of an oedometric study
  const bool wet = cfg.capillary.liquid_content > 0.0;
  double steps = expected_preparation_steps(procedure, n, cfg.preparation.end_game, wet), seconds = 0.0;
  if (reported) {
    steps += cost_term("path_steps", wet ? "wet" : "all", n) * points;  // "all" where the table has no "wet"
    seconds += moduli_seconds(n, rate) * points;
  }
  return steps * n / rate + seconds;
}

/// The laboratory samples' pulses [core-seconds]: P and S at the laboratory's
/// frequency and at pulse.wavelength through every step of the path (the
/// preload's and the stresses'), with the static solve, per sample.
double laboratory_pulse_seconds(const Config& cfg, double rate) {
  double total = 0.0;
  for (const auto& p : cfg.study.procedures) {
    if (!is_laboratory(p)) continue;
    const auto [lab, n] = laboratory_sample(cfg, p);
    const auto steps = static_cast<double>(lab.params.preload.size() + lab.params.stresses.size());
    total += steps * cost_term("laboratory_pulse_steps", "all", n) * n / rate;
  }
  return total * static_cast<double>(cfg.study.samples);
}

}  // namespace

double expected_pulse_seconds(const Config& cfg, double rate) {
  if (!cfg.study.pulse) return 0.0;
  const PulseParams& pp = cfg.pulse;
  const double n = static_cast<double>(cfg.preparation.grains);
  // The copies the path needs (wave/pulse.hpp) of a cube at Phi about 0.6.
  const double copies = pulse_copies(pp, std::cbrt(n * std::numbers::pi / 6.0 / 0.6));
  // Steps of a P and an S pulse together, in proportion to the duration,
  // about the path plus two wavelengths (100 diameters at the defaults).
  double steps = 0.0;
  double procedures = 0.0;  // the periodic ones (the laboratory's: laboratory_pulse_seconds)
  for (const auto& p : cfg.study.procedures)
    if (!is_laboratory(p)) {
      steps += cost_term("pulse_steps", p, n);
      procedures += 1.0;
    }
  steps *= (pp.min_path + 2.0 * pp.wavelength) / 100.0 * (pp.inverted_pair ? 1.0 : 0.5);
  // The replicated sample runs slower than measure_rate's (out of cache);
  // two stiffness matrices per point (P and S).
  const auto points = static_cast<double>(path_points(cfg));
  const double rate_fraction = cost_term("pulse_rate", "all", n);
  return points * (steps * n * copies / (rate_fraction * rate) + procedures * 2.0 * moduli_seconds(n, rate)) +
         laboratory_pulse_seconds(cfg, rate);
}

double expected_core_seconds(const Config& cfg, double rate) {
  double total = 0.0;
  for (const auto& p : cfg.study.procedures) total += sample_seconds(cfg, p, true, rate);
  if (!wants(cfg, "A") && wants(cfg, "C")) total += sample_seconds(cfg, "A", false, rate);
  return total * static_cast<double>(cfg.study.samples) + expected_pulse_seconds(cfg, rate);
}

double expected_chain_seconds(const Config& cfg, double rate) {
  // The pulses of one procedure's first sample follow its path.
  const double pulses =
      expected_pulse_seconds(cfg, rate) / std::max<double>(1.0, cfg.study.procedures.size());
  double longest = 0.0;
  for (const auto& p : cfg.study.procedures) longest = std::max(longest, sample_seconds(cfg, p, true, rate));
  if (wants(cfg, "C"))
    longest = std::max(
        longest, sample_seconds(cfg, "A", wants(cfg, "A"), rate) + sample_seconds(cfg, "C", true, rate));
  return longest + pulses;
}

double measure_rate(const Config& cfg, double seconds) {
  GasParams gp;
  gp.grains = static_cast<Index>(std::min<std::int64_t>(cfg.preparation.grains, 4000));
  gp.seed = static_cast<std::uint64_t>(cfg.preparation.seed);
  gp.polydispersity = cfg.preparation.polydispersity;
  GranularGas gas = make_granular_gas(cfg.material, gp);
  const PeriodicCell cell(gas.cell.matrix() * std::cbrt(gp.solid_fraction / 0.62));
  HertzMindlinParams law = cfg.contact_law();
  law.friction = 0.3;
  const double r_min = *std::min_element(gas.radii.begin(), gas.radii.end());
  IntegrationParams ip = integration_for(cfg, r_min, 1e5);
  ip.time_step *= 1e-3;  // the squeezed gas overlaps far more than a packing: keep it still
  Simulation sim(cfg.material, law, cell, Grains::make(cfg.material, gas.radii, gas.reduced), ip,
                 CellControl{}, 1);
  (void)sim.run(20);  // warm-up: the list, the contacts, the caches
  long steps = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double wall = 0.0;
  while (wall < seconds) {
    steps += sim.run(50).steps;
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return double(steps) * double(gp.grains) / wall;
}

}  // namespace packwave
