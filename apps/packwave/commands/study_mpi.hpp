// `packwave study` over MPI ranks (Debian's OpenMPI, when the build found it):
// under mpirun or srun, rank 0 plans the study, runs stages in one local slot
// and hands the others to the ranks as they become free (study_scheduler.hpp);
// every other rank waits for a command, runs it in a child process on its node
// (single-threaded), and reports its exit code. Rank 0 alone writes the
// tables and the report. Samples are files on a file system every rank sees
// (docs/cluster.md), so the result does not depend on which rank ran what.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "packwave/commands/study_scheduler.hpp"

namespace packwave::cli {

struct MpiSession {
  int rank = 0;
  int size = 1;
  std::vector<std::string> hosts;  ///< per rank, on rank 0
};

/// Whether an MPI launcher started this process (OpenMPI's, PMI or PMIx
/// variables in the environment).
[[nodiscard]] bool launched_by_mpi();
/// Whether this build can talk MPI.
[[nodiscard]] bool built_with_mpi();
/// MPI_Init and the ranks' host names; nothing when not launched by MPI or
/// built without it.
[[nodiscard]] std::optional<MpiSession> start_mpi();
/// A slot per rank other than 0 (on rank 0).
[[nodiscard]] std::vector<std::unique_ptr<Slot>> rank_slots(const MpiSession& session);
/// On a rank other than 0: run the commands rank 0 sends until it says stop.
void serve_commands();
/// On rank 0: tell every other rank to stop. Then, on every rank: MPI_Finalize.
void release_ranks(const MpiSession& session);
void finish_mpi();

}  // namespace packwave::cli
