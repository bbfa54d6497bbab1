#include "server/rpc/worker_pool.h"

#include "absl/strings/str_cat.h"
#include "server/rpc/clock.h"
#include "worker/aero/model_revision.h"

namespace rotortrim::server {
namespace {
// The message that stops `w`'s current dispatch on its worker.
template <typename Worker>
v1::CoordinatorMessage CancellationOf(const Worker& w) {
  v1::CoordinatorMessage m;
  m.mutable_cancellation()->set_evaluation_id(w.current.task.assignment.evaluation_id());
  m.mutable_cancellation()->set_attempt(w.current.attempts);
  return m;
}
}  // namespace

void WorkerPool::Deferred::Run() {
  for (auto& c : calls) c();
  for (Sending& s : sends) {
    if (s.on_dispatch) s.on_dispatch(s.info, s.attempt);
    // A failed write means the stream is going away; its session will call
    // Unregister, which puts the task back in the queue.
    s.send(s.message);
  }
}

WorkerPool::WorkerPool(WorkerPoolOptions options) : options_(options) {
  monitor_ = std::thread([this] { Monitor(); });
}

WorkerPool::~WorkerPool() {
  Shutdown();
  if (monitor_.joinable()) monitor_.join();
}

int64_t WorkerPool::Register(const v1::WorkerHello& hello, const std::string& peer, SendFn send,
                             std::function<void()> drop) {
  Deferred d;
  int64_t id;
  {
    std::lock_guard lock(mu_);
    id = next_id_++;
    Worker& w = workers_[id];
    w.id = id;
    w.info.set_name(hello.name().empty() ? absl::StrCat("worker-", id) : hello.name());
    for (const std::string& model : hello.models()) {
      const int want = aero::BuiltinModelRevision(model);
      const auto it = hello.model_revisions().find(model);
      const int got = it == hello.model_revisions().end() ? 0 : it->second;
      if (want != got) {
        const std::string why =
            got == 0 ? absl::StrCat("worker ", w.info.name(),
                                    " reports no revision of it (a build older than this "
                                    "coordinator's revision ",
                                    want, ")")
                     : absl::StrCat("worker ", w.info.name(), " computes revision ", got,
                                    ", this coordinator revision ", want);
        w.info.add_refused_models(absl::StrCat(model, ": ", why));
        w.refused[model] = why;
        continue;
      }
      w.info.add_models(model);
      w.models.insert(model);
    }
    w.info.set_ranks(hello.ranks());
    w.info.set_build_id(hello.build_id());
    w.info.set_peer(peer);
    w.info.set_connected_unix_us(NowUs());
    w.send = std::move(send);
    w.drop = std::move(drop);
    w.last_seen = Clock::now();
    MatchLocked(d);
  }
  cv_.notify_all();
  d.Run();
  return id;
}

void WorkerPool::EndAttemptLocked(Worker& w, const std::string& outcome, const std::string& message,
                                  Deferred& d, bool retry) {
  Queued q = std::move(w.current);
  w.busy = false;
  w.current = Queued{};
  w.info.set_busy(false);
  w.info.clear_evaluation_id();
  AttemptEnd end{q.attempts, w.info, w.dispatched_us, NowUs(), outcome, message};
  if (q.task.on_attempt) d.calls.push_back([cb = q.task.on_attempt, end] { cb(end); });
  if (outcome != "cancelled" && outcome != "handed back") q.tried.insert(w.id);
  if (outcome == "handed back") ++q.handed_back;  // not the worker's fault: not counted
  if (outcome == "deadline") {
    // It may be stopped or stuck: nothing more goes to it until it answers.
    w.quarantined = true;
    w.info.set_quarantined(true);
    w.info.set_quarantine_reason(absl::StrCat("missed the deadline of ",
                                              q.task.assignment.evaluation_id(), " (", message,
                                              "); sent nothing until it answers"));
  }
  const int counted = q.attempts - q.handed_back;
  if (retry && outcome != "cancelled" && !shutdown_ && counted < options_.max_attempts) {
    queue_.push_front(std::move(q));  // retried first, on another worker if one offers it
    return;
  }
  const std::string why =
      outcome == "cancelled"
          ? std::string("cancelled")
          : absl::StrCat("evaluation ", q.task.assignment.evaluation_id(), " ", outcome, " on ",
                         w.info.name(), " (attempt ", counted, " of ", options_.max_attempts, ")",
                         message.empty() ? "" : ": ", message,
                         retry ? "" : " (not retried: the model reported the failure as final)");
  const absl::Status status =
      outcome == "cancelled" ? absl::CancelledError(why) : absl::UnavailableError(why);
  d.calls.push_back([cb = std::move(q.task.on_done), status, info = w.info] { cb(status, info); });
}

void WorkerPool::Unregister(int64_t worker_id) {
  Deferred d;
  {
    std::lock_guard lock(mu_);
    auto it = workers_.find(worker_id);
    if (it == workers_.end()) return;
    if (it->second.busy) EndAttemptLocked(it->second, "lost", "worker stream ended", d);
    workers_.erase(it);
    MatchLocked(d);
  }
  d.Run();
}

WorkerPool::Worker* WorkerPool::HeardFromLocked(int64_t worker_id) {
  auto it = workers_.find(worker_id);
  if (it == workers_.end()) return nullptr;
  it->second.last_seen = Clock::now();
  return &it->second;
}

void WorkerPool::OnHeartbeat(int64_t worker_id) {
  std::lock_guard lock(mu_);
  HeardFromLocked(worker_id);
}

void WorkerPool::OnDrain(int64_t worker_id, const v1::Drain& drain) {
  Deferred d;
  {
    std::lock_guard lock(mu_);
    Worker* seen = HeardFromLocked(worker_id);
    if (seen == nullptr) return;
    Worker& w = *seen;
    w.draining = true;
    w.info.set_draining(true);
    const bool keeps = !drain.hand_back() && w.busy &&
                       w.current.task.assignment.evaluation_id() == drain.evaluation_id() &&
                       w.current.attempts == drain.attempt();
    if (w.busy && !keeps) {
      // Given back by the worker, or sent to it after it stopped taking
      // work (before its drain was read): it will not run it.
      EndAttemptLocked(w, "handed back",
                       drain.hand_back() ? "worker draining: handed back"
                                         : "worker draining: sent after it stopped taking work",
                       d);
    }
    MatchLocked(d);
  }
  d.Run();
}

void WorkerPool::OnResult(int64_t worker_id, const v1::EvaluationResult& result) {
  Deferred d;
  {
    std::lock_guard lock(mu_);
    Worker* seen = HeardFromLocked(worker_id);
    if (seen == nullptr) return;
    Worker& w = *seen;
    if (w.quarantined) {
      // It answered (also when only for the dispatch it missed): it runs again.
      w.quarantined = false;
      w.info.set_quarantined(false);
      w.info.clear_quarantine_reason();
    }
    if (!w.busy || w.current.task.assignment.evaluation_id() != result.evaluation_id() ||
        (result.attempt() != 0 && result.attempt() != w.current.attempts)) {
      // A result for a dispatch that already ended (deadline, cancel), also
      // when the same evaluation was sent to this worker again since.
    } else if (!result.ok()) {
      EndAttemptLocked(w, "failed", result.error(), d, /*retry=*/!result.final());
    } else {
      Queued q = std::move(w.current);
      w.busy = false;
      w.current = Queued{};
      w.info.set_busy(false);
      w.info.clear_evaluation_id();
      w.info.set_evaluations_done(w.info.evaluations_done() + 1);
      AttemptEnd end{q.attempts, w.info, w.dispatched_us, NowUs(), "done", ""};
      if (q.task.on_attempt) d.calls.push_back([cb = q.task.on_attempt, end] { cb(end); });
      d.calls.push_back(
          [cb = std::move(q.task.on_done), result, info = w.info] { cb(result, info); });
    }
    MatchLocked(d);
  }
  d.Run();
}

void WorkerPool::Submit(EvalTask task) {
  Deferred d;
  {
    std::lock_guard lock(mu_);
    if (shutdown_) {
      d.calls.push_back([cb = std::move(task.on_done)] {
        cb(absl::UnavailableError("trimd is shutting down"), v1::WorkerInfo{});
      });
    } else if (cancelled_jobs_.count(task.job_id)) {
      // Submitted after its job was cancelled (the job thread was mid-batch).
      d.calls.push_back([cb = std::move(task.on_done)] {
        cb(absl::CancelledError("job cancelled"), v1::WorkerInfo{});
      });
    } else {
      queue_.push_back({std::move(task), 0, 0, {}});
      MatchLocked(d);
    }
  }
  d.Run();
}

void WorkerPool::CancelJob(const std::string& job_id) {
  Deferred d;
  std::vector<std::pair<SendFn, v1::CoordinatorMessage>> cancels;
  {
    std::lock_guard lock(mu_);
    cancelled_jobs_.insert(job_id);
    for (auto it = queue_.begin(); it != queue_.end();) {
      if (it->task.job_id == job_id) {
        d.calls.push_back([cb = std::move(it->task.on_done)] {
          cb(absl::CancelledError("job cancelled"), v1::WorkerInfo{});
        });
        it = queue_.erase(it);
      } else {
        ++it;
      }
    }
    for (auto& [id, w] : workers_) {
      if (w.busy && w.current.task.job_id == job_id) {
        cancels.emplace_back(w.send, CancellationOf(w));
        EndAttemptLocked(w, "cancelled", "job cancelled", d);
      }
    }
    MatchLocked(d);
  }
  for (auto& [send, m] : cancels) send(m);
  d.Run();
}

void WorkerPool::ForgetJob(const std::string& job_id) {
  std::lock_guard lock(mu_);
  cancelled_jobs_.erase(job_id);
}

void WorkerPool::Shutdown() {
  Deferred d;
  {
    std::lock_guard lock(mu_);
    if (shutdown_) return;
    shutdown_ = true;
    for (Queued& q : queue_) {
      d.calls.push_back([cb = std::move(q.task.on_done)] {
        cb(absl::UnavailableError("trimd is shutting down"), v1::WorkerInfo{});
      });
    }
    queue_.clear();
    for (auto& [id, w] : workers_) {
      if (w.busy) EndAttemptLocked(w, "cancelled", "trimd is shutting down", d);
    }
  }
  cv_.notify_all();
  d.Run();
}

std::vector<v1::WorkerInfo> WorkerPool::Workers() {
  std::lock_guard lock(mu_);
  std::vector<v1::WorkerInfo> out;
  for (auto& [id, w] : workers_) out.push_back(w.info);
  return out;
}

int WorkerPool::QueuedCount() {
  std::lock_guard lock(mu_);
  return static_cast<int>(queue_.size());
}

bool WorkerPool::OffersModel(const std::string& model) {
  std::lock_guard lock(mu_);
  for (const auto& [id, w] : workers_) {
    if (w.models.count(model)) return true;
  }
  return false;
}

std::string WorkerPool::RefusedOffer(const std::string& model) {
  std::lock_guard lock(mu_);
  for (const auto& [id, w] : workers_) {
    if (auto it = w.refused.find(model); it != w.refused.end()) return it->second;
  }
  return "";
}

bool WorkerPool::WaitForWorkers(int n, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mu_);
  return cv_.wait_for(lock, timeout, [&] {
    return shutdown_ || static_cast<int>(workers_.size()) >= n;
  }) && !shutdown_;
}

