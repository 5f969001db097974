// The children of `packwave study` (apps/packwave/commands/study_scheduler.hpp):
// the thread count they are told, and the OpenMP limit their environment gets
// from it, read back by a shell started the same way.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "packwave/commands/study_scheduler.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_study_scheduler {
using namespace packwave::cli;
namespace {

TEST(StudyScheduler, RequestedThreadsIsTheCountAfterTheOption) {
  EXPECT_EQ(requested_threads({"packwave", "prepare", "--threads", "3", "--resume"}), 3);
  EXPECT_EQ(requested_threads({"packwave", "prepare", "--threads", "auto"}), 0);
  EXPECT_EQ(requested_threads({"packwave", "prepare", "--threads"}), 0);
  EXPECT_EQ(requested_threads({"packwave", "prepare", "--resume"}), 0);
  EXPECT_EQ(requested_threads({"packwave", "--threads", "-1"}), 0);
}

/// What a child started by spawn_child() sees as OMP_THREAD_LIMIT ("unset" if none).
std::string limit_seen_by_child(const std::string& threads) {
  const auto log = std::filesystem::temp_directory_path() /
                   ("packwave_scheduler_" + std::to_string(::getpid()) + "_" + threads + ".log");
  std::filesystem::remove(log);
  // sh -c SCRIPT NAME ARGS: "--threads N" are the script's $0 and $1, as they
  // would be a stage's options.
  const int pid = spawn_child({"/bin/sh", "-c", "echo \"${OMP_THREAD_LIMIT:-unset}\"", "--threads", threads},
                              log.string());
  EXPECT_EQ(wait_child(pid, true), 0);
  std::ifstream in(log);
  std::string seen;
  std::getline(in, seen);
  std::filesystem::remove(log);
  return seen;
}

TEST(StudyScheduler, ChildrenRunAtMostTheirThreads) {
  ::unsetenv("OMP_THREAD_LIMIT");
  EXPECT_EQ(limit_seen_by_child("1"), "1");
  EXPECT_EQ(limit_seen_by_child("4"), "4");
  EXPECT_EQ(limit_seen_by_child("auto"), "unset");
  // A limit the user set is theirs: kept as it is.
  ::setenv("OMP_THREAD_LIMIT", "7", 1);
  EXPECT_EQ(limit_seen_by_child("1"), "7");
  ::unsetenv("OMP_THREAD_LIMIT");
}

}  // namespace
}  // namespace packwave_test_study_scheduler
