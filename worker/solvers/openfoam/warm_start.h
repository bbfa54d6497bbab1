// Warm starts (docs/openfoam.md, "Warm start"): the converged fields of an
// evaluation are saved under its id, and a later evaluation on the same
// mesh starts from the fields of its `nearest` evaluation.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "absl/status/status.h"

namespace rotortrim::openfoam {

// The directory of saved solutions: --warm-dir, else
// $ROTORTRIM_OPENFOAM_WARM_DIR, else $TMPDIR/trim-openfoam (or /tmp/...).
std::string WarmDir(const std::string& flag);

// Saves U, p, k, omega, nut of `time_dir` and `mesh_key` as WARM/ID
// (written to a temporary directory, then renamed into place).
absl::Status SaveFields(const std::string& warm_dir, const std::string& id,
                        const std::string& time_dir, const std::string& mesh_key);

// Copies the saved fields of `id` into `zero_dir` (the case's 0/) if they
// exist and were computed on the mesh `mesh_key`. OK(true) when restored,
// OK(false) when there is nothing to start from (with the reason in *why).
absl::Status RestoreFields(const std::string& warm_dir, const std::string& id,
                           const std::string& mesh_key, const std::string& zero_dir, bool* restored,
                           std::string* why);

// The default bound on the saved solutions' total size (--warm-max-gb).
inline constexpr double kDefaultWarmMaxGb = 20;

struct PruneSummary {
  int removed = 0;          // saved solutions removed
  int64_t freed_bytes = 0;  // their size
  int64_t kept_bytes = 0;   // what stays
};

// Keeps the saved solutions in `warm_dir` within `max_bytes`: removes the
// least recently used ones first (saved, or started from: RestoreFields
// marks a use), never `keep_id` and never one used within `recent` (another
// adapter may be copying it). Also removes unfinished saves older than a
// day. Errors on single entries are skipped: the next prune retries them.
PruneSummary PruneSaved(const std::string& warm_dir, int64_t max_bytes, const std::string& keep_id,
                        std::chrono::seconds recent = std::chrono::minutes(10));

}  // namespace rotortrim::openfoam
