// Runs trim jobs: validates a request, persists the job, runs its layers'
// Newton loops (server/trim) on a bounded pool of runner threads (one job per
// thread at a time; later jobs queue) with evaluations dispatched
// through the WorkerPool, records every evaluation and iteration in the
// store, and publishes job events to watchers.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "core/mutex.h"
#include "rotortrim/v1/trim.pb.h"
#include "server/rpc/worker_pool.h"
#include "server/store/evaluation_store.h"

namespace rotortrim::server {

struct JobManagerOptions {
  // Jobs whose Newton loops run at once, each on a thread of a fixed pool;
  // later jobs wait, queued, for a free one. Ended jobs leave memory (their
  // record is the store's).
  int max_running_jobs = 128;
};

class JobManager {
 public:
  JobManager(store::EvaluationStore* store, WorkerPool* pool, JobManagerOptions options = {});
  ~JobManager();
  // Jobs in memory (queued or running), and those running now.
  int ActiveJobs();
  int RunningJobs();

  // Validates (InvalidArgument naming the field), stores and starts the job,
  // submitted by the client credential `owner` ("" without access control).
  absl::StatusOr<std::string> Submit(const v1::TrimRequest& request, const std::string& owner = "");
  absl::StatusOr<v1::Job> Get(const std::string& id);
  absl::StatusOr<v1::Job> Cancel(const std::string& id);
  // Streams the job's events to `emit`: a snapshot, then every event since
  // the job started (replayed), then live ones, until the job ends, `emit`
  // returns false or `stop()` turns true. With `summary_only` the
  // per-evaluation events are left out (and do not wake the watcher).
  absl::Status Watch(const std::string& id, const std::function<bool(const v1::JobEvent&)>& emit,
                     const std::function<bool()>& stop, bool summary_only = false);
  // Starts again every job the store has as queued or running; one that
  // trimd already died resuming more than kMaxUncleanResumes times in a row
  // (before it made progress) fails instead.
  static constexpr int kMaxUncleanResumes = 1;
  absl::Status ResumeUnfinished();
  // Stops all job threads; running jobs stay "running" in the store so that
  // the next trimd resumes them.
  void Shutdown();

 private:
  struct JobState {
    JobState(std::string job_id, v1::TrimRequest job_request)
        : id_(std::move(job_id)), request_(std::move(job_request)) {}
    core::Mutex mu;
    std::condition_variable cv;          // any event (watchers of every event)
    std::condition_variable summary_cv;  // iteration, layer and job events
    v1::Job job ABSL_GUARDED_BY(mu);
    // The job's id and request, copies that never change: read without the
    // lock (`job` is replaced under it when the job ends).
    const std::string& id() const { return id_; }
    const v1::TrimRequest& request() const { return request_; }
    std::vector<v1::JobEvent> events ABSL_GUARDED_BY(mu);
    // Indices into `events` of the summary kinds.
    std::vector<size_t> summary_events ABSL_GUARDED_BY(mu);
    int full_watchers ABSL_GUARDED_BY(mu) = 0;  // watchers that want per-evaluation events
    bool finished ABSL_GUARDED_BY(mu) = false;
    int done ABSL_GUARDED_BY(mu) = 0;
    int cache_hits ABSL_GUARDED_BY(mu) = 0;
    int in_flight ABSL_GUARDED_BY(mu) = 0;
    int next_eval ABSL_GUARDED_BY(mu) = 0;
    std::atomic<bool> cancel{false};
    bool resumed = false;                 // restarted from the store: set before it is shared
    std::atomic<bool> progressed{false};  // resumed, and computed an evaluation since
    // Models a KIND_WAITING event was sent for.
    std::set<std::string> waiting_noticed ABSL_GUARDED_BY(mu);
    // Finished evaluations of external layers (layer, the id of the run that
    // computed it, controls): the restart hints of external solvers.
    struct Done {
      int layer;
      std::string run_id;
      google::protobuf::RepeatedPtrField<v1::ControlValue> controls;
    };
    std::vector<Done> finished_evaluations ABSL_GUARDED_BY(mu);
    // Per layer, the longest compute time of its finished evaluations: what
    // the next one is expected to take (EvalTask::expected_seconds).
    std::map<int, double> longest_compute_s ABSL_GUARDED_BY(mu);

