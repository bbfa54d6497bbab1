// Connected solver workers and the queue of evaluations waiting for one.
// Each worker runs one evaluation at a time; queued evaluations go to idle
// workers that offer their model, first come first served. An evaluation
// whose worker is lost (stream dropped, heartbeats missed), that passes its
// deadline, or that comes back with an error is queued again until
// `max_attempts` dispatches are used up. A retry goes to a worker that has
// not yet had the evaluation whenever a connected one offers its model, and a
// worker that misses a deadline is quarantined (sent nothing) until it answers
// again: a hung worker does not get every retry. A worker that drains
// (stopping: SIGTERM, idle exit) is sent nothing more; the dispatch it hands
// back goes to another worker without counting an attempt. A built-in model offered at another
// revision than the coordinator's (core/model_catalogue.h) is refused:
// the worker is not sent its evaluations.
//
// Reattach: a worker that reconnects names what it holds from its previous
// stream (WorkerHello.held: the evaluation it runs, results it could not
// deliver). A task submitted with `reattach` (a restarted trimd resuming an
// evaluation its store shows dispatched) waits up to `reattach_grace` for a
// worker to name it (evaluation id and content key) and is adopted, not
// dispatched again; a held result arriving before its task is submitted is
// kept for that long, and a held run that no task claims is cancelled after
// it. A result of an earlier dispatch of an evaluation still in the pool
// (queued, or dispatched again elsewhere) completes it. Thread-safe: the
// callbacks of EvalTask run one at a time, without pool locks held, in the
// order the pool decided them, possibly on another caller's thread; a call
// returns once the callbacks it caused have run (except when made from a
// callback: they run later, in order).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "core/mutex.h"
#include "rotortrim/v1/trim.pb.h"

