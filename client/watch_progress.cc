#include "client/watch_progress.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "proto/convert/wire.h"

namespace rotortrim::client {
namespace {

const char* KindName(v1::JobEvent::Kind k) {
  switch (k) {
    case v1::JobEvent::KIND_SNAPSHOT:
      return "snapshot";
    case v1::JobEvent::KIND_EVALUATION_DISPATCHED:
      return "evaluation_dispatched";
    case v1::JobEvent::KIND_EVALUATION_FINISHED:
      return "evaluation_finished";
    case v1::JobEvent::KIND_ITERATION_FINISHED:
      return "iteration_finished";
    case v1::JobEvent::KIND_LAYER_FINISHED:
      return "layer_finished";
    case v1::JobEvent::KIND_JOB_FINISHED:
      return "job_finished";
    case v1::JobEvent::KIND_WAITING:
      return "waiting";
    default:
      return "unknown";
  }
}

nlohmann::ordered_json OrNull(const std::optional<double>& v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

}  // namespace

std::string Duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) seconds = 0;
  if (seconds < 60) return absl::StrFormat("%.1f s", seconds);
  const int64_t s = static_cast<int64_t>(std::llround(seconds));
  if (s < 3600) return absl::StrFormat("%dm %02ds", s / 60, s % 60);
  return absl::StrFormat("%dh %02dm", s / 3600, (s % 3600) / 60);
}

void WatchProgress::Snapshot(const v1::Job& job, int64_t now_us) {
  // Since the job was submitted, unless the clocks disagree.
  start_us_ =
      job.created_unix_us() > 0 && job.created_unix_us() <= now_us ? job.created_unix_us() : now_us;
  done_ = job.evaluations();
}

void WatchProgress::StoredComputeTime(const std::string& model, double mean_s, int count) {
  if (count > 0 && std::isfinite(mean_s) && mean_s >= 0) stored_compute_[model] = mean_s;
}

void WatchProgress::Event(const v1::JobEvent& e, int64_t now_us) {
  if (start_us_ == 0) start_us_ = now_us;
  done_ = e.evaluations_done();
  in_flight_ = e.evaluations_in_flight();
  const v1::Evaluation& ev = e.evaluation();
  switch (e.kind()) {
    case v1::JobEvent::KIND_EVALUATION_DISPATCHED:
      ++batch_dispatched_;
      running_[ev.id()] = Running{ev.model(), ev.layer(), now_us};
      break;
    case v1::JobEvent::KIND_EVALUATION_FINISHED:
      ++batch_finished_;
      running_.erase(ev.id());
      if (!ev.cache_hit() && ev.compute_seconds() > 0) {
        auto& [sum, n] = layer_compute_[ev.layer()];
        sum += ev.compute_seconds();
        ++n;
      }
      break;
    case v1::JobEvent::KIND_ITERATION_FINISHED:
      batch_dispatched_ = batch_finished_ = 0;
      break;
    default:
      break;
  }
}

double WatchProgress::ElapsedSeconds(int64_t now_us) const {
  return start_us_ > 0 ? static_cast<double>(now_us - start_us_) * 1e-6 : 0.0;
}

std::optional<double> WatchProgress::Expected(int layer, const std::string& model) const {
  if (const auto it = layer_compute_.find(layer); it != layer_compute_.end()) {
    return it->second.first / it->second.second;
  }
  if (const auto it = stored_compute_.find(model); it != stored_compute_.end()) return it->second;
  return std::nullopt;
}

std::optional<double> WatchProgress::BatchRemainingSeconds(int64_t now_us) const {
  std::optional<double> longest;
  for (const auto& [id, r] : running_) {
    const std::optional<double> expected = Expected(r.layer, r.model);
    if (!expected) return std::nullopt;  // one unknown: the batch's end is unknown
    const double left = std::max(0.0, *expected - static_cast<double>(now_us - r.since_us) * 1e-6);
    longest = std::max(longest.value_or(0.0), left);
  }
  return longest;
}

std::string WatchProgress::BarLine(int64_t now_us) const {
  constexpr int kWidth = 20;
  const int total = std::max(batch_dispatched_, 1);
  const int filled = kWidth * std::min(batch_finished_, total) / total;
  std::string line = absl::StrCat("[", std::string(filled, '#'), std::string(kWidth - filled, '.'),
                                  "] ", done_, " done, ", running_.size(), " running");
  double longest = 0;
  for (const auto& [id, r] : running_) {
    longest = std::max(longest, static_cast<double>(now_us - r.since_us) * 1e-6);
  }
  if (!running_.empty()) absl::StrAppend(&line, " (longest ", Duration(longest), ")");
  if (const std::optional<double> left = BatchRemainingSeconds(now_us)) {
    absl::StrAppend(&line, ", batch ~", Duration(*left), " left");
  }
  absl::StrAppend(&line, ", elapsed ", Duration(ElapsedSeconds(now_us)));
  return line;
}

std::string WatchProgress::ElapsedSuffix(int64_t now_us) const {
  return absl::StrCat(" (elapsed ", Duration(ElapsedSeconds(now_us)), ")");
}

nlohmann::ordered_json WatchProgress::Json(const v1::JobEvent& e, const std::string& line,
                                           int64_t now_us) const {
  nlohmann::ordered_json running = nlohmann::ordered_json::array();
  for (const auto& [id, r] : running_) {
    running.push_back({{"evaluation", id},
                       {"model", r.model},
                       {"layer", r.layer + 1},
                       {"running_s", static_cast<double>(now_us - r.since_us) * 1e-6},
                       {"expected_s", OrNull(Expected(r.layer, r.model))}});
  }
  nlohmann::ordered_json j = {{"event", KindName(e.kind())},
                              {"job", e.job_id()},
                              {"elapsed_s", ElapsedSeconds(now_us)},
                              {"evaluations_done", done_},
                              {"evaluations_in_flight", in_flight_},
                              {"running", running},
                              {"batch_remaining_s", OrNull(BatchRemainingSeconds(now_us))}};
  if (e.kind() == v1::JobEvent::KIND_EVALUATION_DISPATCHED ||
      e.kind() == v1::JobEvent::KIND_EVALUATION_FINISHED) {
    j["evaluation"] = e.evaluation().id();
  }
  if (e.kind() == v1::JobEvent::KIND_EVALUATION_FINISHED) {
    j["compute_s"] = e.evaluation().compute_seconds();
  }
  if (e.kind() == v1::JobEvent::KIND_JOB_FINISHED || e.kind() == v1::JobEvent::KIND_SNAPSHOT) {
    j["status"] = convert::JobStatusName(e.job().status());
  }
  if (!line.empty()) j["line"] = line;
  return j;
}

}  // namespace rotortrim::client