   private:
    const std::string id_;
    const v1::TrimRequest request_;
  };

  using Completion = std::function<void(absl::StatusOr<v1::EvaluationResult>)>;
  using Waiter =
      std::function<void(absl::StatusOr<v1::EvaluationResult>, const std::string& leader_id)>;

  void Start(std::shared_ptr<JobState> state);
  // Adds the finished evaluations of job `job_id` (from the store) to the
  // restart hints of `state` (TrimRequest.hint_job_id).
  absl::Status SeedHints(const std::string& job_id, JobState* state);
  // Records a finished evaluation of an external layer as a restart hint
  // (the run that computed it: its own id, or a reused one's source).
  static void AddHint(JobState* state, const v1::Evaluation& e)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(state->mu);
  // One evaluation of a job: replayed from the store after a restart, reused
  // from a finished evaluation with the same content key, joined to an
  // identical one in flight, or dispatched. Calls `done` exactly once.
  void Evaluate(const std::shared_ptr<JobState>& state, std::shared_ptr<v1::Evaluation> e,
                Completion done);
  void Dispatch(const std::shared_ptr<JobState>& state, std::shared_ptr<v1::Evaluation> e,
                Completion done);
  // `e` is served by the finished evaluation `src` (a cache hit).
  void Reuse(const std::shared_ptr<JobState>& state, const std::shared_ptr<v1::Evaluation>& e,
             const v1::Evaluation& src, const Completion& done);
  void Finished(const std::shared_ptr<JobState>& state, v1::Evaluation& e, bool cache_hit);
  void Run(std::shared_ptr<JobState> state);
  // A runner thread: takes queued jobs and runs them until Shutdown.
  void RunnerLoop();
  void Publish(JobState& s, v1::JobEvent event) ABSL_EXCLUSIVE_LOCKS_REQUIRED(s.mu);
  // While the store's writes fail: the job is paused (message and a
  // KIND_WAITING event naming the store and the error) until they succeed
  // again, it is cancelled or trimd stops. s.mu not held.
  void WaitForStore(JobState& s);
  // A direct store write's error goes to trimd's log (queued group-commit
  // writes do not fail: their commit is retried until it succeeds).
  static void Checked(const absl::Status& s, const std::string& what);
  std::shared_ptr<JobState> Find(const std::string& id);

  store::EvaluationStore* store_;
  WorkerPool* pool_;
  const JobManagerOptions options_;
  core::Mutex mu_;
  std::condition_variable runnable_cv_;  // a job queued, or shutdown
  std::map<std::string, std::shared_ptr<JobState>> jobs_ ABSL_GUARDED_BY(mu_);  // queued, running
  std::deque<std::shared_ptr<JobState>> runnable_ ABSL_GUARDED_BY(mu_);         // queued, in order
  int running_ ABSL_GUARDED_BY(mu_) = 0;
  std::vector<std::thread> runners_;
  std::atomic<bool> shutdown_{false};
  // Content keys being computed -> jobs' points waiting for the same result.
  core::Mutex inflight_mu_;
  std::map<std::string, std::vector<Waiter>> inflight_ ABSL_GUARDED_BY(inflight_mu_);
  // Results computed here whose rows may not be committed yet (cleared once
  // they are), so that reuse never misses an evaluation that just finished.
  struct Recent {
    v1::EvaluationResult result;
    std::string source_id;
    std::string worker, worker_credential, build_id;  // who computed it
  };
  std::map<std::string, Recent> recent_ ABSL_GUARDED_BY(inflight_mu_);
  // A recent_ entry as the evaluation row it stands for.
  static v1::Evaluation FromRecent(const Recent& r);
};

}  // namespace rotortrim::server
