// The scheduler of `packwave study`: runs the stages of a study plan
// (study/plan.hpp) on slots as they become free, longest first as the plan
// orders them, and tells what each sample reached. A slot runs one stage at a
// time in a child process of this program (`packwave prepare|compress ...
// --resume`, single-threaded): a local slot spawns the child itself; a rank
// slot (study_mpi.hpp) hands the command to another MPI rank, which spawns it
// on its node. Children die with the process that started them
// (PACKWAVE_PARENT_PID, see main.cpp), so a killed runner leaves no orphan
// writing a sample's directory; its checkpoints stay, and a study run again
// resumes from them.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "study/plan.hpp"

namespace packwave::cli {

/// Where one stage at a time runs.
class Slot {
 public:
  virtual ~Slot() = default;
  /// Start a child with these arguments (the program first) logging to `log`.
  virtual void start(const std::vector<std::string>& args, const std::string& log) = 0;
  /// The exit code of the child when it has ended (after which the slot is free).
  [[nodiscard]] virtual std::optional<int> poll() = 0;
  /// Who runs it, for the log ("local", "rank 2 on node7").
  [[nodiscard]] virtual std::string where() const = 0;
};

/// A slot of this process: a child process started with posix_spawn.
[[nodiscard]] std::unique_ptr<Slot> local_slot();

/// The N of `--threads N` in a child's arguments; 0 where there is none, or it
/// is not a count ("auto").
[[nodiscard]] int requested_threads(const std::vector<std::string>& args);
/// Start a child process of `args` (its stdout and stderr appended to `log`,
/// stdin /dev/null) that dies with this process, its OpenMP threads limited to
/// requested_threads(args) unless OMP_THREAD_LIMIT is set; returns its pid.
int spawn_child(const std::vector<std::string>& args, const std::string& log);
/// Wait for a child: its exit code (128 + signal when killed); blocking or not.
[[nodiscard]] std::optional<int> wait_child(int pid, bool block);

struct ScheduleResult {
  std::vector<SampleStage> stages;    ///< per sample of the plan
  std::vector<std::string> failures;  ///< why, for the failed ones
};

/// Run every stage not finished on disk (none with `report_only`); `say`
/// receives the progress lines.
[[nodiscard]] ScheduleResult run_schedule(const StudyPlan& plan, std::vector<std::unique_ptr<Slot>>& slots,
                                          bool report_only,
                                          const std::function<void(const std::string&)>& say);

}  // namespace packwave::cli
