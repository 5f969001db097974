#include "packwave/commands/study_mpi.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <thread>

#ifdef PACKWAVE_HAVE_MPI
#include <mpi.h>
#endif

namespace packwave::cli {

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

#ifdef PACKWAVE_HAVE_MPI

namespace {

constexpr int kTagWork = 1;  // rank 0 -> worker: "log\0arg1\0arg2..." (arguments after the program)
constexpr int kTagDone = 2;  // worker -> rank 0: the child's exit code
constexpr int kTagStop = 3;  // rank 0 -> worker: no more work

/// Wait for a message without spinning: MPI_Recv polls a core at 100 % in
/// OpenMPI, which would take it from the child doing the work.
MPI_Status wait_for(int source, int tag) {
  MPI_Status st;
  for (;;) {
    int ready = 0;
    MPI_Iprobe(source, tag, MPI_COMM_WORLD, &ready, &st);
    if (ready) return st;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

class RankSlot : public Slot {
 public:
  RankSlot(int rank, std::string host) : rank_(rank), host_(std::move(host)) {}
  void start(const std::vector<std::string>& args, const std::string& log) override {
    std::string payload = log;
    for (size_t k = 1; k < args.size(); ++k) payload += std::string(1, '\0') + args[k];
    MPI_Send(payload.data(), static_cast<int>(payload.size()), MPI_CHAR, rank_, kTagWork, MPI_COMM_WORLD);
    busy_ = true;
  }
  std::optional<int> poll() override {
    if (!busy_) return std::nullopt;
    int ready = 0;
    MPI_Status st;
    MPI_Iprobe(rank_, kTagDone, MPI_COMM_WORLD, &ready, &st);
    if (!ready) return std::nullopt;
    int rc = 0;
    MPI_Recv(&rc, 1, MPI_INT, rank_, kTagDone, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    busy_ = false;
    return rc;
  }
  [[nodiscard]] std::string where() const override { return fmt::format("rank {} ({})", rank_, host_); }

 private:
  int rank_;
  std::string host_;
  bool busy_ = false;
};

}  // namespace

bool built_with_mpi() { return true; }

std::optional<MpiSession> start_mpi() {
  if (!launched_by_mpi()) return std::nullopt;
  MPI_Init(nullptr, nullptr);
  MpiSession s;
  MPI_Comm_rank(MPI_COMM_WORLD, &s.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &s.size);
  char name[MPI_MAX_PROCESSOR_NAME] = {};
  int len = 0;
  MPI_Get_processor_name(name, &len);
  std::vector<char> all(static_cast<size_t>(s.size) * MPI_MAX_PROCESSOR_NAME);
  MPI_Gather(name, MPI_MAX_PROCESSOR_NAME, MPI_CHAR, all.data(), MPI_MAX_PROCESSOR_NAME, MPI_CHAR, 0,
             MPI_COMM_WORLD);
  if (s.rank == 0)
    for (int r = 0; r < s.size; ++r)
      s.hosts.emplace_back(all.data() + static_cast<size_t>(r) * MPI_MAX_PROCESSOR_NAME);
  return s;
}

std::vector<std::unique_ptr<Slot>> rank_slots(const MpiSession& session) {
  std::vector<std::unique_ptr<Slot>> slots;
  for (int r = 1; r < session.size; ++r) slots.push_back(std::make_unique<RankSlot>(r, session.hosts[r]));
  return slots;
}

void serve_commands() {
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  for (;;) {
    const MPI_Status st = wait_for(0, MPI_ANY_TAG);
    if (st.MPI_TAG == kTagStop) {
      MPI_Recv(nullptr, 0, MPI_CHAR, 0, kTagStop, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      return;
    }
    int count = 0;
    MPI_Get_count(&st, MPI_CHAR, &count);
    std::string payload(static_cast<size_t>(count), '\0');
    MPI_Recv(payload.data(), count, MPI_CHAR, 0, kTagWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    std::vector<std::string> parts;
    size_t from = 0;
    for (;;) {
      const size_t at = payload.find('\0', from);
      parts.push_back(payload.substr(from, at == std::string::npos ? std::string::npos : at - from));
      if (at == std::string::npos) break;
      from = at + 1;
    }
    std::vector<std::string> args{self};  // this node's program
    args.insert(args.end(), parts.begin() + 1, parts.end());
    int rc = 125;  // the child could not be started
    try {
      rc = *wait_child(spawn_child(args, parts[0]), true);
    } catch (const std::exception&) {
    }
    MPI_Send(&rc, 1, MPI_INT, 0, kTagDone, MPI_COMM_WORLD);
  }
}

void release_ranks(const MpiSession& session) {
  for (int r = 1; r < session.size; ++r) MPI_Send(nullptr, 0, MPI_CHAR, r, kTagStop, MPI_COMM_WORLD);
}

void finish_mpi() { MPI_Finalize(); }

#else  // built without MPI

bool built_with_mpi() { return false; }
std::optional<MpiSession> start_mpi() { return std::nullopt; }
std::vector<std::unique_ptr<Slot>> rank_slots(const MpiSession&) { return {}; }
void serve_commands() {}
void release_ranks(const MpiSession&) {}
void finish_mpi() {}

#endif

}  // namespace packwave::cli
