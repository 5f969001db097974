#include "packwave/commands/study_scheduler.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <thread>

#include "core/errors.hpp"

extern char** environ;

namespace packwave::cli {

namespace fs = std::filesystem;

int requested_threads(const std::vector<std::string>& args) {
  for (size_t k = 0; k + 1 < args.size(); ++k) {
    if (args[k] != "--threads") continue;
    const std::string& v = args[k + 1];
    if (v.empty() || v.size() > 6 ||
        !std::all_of(v.begin(), v.end(), [](char ch) { return ch >= '0' && ch <= '9'; }))
      return 0;
    return std::stoi(v);
  }
  return 0;
}

int spawn_child(const std::vector<std::string>& args, const std::string& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  // The environment, with PACKWAVE_PARENT_PID: the child dies with us (main.cpp).
  std::vector<std::string> env_text;
  bool limited = false;
  for (char** e = environ; *e; ++e) {
    if (std::strncmp(*e, "PACKWAVE_PARENT_PID=", 20) == 0) continue;
    limited = limited || std::strncmp(*e, "OMP_THREAD_LIMIT=", 17) == 0;
    env_text.emplace_back(*e);
  }
  env_text.push_back(fmt::format("PACKWAVE_PARENT_PID={}", ::getpid()));
  // A stage told `--threads N` runs at most N OpenMP threads. CHOLMOD 3 (Debian
  // 12) runs the zeroing and assembly of its supernodes in teams of a
  // compiled-in 4 threads (CHOLMOD_OMP_NUM_THREADS, cholmod_core.h) whatever
  // omp_set_num_threads() says; with the samples side by side on every core
  // those threads wait for each other's time slices: futex waits and wake-ups
  // were 8 % of a 4000-grain compression path's samples, and two such paths
  // side by side spent 26.5 s in their moduli instead of 23.3 s with the limit,
  // the same bits (docs/performance.md, "Stiffness solve"). OMP_THREAD_LIMIT is
  // read when the OpenMP runtime starts, hence here, for the child; a limit
  // already in the environment is kept.
  const int threads = requested_threads(args);
  if (!limited && threads > 0) env_text.push_back(fmt::format("OMP_THREAD_LIMIT={}", threads));
  std::vector<char*> envp;
  envp.reserve(env_text.size() + 1);
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw IoError(fmt::format("cannot start {}: {}", args[0], std::strerror(rc)));
  return pid;
}

std::optional<int> wait_child(int pid, bool block) {
  int status = 0;
  const pid_t r = ::waitpid(pid, &status, block ? 0 : WNOHANG);
  if (r == 0) return std::nullopt;
  if (r < 0) throw IoError(fmt::format("waitpid: {}", std::strerror(errno)));
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

namespace {

class LocalSlot : public Slot {
 public:
  void start(const std::vector<std::string>& args, const std::string& log) override {
    pid_ = spawn_child(args, log);
  }
  std::optional<int> poll() override {
    if (pid_ < 0) return std::nullopt;
    const auto rc = wait_child(pid_, false);
    if (rc) pid_ = -1;
    return rc;
  }
  [[nodiscard]] std::string where() const override { return "local"; }

 private:
  int pid_ = -1;
};

std::string now_text() {
  const std::time_t t = std::time(nullptr);
  char buf[16];
  std::strftime(buf, sizeof buf, "%H:%M:%S", std::localtime(&t));
  return buf;
}

}  // namespace

std::unique_ptr<Slot> local_slot() { return std::make_unique<LocalSlot>(); }

ScheduleResult run_schedule(const StudyPlan& plan, std::vector<std::unique_ptr<Slot>>& slots,
                            bool report_only, const std::function<void(const std::string&)>& say) {
  const size_t n = plan.samples.size();
  ScheduleResult out;
  out.stages.assign(n, SampleStage::Prepare);
  out.failures.assign(n, "");
  auto& stage = out.stages;
  std::vector<long> running(slots.size(), -1);  // sample of each slot, or -1
  const auto start = std::chrono::steady_clock::now();
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  for (size_t k = 0; k < n; ++k) {
    stage[k] = stage_on_disk(plan.samples[k], plan.points);
    if (stage[k] == SampleStage::Done && plan.samples[k].reported)
      say(fmt::format("[{}] {} s{}: finished before, kept", now_text(), plan.samples[k].procedure,
                      plan.samples[k].seed));
  }
  auto busy = [&](size_t k) { return std::find(running.begin(), running.end(), long(k)) != running.end(); };
  // The first ready stage of the lowest tier (plan.hpp, stage_tier: the
  // preparations before the short paths), in plan order within a tier.
  auto next_ready = [&]() -> long {
    long later = -1;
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
          out.failures[k] = "its A state could not be prepared";
          continue;
        }
        if (!sample_prepared(plan.samples[static_cast<size_t>(dep)])) continue;
      }
      if (stage_tier(plan.samples[k], stage[k]) == 0) return static_cast<long>(k);
      if (later < 0) later = static_cast<long>(k);
    }
    return later;
  };
  for (;;) {
    for (size_t s = 0; s < slots.size() && !report_only; ++s) {
      if (running[s] >= 0) continue;
      const long k = next_ready();
      if (k < 0) break;
      const StudySample& sm = plan.samples[static_cast<size_t>(k)];
      fs::create_directories(sm.dir);
      std::vector<std::string> args{self};
      for (auto& a : stage_arguments(plan, static_cast<size_t>(k), stage[k])) args.push_back(a);
      const fs::path log = stage_log(sm, stage[k]);
      slots[s]->start(args, log.string());
      running[s] = k;
      say(fmt::format("[{}] {} s{}: {} started on {} (log {})", now_text(), sm.procedure, sm.seed,
                      to_string(stage[k]), slots[s]->where(), log.string()));
    }
    if (std::all_of(running.begin(), running.end(), [](long r) { return r < 0; })) break;
    bool progressed = false;
    for (size_t s = 0; s < slots.size(); ++s) {
      if (running[s] < 0) continue;
      const std::optional<int> rc = slots[s]->poll();
      if (!rc) continue;
      progressed = true;
      const auto k = static_cast<size_t>(running[s]);
      running[s] = -1;
      const StudySample& sm = plan.samples[k];
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const SampleStage was = stage[k];
      const SampleStage now = stage_on_disk(sm, plan.points);
      if (*rc == 0 && now != was) {
        stage[k] = now;
        say(fmt::format("[{}] {} s{}: {} done ({:.0f} s into the study)", now_text(), sm.procedure, sm.seed,
                        to_string(was), t));
      } else {
        stage[k] = SampleStage::Failed;
        const fs::path log = stage_log(sm, was);
        out.failures[k] = *rc == 3
                              ? fmt::format(
                                    "its directory is in use by another packwave process, or could not "
                                    "be written (see {})",
                                    log.string())
                              : fmt::format("{} exited with {} (see {})", to_string(was), *rc, log.string());
        say(fmt::format("[{}] {} s{}: FAILED: {}", now_text(), sm.procedure, sm.seed, out.failures[k]));
      }
    }
    if (!progressed) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return out;
}

}  // namespace packwave::cli
