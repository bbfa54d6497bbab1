// SQLite store of trim jobs, their iteration history and every evaluation
// (dispatched and finished). One connection guarded by a mutex: trimd is the
// only writer, and the store's lock (store_lock.h) keeps a second one out.
// WAL journal, synchronous=NORMAL (see docs/store.md).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "rotortrim/v1/trim.pb.h"
#include "server/store/store_lock.h"

struct sqlite3;

namespace rotortrim::store {

inline constexpr int kSchemaVersion = 5;
// SQLite's application_id of a rotortrim store ("RTRM"): a file of another
// program is refused, not taken over.
inline constexpr int64_t kApplicationId = 0x5254524d;

// A range on one stored quantity (EvaluationFilter::ranges). `field`:
// a flight-condition column of the job (advance_ratio, speed_m_s,
// density_kg_m3, speed_of_sound_m_s), a total load (CFX .. CMZ), a rotor's
// result ROTOR.LOAD (LOAD: CFX .. CMZ, CT, CQ, CP, inflow_ratio,
// figure_of_merit), compute_s, or a control stored with the evaluations
// (ROTOR.VAR or a linked control; bounds in degrees).
struct RangeFilter {
  std::string field;
  std::optional<double> min, max;  // unset: unbounded
  bool min_inclusive = true, max_inclusive = true;
};

// At most this many EvaluationFilter::job_ids (one SQL parameter each).
inline constexpr size_t kMaxFilterJobIds = 10000;

struct EvaluationFilter {
  std::string job_id;                                               // empty: any
  v1::EvaluationStatus status = v1::EVALUATION_STATUS_UNSPECIFIED;  // any
  std::string model;                                                // empty: any
  // Evaluations of any of these jobs (e.g. a sweep's); empty: any. With
  // job_id both must hold. At most kMaxFilterJobIds.
  std::vector<std::string> job_ids;
  // The case's name; also selects the points of a `trimctl sweep` of it
  // (named "NAME [KEY=VALUE ...]"). Empty: any.
  std::string case_name;
  int layer = -1;                 // 0-based as in v1::Evaluation; -1: any
  std::string worker;             // the name a worker gave itself; empty: any
  std::string worker_credential;  // the credential it connected with; empty: any
  // Evaluations of the jobs this client credential submitted (a client sees
  // only its own); unset: any job.
  std::optional<std::string> owner;
  int64_t finished_since_us = 0;    // finished at or after; 0: unbounded
  int64_t finished_until_us = 0;    // finished before; 0: unbounded
  std::vector<RangeFilter> ranges;  // all must hold
  // "" (store order) or FIELD / -FIELD (descending): a RangeFilter field,
  // dispatched or finished; ties in store order.
  std::string sort;
};

struct JobFilter {
  v1::JobStatus status = v1::JOB_STATUS_UNSPECIFIED;  // any
  std::string case_name;                              // as EvaluationFilter::case_name
  int64_t created_since_us = 0;                       // created at or after; 0: unbounded
  int64_t created_until_us = 0;                       // created before; 0: unbounded
  std::optional<std::string> owner;                   // jobs this credential submitted; unset: any
};

struct EvaluationPage {
  std::vector<v1::Evaluation> evaluations;
  std::string next_page_token;  // empty: last page
};

// One dispatch of an evaluation to a worker and how it ended.
struct AttemptRecord {
  std::string evaluation_id;
  int attempt = 0;  // 1-based
  std::string worker;
  int64_t dispatched_us = 0;
  int64_t finished_us = 0;
  std::string outcome;  // done | failed | lost | cancelled | deadline
  std::string message;
  std::string worker_credential;  // the credential the worker connected with
};

// Which finished, computed evaluations EvaluationStore::Invalidate marks;
// every given field must hold, and at least one must be given.
struct InvalidateFilter {
  std::string job_id;
  std::string model;
  std::string build_id;
  std::string worker;             // the name a worker gave itself
  std::string worker_credential;  // the credential it connected with
};

struct InvalidateResult {
  int64_t invalidated = 0;
  // Jobs whose evaluations computed or reused an invalidated result, oldest
  // first, at most kMaxAffectedJobs.
  std::vector<std::string> affected_job_ids;
};
inline constexpr int kMaxAffectedJobs = 10000;

struct JobPage {
  std::vector<v1::Job> jobs;
  std::string next_page_token;
};

// The group-commit writer's settings (EvaluationStore::EnableGroupCommit).
struct StoreWriterOptions {
  std::function<void(const std::string&)> log;  // failures and recoveries
  std::chrono::milliseconds first_retry{100};   // backoff of a failed commit,
  std::chrono::milliseconds max_retry{5000};    // doubling up to this
};

class EvaluationStore {
 public:
  // Locks (refusing a store another process has open), opens (creating if
  // absent) and checks the file, in time independent of its size: refuses a
  // file of another program (application_id, tables) or a newer schema
  // version. On a network filesystem the connection
  // keeps its lock (locking_mode EXCLUSIVE): the WAL index then lives in
  // trimd's memory, and other readers wait until trimd stops.
  static absl::StatusOr<std::unique_ptr<EvaluationStore>> Open(const std::string& path);
  // SQLite's quick_check on a read-only connection of its own (linear in the
  // store's size: trimd runs it in the background); DataLoss naming the
  // damage. Skipped on a network filesystem (no second connection there).
  absl::Status CheckIntegrity() const;
  // The network filesystem the store is on ("nfs", "lustre", ...; "" local).
  const std::string& network_filesystem() const { return network_filesystem_; }
  ~EvaluationStore();
  EvaluationStore(const EvaluationStore&) = delete;
  EvaluationStore& operator=(const EvaluationStore&) = delete;

