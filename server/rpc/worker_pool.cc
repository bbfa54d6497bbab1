#include "server/rpc/worker_pool.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/model_catalogue.h"
#include "server/log/event_log.h"
#include "server/metrics/metrics.h"
#include "server/rpc/clock.h"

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
// Results kept for a task that has not been submitted (yet): at most this many.
constexpr size_t kMaxOrphans = 4096;
// A lost dispatch and its worker's exit explain each other for this long;
// at most this many of each are kept.
constexpr std::chrono::seconds kExplainWindow{60};
constexpr size_t kMaxRecent = 1024;
}  // namespace

void WorkerPool::Deferred::Run() {
  for (auto& c : calls) c();
}

WorkerPool::WorkerPool(WorkerPoolOptions options) : options_(options) {
  monitor_ = std::thread([this] { Monitor(); });
}

WorkerPool::~WorkerPool() {
  Shutdown();
  if (monitor_.joinable()) monitor_.join();
  // Another thread may still be running the last batches, or waiting for
  // its own to run.
  core::MutexLock lock(&mu_);
  mu_.Wait(ran_cv_, [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return in_run_ready_ == 0 && ready_.empty();
  });
}

void WorkerPool::SendLocked(const SendFn& send, const v1::CoordinatorMessage& m) {
  // A failed write means the stream is going away; its session will call
  // Unregister, which puts the task back in the queue.
  (void)send(m);
}

uint64_t WorkerPool::QueueLocked(Deferred d) {
  if (d.calls.empty()) return 0;
  ready_.push_back(std::move(d));
  return ++queued_batches_;
}

void WorkerPool::RunReady(uint64_t ticket) {
  if (ticket == 0) return;  // nothing to run
  mu_.Lock();
  if (running_ready_ && runner_ == std::this_thread::get_id()) {
    // Called from a callback: the loop below runs this batch later.
    mu_.Unlock();
    return;
  }
  ++in_run_ready_;
  while (ran_batches_ < ticket) {
    if (running_ready_) {
      waiting_tickets_.insert(ticket);
      mu_.Wait(ran_cv_, [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
        return ran_batches_ >= ticket || !running_ready_;
      });
      waiting_tickets_.erase(waiting_tickets_.find(ticket));
      continue;  // run, or the runner handed over
    }
    // This thread runs the batches up to its own, and then on while no other
    // caller waits for a later one (it would take over): so each caller runs
    // about its own batches, and none queued is left without a runner.
    running_ready_ = true;
    runner_ = std::this_thread::get_id();
    while (!ready_.empty() && (ran_batches_ < ticket || waiting_tickets_.empty() ||
                               *waiting_tickets_.rbegin() <= ran_batches_)) {
      Deferred d = std::move(ready_.front());
      ready_.pop_front();
      mu_.Unlock();
      d.Run();
      mu_.Lock();
      ++ran_batches_;
      ran_cv_.notify_all();
    }
    running_ready_ = false;
    runner_ = std::thread::id();
    ran_cv_.notify_all();
  }
  --in_run_ready_;
  ran_cv_.notify_all();  // under the lock: the destructor may be waiting for this
  mu_.Unlock();
}

