// The plan of a study (`packwave study`): which samples it runs, in which
// order, with which commands, and what is finished on disk. It runs nothing
// (the scheduler of apps/packwave/commands does) and prints nothing.
//
// Layout of a study directory DIR:
//   study.toml                  the effective configuration (children read it)
//   <P>/s<seed>/prepare/        state.pwstate, summary.json (packwave prepare)
//   <P>/s<seed>/path/           path.csv, one state per pressure (packwave compress)
//   <P>/s<seed>/isotropic/      along a non-isotropic study.path: the isotropic
//                               path of the same sample at the same pressures,
//                               the reference of the report's comparison
//   <P>/s<seed>/{prepare,path,isotropic}.log
//   table.csv, summary.csv, failures.csv, lab_data.csv, figures/*.png|svg,
//   report.md, report.html
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "core/names.hpp"

namespace packwave {

struct StudySample {
  std::string procedure;  ///< "A" .. "D", or the laboratory's "E1", "E2"
  long seed = 0;
  std::filesystem::path dir;  ///< DIR/<P>/s<seed>
  bool reported = true;       ///< false: an A state prepared only for the C of its seed (no path)
  long depends_on = -1;       ///< index of the sample whose state it starts from (C: its A), or -1
  bool reference = false;     ///< also an isotropic reference path (study.path not isotropic)
  /// Also P and S pulses at every point of its path (study.pulse): the first
  /// seed of a periodic procedure; every laboratory sample, piston to piston
  /// at every step (their measurement, cheap beside their deposition).
  bool pulse = false;
};

/// Reference: the isotropic path of a sample of a non-isotropic study; Pulse:
/// the pulses through the states of its path (study.pulse).
enum class SampleStage { Prepare, Path, Reference, Pulse, Done, Failed };
/// The stages in the scheduler's messages.
template <>
struct EnumNames<SampleStage> {
  static constexpr std::string_view what = "sample stage";
  static constexpr std::array table{std::pair{SampleStage::Prepare, "preparation"},
                                    std::pair{SampleStage::Path, "compression path"},
                                    std::pair{SampleStage::Reference, "isotropic reference path"},
                                    std::pair{SampleStage::Pulse, "pulses"},
                                    std::pair{SampleStage::Done, "done"},
                                    std::pair{SampleStage::Failed, "failed"}};
};
/// The order in which the runner starts the stages that are ready, longest
/// first as the plan's: tier 0, the preparations (40-170 s each at 4000
/// grains), the pulses, and the paths whose pulses follow; tier 1, the other
/// paths and references (10-25 s), which then fill the end of the study, where
/// a slot would otherwise wait for the last preparation (docs/performance.md,
/// "Cost of a study": the paper study's last 31 s on one core). Within a tier,
/// plan order.
[[nodiscard]] int stage_tier(const StudySample& sample, SampleStage stage);

struct StudyPlan {
  std::filesystem::path output;       ///< DIR, absolute
  std::filesystem::path config_copy;  ///< DIR/study.toml
  std::vector<double> pressures;      ///< increasing [Pa]
  bool cycle = false;
  std::size_t points = 0;             ///< rows of a finished path table
  int threads = 1;                    ///< threads of each child (packwave study --threads)
  Loading path = Loading::Isotropic;  ///< the loading path (study.path)
  std::vector<StudySample> samples;   ///< in the order they are started
};

/// The plan of `config`'s [study] in `output`, longest first, so that the last
/// samples to start are the short ones and the slots finish together: the A
/// states (the longest preparations, and each C waits for the A of its seed),
/// then C, B, D (docs/performance.md, time to equilibrium), seed by seed within
/// a procedure. Throws InputError when study.pressures does not increase.
[[nodiscard]] StudyPlan plan_study(const Config& config, const std::filesystem::path& output,
                                   const std::string& source);

/// E1 and E2: the laboratory's samples (`packwave laboratory` in
/// DIR/<P>/s<seed>/laboratory: E1 poured in layers and tapped, E2 lubricated),
/// one stage that deposits them and takes them through laboratory.preload and
/// laboratory.stresses; their rows of table.csv are the path's steps.
[[nodiscard]] bool is_laboratory(const std::string& procedure);
/// What is finished of a sample on disk: a preparation whose summary.json says
/// equilibrium, a path whose table has every point, all in equilibrium.
[[nodiscard]] bool sample_prepared(const StudySample& sample);
[[nodiscard]] bool sample_path_done(const StudySample& sample, std::size_t points);
/// The same for the isotropic reference path (DIR/<P>/s<seed>/isotropic).
[[nodiscard]] bool sample_reference_done(const StudySample& sample, std::size_t points);
/// The pulses of a sample's path: DIR/<P>/s<seed>/pulse/pulses.csv with a row
/// per point (of a laboratory sample: per row of its laboratory.csv).
[[nodiscard]] bool sample_pulses_done(const StudySample& sample, std::size_t points);
/// The stage a sample has reached on disk.
[[nodiscard]] SampleStage stage_on_disk(const StudySample& sample, std::size_t points);

/// The arguments (after the program) of the child that runs `stage` of sample
/// `k`: `packwave prepare ... --resume` or `packwave compress ... --resume`,
/// with plan.threads threads (1 by default), with the study's configuration copy.
[[nodiscard]] std::vector<std::string> stage_arguments(const StudyPlan& plan, std::size_t k,
                                                       SampleStage stage);
/// The log file of that child.
[[nodiscard]] std::filesystem::path stage_log(const StudySample& sample, SampleStage stage);

/// The steps a sample of `procedure` takes to equilibrium at N grains
/// (C: after its A state), in steps of the measured rate (measure_rate): the
/// cost model's preparation_steps (study/cost_model.hpp; A_minimised for A
/// with the minimising end game, its force evaluations in steps; with a
/// liquid, `wet`, the procedure's _wet term where the table has one: its
/// slower steps and its longer assembly are both in it).
[[nodiscard]] double expected_preparation_steps(const std::string& procedure, double grains,
                                                EndGame end_game = EndGame::Minimise, bool wet = false);

/// The cost of the study [core-seconds] at `rate` particle-steps per second
/// per core (measure_rate): the preparations, the cost model's path_steps per
/// point of each path (and of the isotropic reference of an oedometric study)
/// and its moduli_seconds per point (study/cost_model.hpp).
[[nodiscard]] double expected_core_seconds(const Config& config, double rate);
/// Its share for the pulses of `study.pulse` (one sample per periodic
/// procedure, P and S at every point): the cost model's pulse_steps per point,
/// times (min_path + 2 wavelength) / 100, of N K grains, K the copies the path
/// needs, at pulse_rate of `rate`, and two stiffness matrices per point; and
/// every laboratory sample's laboratory_pulse_steps per step of its path.
[[nodiscard]] double expected_pulse_seconds(const Config& config, double rate);

/// The longest chain of one seed [seconds]: its A state then its C, with
/// their paths (C waits for its A), or the longest single sample.
[[nodiscard]] double expected_chain_seconds(const Config& config, double rate);

/// This machine's speed [particle-steps per second per core] on the dynamics
/// of a dense random packing of min(N, 4000) grains (a gas of the study's
/// seed squeezed to Phi = 0.62, mu = 0.3, the time step of 100 kPa), timed over
/// about `seconds` on one thread after a warm-up.
[[nodiscard]] double measure_rate(const Config& config, double seconds = 0.3);

}  // namespace packwave
