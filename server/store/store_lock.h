// The one-trimd-per-store lock: an exclusive flock(2) on FILE.lock beside the
// store FILE and an open-file-description write lock on one byte of FILE
// itself (so a symbolic or hard link to the same database is refused too),
// held while the store is open and released by the kernel when the process
// ends however it ends (kill -9 included). The lock file holds the
// holder's pid, host and start time, so a second trimd on the same store is
// refused with who has it. Also classifies the store's filesystem: SQLite's
// WAL index is shared memory, which network filesystems do not share.
#pragma once

#include <string>

#include "absl/status/statusor.h"

namespace rotortrim::store {

class StoreLock {
 public:
  // Locks `store_path` + ".lock" (created if absent). FailedPrecondition when
  // another process holds it (naming its pid, host and start) or when the
  // filesystem has no file locks.
  static absl::StatusOr<StoreLock> Acquire(const std::string& store_path);
  StoreLock(StoreLock&& other) noexcept : fd_(other.fd_), db_fd_(other.db_fd_) {
    other.fd_ = other.db_fd_ = -1;
  }
  StoreLock& operator=(StoreLock&& other) noexcept;
  StoreLock(const StoreLock&) = delete;
  StoreLock& operator=(const StoreLock&) = delete;
  ~StoreLock();

 private:
  StoreLock(int fd, int db_fd) : fd_(fd), db_fd_(db_fd) {}
  void Release();
  int fd_ = -1;     // FILE.lock
  int db_fd_ = -1;  // FILE (closed after SQLite's connection: see EvaluationStore)
};

// The kind of filesystem `statfs(2)` reports for f_type `magic`: its name
// ("nfs", "lustre", "gpfs", ...) if it is a network or cluster filesystem,
// "" for a local one.
std::string NetworkFilesystemName(long magic);
// NetworkFilesystemName of the filesystem holding `path`'s directory ("" when
// it cannot be told).
std::string NetworkFilesystemOf(const std::string& path);

}  // namespace rotortrim::store
