// `trimctl store backup`: a consistent copy of a store file, live or not,
// made with SQLite's online backup API (docs/store.md, "Backups").
#pragma once

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"

namespace rotortrim::client {

// What a backup copied (rows of the copy).
struct BackupSummary {
  int64_t jobs = 0;
  int64_t evaluations = 0;
  int64_t attempts = 0;  // evaluation_attempts rows (0 in a v1 store, which has no such table)
  int64_t bytes = 0;     // size of the copy
};

// Copies the database `store` to `out`: one read transaction on the store
// (a snapshot, also while trimd writes it in WAL mode) into `out`.tmp, checked
// with PRAGMA integrity_check, then renamed to `out`. An existing `out` is
// refused (ALREADY_EXISTS) unless `force`. The store is opened read-only.
absl::StatusOr<BackupSummary> BackupStore(const std::string& store, const std::string& out,
                                          bool force);

}  // namespace rotortrim::client