  // Jobs. The stored row keeps the request and the result fields of `job`;
  // `history` is stored per iteration by RecordIteration.
  absl::Status PutJob(const v1::Job& job);
  absl::StatusOr<v1::Job> GetJob(const std::string& id);  // NotFound if absent
  // Jobs in submission order; only those with `status` unless UNSPECIFIED.
  absl::StatusOr<JobPage> ListJobs(int page_size, const std::string& page_token,
                                   v1::JobStatus status = v1::JOB_STATUS_UNSPECIFIED);
  // Jobs in submission order matching `filter`; each with its case_name.
  absl::StatusOr<JobPage> ListJobs(int page_size, const std::string& page_token,
                                   const JobFilter& filter);
  // Jobs whose status is queued or running (to resume after a restart).
  absl::StatusOr<std::vector<std::string>> UnfinishedJobIds();

  // A job is being resumed after a restart: counts it (committed before
  // the call returns) and returns how many resumes in a row have not been
  // followed by progress or a clean stop (ClearResumed), this one included.
  absl::StatusOr<int> MarkResumed(const std::string& job_id);
  // The job made progress (a newly computed evaluation, its end) or trimd
  // stopped cleanly: its resumes no longer count as crashes.
  absl::Status ClearResumed(const std::string& job_id);

  absl::Status RecordIteration(const std::string& job_id, const v1::IterationRecord& record);

  // Evaluations: insert at dispatch, update at finish (same id).
  absl::Status RecordDispatched(const v1::Evaluation& e);
  absl::Status RecordFinished(const v1::Evaluation& e);
  absl::StatusOr<EvaluationPage> QueryEvaluations(const EvaluationFilter& filter, int page_size,
                                                  const std::string& page_token);
  absl::StatusOr<int64_t> CountEvaluations(const EvaluationFilter& filter);
  // The two lookups on trimd's dispatch path see committed rows only (no
  // flush): trimd keeps results it has not yet seen committed in memory.
  absl::StatusOr<std::optional<v1::Evaluation>> GetEvaluation(const std::string& id);
  // The newest finished, computed (not a cache hit), valid evaluation with
  // this content key whose result matches its checksum, if any. Both lookups
  // skip (and log) a result that fails its checksum: it is computed again.
  absl::StatusOr<std::optional<v1::Evaluation>> FindReusable(const std::string& content_key);
  absl::Status RecordAttempt(const AttemptRecord& attempt);
  absl::StatusOr<std::vector<AttemptRecord>> Attempts(const std::string& job_id);
  // Marks matching finished, computed evaluations as not reusable; returns
  // how many.
  absl::StatusOr<InvalidateResult> Invalidate(const InvalidateFilter& filter);
  // The job row and one iteration record, committed in one transaction.
  absl::Status Checkpoint(const v1::Job& job, const v1::IterationRecord& record);

