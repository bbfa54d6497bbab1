// The points of a `trimctl sweep` campaign, and the starting controls each
// point takes from the points before it (continuation). Pure: no gRPC, no
// files. Format and behaviour: docs/sweeps.md.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"

namespace rotortrim::client {

// One swept case-file key and its values, as YAML scalars (e.g. "0.15").
struct SweepAxis {
  std::string key;
  std::vector<std::string> values;
};

// Parses `--vary KEY=VALUES`: VALUES is a list "v1,v2,..." or an inclusive
// range "START:STOP:STEP" whose STOP is START + k STEP for a whole k.
// InvalidArgument naming the argument otherwise.
absl::StatusOr<SweepAxis> ParseVary(const std::string& arg);

// Splits `--set KEY=VALUE` (VALUE any YAML text, e.g. "{value: 2, frozen: true}").
absl::StatusOr<std::pair<std::string, std::string>> ParseSet(const std::string& arg);

enum class Predictor {
  kPrevious,  // a point starts from the last converged point of its chain
  kSecant,    // ... extrapolated linearly through the last two (default)
};

struct SweepOptions {
  std::vector<SweepAxis> axes;
  // false: the grid of all combinations, the last axis varying fastest;
  // true: the axes' values taken together (all axes the same length).
  bool zip = false;
  // true: each point starts from the trimmed controls of the points before it
  // in its chain; false: every point starts from the case's `init` values.
  bool continuation = true;
  Predictor predictor = Predictor::kSecant;
};

struct SweepPoint {
  int index = 0;                                            // 0-based, sweep order
  std::vector<std::pair<std::string, std::string>> values;  // (key, value) per axis
  int chain = 0;     // points of a chain run one after the other
  double param = 0;  // continuation parameter along the chain
};

// The points, in order. Grid with continuation: one chain per combination of
// all axes but the last, along the last (its values as parameter when all are
// numbers, else the position). Zip with continuation: one chain, along the
// first axis. Without continuation every point is a chain of its own.
struct SweepPlan {
  std::vector<SweepPoint> points;
  std::vector<std::vector<int>> chains;  // point indices, in order
};

// InvalidArgument for no axes, an empty or repeated key, unequal lengths under
// `zip`, or more than kMaxSweepPoints points.
absl::StatusOr<SweepPlan> PlanSweep(const SweepOptions& options);
inline constexpr int kMaxSweepPoints = 100000;

// A converged point of a chain: its parameter and free controls (deg).
struct ChainSample {
  double param = 0;
  std::map<std::string, double> controls;
};

// The starting controls (deg) of a point at `param` from its chain's
// converged points so far (oldest first): empty when there are none, the last
// one's controls for kPrevious or a single sample, the secant through the last
// two for kSecant. A secant value outside [-limit_deg, limit_deg] falls back
// to the last sample's value for that control.
std::map<std::string, double> PredictStart(const std::vector<ChainSample>& converged, double param,
                                           Predictor predictor, double limit_deg);

}  // namespace rotortrim::client
