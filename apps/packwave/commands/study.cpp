// `packwave study [STUDY.toml]`: the paper's study end to end. The plan
// (study/plan.hpp) says which samples and commands; this scheduler runs each
// stage of each sample in a child process of this same program (one core
// each, up to study.parallel at a time), and the tables (study/tables.hpp)
// and the embedded matplotlib report (scripts/study_report.py) are made from
// what is finished. Children write atomically and checkpoint, so an
// interrupted study run again with the same --output continues where it
// stopped; one failed sample does not stop the others.
#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <ctime>
#include <map>
#include <thread>

#include "io/atomic_file.hpp"
#include "packwave/commands/commands.hpp"
#include "packwave/embedded.hpp"
#include "study/plan.hpp"
#include "study/tables.hpp"

extern char** environ;

namespace packwave::cli {

namespace {

namespace fs = std::filesystem;

std::string now_text() {
  const std::time_t t = std::time(nullptr);
  char buf[16];
  std::strftime(buf, sizeof buf, "%H:%M:%S", std::localtime(&t));
  return buf;
}

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw IoError(fmt::format("cannot start {}: {}", args[0], std::strerror(rc)));
  return pid;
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

struct StudyCommand : Command {
  std::string file, output;
  int parallel = 0;
  bool report_only = false;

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
    sub_->add_flag("--report-only", report_only, "only gather the tables and the report of what is finished");
    sub_->add_flag("--json", common.json, "print a machine-readable summary at the end");
  }

  int run(const Common& common) override {
    Config cfg = file.empty() ? parse_config(embedded_quick_study(), "examples/quick.toml (embedded)")
                              : load_config(file);
    // Overlay files are relative to the study file.
    const fs::path base = file.empty() ? fs::current_path() : fs::absolute(file).parent_path();
    for (auto& f : cfg.study.lab_data)
      if (fs::path(f).is_relative()) f = (base / f).lexically_normal().string();
    const StudyPlan plan = plan_study(cfg, output, file.empty() ? "(embedded)" : file);
    const std::string lab = merged_lab_data(cfg.study.lab_data);  // bad overlays fail before any run
    const std::string effective = config_toml(cfg);
    check_same_study(plan.config_copy, effective);
    fs::create_directories(plan.output);
    write_file_atomically(plan.config_copy, effective);
    write_file_atomically(plan.output / "lab_data.csv", lab);
    // How many samples run at once does not change the study.
    if (parallel > 0) cfg.study.parallel = parallel;
    const int workers = cfg.study.parallel > 0
                            ? static_cast<int>(cfg.study.parallel)
                            : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const double cost = expected_core_seconds(cfg);
    fmt::print("study: procedures {}, {} sample(s) each, {} grains, {} pressures{} -> {}\n",
               fmt::join(cfg.study.procedures, ","), cfg.study.samples, cfg.preparation.grains,
               plan.pressures.size(), plan.cycle ? " and back" : "", plan.output.string());
    fmt::print(
        "study: expected cost about {:.2g} core-hours, {:.2g} h on {} worker(s) (rough: steps measured at "
        "N = 4000, 5e6 particle-steps/s per core)\n",
        cost / 3600.0, cost / 3600.0 / workers, workers);
    std::fflush(stdout);

    const auto start = std::chrono::steady_clock::now();
    const std::vector<SampleStage> stages = schedule(plan, workers);
    return finish(plan, stages, common.json, start);
  }