  // Group commit (trimd turns it on): writes return at once and a writer
  // thread commits everything queued in one transaction, so concurrent jobs
  // share commits. Reads first wait for queued writes (read-your-writes),
  // except while writes are failing: then they read what is committed.
  // A failed commit (disk full, the database locked past the busy timeout,
  // an I/O error) loses nothing: the batch stays queued in memory and is
  // committed again, with backoff, until it succeeds; `log` hears of the
  // failure (naming the store and SQLite's error) and of the recovery.
  void EnableGroupCommit(StoreWriterOptions options = {});
  // Ends group commit: commits what is queued (while writes are failing, one
  // last try; what still fails is not committed, and `log` says so), runs the
  // after-commit callbacks of what was committed and joins the writer; later
  // writes are direct. Idempotent; the destructor calls it.
  void StopGroupCommit();
  // Waits until every write queued so far is committed (through retries).
  void Flush();
  // As Flush, for at most `timeout`; whether everything queued was committed.
  bool FlushFor(std::chrono::milliseconds timeout);
  // Runs `fn` once every write queued so far is committed (at once when
  // writes are direct). From the writer thread: keep it short.
  void AfterCommit(std::function<void()> fn);
  // Why the last commit failed while its writes wait for a retry (naming the
  // store and SQLite's error); OK when writes succeed.
  absl::Status WriteError();
  // Blocks while writes are failing, until they succeed again or `stop()`
  // (checked every `poll`) turns true; OK, or the write error when stopped.
  absl::Status WaitUntilWritable(const std::function<bool()>& stop,
                                 std::chrono::milliseconds poll = std::chrono::milliseconds(250));
  const std::string& path() const { return path_; }

 private:
  EvaluationStore(sqlite3* db, StoreLock lock) : db_(db), lock_(std::move(lock)) {}
  absl::Status Exec(const char* sql);
  // Runs `op` (SQL on db_, no locking of its own) now under mu_, or queues it
  // for the group-commit writer. `transaction`: direct writes get their own.
  absl::Status Write(std::function<absl::Status()> op, bool transaction = false);
  absl::Status InsertIteration(const std::string& job_id, const v1::IterationRecord& record);
  void WriterLoop();

  // Logs that evaluation `id`'s stored result fails its checksum.
  void ReportDamaged(const std::string& id);
  // Waits for queued writes before a read, unless writes are failing.
  void FlushForRead();

  sqlite3* db_;
  StoreLock lock_;  // released after the connection closes
  std::string path_;
  std::string network_filesystem_;
  std::mutex mu_;  // the connection
  std::mutex recorded_mu_;
  std::set<std::string> recorded_jobs_;  // jobs whose typed columns PutJob has written
  std::atomic<bool> group_commit_{false};
  std::mutex queue_mu_;
  StoreWriterOptions writer_options_;
  std::condition_variable queue_cv_, flushed_cv_;
  std::vector<std::function<absl::Status()>> pending_;
  std::vector<std::function<void()>> pending_after_;
  uint64_t enqueued_ = 0, committed_ = 0;
  bool stop_ = false;
  absl::Status write_error_;  // the failing batch's error; OK when writes succeed
  std::thread writer_;
};

}  // namespace rotortrim::store