int64_t WorkerPool::Register(const v1::WorkerHello& hello, const std::string& peer, SendFn send,
                             std::function<void()> drop, const std::string& credential) {
  uint64_t ticket = 0;  // its callbacks' batch (RunReady)
  Deferred d;
  int64_t id;
  {
    core::MutexLock lock(&mu_);
    id = next_id_++;
    Worker& w = workers_[id];
    w.id = id;
    w.info.set_name(hello.name().empty() ? absl::StrCat("worker-", id) : hello.name());
    for (const std::string& model : hello.models()) {
      const int want = core::BuiltinModelRevision(model);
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
    w.allocation_end_us = hello.allocation_end_unix_us();
    w.info.set_allocation_end_unix_us(hello.allocation_end_unix_us());
    w.info.set_peer(peer);
    w.info.set_credential(credential);
    w.info.set_connected_unix_us(NowUs());
    w.send = std::move(send);
    w.drop = std::move(drop);
    w.last_seen = Clock::now();
    for (const v1::HeldEvaluation& held : hello.held()) {
      if (held.finished() || w.busy || w.unclaimed) continue;  // results follow the hello
      auto it = awaiting_.find(held.evaluation_id());
      if (it != awaiting_.end() && !held.content_key().empty() &&
          it->second.q.task.assignment.content_key() == held.content_key() &&
          MayReattach(it->second.q, w.info)) {
        Queued q = std::move(it->second.q);
        awaiting_.erase(it);
        const int64_t since = q.task.reattach ? q.task.reattach->dispatched_us : NowUs();
        AdoptLocked(w, std::move(q), held.attempt(), since, d);
      } else {
        w.unclaimed = held;
        w.unclaimed_since = Clock::now();
        w.info.set_busy(true);
        w.info.set_evaluation_id(held.evaluation_id());
      }
    }
    // The worker a resumed dispatch was sent to is back and does not hold
    // it (a restarted worker process, a coordinator's new local worker of
    // the same name): it is dispatched again now, not after the grace.
    for (auto it = awaiting_.begin(); it != awaiting_.end();) {
      const bool holds = std::any_of(hello.held().begin(), hello.held().end(),
                                     [&](auto& h) { return h.evaluation_id() == it->first; });
      if (holds || it->second.q.task.reattach->worker != w.info.name() ||
          it->second.q.task.reattach->worker_credential != w.info.credential()) {
        ++it;
        continue;
      }
      Queued q = std::move(it->second.q);
      it = awaiting_.erase(it);
      ReleaseLocked(std::move(q), "its worker reconnected without it", d);
    }
    LogEvent(LogLevel::kInfo, "worker_joined",
             {{"worker", w.info.name()},
              {"peer", peer},
              {"credential", credential},
              {"ranks", hello.ranks()},
              {"models", absl::StrJoin(w.info.models(), ",")},
              {"held", hello.held_size()},
              {"build", hello.build_id()}});
    MatchLocked(d);
    ticket = QueueLocked(std::move(d));
  }
  cv_.notify_all();
  RunReady(ticket);
  return id;
}

void WorkerPool::EndAttemptLocked(Worker& w, const std::string& outcome, const std::string& message,
                                  Deferred& d, bool retry) {
  Queued q = std::move(w.current);
  w.busy = false;
  w.current = Queued{};
  w.info.set_busy(false);
  w.info.clear_evaluation_id();
  if (outcome == "deadline") {
    // It may be stopped or stuck: nothing more goes to it until it answers.
    w.quarantined = true;
    w.info.set_quarantined(true);
    w.info.set_quarantine_reason(absl::StrCat("missed the deadline of ",
                                              q.task.assignment.evaluation_id(), " (", message,
                                              "); sent nothing until it answers"));
    LogEvent(LogLevel::kWarn, "worker_quarantined", {{"worker", w.info.name()}},
             w.info.quarantine_reason());
  }
  EndQueuedLocked(std::move(q), &w, w.info, w.dispatched_us, outcome, message, d, retry);
}

void WorkerPool::EndQueuedLocked(Queued q, Worker* w, v1::WorkerInfo info, int64_t dispatched_us,
                                 const std::string& outcome, const std::string& given, Deferred& d,
                                 bool retry) {
  std::string message = given;
  if (outcome == "lost") {
    // Why its worker went, when trimd knows (its own local workers).
    const auto exit = exits_.find(info.name());
    if (exit != exits_.end()) {
      absl::StrAppend(&message, "; worker ", exit->second.first);
    } else if (q.task.on_attempt) {
      if (losses_.size() >= kMaxRecent) losses_.pop_front();
      losses_.push_back({AttemptEnd{q.attempts, info, dispatched_us, NowUs(), outcome, message},
                         q.task.on_attempt, Clock::now()});
    }
  }
  AttemptEnd end{q.attempts, info, dispatched_us, NowUs(), outcome, message};
  if (q.task.on_attempt) d.calls.push_back([cb = q.task.on_attempt, end] { cb(end); });
  if (!(shutdown_ && outcome == "cancelled")) {
    LogEvent(outcome == "cancelled" || outcome == "handed back" ? LogLevel::kInfo : LogLevel::kWarn,
             "evaluation_attempt_ended",
             {{"job", q.task.job_id},
              {"evaluation", q.task.assignment.evaluation_id()},
              {"worker", info.name()},
              {"attempt", q.attempts},
              {"outcome", outcome}},
             message);
  }
  if (w != nullptr && outcome != "cancelled" && outcome != "handed back") q.tried.insert(w->id);
  if (outcome == "handed back") ++q.handed_back;  // not the worker's fault: not counted
  const int counted = q.attempts - q.handed_back;
  Metrics::Global().Add("rotortrim_evaluation_attempts_total", Labels({{"outcome", outcome}}));
  if (retry && outcome != "cancelled" && !shutdown_ && counted < options_.max_attempts) {
    q.queued_at = Clock::now();
    queue_.push_front(std::move(q));  // retried first, on another worker if one offers it
    return;
  }
  const std::string why =
      outcome == "cancelled"
          ? std::string("cancelled")
          : absl::StrCat("evaluation ", q.task.assignment.evaluation_id(), " ", outcome, " on ",
                         info.name(), " (attempt ", counted, " of ", options_.max_attempts, ")",
                         message.empty() ? "" : ": ", message,
                         retry ? "" : " (not retried: the model reported the failure as final)");
  // Cancelled; FailedPrecondition when the model reported the failure as
  // final (another dispatch would fail the same way); Unavailable otherwise
  // (lost, past its deadline, failed: its attempts are used up).
  const absl::Status status = outcome == "cancelled" ? absl::CancelledError(why)
                              : retry                ? absl::UnavailableError(why)
                                                     : absl::FailedPreconditionError(why);
  d.calls.push_back([cb = std::move(q.task.on_done), status, info] { cb(status, info); });
}

void WorkerPool::CompleteLocked(Queued q, const v1::WorkerInfo& info, int64_t dispatched_us,
                                const v1::EvaluationResult& result, Deferred& d) {
  // The dispatch that computed it (an earlier one than the last, possibly).
  AttemptEnd end{result.attempt() > 0 ? result.attempt() : q.attempts,
                 info,
                 dispatched_us,
                 NowUs(),
                 "done",
                 ""};
  if (q.task.on_attempt) d.calls.push_back([cb = q.task.on_attempt, end] { cb(end); });
  d.calls.push_back([cb = std::move(q.task.on_done), result, info] { cb(result, info); });
}

void WorkerPool::ReleaseLocked(Queued q, const std::string& why, Deferred& d) {
  v1::WorkerInfo info;
  info.set_name(q.task.reattach->worker);
  info.set_credential(q.task.reattach->worker_credential);
  const int64_t since = q.task.reattach->dispatched_us;
  EndQueuedLocked(std::move(q), nullptr, info, since, "lost", why, d, /*retry=*/true);
}

void WorkerPool::AdoptLocked(Worker& w, Queued q, int attempt, int64_t dispatched_us, Deferred& d) {
  w.unclaimed.reset();
  w.busy = true;
  w.current = std::move(q);
  w.current.attempts = std::max(w.current.attempts, attempt);
  w.current.credentials.insert(w.info.credential());
  const int64_t held_us = std::max<int64_t>(0, NowUs() - dispatched_us);
  w.started = Clock::now() - std::chrono::microseconds(held_us);  // the deadline runs on
  w.dispatched_us = dispatched_us;
  w.info.set_busy(true);
  w.info.set_evaluation_id(w.current.task.assignment.evaluation_id());
  if (w.current.task.on_reattach) {
    d.calls.push_back(
        [cb = w.current.task.on_reattach, info = w.info, a = w.current.attempts] { cb(info, a); });
  }
}

void WorkerPool::OnUnmatchedResultLocked(Worker& w, const v1::EvaluationResult& result,
                                         Deferred& d) {
  const std::string& id = result.evaluation_id();
  const auto same = [&](const v1::Assignment& a) {
    return a.evaluation_id() == id && a.content_key() == result.content_key();
  };
  if (w.unclaimed && w.unclaimed->evaluation_id() == id) {
    w.unclaimed.reset();  // its held run ended: it is free
    w.info.set_busy(false);
    w.info.clear_evaluation_id();
  }
  if (result.content_key().empty()) return;  // an older worker: not matched
  // A resumed dispatch waiting for its worker.
  if (auto it = awaiting_.find(id); it != awaiting_.end() && same(it->second.q.task.assignment) &&
                                    MayReattach(it->second.q, w.info)) {
    Queued q = std::move(it->second.q);
    awaiting_.erase(it);
    if (q.task.on_reattach) {
      d.calls.push_back(
          [cb = q.task.on_reattach, info = w.info, a = result.attempt()] { cb(info, a); });
    }
    const int64_t dispatched_us = q.task.reattach ? q.task.reattach->dispatched_us : NowUs();
    q.attempts = std::max(q.attempts, result.attempt());
    if (result.ok()) {
      w.info.set_evaluations_done(w.info.evaluations_done() + 1);
      CompleteLocked(std::move(q), w.info, dispatched_us, result, d);
    } else {
      EndQueuedLocked(std::move(q), &w, w.info, dispatched_us, "failed", result.error(), d,
                      /*retry=*/!result.final());
    }
    return;
  }
  if (!result.ok()) return;  // a failed earlier dispatch: the current one goes on
  // Queued again (its dispatch was lost) or dispatched again elsewhere: the
  // earlier dispatch's answer ends it.
  // Only from a credential it was dispatched to.
  const auto dispatched_to_it = [&](const Queued& q) {
    return q.credentials.count(w.info.credential()) > 0 ||
           (q.task.reattach && q.task.reattach->worker_credential == w.info.credential());
  };
  for (auto it = queue_.begin(); it != queue_.end(); ++it) {
    if (!same(it->task.assignment) || !dispatched_to_it(*it)) continue;
    Queued q = std::move(*it);
    queue_.erase(it);
    w.info.set_evaluations_done(w.info.evaluations_done() + 1);
    CompleteLocked(std::move(q), w.info, NowUs(), result, d);
    return;
  }
  for (auto& [other_id, other] : workers_) {
    if (!other.busy || !same(other.current.task.assignment) || !dispatched_to_it(other.current)) {
      continue;
    }
    SendLocked(other.send, CancellationOf(other));
    Queued q = std::move(other.current);
    other.busy = false;
    other.current = Queued{};
    other.info.set_busy(false);
    other.info.clear_evaluation_id();
    AttemptEnd superseded{
        q.attempts,          other.info,
        other.dispatched_us, NowUs(),
        "cancelled",         absl::StrCat("an earlier dispatch on ", w.info.name(), " delivered")};
    if (q.task.on_attempt) {
      d.calls.push_back([cb = q.task.on_attempt, superseded] { cb(superseded); });
    }
    w.info.set_evaluations_done(w.info.evaluations_done() + 1);
    CompleteLocked(std::move(q), w.info, NowUs(), result, d);
    return;
  }
  // No task yet (a restarted trimd that has not resumed its job) or none any
  // more: kept for a task that may still come.
  if (orphans_.size() >= kMaxOrphans) orphans_.erase(orphans_.begin());
  orphans_[id] = Orphan{result, w.info, Clock::now() + options_.reattach_grace};
}

void WorkerPool::Unregister(int64_t worker_id) {
  uint64_t ticket = 0;  // its callbacks' batch (RunReady)
  Deferred d;
  {
    core::MutexLock lock(&mu_);
    auto it = workers_.find(worker_id);
    if (it == workers_.end()) return;
    LogEvent(LogLevel::kInfo, "worker_left",
             {{"worker", it->second.info.name()},
              {"evaluation", it->second.busy ? it->second.current.task.assignment.evaluation_id()
                                             : std::string()},
              {"evaluations_done", it->second.info.evaluations_done()}});
    if (it->second.busy) EndAttemptLocked(it->second, "lost", "worker stream ended", d);
    workers_.erase(it);
    MatchLocked(d);
    ticket = QueueLocked(std::move(d));
  }
  RunReady(ticket);
}

WorkerPool::Worker* WorkerPool::HeardFromLocked(int64_t worker_id) {
  auto it = workers_.find(worker_id);
  if (it == workers_.end()) return nullptr;
  it->second.last_seen = Clock::now();
  return &it->second;
}

void WorkerPool::OnHeartbeat(int64_t worker_id) {
  core::MutexLock lock(&mu_);
  HeardFromLocked(worker_id);
}

void WorkerPool::OnDrain(int64_t worker_id, const v1::Drain& drain) {
  uint64_t ticket = 0;  // its callbacks' batch (RunReady)
  Deferred d;
  {
    core::MutexLock lock(&mu_);
    Worker* seen = HeardFromLocked(worker_id);
    if (seen == nullptr) return;
    Worker& w = *seen;
    w.draining = true;
    w.info.set_draining(true);
    LogEvent(LogLevel::kInfo, "worker_draining",
             {{"worker", w.info.name()},
              {"evaluation", drain.evaluation_id()},
              {"hand_back", drain.hand_back() ? "true" : "false"}});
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
    ticket = QueueLocked(std::move(d));
  }
  RunReady(ticket);
}

void WorkerPool::OnWorkerExited(const std::string& name, const std::string& how) {
  uint64_t ticket = 0;  // its callbacks' batch (RunReady)
  {
    core::MutexLock lock(&mu_);
    Deferred d;
    if (exits_.size() >= kMaxRecent) exits_.erase(exits_.begin());
    exits_[name] = {how, Clock::now()};
    for (auto it = losses_.begin(); it != losses_.end();) {
      if (it->end.worker.name() != name) {
        ++it;
        continue;
      }
      it->end.message += "; worker " + how;
      d.calls.push_back([cb = std::move(it->on_attempt), end = std::move(it->end)] { cb(end); });
      it = losses_.erase(it);
    }
    ticket = QueueLocked(std::move(d));
  }
  RunReady(ticket);
}

void WorkerPool::OnResult(int64_t worker_id, const v1::EvaluationResult& result) {
  uint64_t ticket = 0;  // its callbacks' batch (RunReady)
  Deferred d;
  {
    core::MutexLock lock(&mu_);
    Worker* seen = HeardFromLocked(worker_id);
    if (seen == nullptr) return;
    Worker& w = *seen;
    if (w.quarantined) {
      LogEvent(LogLevel::kInfo, "worker_released", {{"worker", w.info.name()}},
               "answered after missing a deadline: sent evaluations again");
      // It answered (also when only for the dispatch it missed): it runs again.
      w.quarantined = false;
      w.info.set_quarantined(false);
      w.info.clear_quarantine_reason();
    }
    if (!w.busy || w.current.task.assignment.evaluation_id() != result.evaluation_id() ||
        (result.attempt() != 0 && result.attempt() != w.current.attempts)) {
      // Not its current dispatch: one held across a restart, or an earlier
      // dispatch (deadline, lost stream) of an evaluation still wanted.
      OnUnmatchedResultLocked(w, result, d);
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
    ticket = QueueLocked(std::move(d));
  }
  RunReady(ticket);
}

void WorkerPool::Submit(EvalTask task) {
  uint64_t ticket = 0;  // its callbacks' batch (RunReady)
  Deferred d;
  {
    core::MutexLock lock(&mu_);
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
      Queued q;
      q.task = std::move(task);
      SubmitLocked(std::move(q), d);
      MatchLocked(d);
    }
    ticket = QueueLocked(std::move(d));
  }
  RunReady(ticket);
}

bool WorkerPool::MayReattach(const Queued& q, const v1::WorkerInfo& w) {
  return !q.task.reattach || q.task.reattach->worker_credential == w.credential();
}

void WorkerPool::SubmitLocked(Queued q, Deferred& d) {
  q.attempts = q.task.prior_attempts;
  const v1::Assignment& a = q.task.assignment;
  const std::string& id = a.evaluation_id();
  // Its result arrived first (held by a worker across the restart).
  if (auto it = orphans_.find(id); it != orphans_.end() && !a.content_key().empty() &&
                                   it->second.result.content_key() == a.content_key() &&
                                   MayReattach(q, it->second.worker)) {
    Orphan o = std::move(it->second);
    orphans_.erase(it);
    if (q.task.on_reattach) {
      d.calls.push_back(
          [cb = q.task.on_reattach, info = o.worker, n = o.result.attempt()] { cb(info, n); });
    }
    q.attempts = std::max(q.attempts, o.result.attempt());
    const int64_t since = q.task.reattach ? q.task.reattach->dispatched_us : NowUs();
    CompleteLocked(std::move(q), o.worker, since, o.result, d);
    return;
  }
  // A connected worker runs it (it said so in its hello).
  for (auto& [wid, w] : workers_) {
    if (!w.unclaimed || w.unclaimed->evaluation_id() != id || a.content_key().empty() ||
        w.unclaimed->content_key() != a.content_key() || !MayReattach(q, w.info)) {
      continue;
    }
    const int attempt = w.unclaimed->attempt();
    const int64_t since = q.task.reattach ? q.task.reattach->dispatched_us : NowUs();
    AdoptLocked(w, std::move(q), attempt, since, d);
    return;
  }
  if (q.task.reattach) {
    q.attempts = std::max(q.attempts, q.task.reattach->attempt);
    const bool back_without_it = std::any_of(workers_.begin(), workers_.end(), [&](auto& kv) {
      return kv.second.info.name() == q.task.reattach->worker &&
             kv.second.info.credential() == q.task.reattach->worker_credential;
    });
    if (back_without_it) {
      ReleaseLocked(std::move(q), "its worker reconnected without it", d);
    } else {
      awaiting_[id] = Awaiting{std::move(q), Clock::now() + options_.reattach_grace};
    }
    return;
  }
  q.queued_at = Clock::now();
  queue_.push_back(std::move(q));
}

void WorkerPool::CancelJob(const std::string& job_id) {
  uint64_t ticket = 0;  // its callbacks' batch (RunReady)
  {
    core::MutexLock lock(&mu_);
    Deferred d;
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
    for (auto it = awaiting_.begin(); it != awaiting_.end();) {
      if (it->second.q.task.job_id == job_id) {
        d.calls.push_back([cb = std::move(it->second.q.task.on_done)] {
          cb(absl::CancelledError("job cancelled"), v1::WorkerInfo{});
        });
        it = awaiting_.erase(it);
      } else {
        ++it;
      }
    }
    for (auto& [id, w] : workers_) {
      if (w.busy && w.current.task.job_id == job_id) {
        SendLocked(w.send, CancellationOf(w));
        EndAttemptLocked(w, "cancelled", "job cancelled", d);
      }
    }
    MatchLocked(d);
    ticket = QueueLocked(std::move(d));
  }
  RunReady(ticket);
}

void WorkerPool::ForgetJob(const std::string& job_id) {
  core::MutexLock lock(&mu_);
  cancelled_jobs_.erase(job_id);
}

void WorkerPool::Shutdown() {
  uint64_t ticket = 0;  // its callbacks' batch (RunReady)
  Deferred d;
  {
    core::MutexLock lock(&mu_);
    if (shutdown_) return;
    shutdown_ = true;
    for (Queued& q : queue_) {
      d.calls.push_back([cb = std::move(q.task.on_done)] {
        cb(absl::UnavailableError("trimd is shutting down"), v1::WorkerInfo{});
      });
    }
    queue_.clear();
    for (auto& [id, a] : awaiting_) {
      d.calls.push_back([cb = std::move(a.q.task.on_done)] {
        cb(absl::UnavailableError("trimd is shutting down"), v1::WorkerInfo{});
      });
    }
    awaiting_.clear();
    orphans_.clear();
    for (auto& [id, w] : workers_) {
      if (w.busy) EndAttemptLocked(w, "cancelled", "trimd is shutting down", d);
    }
    ticket = QueueLocked(std::move(d));
  }
  cv_.notify_all();
  RunReady(ticket);
}

std::vector<v1::WorkerInfo> WorkerPool::Workers() {
  core::MutexLock lock(&mu_);
  std::vector<v1::WorkerInfo> out;
  for (auto& [id, w] : workers_) out.push_back(w.info);
  return out;
}

int WorkerPool::QueuedCount() {
  core::MutexLock lock(&mu_);
  return static_cast<int>(queue_.size());
}

bool WorkerPool::OffersModel(const std::string& model) {
  core::MutexLock lock(&mu_);
  for (const auto& [id, w] : workers_) {
    if (w.models.count(model)) return true;
  }
  return false;
}

std::string WorkerPool::RefusedOffer(const std::string& model) {
  core::MutexLock lock(&mu_);
  for (const auto& [id, w] : workers_) {
    if (auto it = w.refused.find(model); it != w.refused.end()) return it->second;
  }
  return "";
}

bool WorkerPool::WaitForWorkers(int n, std::chrono::milliseconds timeout) {
  core::MutexLock lock(&mu_);
  auto ready = [this, n]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return shutdown_ || static_cast<int>(workers_.size()) >= n;
  };
  return mu_.WaitFor(cv_, timeout, ready) && !shutdown_;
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

bool WorkerPool::OutlastsLocked(const Queued& q, const Worker& w) const {
  if (w.allocation_end_us <= 0 || q.task.expected_seconds <= 0) return false;
  const double needed_us = options_.walltime_factor * q.task.expected_seconds * 1e6;
  return static_cast<double>(NowUs()) + needed_us > static_cast<double>(w.allocation_end_us);
}

void WorkerPool::MatchLocked(Deferred& d) {
  if (shutdown_) return;
  for (auto& [id, w] : workers_) {
    if (w.busy || w.unclaimed || w.quarantined || w.draining) continue;
    for (auto it = queue_.begin(); it != queue_.end(); ++it) {
      if (!w.models.count(it->task.model)) continue;
      if (WaitsForAnotherLocked(*it, id)) continue;
      if (OutlastsLocked(*it, w)) continue;
      w.busy = true;
      w.current = std::move(*it);
      queue_.erase(it);
      Metrics::Global().Observe(
          "rotortrim_dispatch_latency_seconds", Labels({{"model", w.current.task.model}}),
          std::chrono::duration<double>(Clock::now() - w.current.queued_at).count());
      ++w.current.attempts;
      w.current.credentials.insert(w.info.credential());
      w.started = Clock::now();
      w.dispatched_us = NowUs();
      w.info.set_busy(true);
      w.info.set_evaluation_id(w.current.task.assignment.evaluation_id());
      v1::CoordinatorMessage m;
      *m.mutable_assignment() = w.current.task.assignment;
      m.mutable_assignment()->set_attempt(w.current.attempts);
      SendLocked(w.send, m);
      if (w.current.task.on_dispatch) {
        d.calls.push_back([cb = w.current.task.on_dispatch, info = w.info, a = w.current.attempts] {
          cb(info, a);
        });
      }
      break;
    }
  }
}

void WorkerPool::Monitor() {
  mu_.Lock();
  while (!shutdown_) {
    mu_.WaitFor(cv_, options_.monitor_period,
                [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return shutdown_; });
    if (shutdown_) break;
    const auto now = Clock::now();
    Deferred d;
    uint64_t ticket = 0;
    std::vector<std::function<void()>> drops;
    for (auto& [id, w] : workers_) {
      if (now - w.last_seen > options_.heartbeat_timeout && w.drop) {
        drops.push_back(w.drop);  // its session then unregisters it
        w.drop = nullptr;
        continue;
      }
      if (w.busy && now - w.started > w.current.task.deadline) {
        SendLocked(w.send, CancellationOf(w));
        EndAttemptLocked(w, "deadline",
                         absl::StrCat("no result within ", w.current.task.deadline.count(), " ms"),
                         d);
      }
      if (w.unclaimed && now - w.unclaimed_since > options_.reattach_grace) {
        // Held from before a restart, and no job wants it: stopped.
        v1::CoordinatorMessage m;
        m.mutable_cancellation()->set_evaluation_id(w.unclaimed->evaluation_id());
        m.mutable_cancellation()->set_attempt(w.unclaimed->attempt());
        SendLocked(w.send, m);
        w.unclaimed.reset();
        w.info.set_busy(false);
        w.info.clear_evaluation_id();
      }
    }
    for (auto it = awaiting_.begin(); it != awaiting_.end();) {
      if (now < it->second.until) {
        ++it;
        continue;
      }
      // Its worker did not come back: dispatched again (the lost dispatch counts).
      Queued q = std::move(it->second.q);
      it = awaiting_.erase(it);
      ReleaseLocked(std::move(q),
                    absl::StrCat("not reported by its worker within ",
                                 options_.reattach_grace.count() / 1000.0,
                                 " s of the trimd restart (--reattach-grace)"),
                    d);
    }
    for (auto it = orphans_.begin(); it != orphans_.end();) {
      it = now >= it->second.until ? orphans_.erase(it) : std::next(it);
    }
    while (!losses_.empty() && now - losses_.front().when > kExplainWindow) losses_.pop_front();
    for (auto it = exits_.begin(); it != exits_.end();) {
      it = now - it->second.second > kExplainWindow ? exits_.erase(it) : std::next(it);
    }
    MatchLocked(d);
    ticket = QueueLocked(std::move(d));
    mu_.Unlock();
    for (auto& drop : drops) drop();
    RunReady(ticket);
    mu_.Lock();
  }
  mu_.Unlock();
}

}  // namespace rotortrim::server