  /// Run every stage of every sample that is not finished on disk; returns the
  /// stage each sample ended in.
  std::vector<SampleStage> schedule(const StudyPlan& plan, int workers) const {
    const size_t n = plan.samples.size();
    std::vector<SampleStage> stage(n, SampleStage::Prepare);
    std::vector<std::string> failure(n);
    std::map<pid_t, size_t> running;
    const auto start = std::chrono::steady_clock::now();
    const std::string self = fs::read_symlink("/proc/self/exe").string();
    for (size_t k = 0; k < n; ++k) {
      stage[k] = stage_on_disk(plan.samples[k], plan.points);
      if (stage[k] == SampleStage::Done && plan.samples[k].reported)
        fmt::print("[{}] {} s{}: finished before, kept\n", now_text(), plan.samples[k].procedure,
                   plan.samples[k].seed);
    }
    auto busy = [&](size_t k) {
      for (const auto& [pid, r] : running)
        if (r == k) return true;
      return false;
    };
    auto next_ready = [&]() -> long {
      for (size_t k = 0; k < n; ++k) {
        if (stage[k] == SampleStage::Done || stage[k] == SampleStage::Failed || busy(k)) continue;
        // Look again on disk: another study working on the same directory (two
        // runners share the samples through the directory locks) may have
        // finished this stage meanwhile.
        stage[k] = stage_on_disk(plan.samples[k], plan.points);
        if (stage[k] == SampleStage::Done) continue;
        const long dep = plan.samples[k].depends_on;
        if (dep >= 0 && stage[k] == SampleStage::Prepare) {
          if (stage[static_cast<size_t>(dep)] == SampleStage::Failed) {
            stage[k] = SampleStage::Failed;
            failure[k] = "its A state could not be prepared";
            continue;
          }
          if (!sample_prepared(plan.samples[static_cast<size_t>(dep)])) continue;
        }
        return static_cast<long>(k);
      }
      return -1;
    };
    for (;;) {
      while (!report_only && static_cast<int>(running.size()) < workers) {
        const long k = next_ready();
        if (k < 0) break;
        const StudySample& s = plan.samples[static_cast<size_t>(k)];
        fs::create_directories(s.dir);
        std::vector<std::string> args{self};
        for (auto& a : stage_arguments(plan, static_cast<size_t>(k), stage[k])) args.push_back(a);
        const fs::path log = stage_log(s, stage[k]);
        running[spawn(args, log)] = static_cast<size_t>(k);
        fmt::print("[{}] {} s{}: {} started (log {})\n", now_text(), s.procedure, s.seed,
                   stage[k] == SampleStage::Prepare ? "preparation" : "compression path", log.string());
        std::fflush(stdout);
      }
      if (running.empty()) break;
      int status = 0;
      const pid_t pid = waitpid(-1, &status, 0);
      if (pid < 0) throw IoError(fmt::format("waitpid: {}", std::strerror(errno)));
      const auto it = running.find(pid);
      if (it == running.end()) continue;
      const size_t k = it->second;
      running.erase(it);
      const StudySample& s = plan.samples[k];
      const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const SampleStage was = stage[k];
      const SampleStage now = stage_on_disk(s, plan.points);
      if (rc == 0 && now != was) {
        stage[k] = now;
        fmt::print("[{}] {} s{}: {} ({:.0f} s into the study)\n", now_text(), s.procedure, s.seed,
                   was == SampleStage::Prepare ? "prepared" : "compression path done", t);
      } else {
        stage[k] = SampleStage::Failed;
        const fs::path log = stage_log(s, was);
        failure[k] = rc == 3 ? fmt::format(
                                   "its directory is in use by another packwave process, or could not be "
                                   "written (see {})",
                                   log.string())
                             : fmt::format("{} exited with {} (see {})",
                                           was == SampleStage::Prepare ? "preparation" : "compression path",
                                           rc, log.string());
        fmt::print("[{}] {} s{}: FAILED: {}\n", now_text(), s.procedure, s.seed, failure[k]);
      }
      std::fflush(stdout);
    }
    failures_ = failure;
    return stage;
  }

  int finish(const StudyPlan& plan, const std::vector<SampleStage>& stage, bool json,
             std::chrono::steady_clock::time_point start) const {
    const CsvTable table = gather_table(plan);
    write_file_atomically(plan.output / "table.csv", table.str());
    write_file_atomically(plan.output / "summary.csv", summarise(table).str());
    std::string failures = "procedure,seed,reason\n";
    int failed = 0;
    for (size_t k = 0; k < plan.samples.size(); ++k)
      if (stage[k] != SampleStage::Done) {
        ++failed;
        failures += fmt::format("{},{},{}\n", plan.samples[k].procedure, plan.samples[k].seed,
                                stage[k] == SampleStage::Failed ? failures_[k] : "not run (--report-only)");
      }
    write_file_atomically(plan.output / "failures.csv", failures);
    write_file_atomically(plan.output / "study_report.py", embedded_report_script());
    const std::string python = "/usr/bin/python3";
    int plot_rc = 127;
    if (fs::exists(python)) {
      const pid_t pid = spawn({python, (plan.output / "study_report.py").string(), plan.output.string()},
                              plan.output / "report.log");
      int status = 0;
      waitpid(pid, &status, 0);
      plot_rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (json) {
      print_json(Json{{"output", plan.output.string()},
                      {"samples", plan.samples.size()},
                      {"failed", failed},
                      {"report", plot_rc == 0},
                      {"wall_seconds", wall}});
    } else {
      fmt::print("study: {} sample(s), {} not finished; {:.0f} s\n", plan.samples.size(), failed, wall);
      fmt::print(
          "wrote {}, {}{}\n", (plan.output / "table.csv").string(), (plan.output / "summary.csv").string(),
          plot_rc == 0 ? fmt::format(", {} and the figures in {}", (plan.output / "report.md").string(),
                                     (plan.output / "figures").string())
                       : "");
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

  mutable std::vector<std::string> failures_;
};

}  // namespace

std::unique_ptr<Command> make_study_command() { return std::make_unique<StudyCommand>(); }

}  // namespace packwave::cli
