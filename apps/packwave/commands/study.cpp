// `packwave study [STUDY.toml]`: the paper's study end to end. The plan
// (study/plan.hpp) says which samples and commands; this scheduler runs each
// stage of each sample in a child process of this same program (one core
// each, up to study.parallel at a time), and the tables (study/tables.hpp)
// and the embedded matplotlib report (scripts/study_report.py) are made from
// what is finished. Children write atomically and checkpoint, so an
// interrupted study run again with the same --output continues where it
// stopped; one failed sample does not stop the others.
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <map>
#include <thread>

#include "io/atomic_file.hpp"
#include "packwave/commands/commands.hpp"
#include "packwave/commands/study_mpi.hpp"
#include "packwave/commands/study_scheduler.hpp"
#include "packwave/embedded.hpp"
#include "study/plan.hpp"
#include "study/tables.hpp"

namespace packwave::cli {

namespace {

namespace fs = std::filesystem;

/// Rank 0 of an MPI study tells the other ranks to stop however it leaves
/// (a bad study file included), so that none waits for ever.
struct RankRelease {
  const std::optional<MpiSession>& session;
  ~RankRelease() {
    if (!session) return;
    release_ranks(*session);
    finish_mpi();
  }
};

/// "ranks 1-3 on node7" lines of the hosts of an MPI session.
std::string describe_ranks(const MpiSession& s) {
  std::map<std::string, std::vector<int>> by_host;
  for (int r = 0; r < s.size; ++r) by_host[s.hosts[r]].push_back(r);
  std::string out;
  for (const auto& [host, ranks] : by_host) {
    out += fmt::format(
        "{}{} {} on {}", out.empty() ? "" : "; ", ranks.size() == 1 ? "rank" : "ranks",
        ranks.size() == 1 ? std::to_string(ranks[0]) : fmt::format("{}-{}", ranks.front(), ranks.back()),
        host);
  }
  return out;
}

/// A study stopped by a signal (under mpirun: a lost rank makes mpirun stop
/// every other one) says how to go on; its samples' checkpoints stay.
extern "C" void on_stop_signal(int sig) {
  const char msg[] =
      "packwave study: stopped by a signal (under MPI, a rank was lost); run the same command again (with "
      "any "
      "number of ranks) to resume from what is finished\n";
  (void)!::write(2, msg, sizeof(msg) - 1);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

/// The effective configuration of a study directory must be the same as the
/// one asked for: compared as parsed values, so that keys added to the schema
/// since the directory was written do not count as a difference.
void check_same_study(const fs::path& copy, const std::string& effective) {
  if (!fs::exists(copy)) return;
  if (config_toml(load_config(copy)) != effective)
    throw InputError(
        fmt::format("{}: this directory holds a study with another configuration; use another "
                    "--output or the same study file",
                    copy.string()));
}

/// "42 s", "3.5 min", "1.2 h" (`prefix` before the unit: "core-").
std::string duration_text(double seconds, const std::string& prefix) {
  if (seconds < 120.0) return fmt::format("{:.0f} {}s", seconds, prefix);
  if (seconds < 7200.0) return fmt::format("{:.1f} {}min", seconds / 60.0, prefix);
  return fmt::format("{:.1f} {}h", seconds / 3600.0, prefix);
}

struct StudyCommand : Command {
  std::string file, output;
  int parallel = 0;
  int threads = 1;
  bool report_only = false;
  bool no_report = false;

  void add_to(CLI::App& app, Common& common) override {
    sub_ = app.add_subcommand("study",
                              "the paper's study: prepare samples, compress them, moduli at every pressure, "
                              "tables, figures, report");
    sub_->add_option(
            "STUDY", file,
            "study file: a configuration with a [study] section (default: the embedded examples/quick.toml)")
        ->check(existing_file());
    sub_->add_option("--output", output, "output directory (run again with the same one to resume)")
        ->required();
    sub_->add_option("--parallel", parallel, "samples run at once (default: study.parallel)")
        ->check(integer_in(1, 1024));
    CLI::Option* only = sub_->add_flag("--report-only", report_only,
                                       "only gather the tables and the report of what is finished");
    sub_->add_flag("--no-report", no_report,
                   "the tables only, no figures or report (no python3-matplotlib needed; --report-only makes "
                   "them later)")
        ->excludes(only);
    sub_->add_option("--threads", threads, "threads of each sample's run (default 1: one core per sample)")
        ->check(integer_in(1, 1024));
    sub_->add_flag("--json", common.json, "print a machine-readable summary at the end");
  }

  int run(const Common& common) override {
    const std::optional<MpiSession> mpi = start_mpi();
    if (mpi && mpi->rank != 0) {  // a worker: run what rank 0 sends
      serve_commands();
      finish_mpi();
      return 0;
    }
    if (!mpi && launched_by_mpi()) {
      // Built without MPI: one rank runs the study, the others leave at once.
      const char* rank =
          std::getenv("OMPI_COMM_WORLD_RANK") ? std::getenv("OMPI_COMM_WORLD_RANK") : std::getenv("PMI_RANK");
      if (rank && std::string(rank) != "0") return 0;
      std::fprintf(stderr,
                   "packwave: launched by MPI, but this build has no MPI (install libopenmpi-dev and "
                   "rebuild): rank 0 runs the whole study\n");
    }
    const RankRelease release{mpi};
    Config cfg = file.empty() ? parse_config(embedded_quick_study(), "examples/quick.toml (embedded)")
                              : load_config(file);
    // Overlay files are relative to the study file.
    const fs::path base = file.empty() ? fs::current_path() : fs::absolute(file).parent_path();
    for (auto& f : cfg.study.lab_data)
      if (fs::path(f).is_relative()) f = (base / f).lexically_normal().string();
    StudyPlan plan = plan_study(cfg, output, file.empty() ? "(embedded)" : file);
    plan.threads = threads;
    const std::string lab = merged_lab_data(cfg.study.lab_data);  // bad overlays fail before any run
    const std::string effective = config_toml(cfg);
    check_same_study(plan.config_copy, effective);
    fs::create_directories(plan.output);
    write_file_atomically(plan.config_copy, effective);
    write_file_atomically(plan.output / "lab_data.csv", lab);
    // How many samples run at once does not change the study. Under MPI: one
    // sample at a time on every rank, rank 0 included.
    if (parallel > 0) cfg.study.parallel = parallel;
    std::vector<std::unique_ptr<Slot>> slots;
    const int local =
        mpi ? 1
            : (cfg.study.parallel > 0 ? static_cast<int>(cfg.study.parallel)
                                      : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    slots.reserve(static_cast<size_t>(local) + static_cast<size_t>(mpi ? mpi->size : 0));
    for (int k = 0; k < local; ++k) slots.push_back(local_slot());
    if (mpi)
      for (auto& s : rank_slots(*mpi)) slots.push_back(std::move(s));
    const int workers = static_cast<int>(slots.size());
    if (mpi)
      fmt::print(
          "study: over {} MPI rank(s): {}; rank 0 plans, runs one sample at a time and writes the tables\n",
          mpi->size, describe_ranks(*mpi));
    const double rate = measure_rate(cfg);
    const double cost = expected_core_seconds(cfg, rate);
    fmt::print("study: procedures {}, {} sample(s) each, {} grains, {} pressures{} -> {}\n",
               fmt::join(cfg.study.procedures, ","), cfg.study.samples, cfg.preparation.grains,
               plan.pressures.size(), plan.cycle ? " and back" : "", plan.output.string());
    // The wall time: the work over the workers, or the longest chain (an A then its C).
    const double wall = std::max(cost / workers, expected_chain_seconds(cfg, rate));
    fmt::print(
        "study: expected cost about {}, {} on {} worker(s) ({:.3g} particle-steps/s per core measured on "
        "this machine; steps to equilibrium of docs/performance.md)\n",
        duration_text(cost, "core-"), duration_text(wall, ""), workers, rate);
    std::fflush(stdout);
    // What the estimate rested on, for scripts/fit_cost_model.py to refit the
    // cost model (study/cost_model.csv) from this study once it is done.
    if (!report_only)
      write_file_atomically(plan.output / "cost.json", Json{{"rate", rate},
                                                            {"expected_core_seconds", cost},
                                                            {"expected_wall_seconds", wall},
                                                            {"workers", workers},
                                                            {"grains", cfg.preparation.grains},
                                                            {"end_game", to_string(cfg.preparation.end_game)}}
                                                               .dump(2) +
                                                           "\n");
    std::signal(SIGTERM, on_stop_signal);
    std::signal(SIGINT, on_stop_signal);

    const auto start = std::chrono::steady_clock::now();
    const ScheduleResult result = run_schedule(plan, slots, report_only, [](const std::string& line) {
      fmt::print("{}\n", line);
      std::fflush(stdout);
    });
    failure_reasons = result.failures;
    return finish(plan, result.stages, common.json, start);
  }

  [[nodiscard]] int finish(const StudyPlan& plan, const std::vector<SampleStage>& stage, bool json,
                           std::chrono::steady_clock::time_point start) const {
    const CsvTable table = gather_table(plan);
    write_file_atomically(plan.output / "table.csv", table.str());
    write_file_atomically(plan.output / "summary.csv", summarise(table).str());
    std::string failures = "procedure,seed,reason\n";
    int failed = 0;
    for (size_t k = 0; k < plan.samples.size(); ++k)
      if (stage[k] != SampleStage::Done) {
        ++failed;
        failures +=
            fmt::format("{},{},{}\n", plan.samples[k].procedure, plan.samples[k].seed,
                        stage[k] == SampleStage::Failed ? failure_reasons[k] : "not run (--report-only)");
      }
    write_file_atomically(plan.output / "failures.csv", failures);
    write_file_atomically(plan.output / "study_report.py", embedded_report_script());
    const std::string python = "/usr/bin/python3";
    int plot_rc = no_report ? 0 : 127;
    if (!no_report && fs::exists(python)) {
      plot_rc =
          *wait_child(spawn_child({python, (plan.output / "study_report.py").string(), plan.output.string()},
                                  (plan.output / "report.log").string()),
                      true);
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (json) {
      print_json(Json{{"output", plan.output.string()},
                      {"samples", plan.samples.size()},
                      {"failed", failed},
                      {"report", !no_report && plot_rc == 0},
                      {"wall_seconds", wall}});
    } else {
      fmt::print("study: {} sample(s), {} not finished; {:.0f} s\n", plan.samples.size(), failed, wall);
      std::string made;
      if (no_report)
        made = fs::exists(plan.output / "report.md")
                   ? " (no report: --no-report; the report.md there is an earlier run's)"
                   : " (no report: --no-report)";
      else if (plot_rc == 0)
        made = fmt::format(", {} and the figures in {}", (plan.output / "report.md").string(),
                           (plan.output / "figures").string());
      fmt::print("wrote {}, {}{}\n", (plan.output / "table.csv").string(),
                 (plan.output / "summary.csv").string(), made);
    }
    if (plot_rc != 0)
      std::fprintf(
          stderr,
          "packwave: the figures and the report could not be made (%s; see %s): install python3-matplotlib "
          "(scripts/bootstrap.sh does)\n",
          plot_rc == 127 ? "no /usr/bin/python3" : "the report script failed",
          (plan.output / "report.log").c_str());
    return failed > 0 || plot_rc != 0 ? 1 : 0;
  }

  std::vector<std::string> failure_reasons;
};

}  // namespace

std::unique_ptr<Command> make_study_command() { return std::make_unique<StudyCommand>(); }

}  // namespace packwave::cli