bool WorkerPool::WaitsForAnotherLocked(const Queued& q, int64_t worker_id) const {
  if (!q.tried.count(worker_id)) return false;
  for (const auto& [id, other] : workers_) {
    if (id != worker_id && !other.quarantined && !other.draining && !q.tried.count(id) &&
        other.models.count(q.task.model)) {
      return true;
    }
  }
  return false;
}

void WorkerPool::MatchLocked(Deferred& d) {
  if (shutdown_) return;
  for (auto& [id, w] : workers_) {
    if (w.busy || w.quarantined || w.draining) continue;
    for (auto it = queue_.begin(); it != queue_.end(); ++it) {
      if (!w.models.count(it->task.model)) continue;
      if (WaitsForAnotherLocked(*it, id)) continue;
      w.busy = true;
      w.current = std::move(*it);
      queue_.erase(it);
      ++w.current.attempts;
      w.started = Clock::now();
      w.dispatched_us = NowUs();
      w.info.set_busy(true);
      w.info.set_evaluation_id(w.current.task.assignment.evaluation_id());
      Sending s;
      s.send = w.send;
      *s.message.mutable_assignment() = w.current.task.assignment;
      s.message.mutable_assignment()->set_attempt(w.current.attempts);
      s.info = w.info;
      s.attempt = w.current.attempts;
      s.on_dispatch = w.current.task.on_dispatch;
      d.sends.push_back(std::move(s));
      break;
    }
  }
}

void WorkerPool::Monitor() {
  std::unique_lock lock(mu_);
  while (!shutdown_) {
    cv_.wait_for(lock, options_.monitor_period, [&] { return shutdown_; });
    if (shutdown_) break;
    const auto now = Clock::now();
    Deferred d;
    std::vector<std::function<void()>> drops;
    std::vector<std::pair<SendFn, v1::CoordinatorMessage>> cancels;
    for (auto& [id, w] : workers_) {
      if (now - w.last_seen > options_.heartbeat_timeout && w.drop) {
        drops.push_back(w.drop);  // its session then unregisters it
        w.drop = nullptr;
        continue;
      }
      if (w.busy && now - w.started > w.current.task.deadline) {
        cancels.emplace_back(w.send, CancellationOf(w));
        EndAttemptLocked(w, "deadline",
                         absl::StrCat("no result within ", w.current.task.deadline.count(), " ms"),
                         d);
      }
    }
    MatchLocked(d);
    lock.unlock();
    for (auto& drop : drops) drop();
    for (auto& [send, m] : cancels) send(m);
    d.Run();
    lock.lock();
  }
}

}  // namespace rotortrim::server
