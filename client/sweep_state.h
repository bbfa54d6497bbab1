// The state file of a `trimctl sweep` campaign: what the sweep is, and per
// point its job, its starting controls and its result, so that a sweep run
// again with the same state file carries on where it stopped. JSON lines: a
// header (the sweep), then one line per change of a point, appended and
// synced as it happens (the last line of a point wins), so each change costs
// one line however many points the sweep has. Each run starts by rewriting
// the file compacted (temporary file, fsync, rename). Format: docs/sweeps.md.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "client/sweep_plan.h"

namespace rotortrim::client {

// What identifies a sweep: a state file only continues the same sweep.
struct SweepSpec {
  std::string case_path;                                 // absolute
  std::string case_digest;                               // FNV-1a 64 of the case file's bytes, hex
  std::vector<std::pair<std::string, std::string>> set;  // --set KEY=VALUE, in order
  std::vector<SweepAxis> axes;
  bool zip = false;
  bool continuation = true;
  std::string predictor = "secant";  // "secant" | "previous"
  bool warm_layers = true;           // layers after the first start from the previous point's
};

// Empty when `a` and `b` are the same sweep, else what differs.
std::string SpecDifference(const SweepSpec& a, const SweepSpec& b);

std::string Fnv1aHex(const std::string& bytes);

enum class PointState {
  kPending,    // not submitted
  kSubmitted,  // a job exists (job_id); its result is not recorded yet
  kFinished,   // the job ended; status and result recorded
};

// Per layer of a finished job: where it ended and its last Jacobian.
struct LayerResult {
  std::vector<double> controls_deg;      // free controls, request order
  std::vector<double> jacobian_per_deg;  // row-major targets x free; may be empty
};

// Per layer of a submitted job: its warm start (Layer.start_shift_deg and
// Layer.initial_jacobian_per_deg); both empty: none.
struct LayerStart {
  std::vector<double> shift_deg;
  std::vector<double> jacobian_per_deg;
};

struct PointRecord {
  PointState state = PointState::kPending;
  std::string job_id;
  // Starting values (deg) given to free controls, fixed when the point is
  // first submitted; empty: the case's `init` values.
  std::map<std::string, double> start;
  std::string start_from;                // e.g. "secant of points 1, 2"; empty: the case
  std::vector<LayerStart> layer_starts;  // per layer; empty: none
  // The result, once finished.
  std::string status;  // "converged", "failed", "cancelled"
  std::string message;
  std::map<std::string, double> controls;  // free controls, deg
  std::map<std::string, double> loads;     // CFX ... CMZ
  int iterations = 0;                      // Newton iterations, all layers
  int evaluations = 0;
  int cache_hits = 0;
  double wall_seconds = 0;            // job created -> finished, on trimd
  std::vector<LayerResult> layers;    // layers run
  std::vector<std::string> warnings;  // e.g. unsteady evaluations that were not periodic
  // Of `evaluations`, those of the last layer (the expensive one in a
  // two-layer trim).
  int last_layer_evaluations = 0;
};

struct SweepState {
  SweepSpec spec;
  std::vector<PointRecord> points;  // one per plan point, same order
};

// nullopt when the file does not exist; InvalidArgument naming the file (and
// line) when it is not a sweep state file. A last line without its newline (a
// write cut short) is ignored.
absl::StatusOr<std::optional<SweepState>> LoadSweepState(const std::string& path);
// The job ids a state file records (each point's current job: submitted and
// finished points; pending ones have none), in point order, each once.
// NotFound / InvalidArgument naming the file when it is missing, unreadable
// or not a sweep state file.
absl::StatusOr<std::vector<std::string>> SweepJobIds(const std::string& path);
// Writes the whole state, compacted, atomically.
absl::Status SaveSweepState(const std::string& path, const SweepState& state);
// Appends point `index`'s record to a state file that SaveSweepState wrote.
absl::Status AppendSweepPoint(const std::string& path, size_t index, const PointRecord& point);

// Holds `path`.lock (flock, released when the process ends, even by a crash)
// so that one sweep at a time runs on a state file. FailedPrecondition when
// another process holds it.
class SweepStateLock {
 public:
  absl::Status Acquire(const std::string& path);
  ~SweepStateLock();

 private:
  int fd_ = -1;
};

}  // namespace rotortrim::client
