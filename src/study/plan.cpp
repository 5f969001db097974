#include "study/plan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>

#include "config/setup.hpp"
#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_table.hpp"
#include "io/json.hpp"
#include "io/path_table.hpp"
#include "io/state_file.hpp"
#include "protocols/granular_gas.hpp"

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

/// One stiffness matrix of N grains [s]: 1.3 (N / 4000)^1.4 s at 1e7
/// particle-steps/s, scaled by the rate (the paper study of December 18,
/// 2026: 1.02 s per point at 1.28e7, with the freed memory kept).
double moduli_seconds(double grains, double rate) {
  return 1.3 * std::pow(grains / 4000.0, 1.4) * (1e7 / rate);
}

std::string join_pressures(const std::vector<double>& p) {
  std::string s;
  for (size_t k = 0; k < p.size(); ++k) s += fmt::format("{}{:.9g}", k ? "," : "", p[k]);
  return s;
}

}  // namespace

StudyPlan plan_study(const Config& cfg, const fs::path& output, const std::string& source) {
  const std::vector<double>& pressures = cfg.study.pressures;
  if (!std::is_sorted(pressures.begin(), pressures.end()) ||
      std::adjacent_find(pressures.begin(), pressures.end()) != pressures.end())
    throw InputError(fmt::format("{}: study.pressures must increase strictly", source));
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
    return CsvTable::parse(read_file(table), table.string()).rows.size() == points;
  } catch (const InputError&) {
    return false;
  }
}

SampleStage stage_on_disk(const StudySample& sample, std::size_t points) {
  if (!sample_prepared(sample)) return SampleStage::Prepare;
  if (!sample.reported) return SampleStage::Done;
  if (!sample_path_done(sample, points)) return SampleStage::Path;
  if (sample.reference && !sample_reference_done(sample, points)) return SampleStage::Reference;
  if (sample.pulse && !sample_pulses_done(sample, points)) return SampleStage::Pulse;
  return SampleStage::Done;
}

std::vector<std::string> stage_arguments(const StudyPlan& plan, std::size_t k, SampleStage stage) {
  const StudySample& s = plan.samples[k];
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
    return {"pulse",       (s.dir / "path" / "path.csv").string(),
            "--output",    (s.dir / "pulse").string(),
            "--config",    plan.config_copy.string(),
            "--threads",   std::to_string(plan.threads),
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
  if (stage == SampleStage::Prepare) return sample.dir / "prepare.log";
  if (stage == SampleStage::Pulse) return sample.dir / "pulse.log";
  return sample.dir / (stage == SampleStage::Reference ? "isotropic.log" : "path.log");
}

double expected_preparation_steps(const std::string& procedure, double grains, EndGame end_game) {
  // Measured (December 2026, seeds 1 and 3, this machine): A 386 600 steps at
  // 500 grains, 467 200 at 1000, 1 378 600 at 4000 (0.52-1.38 million over
  // seeds 1-5, the issue 18 log); B 171 400, 244 000; D 129 600-145 200 from
  // 200 to 4000 grains. C after its A, its mixing ending on a plateau of the
  // MSD whose detection scatters: 272 000-472 000 at 500 grains (seeds 1-8,
  // mean 376 000, December 18), 339 000-771 000 at 4000 (the paper study's
  // seeds 1-5, mean 493 000), whose steps, in the elastic gas, cost about 0.55
  // of the measured rate's since the elastic law and the pass's local pointers
  // (docs/performance.md, "The elastic law", "Local pointers in the pass"):
  // 2.6e5 steps of that rate (the paper study of December 18, 13:14 UTC: C 82 s
  // per sample at 1.28e7 particle-steps/s; 106 s at 10:38 UTC, 3.4e5).
  // With the minimising end game (the default since December 2026, a preload
  // of 10 P0): A 120 000-189 000 force evaluations at 4000 grains (seeds 1-5,
  // mean 157 000), 35 000-101 000 at 1000 (seeds 1, 2, 5), 31 600 at 500 (seed
  // 1), an evaluation about 1.2 steps of the measured rate (the same study: A
  // 58 s per sample, 185 000 steps; docs/performance.md, "The preload").
  static const std::map<std::string, std::pair<double, double>> model{
      {"A", {9.0e5, 0.45}}, {"C", {2.6e5, 0.13}}, {"B", {2.3e5, 0.17}}, {"D", {1.7e5, 0.05}}};
  const std::pair<double, double> a_minimised{1.9e5, 0.77};
  const auto& [s4000, alpha] =
      procedure == "A" && end_game == EndGame::Minimise ? a_minimised : model.at(procedure);
  return s4000 * std::pow(grains / 4000.0, alpha);
}

namespace {

/// The seconds of one sample of `procedure` (its preparation, then its path
/// and moduli when `reported`), at `rate`.
double sample_seconds(const Config& cfg, const std::string& procedure, bool reported, double rate) {
  const double n = static_cast<double>(cfg.preparation.grains);
  const double points =
      static_cast<double>(cfg.study.pressures.size()) * (cfg.study.cycle ? 2.0 : 1.0) *
      (cfg.study.path == Loading::Isotropic ? 1.0 : 2.0);  // the isotropic reference of an oedometric study
  double steps = expected_preparation_steps(procedure, n, cfg.preparation.end_game), seconds = 0.0;
  if (reported) {
    // Per point: 3.5e3 steps at 4000 grains (the paper study of December 18,
    // 2026: 3 190 steps per point, A 1 790, B 1 840, C 4 960, D 4 180, 1.09 s
    // at 1.28e7 particle-steps/s), 2e3 at 500 (the path tables of December
    // 2026); the moduli 1.3 s at 4000, 0.07 s at 500, at 1e7 steps/s.
    steps += 3.5e3 * std::pow(n / 4000.0, 0.27) * points;
    seconds += moduli_seconds(n, rate) * points;
  }
  return steps * n / rate + seconds;
}

}  // namespace

double expected_pulse_seconds(const Config& cfg, double rate) {
  if (!cfg.study.pulse) return 0.0;
  const PulseParams& pp = cfg.pulse;
  const double n = static_cast<double>(cfg.preparation.grains);
  // The copies the path needs (wave/pulse.hpp) of a cube at Phi about 0.6.
  const double copies = pulse_copies(pp, std::cbrt(n * std::numbers::pi / 6.0 / 0.6));
  // Steps of a P and an S pulse together, both runs of the inverted pair, at
  // the defaults (the 4000-grain study of December 2026, mean over 1e4-1e8
  // Pa: A 8.2e3, B 8.4e3, C 10.9e3, D 11.0e3; the slower waves of C and D take
  // more), in proportion to the duration, about the path plus two wavelengths.
  static const std::map<std::string, double> per_point{
      {"A", 8.2e3}, {"B", 8.4e3}, {"C", 10.9e3}, {"D", 11.0e3}};
  double steps = 0.0;
  for (const auto& p : cfg.study.procedures) steps += per_point.at(p);
  steps *= (pp.min_path + 2.0 * pp.wavelength) / 100.0 * (pp.inverted_pair ? 1.0 : 0.5);
  // The replicated sample runs at about 0.58 of the rate of measure_rate
  // (7.2e6 against 1.24e7 particle-steps/s at 32 000 grains, the same study:
  // out of cache); two stiffness matrices per point (P and S).
  const auto points = static_cast<double>(path_points(cfg));
  const double procedures = static_cast<double>(cfg.study.procedures.size());
  return points * (steps * n * copies / (0.58 * rate) + procedures * 2.0 * moduli_seconds(n, rate));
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