namespace rotortrim::server {

// How one dispatch of an evaluation ended.
struct AttemptEnd {
  int attempt = 0;  // 1-based
  v1::WorkerInfo worker;
  int64_t dispatched_us = 0;
  int64_t finished_us = 0;
  std::string outcome;  // done | failed | lost | deadline | cancelled | handed back
  std::string message;
};

struct EvalTask {
  std::string job_id;
  std::string model;
  v1::Assignment assignment;  // evaluation_id, case, layer, controls
  std::chrono::milliseconds deadline{600'000};
  // Called (without pool locks held) when the task is sent to a worker.
  std::function<void(const v1::WorkerInfo& worker, int attempt)> on_dispatch;
  // Set by a restarted trimd for an evaluation its store shows dispatched:
  // which dispatch it was (the pool waits for a worker to name it).
  struct Reattach {
    int attempt = 0;
    std::string worker;
    int64_t dispatched_us = 0;
    // The credential that worker connected with: only a worker of the same
    // credential can deliver or be adopted for the dispatch.
    std::string worker_credential;
  };
  std::optional<Reattach> reattach;
  int prior_attempts = 0;
  // Expected compute time (s; 0: unknown): not sent to a worker whose
  // allocation ends sooner than walltime_factor times this from now.
  double expected_seconds = 0;  // dispatches before a restart (counted against max_attempts)
  // Called (without pool locks held) when a worker is found to hold the
  // task's dispatch (reattached, or a held result matched it); may be empty.
  std::function<void(const v1::WorkerInfo& worker, int attempt)> on_reattach;
  // Called when a dispatch ends, before a retry or on_done (may be empty).
  std::function<void(const AttemptEnd&)> on_attempt;
  // Called exactly once with the worker's result or the error that ends the
  // evaluation (cancelled, shut down, attempts exhausted).
  std::function<void(absl::StatusOr<v1::EvaluationResult> result, const v1::WorkerInfo& worker)>
      on_done;
};

struct WorkerPoolOptions {
  int max_attempts = 3;
  std::chrono::milliseconds heartbeat_timeout{10'000};
  std::chrono::milliseconds monitor_period{250};
  // How long a resumed dispatch waits for its worker to reconnect and name
  // it, and a held result or run for its task (trimd --reattach-grace).
  std::chrono::milliseconds reattach_grace{60'000};
  // A worker whose allocation ends (WorkerHello.allocation_end_unix_us) is
  // sent an evaluation only if it has this many times its expected compute
  // time left (trimd --walltime-factor).
  double walltime_factor = 1.5;
};

class WorkerPool {
 public:
  using SendFn = std::function<bool(const v1::CoordinatorMessage&)>;

  explicit WorkerPool(WorkerPoolOptions options = {});
  ~WorkerPool();

  // A worker said hello. `send` queues a message on its stream; it is called
  // with the pool's lock held, so it must not block or call into the pool.
  // `drop` ends its stream (used when its heartbeats stop); `credential`
  // names the credential it connected with. Returns its id in the pool.
  int64_t Register(const v1::WorkerHello& hello, const std::string& peer, SendFn send,
                   std::function<void()> drop, const std::string& credential = "");
  // The worker's stream ended: its evaluation (if any) is queued again.
  void Unregister(int64_t worker_id);
  void OnResult(int64_t worker_id, const v1::EvaluationResult& result);
  void OnHeartbeat(int64_t worker_id);
  // The worker is stopping: it is sent nothing more. Its current dispatch
  // stays with it if it is the one the drain names and not `hand_back`;
  // otherwise that dispatch is queued again, not counted as an attempt.
  void OnDrain(int64_t worker_id, const v1::Drain& drain);
  // The process of the worker named `name` has ended, as `how` says ("local-1
  // (pid 7) killed by signal 9 (Killed); last stderr: ..."; trimd's local
  // workers). Its dispatches lost in the last minute get `how` in their
  // attempt's message (their on_attempt is called again), and so do those
  // it loses in the next minute (the stream may end after the exit is seen).
  void OnWorkerExited(const std::string& name, const std::string& how);

  void Submit(EvalTask task);
  // Drops queued tasks of the job, asks workers to stop its in-flight ones,
  // and refuses its later submissions.
  void CancelJob(const std::string& job_id);
  // The job has ended: forget that it was cancelled (its id is not reused).
  void ForgetJob(const std::string& job_id);
  // Fails every queued and in-flight task; later submissions fail at once.
  void Shutdown();

  std::vector<v1::WorkerInfo> Workers();
  int QueuedCount();
  // Whether a connected worker offers `model` (busy or not).
  bool OffersModel(const std::string& model);
  // Why a connected worker that offered `model` is not sent it (another
  // revision of the built-in model: "worker W computes revision 1, this
  // coordinator revision 2"); empty when none was refused.
  std::string RefusedOffer(const std::string& model);
  // Blocks until at least `n` workers are connected or the pool shuts down.
  bool WaitForWorkers(int n, std::chrono::milliseconds timeout);

 private:
  using Clock = std::chrono::steady_clock;
  struct Queued {
    EvalTask task;
    int attempts = 0;         // dispatches already used
    int handed_back = 0;      // of those, handed back by draining workers: not counted
    std::set<int64_t> tried;  // workers whose dispatch of it ended
    // The credentials of the workers it was dispatched to (and, resumed, the
    // one it was dispatched to before the restart): only they may deliver
    // it other than as its current dispatch.
    std::set<std::string> credentials;
    std::chrono::steady_clock::time_point queued_at;  // last put in the queue
  };
  struct Worker {
    int64_t id = 0;
    v1::WorkerInfo info;
    std::set<std::string> models;                // what it is sent
    std::map<std::string, std::string> refused;  // offered, not sent: model -> why
    SendFn send;
    std::function<void()> drop;
    Clock::time_point last_seen;
    bool busy = false;
    bool quarantined = false;  // missed a deadline, has not answered since
    bool draining = false;     // stopping: sent nothing more
    Queued current;            // valid when busy
    Clock::time_point started;
    int64_t dispatched_us = 0;
    // A run it held when it connected that no task has claimed yet: sent
    // nothing meanwhile; cancelled on it after the grace period.
    std::optional<v1::HeldEvaluation> unclaimed;
    Clock::time_point unclaimed_since;
    int64_t allocation_end_us = 0;  // 0: no known end
  };
  // A resumed dispatch waiting for its worker (EvalTask::reattach).
  struct Awaiting {
    Queued q;
    Clock::time_point until;
  };
  // A result no task was waiting for, kept for the grace period.
  struct Orphan {
    v1::EvaluationResult result;
    v1::WorkerInfo worker;
    Clock::time_point until;
  };
  // A critical section's task callbacks, queued in ready_ before the section
  // ends and run after the lock is released (RunReady).
  struct Deferred {
    std::vector<std::function<void()>> calls;
    void Run();
  };
  // Sends `m` to a worker with the lock held, so each worker gets its
  // messages in the order the pool decided them (an assignment before its
  // cancellation). SendFn only queues the message on the worker's stream.
  static void SendLocked(const SendFn& send, const v1::CoordinatorMessage& m);
  // Queues a critical section's callbacks behind those of earlier ones;
  // returns their ticket for RunReady (0: there were none).
  uint64_t QueueLocked(Deferred d) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Runs the queued batches in the order their critical sections ran, one
  // thread at a time, and returns when batch `ticket` has run: this thread
  // runs them unless another one is (then it waits, and takes over if that
  // one stops first); a runner stops after its own batch when another caller
  // waits for a later one. From a callback it returns at once, and the batch
  // runs after those queued before it. So a dispatch's on_dispatch comes
  // before anything a later section decided about it (on_attempt, on_done),
  // whichever thread decided it.
  void RunReady(uint64_t ticket) ABSL_LOCKS_EXCLUDED(mu_);

  void MatchLocked(Deferred& d) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Whether worker `w` may take over `q`'s dispatch from before a restart:
  // it connected with the credential the dispatch went to (any worker when
  // `q` is not a resumed dispatch).
  static bool MayReattach(const Queued& q, const v1::WorkerInfo& w);
  // Places a submitted task: completed by a held result, adopted by the
  // worker running it, awaiting its worker (reattach), or queued. Lock held.
  void SubmitLocked(Queued q, Deferred& d) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // The worker with this id, its last_seen now; null if it is gone. Lock held.
  Worker* HeardFromLocked(int64_t worker_id) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Whether the worker's allocation ends before `q` is expected to finish.
  bool OutlastsLocked(const Queued& q, const Worker& w) const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Whether `q` should wait for another worker rather than go to `worker_id`
  // again: that worker had it already and a connected, unquarantined worker
  // offering its model (and not draining) has not. Lock held.
  bool WaitsForAnotherLocked(const Queued& q, int64_t worker_id) const
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Ends the worker's current dispatch: requeue (if `retry` and attempts
  // are left) or fail. Lock held.
  void EndAttemptLocked(Worker& w, const std::string& outcome, const std::string& message,
                        Deferred& d, bool retry = true) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Ends dispatch `q` (no longer any worker's current) of worker `w`.
  void EndQueuedLocked(Queued q, Worker* w, v1::WorkerInfo info, int64_t dispatched_us,
                       const std::string& outcome, const std::string& message, Deferred& d,
                       bool retry) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Completes `q` with a successful result computed by `info`.
  void CompleteLocked(Queued q, const v1::WorkerInfo& info, int64_t dispatched_us,
                      const v1::EvaluationResult& result, Deferred& d)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // A resumed dispatch (EvalTask::reattach) its worker does not hold: ended
  // as lost with `why`, and queued again. Lock held.
  void ReleaseLocked(Queued q, const std::string& why, Deferred& d)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Makes `q` the worker's current dispatch, held by it since `dispatched_us`.
  void AdoptLocked(Worker& w, Queued q, int attempt, int64_t dispatched_us, Deferred& d)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // A result that is not the worker's current dispatch: completes the task it
  // belongs to wherever it is, or is kept as an orphan. Lock held.
  void OnUnmatchedResultLocked(Worker& w, const v1::EvaluationResult& result, Deferred& d)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void Monitor();

  const WorkerPoolOptions options_;
  core::Mutex mu_;
  std::condition_variable cv_;  // workers joined, shutdown
  std::map<int64_t, Worker> workers_ ABSL_GUARDED_BY(mu_);
  std::deque<Queued> queue_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, Awaiting> awaiting_ ABSL_GUARDED_BY(mu_);  // evaluation id ->
  std::map<std::string, Orphan> orphans_ ABSL_GUARDED_BY(mu_);     // evaluation id ->
  // Recent dispatches lost with their worker's stream, and recent worker
  // exits (OnWorkerExited): each explains the other, for a minute.
  struct Loss {
    AttemptEnd end;
    std::function<void(const AttemptEnd&)> on_attempt;
    Clock::time_point when;
  };
  std::deque<Loss> losses_ ABSL_GUARDED_BY(mu_);
  // name -> how, when
  std::map<std::string, std::pair<std::string, Clock::time_point>> exits_ ABSL_GUARDED_BY(mu_);
  // Their later submissions fail at once.
  std::set<std::string> cancelled_jobs_ ABSL_GUARDED_BY(mu_);
  // See RunReady.
  std::deque<Deferred> ready_ ABSL_GUARDED_BY(mu_);
  bool running_ready_ ABSL_GUARDED_BY(mu_) = false;
  std::thread::id runner_ ABSL_GUARDED_BY(mu_);  // the thread running them
  uint64_t queued_batches_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t ran_batches_ ABSL_GUARDED_BY(mu_) = 0;
  std::multiset<uint64_t> waiting_tickets_ ABSL_GUARDED_BY(mu_);  // of waiting callers
  int in_run_ready_ ABSL_GUARDED_BY(mu_) = 0;  // threads in RunReady (the destructor waits)
  std::condition_variable ran_cv_;             // a batch ran, a runner stopped, a thread left
  int64_t next_id_ ABSL_GUARDED_BY(mu_) = 1;
  bool shutdown_ ABSL_GUARDED_BY(mu_) = false;
  std::thread monitor_;
};

}  // namespace rotortrim::server
