// An exclusive lock on an output directory for the life of a command (flock on
// DIR/.lock, released by the kernel when the process ends, even by SIGKILL):
// two runs never write the same directory, e.g. a study restarted while an
// orphaned child of the killed one still works on a sample. flock holds across
// processes of one machine, and across machines on file systems that
// implement it (NFSv4, Lustre, GPFS with the right mount options).
#pragma once

#include <filesystem>

namespace packwave {

class DirectoryLock {
 public:
  /// Throws IoError when the lock file cannot be opened or another process
  /// holds the lock.
  explicit DirectoryLock(const std::filesystem::path& dir);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace packwave
