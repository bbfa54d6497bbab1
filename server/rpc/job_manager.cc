#include "server/rpc/job_manager.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>
#include <numbers>
#include <optional>
#include <random>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/model_catalogue.h"
#include "proto/convert/case_convert.h"
#include "server/log/event_log.h"
#include "server/metrics/metrics.h"
#include "server/rpc/clock.h"
#include "server/store/content_key.h"
#include "server/trim/trim_runner.h"

namespace rotortrim::server {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

std::string NewJobId() {
  static std::mt19937_64 rng{std::random_device{}()};
  static std::mutex mu;
  std::lock_guard lock(mu);
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return absl::StrFormat("t%s-%08x", buf, static_cast<unsigned>(rng() & 0xffffffffu));
}

void FillControls(const trim::TrimSpec& spec, const std::vector<double>& rad,
                  google::protobuf::RepeatedPtrField<v1::ControlValue>* out) {
  out->Clear();
  for (size_t i = 0; i < spec.controls.size(); ++i) {
    v1::ControlValue* c = out->Add();
    c->set_name(spec.controls[i].name);
    c->set_value_deg(rad[i] * kRadToDeg);
    c->set_frozen(spec.controls[i].frozen);
  }
}

// The model's inputs: every (rotor, variable) slot as ROTOR.VAR, degrees.
void FillSlots(const aero::CaseSpec& c, const std::vector<double>& slots_rad,
               google::protobuf::RepeatedPtrField<v1::ControlValue>* out) {
  out->Clear();
  for (size_t r = 0; r < c.rotors.size(); ++r) {
    for (int v = 0; v < trim::kVarsPerRotor; ++v) {
      v1::ControlValue* cv = out->Add();
      cv->set_name(absl::StrCat(c.rotors[r].name, ".", trim::kControlVarNames[v]));
      cv->set_value_deg(slots_rad[r * trim::kVarsPerRotor + v] * kRadToDeg);
    }
  }
}

// Waits for every evaluation of one batch.
struct BatchLatch {
  std::mutex mu;
  std::condition_variable cv;
  int pending = 0;
  std::vector<absl::StatusOr<v1::EvaluationResult>> results;
};

v1::EvaluationResult ResultFromRow(const v1::Evaluation& row) {
  v1::EvaluationResult r;
  r.set_evaluation_id(row.id());
  r.set_ok(true);
  *r.mutable_loads() = row.loads();
  *r.mutable_rotor_loads() = row.rotor_loads();
  if (row.has_unsteady()) *r.mutable_unsteady() = row.unsteady();
  r.set_compute_seconds(row.compute_seconds());
  return r;
}

// Largest |difference| of the controls two evaluations both name, deg.
double ControlDistanceDeg(const google::protobuf::RepeatedPtrField<v1::ControlValue>& a,
                          const google::protobuf::RepeatedPtrField<v1::ControlValue>& b) {
  double d = 0;
  for (const v1::ControlValue& x : a) {
    for (const v1::ControlValue& y : b) {
      if (x.name() == y.name()) d = std::max(d, std::abs(x.value_deg() - y.value_deg()));
    }
  }
  return d;
}

// The finished evaluation of e's layer nearest to e's controls (the latest
// of equals), or null; its distance in *distance_deg.
template <typename Done>
const Done* Nearest(const std::vector<Done>& done, const v1::Evaluation& e, double* distance_deg) {
  const Done* best = nullptr;
  for (const Done& d : done) {
    if (d.layer != e.layer()) continue;
    const double distance = ControlDistanceDeg(d.controls, e.controls());
    if (best == nullptr || distance <= *distance_deg) {
      best = &d;
      *distance_deg = distance;
    }
  }
  return best;
}

}  // namespace

JobManager::JobManager(store::EvaluationStore* store, WorkerPool* pool, JobManagerOptions options)
    : store_(store), pool_(pool), options_(options) {
  const int n = std::max(1, options_.max_running_jobs);
  runners_.reserve(n);
  for (int i = 0; i < n; ++i) runners_.emplace_back([this] { RunnerLoop(); });
}

JobManager::~JobManager() { Shutdown(); }

int JobManager::ActiveJobs() {
  core::MutexLock lock(&mu_);
  return static_cast<int>(jobs_.size());
}

int JobManager::RunningJobs() {
  core::MutexLock lock(&mu_);
  return running_;
}

void JobManager::RunnerLoop() {
  auto runnable = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return shutdown_ || !runnable_.empty();
  };
  core::MutexLock lock(&mu_);
  while (true) {
    mu_.Wait(runnable_cv_, runnable);
    if (shutdown_) return;
    std::shared_ptr<JobState> state = std::move(runnable_.front());
    runnable_.pop_front();
    ++running_;
    mu_.Unlock();
    Run(state);
    const std::string id = state->id();
    pool_->ForgetJob(id);
    state.reset();
    mu_.Lock();
    --running_;
    // Ended (or left to the next trimd at shutdown): its record is the
    // store's; watchers still attached keep their own reference.
    if (!shutdown_) jobs_.erase(id);
  }
}

std::shared_ptr<JobManager::JobState> JobManager::Find(const std::string& id) {
  core::MutexLock lock(&mu_);
  auto it = jobs_.find(id);
  return it == jobs_.end() ? nullptr : it->second;
}

absl::StatusOr<std::string> JobManager::Submit(const v1::TrimRequest& request,
                                               const std::string& owner) {
  if (shutdown_) return absl::UnavailableError("trimd is shutting down");
  absl::StatusOr<convert::ValidatedRequest> valid = convert::ValidateRequest(request);
  if (!valid.ok()) return valid.status();
  if (absl::Status w = store_->WriteError(); !w.ok()) {
    // A job that cannot be recorded is not accepted; running ones are paused.
    return absl::UnavailableError(
        absl::StrCat(w.message(), "; no job is accepted until then: submit again"));
  }
  v1::Job job;
  // Ids are time-sortable with 32 random bits; a collision with a known job
  // (this trimd's or the store's) draws again.
  do {
    job.set_id(NewJobId());
  } while (Find(job.id()) != nullptr || store_->GetJob(job.id()).ok());
  job.set_status(v1::JOB_STATUS_QUEUED);
  job.set_message("queued");
  job.set_owner(owner);
  // Settings left at their defaults are written out, so equal settings hash
  // to equal content keys however the client spelled them.
  *job.mutable_request() = convert::WithModelDefaults(request);
  job.set_created_unix_us(NowUs());
  std::vector<double> init;
  for (const auto& c : valid->trim.controls) init.push_back(c.initial_rad);
  FillControls(valid->trim, init, job.mutable_controls());
  if (absl::Status s = store_->PutJob(job); !s.ok()) return s;
  const std::string id = job.id();
  auto state = std::make_shared<JobState>(id, job.request());
  // Hints only: an unknown job (another store's) gives none, and a failure
  // to read them changes no result.
  if (!request.hint_job_id().empty()) (void)SeedHints(request.hint_job_id(), state.get());
  {
    core::MutexLock lock(&state->mu);
    state->job = std::move(job);
  }
  Metrics::Global().Add("rotortrim_jobs_submitted_total", "");
  LogEvent(LogLevel::kInfo, "job_submitted",
           {{"job", id},
            {"case", request.case_().name()},
            {"owner", owner},
            {"controls", request.controls_size()},
            {"layers", request.layers_size()}});
  Start(std::move(state));
  return id;
}

void JobManager::AddHint(JobState* state, const v1::Evaluation& e) {
  if (e.settings().model() != "external") return;  // only external solvers restart
  state->finished_evaluations.push_back(
      {e.layer(), e.source_evaluation_id().empty() ? e.id() : e.source_evaluation_id(),
       e.controls()});
}

absl::Status JobManager::SeedHints(const std::string& job_id, JobState* state) {
  // Its last evaluations may still be queued for the store; hints only, so
  // a store whose writes fail is not waited for.
  (void)store_->FlushFor(std::chrono::seconds(1));
  store::EvaluationFilter filter;
  filter.job_id = job_id;
  filter.status = v1::EVALUATION_STATUS_DONE;
  std::string token;
  do {
    absl::StatusOr<store::EvaluationPage> page = store_->QueryEvaluations(filter, 500, token);
    if (!page.ok()) return page.status();
    core::MutexLock lock(&state->mu);
    for (const v1::Evaluation& e : page->evaluations) AddHint(state, e);
    token = page->next_page_token;
  } while (!token.empty());
  return absl::OkStatus();
}

void JobManager::Start(std::shared_ptr<JobState> state) {
  {
    core::MutexLock lock(&mu_);
    const std::string id = state->id();
    jobs_[id] = state;
    runnable_.push_back(std::move(state));
  }
  runnable_cv_.notify_one();
}

absl::StatusOr<v1::Job> JobManager::Get(const std::string& id) {
  if (auto s = Find(id)) {
    core::MutexLock lock(&s->mu);
    return s->job;
  }
  return store_->GetJob(id);
}

absl::StatusOr<v1::Job> JobManager::Cancel(const std::string& id) {
  auto s = Find(id);
  if (!s) {
    absl::StatusOr<v1::Job> stored = store_->GetJob(id);
    if (!stored.ok()) return stored.status();
    return absl::FailedPreconditionError(absl::StrCat(
        "job '", id, "' already ended (", convert::JobStatusName(stored->status()), ")"));
  }
  {
    core::MutexLock lock(&s->mu);
    if (s->finished) {
      return absl::FailedPreconditionError(absl::StrCat(
          "job '", id, "' already ended (", convert::JobStatusName(s->job.status()), ")"));
    }
  }
  s->cancel = true;
  bool queued = false;
  {
    core::MutexLock lock(&mu_);
    if (auto it = std::find(runnable_.begin(), runnable_.end(), s); it != runnable_.end()) {
      runnable_.erase(it);  // never started: it ends here, not after a runner frees
      queued = true;
    }
  }
  if (queued) {
    Run(s);
    core::MutexLock lock(&mu_);
    jobs_.erase(id);
  } else {
    pool_->CancelJob(id);
  }
  core::MutexLock lock(&s->mu);
  s->mu.Wait(s->cv, [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(s->mu) { return s->finished; });
  return s->job;
}

namespace {
bool IsEvaluationEvent(const v1::JobEvent& e) {
  return e.kind() == v1::JobEvent::KIND_EVALUATION_DISPATCHED ||
         e.kind() == v1::JobEvent::KIND_EVALUATION_FINISHED;
}

// The metrics an event of a job moves (server/metrics/metrics.h).
void CountJobEvent(const v1::JobEvent& e) {
  Metrics& m = Metrics::Global();
  const v1::Evaluation& ev = e.evaluation();
  if (e.kind() == v1::JobEvent::KIND_EVALUATION_FINISHED) {
    const std::string outcome = ev.status() != v1::EVALUATION_STATUS_DONE
                                    ? convert::EvaluationStatusName(ev.status())
                                : ev.cache_hit() ? "reused"
                                                 : "done";
    m.Add("rotortrim_evaluations_total", Labels({{"model", ev.model()}, {"outcome", outcome}}));
    if (outcome == "done") {
      m.Observe("rotortrim_evaluation_compute_seconds", Labels({{"model", ev.model()}}),
                ev.compute_seconds());
    }
  } else if (e.kind() == v1::JobEvent::KIND_JOB_FINISHED) {
    m.Add("rotortrim_jobs_finished_total",
          Labels({{"status", convert::JobStatusName(e.job().status())}}));
  }
}

// One log line per event of a job (server/log/event_log.h).
void LogJobEvent(const v1::JobEvent& e) {
  CountJobEvent(e);
  const v1::Evaluation& ev = e.evaluation();
  switch (e.kind()) {
    case v1::JobEvent::KIND_EVALUATION_DISPATCHED:
      LogEvent(LogLevel::kInfo,
               e.message().empty() ? "evaluation_dispatched" : "evaluation_reattached",
               {{"job", e.job_id()},
                {"evaluation", ev.id()},
                {"model", ev.model()},
                {"worker", ev.worker()},
                {"attempt", ev.attempts()}},
               e.message());
      return;
    case v1::JobEvent::KIND_EVALUATION_FINISHED:
      if (ev.status() == v1::EVALUATION_STATUS_DONE) {
        LogEvent(LogLevel::kInfo, ev.cache_hit() ? "evaluation_reused" : "evaluation_finished",
                 {{"job", e.job_id()},
                  {"evaluation", ev.id()},
                  {"model", ev.model()},
                  {"worker", ev.worker()},
                  {"compute_s", ev.compute_seconds()},
                  {"source", ev.source_evaluation_id()}});
      } else {
        LogEvent(LogLevel::kWarn, "evaluation_failed",
                 {{"job", e.job_id()},
                  {"evaluation", ev.id()},
                  {"model", ev.model()},
                  {"worker", ev.worker()},
                  {"status", convert::EvaluationStatusName(ev.status())}},
                 ev.message());
      }
      return;
    case v1::JobEvent::KIND_ITERATION_FINISHED:
      LogEvent(LogLevel::kInfo, "iteration_finished",
               {{"job", e.job_id()},
                {"layer", e.record().layer()},
                {"iteration", e.record().iteration()},
                {"residual_norm", e.record().residual_norm()},
                {"evaluations", e.record().evaluations()}});
      return;
    case v1::JobEvent::KIND_LAYER_FINISHED:
      LogEvent(LogLevel::kInfo, "layer_finished",
               {{"job", e.job_id()},
                {"layer", e.layer()},
                {"model", e.layer_summary().model()},
                {"termination", e.layer_summary().termination()},
                {"evaluations", e.layer_summary().evaluations()}});
      return;
    case v1::JobEvent::KIND_JOB_FINISHED:
      LogEvent(e.job().status() == v1::JOB_STATUS_CONVERGED ? LogLevel::kInfo : LogLevel::kWarn,
               "job_finished",
               {{"job", e.job_id()},
                {"status", convert::JobStatusName(e.job().status())},
                {"evaluations", e.job().evaluations()},
                {"cache_hits", e.job().cache_hits()}},
               e.job().message());
      return;
    case v1::JobEvent::KIND_WAITING:
      LogEvent(LogLevel::kWarn, "job_waiting", {{"job", e.job_id()}}, e.message());
      return;
    default:
      return;
  }
}
}  // namespace

void JobManager::Publish(JobState& s, v1::JobEvent event) {
  event.set_job_id(s.job.id());
  LogJobEvent(event);
  event.set_evaluations_done(s.done);
  event.set_evaluations_in_flight(s.in_flight);
  const bool evaluation = IsEvaluationEvent(event);
  s.events.push_back(std::move(event));
  // Per-evaluation events wake only the watchers that want them: a
  // summary-only watch costs nothing per evaluation.
  if (!evaluation) {
    s.summary_events.push_back(s.events.size() - 1);
    s.summary_cv.notify_all();
  }
  // `cv` also serves Cancel, which waits for the job-finished event.
  if (!evaluation || s.full_watchers > 0) s.cv.notify_all();
}

absl::Status JobManager::Watch(const std::string& id,
                               const std::function<bool(const v1::JobEvent&)>& emit,
                               const std::function<bool()>& stop, bool summary_only) {
  auto s = Find(id);
  if (!s) {
    // Not active in this trimd: the stored record is all there is.
    absl::StatusOr<v1::Job> job = store_->GetJob(id);
    if (!job.ok()) return job.status();
    v1::JobEvent snap;
    snap.set_kind(v1::JobEvent::KIND_SNAPSHOT);
    snap.set_job_id(id);
    *snap.mutable_job() = *job;
    snap.set_evaluations_done(job->evaluations());
    if (!emit(snap)) return absl::OkStatus();
    for (const v1::IterationRecord& rec : job->history()) {
      v1::JobEvent it;
      it.set_kind(v1::JobEvent::KIND_ITERATION_FINISHED);
      it.set_job_id(id);
      it.set_layer(rec.layer());
      it.set_iteration(rec.iteration());
      *it.mutable_record() = rec;
      if (!emit(it)) return absl::OkStatus();
    }
    v1::JobEvent fin = snap;
    fin.set_kind(v1::JobEvent::KIND_JOB_FINISHED);
    emit(fin);
    return absl::OkStatus();
  }
  // Replay the job's events from its start, then follow live ones.
  size_t next = 0;  // into s->events, or into s->summary_events when summary_only
  v1::JobEvent snap;
  {
    core::MutexLock lock(&s->mu);
    snap.set_kind(v1::JobEvent::KIND_SNAPSHOT);
    snap.set_job_id(id);
    *snap.mutable_job() = s->job;
    snap.set_evaluations_done(s->done);
    snap.set_evaluations_in_flight(s->in_flight);
    if (!summary_only) ++s->full_watchers;
  }
  struct Leave {  // the watcher count follows every way out
    JobState* s;
    bool full;
    ~Leave() {
      if (!full) return;
      core::MutexLock lock(&s->mu);
      --s->full_watchers;
    }
  } leave{s.get(), !summary_only};
  // Sent without the job's lock, as every event is: a client that does not
  // read holds up its own watch only, not the job's evaluations.
  if (!emit(snap)) return absl::OkStatus();
  while (true) {
    std::vector<v1::JobEvent> batch;
    bool finished;
    {
      core::MutexLock lock(&s->mu);
      auto ready = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(s->mu) {
        return (summary_only ? next < s->summary_events.size() : next < s->events.size()) ||
               s->finished;
      };
      // The timeout only bounds how long a departed client keeps a thread.
      s->mu.WaitFor(summary_only ? s->summary_cv : s->cv, std::chrono::milliseconds(250), ready);
      if (summary_only) {
        for (; next < s->summary_events.size(); ++next) {
          batch.push_back(s->events[s->summary_events[next]]);
        }
      } else {
        batch.assign(s->events.begin() + next, s->events.end());
        next = s->events.size();
      }
      finished = s->finished;
    }
    for (const v1::JobEvent& e : batch) {
      if (!emit(e)) return absl::OkStatus();
    }
    if (finished || stop()) return absl::OkStatus();
  }
}

absl::Status JobManager::ResumeUnfinished() {
  absl::StatusOr<std::vector<std::string>> ids = store_->UnfinishedJobIds();
  if (!ids.ok()) return ids.status();
  for (const std::string& id : *ids) {
    absl::StatusOr<v1::Job> job = store_->GetJob(id);
    if (!job.ok()) return job.status();
    job->clear_history();
    job->set_status(v1::JOB_STATUS_QUEUED);
    job->set_message("resumed after a trimd restart");
    // A job during whose resume trimd died before it made progress may be
    // what kills trimd: after one such retry it fails instead of taking
    // trimd down at every start.
    if (absl::StatusOr<int> resumes = store_->MarkResumed(id); !resumes.ok()) {
      return resumes.status();
    } else if (*resumes > kMaxUncleanResumes) {
      job->set_status(v1::JOB_STATUS_FAILED);
      job->set_message(
          "failed: trimd stopped unexpectedly while this job ran and again while it was "
          "resumed, before it made progress (it may be what stops trimd: check its size and "
          "its models' logs); submit it again to retry (its finished evaluations are reused)");
      job->set_finished_unix_us(NowUs());
      Checked(store_->PutJob(*job), "job " + id);
      Checked(store_->ClearResumed(id), "job " + id);
      LogEvent(LogLevel::kError, "job_failed_on_resume", {{"job", id}}, job->message());
      continue;
    }
    auto state = std::make_shared<JobState>(job->id(), job->request());
    {
      core::MutexLock lock(&state->mu);
      state->job = std::move(*job);
    }
    state->resumed = true;
    if (const std::string& hint = state->request().hint_job_id(); !hint.empty()) {
      (void)SeedHints(hint, state.get());  // hints only: a failure changes no result
    }
    // The job is run again from its start: it asks for the same evaluations
    // in the same order (same ids), and every one that finished before the
    // restart is taken from the store, so only those in flight are redone.
    LogEvent(LogLevel::kInfo, "job_resumed", {{"job", id}});
    Start(std::move(state));
  }
  return absl::OkStatus();
}

void JobManager::Shutdown() {
  {
    core::MutexLock lock(&mu_);
    shutdown_ = true;
    for (auto& [id, s] : jobs_) s->cancel = true;
    runnable_.clear();  // never started: still queued in the store
  }
  runnable_cv_.notify_all();
  pool_->Shutdown();
  for (std::thread& t : runners_) {
    if (t.joinable()) t.join();
  }
  {
    core::MutexLock lock(&mu_);
    for (auto& [id, s] : jobs_) {
      // A clean stop: the next trimd's resume of this job is no crash retry.
      if (s->resumed) Checked(store_->ClearResumed(id), "job " + id);
      // Jobs that never ran: wake anyone waiting for their end.
      core::MutexLock job_lock(&s->mu);
      s->finished = true;
      s->cv.notify_all();
      s->summary_cv.notify_all();
    }
    jobs_.clear();
  }
  // Commits what is queued and runs its after-commit callbacks, which use
  // this; none runs later.
  store_->StopGroupCommit();
}

void JobManager::WaitForStore(JobState& s) {
  absl::Status w = store_->WriteError();
  if (w.ok()) return;
  {
    core::MutexLock lock(&s.mu);
    s.job.set_message(absl::StrCat("paused: ", w.message()));
    v1::JobEvent je;
    je.set_kind(v1::JobEvent::KIND_WAITING);
    je.set_message(s.job.message());
    Publish(s, std::move(je));
  }
  const absl::Status still =
      store_->WaitUntilWritable([&] { return shutdown_.load() || s.cancel.load(); });
  if (!still.ok()) return;  // stopping: the caller sees the cancel or shutdown
  core::MutexLock lock(&s.mu);
  s.job.set_message("running");
  v1::JobEvent je;
  je.set_kind(v1::JobEvent::KIND_WAITING);
  je.set_message(absl::StrCat("resumed: store ", store_->path(), " is written again"));
  Publish(s, std::move(je));
}

void JobManager::Checked(const absl::Status& s, const std::string& what) {
  if (!s.ok()) LogEvent(LogLevel::kError, "store_write_failed", {{"what", what}}, s.message());
}

void JobManager::Finished(const std::shared_ptr<JobState>& state, v1::Evaluation& e,
                          bool cache_hit) {
  core::MutexLock lock(&state->mu);
  ++state->done;
  if (cache_hit) ++state->cache_hits;
  double& longest = state->longest_compute_s[e.layer()];
  longest = std::max(longest, e.compute_seconds());
  AddHint(state.get(), e);
  v1::JobEvent je;
  je.set_kind(v1::JobEvent::KIND_EVALUATION_FINISHED);
  je.set_layer(e.layer());
  je.set_iteration(e.iteration());
  *je.mutable_evaluation() = e;
  Publish(*state, std::move(je));
}

void JobManager::Evaluate(const std::shared_ptr<JobState>& state, std::shared_ptr<v1::Evaluation> e,
                          Completion done) {
  const bool reuse = !state->request().no_reuse();
  // 1. Replay after a restart: this job's own row with this id, finished.
  if (auto row = state->resumed ? store_->GetEvaluation(e->id())
                                : absl::StatusOr<std::optional<v1::Evaluation>>(std::nullopt);
      row.ok() && row->has_value()) {
    const v1::Evaluation& r = **row;
    if (r.status() == v1::EVALUATION_STATUS_DONE && r.content_key() == e->content_key() &&
        !r.invalidated()) {
      v1::Evaluation copy = r;
      Finished(state, copy, r.cache_hit());
      done(ResultFromRow(r));
      return;
    }
    e->set_attempts(r.attempts());
    if (r.status() == v1::EVALUATION_STATUS_RUNNING && r.attempts() > 0 &&
        r.content_key() == e->content_key()) {
      // Dispatched by the trimd that died: its worker may still run it.
      e->set_status(v1::EVALUATION_STATUS_RUNNING);
      e->set_worker(r.worker());
      e->set_worker_credential(r.worker_credential());
      e->set_build_id(r.build_id());
      e->set_dispatched_unix_us(r.dispatched_unix_us());
    }
  }
  // 2. A finished evaluation with the same content, from any job: one this
  // trimd just computed, or one in the store.
  if (reuse) {
    std::optional<v1::Evaluation> found;
    {
      core::MutexLock lock(&inflight_mu_);
      if (auto it = recent_.find(e->content_key()); it != recent_.end()) {
        found = FromRecent(it->second);
      }
    }
    if (!found) {
      if (auto hit = store_->FindReusable(e->content_key()); hit.ok()) found = std::move(*hit);
    }
    if (found) {
      Reuse(state, e, *found, done);
      return;
    }
  }
  // 3. The same evaluation in flight for another point or job: join it. If
  // it finished since the lookups above, its result is taken instead: from
  // recent_, checked under the same lock as inflight_ (a leader moves its
  // result from one to the other in one step), or, when that entry was
  // already dropped because its row is committed, from the store.
  std::optional<v1::Evaluation> finished_meanwhile;
  {
    core::MutexLock lock(&inflight_mu_);
    auto it = reuse ? inflight_.find(e->content_key()) : inflight_.end();
    if (it != inflight_.end()) {
      it->second.push_back([this, state, e, done](absl::StatusOr<v1::EvaluationResult> r,
                                                  const std::string& leader) {
        // The leader's dispatch ended without a result of the model's own
        // (its job cancelled, or its attempts or deadline, which are its job's
        // settings, used up): this point tries for itself. A failure the
        // model reported as final is this point's too.
        if (!r.ok() && !state->cancel && !shutdown_ &&
            r.status().code() != absl::StatusCode::kFailedPrecondition) {
          Dispatch(state, e, done);
          return;
        }
        if (r.ok()) {
          e->set_status(v1::EVALUATION_STATUS_DONE);
          e->set_cache_hit(true);
          e->set_source_evaluation_id(leader);
          *e->mutable_loads() = r->loads();
          *e->mutable_rotor_loads() = r->rotor_loads();
          if (r->has_unsteady()) *e->mutable_unsteady() = r->unsteady();
          e->set_dispatched_unix_us(NowUs());
          e->set_finished_unix_us(e->dispatched_unix_us());
          Checked(store_->RecordDispatched(*e), "evaluation " + e->id());
          Checked(store_->RecordFinished(*e), "evaluation " + e->id());
          Finished(state, *e, true);
        }
        done(std::move(r));
      });
      return;
    }
    if (reuse) {
      if (auto r = recent_.find(e->content_key()); r != recent_.end()) {
        finished_meanwhile = FromRecent(r->second);
      } else {
        inflight_[e->content_key()];  // this point leads
      }
    }
  }
  std::vector<Waiter> joined;
  if (reuse && !finished_meanwhile) {
    if (auto hit = store_->FindReusable(e->content_key()); hit.ok() && hit->has_value()) {
      // It was committed (and left recent_) between the lookups: no need to
      // lead after all; points that joined this one meanwhile get it too.
      finished_meanwhile = std::move(**hit);
      core::MutexLock lock(&inflight_mu_);
      if (auto it = inflight_.find(e->content_key()); it != inflight_.end()) {
        joined = std::move(it->second);
        inflight_.erase(it);
      }
    }
  }
  if (finished_meanwhile) {
    const absl::StatusOr<v1::EvaluationResult> result = ResultFromRow(*finished_meanwhile);
    const std::string source = finished_meanwhile->id();
    Reuse(state, e, *finished_meanwhile, done);
    for (Waiter& w : joined) w(result, source);
    return;
  }
  Dispatch(state, e, std::move(done));
}

v1::Evaluation JobManager::FromRecent(const Recent& r) {
  v1::Evaluation src;
  src.set_id(r.source_id);
  *src.mutable_loads() = r.result.loads();
  *src.mutable_rotor_loads() = r.result.rotor_loads();
  if (r.result.has_unsteady()) *src.mutable_unsteady() = r.result.unsteady();
  src.set_compute_seconds(r.result.compute_seconds());
  src.set_worker(r.worker);
  src.set_worker_credential(r.worker_credential);
  src.set_build_id(r.build_id);
  return src;
}

void JobManager::Reuse(const std::shared_ptr<JobState>& state,
                       const std::shared_ptr<v1::Evaluation>& e, const v1::Evaluation& src,
                       const Completion& done) {
  e->set_status(v1::EVALUATION_STATUS_DONE);
  e->set_cache_hit(true);
  e->set_source_evaluation_id(src.id());
  *e->mutable_loads() = src.loads();
  *e->mutable_rotor_loads() = src.rotor_loads();
  if (src.has_unsteady()) *e->mutable_unsteady() = src.unsteady();
  e->set_worker(src.worker());
  e->set_worker_credential(src.worker_credential());
  e->set_build_id(src.build_id());
  e->set_dispatched_unix_us(NowUs());
  e->set_finished_unix_us(e->dispatched_unix_us());
  Checked(store_->RecordDispatched(*e), "evaluation " + e->id());
  Checked(store_->RecordFinished(*e), "evaluation " + e->id());
  Finished(state, *e, true);
  done(ResultFromRow(src));
}

void JobManager::Dispatch(const std::shared_ptr<JobState>& state, std::shared_ptr<v1::Evaluation> e,
                          Completion done) {
  const bool leads = !state->request().no_reuse();
  // A dispatch of the trimd that died keeps its row (RUNNING, its worker and
  // attempt) while it waits for that worker: a second restart finds it too.
  const bool reattach = e->status() == v1::EVALUATION_STATUS_RUNNING && e->attempts() > 0;
  if (!reattach) {
    e->set_status(v1::EVALUATION_STATUS_QUEUED);
    Checked(store_->RecordDispatched(*e), "evaluation " + e->id());
  }
  {
    core::MutexLock lock(&state->mu);
    ++state->in_flight;
  }
  EvalTask task;
  task.job_id = e->job_id();
  task.model = e->model();
  task.prior_attempts = e->attempts();
  {
    core::MutexLock lock(&state->mu);
    if (auto it = state->longest_compute_s.find(e->layer()); it != state->longest_compute_s.end()) {
      task.expected_seconds = it->second;
    }
  }
  if (reattach) {
    task.reattach = EvalTask::Reattach{e->attempts(), e->worker(), e->dispatched_unix_us(),
                                       e->worker_credential()};
  }
  // Validated: at most core::kDeadline.hi, so the milliseconds fit.
  task.deadline = std::chrono::milliseconds(
      static_cast<int64_t>(convert::DeadlineSeconds(e->settings()) * 1000));
  v1::Assignment& a = task.assignment;
  a.set_evaluation_id(e->id());
  *a.mutable_case_() = state->request().case_();
  *a.mutable_layer() = e->settings();
  *a.mutable_controls() = e->controls();
  a.set_content_key(e->content_key());
  if (e->settings().model() == "external") {
    core::MutexLock lock(&state->mu);
    double distance_deg = 0;
    if (const JobState::Done* n = Nearest(state->finished_evaluations, *e, &distance_deg)) {
      v1::ExternalNearest* out = a.mutable_nearest();
      out->set_evaluation_id(n->run_id);
      *out->mutable_controls() = n->controls;
      out->set_distance_deg(distance_deg);
    }
  }
  if (!reattach && !pool_->OffersModel(task.model)) {
    core::MutexLock lock(&state->mu);
    if (state->waiting_noticed.insert(task.model).second) {
      v1::JobEvent je;
      je.set_kind(v1::JobEvent::KIND_WAITING);
      je.set_layer(e->layer());
      je.set_iteration(e->iteration());
      const std::string solver = e->settings().external().solver();
      const std::string refused = pool_->RefusedOffer(task.model);
      const std::optional<core::Model> model = core::ModelFromName(e->settings().model());
      je.set_message(absl::StrCat(
          "no connected worker offers model '", task.model, "'; its evaluations wait for one",
          e->settings().model() == "external"
              ? absl::StrCat(" (trim-worker --external ", solver, "=COMMAND)")
              : std::string(),
          model && core::Info(*model).test_only
              ? " (a test model: trim-worker-test offers it, docs/analytic_model.md)"
              : "",
          refused.empty() ? "" : absl::StrCat(" (", refused, ": update that worker)")));
      Publish(*state, std::move(je));
    }
  }
  // Running on worker `w` as attempt `attempt`: a new dispatch, or one a
  // worker still held across a trimd restart (`reattached`: the original
  // dispatch time stays).
  auto running = [this, state, e](const v1::WorkerInfo& w, int attempt, bool reattached) {
    e->set_status(v1::EVALUATION_STATUS_RUNNING);
    e->set_worker(w.name());
    e->set_worker_credential(w.credential());
    e->set_build_id(w.build_id());
    e->set_attempts(attempt);
    if (!reattached) e->set_dispatched_unix_us(NowUs());
    Checked(store_->RecordDispatched(*e), "evaluation " + e->id());
    core::MutexLock lock(&state->mu);
    v1::JobEvent je;
    je.set_kind(v1::JobEvent::KIND_EVALUATION_DISPATCHED);
    je.set_layer(e->layer());
    je.set_iteration(e->iteration());
    if (reattached) {
      je.set_message(absl::StrCat("reattached: ", w.name(), " still held attempt ", attempt,
                                  " after the trimd restart"));
    }
    *je.mutable_evaluation() = *e;
    Publish(*state, std::move(je));
  };
  task.on_dispatch = [running](const v1::WorkerInfo& w, int attempt) {
    running(w, attempt, false);
  };
  task.on_reattach = [running](const v1::WorkerInfo& w, int attempt) { running(w, attempt, true); };
  task.on_attempt = [this, e](const AttemptEnd& end) {
    // Stopping trimd ends nothing: the next trimd reattaches the dispatch.
    if (shutdown_ && end.outcome == "cancelled") return;
    Checked(
        store_->RecordAttempt({e->id(), end.attempt, end.worker.name(), end.dispatched_us,
                               end.finished_us, end.outcome, end.message, end.worker.credential()}),
        "evaluation " + e->id());
  };
  task.on_done = [this, state, e, done, leads](absl::StatusOr<v1::EvaluationResult> r,
                                               const v1::WorkerInfo& w) {
    if (shutdown_ && !r.ok() && r.status().code() == absl::StatusCode::kUnavailable) {
      // Stopped with trimd: the row stays as it is (RUNNING on its worker,
      // or QUEUED) for the next trimd to reattach or dispatch.
      {
        core::MutexLock lock(&state->mu);
        --state->in_flight;
      }
      std::vector<Waiter> waiters;
      if (leads) {
        core::MutexLock lock(&inflight_mu_);
        if (auto it = inflight_.find(e->content_key()); it != inflight_.end()) {
          waiters = std::move(it->second);
          inflight_.erase(it);
        }
      }
      done(r);
      for (Waiter& wt : waiters) wt(r, e->id());
      return;
    }
    e->set_finished_unix_us(NowUs());
    if (r.ok()) {
      // A worker's result names only the case's rotors.
      for (const v1::RotorLoads& rl : r->rotor_loads()) {
        const auto& rotors = state->request().case_().rotors();
        if (std::none_of(rotors.begin(), rotors.end(),
                         [&](const v1::Rotor& ro) { return ro.name() == rl.rotor(); })) {
          r = absl::DataLossError(absl::StrCat("worker ", w.name(), " returned loads of rotor '",
                                               absl::CHexEscape(rl.rotor()),
                                               "', which the case does not have"));
          break;
        }
      }
    }
    if (!w.name().empty()) {
      e->set_worker(w.name());
      e->set_worker_credential(w.credential());
    }
    absl::StatusOr<v1::EvaluationResult> outcome = r;
    if (!r.ok()) {
      e->set_status(r.status().code() == absl::StatusCode::kCancelled
                        ? v1::EVALUATION_STATUS_CANCELLED
                        : v1::EVALUATION_STATUS_FAILED);
      e->set_message(std::string(r.status().message()));
    } else {
      e->set_status(v1::EVALUATION_STATUS_DONE);
      *e->mutable_loads() = r->loads();
      *e->mutable_rotor_loads() = r->rotor_loads();
      if (r->has_unsteady()) *e->mutable_unsteady() = r->unsteady();
      e->set_compute_seconds(r->compute_seconds());
    }
    Checked(store_->RecordFinished(*e), "evaluation " + e->id());
    {
      core::MutexLock lock(&state->mu);
      --state->in_flight;
    }
    if (r.ok()) {
      if (state->resumed && !state->progressed.exchange(true)) {
        Checked(store_->ClearResumed(state->id()), "job " + state->id());
      }
      Finished(state, *e, false);
    } else {
      core::MutexLock lock(&state->mu);
      v1::JobEvent je;
      je.set_kind(v1::JobEvent::KIND_EVALUATION_FINISHED);
      *je.mutable_evaluation() = *e;
      Publish(*state, std::move(je));
    }
    std::vector<Waiter> waiters;
    if (leads) {
      core::MutexLock lock(&inflight_mu_);
      auto it = inflight_.find(e->content_key());
      if (it != inflight_.end()) {
        waiters = std::move(it->second);
        inflight_.erase(it);
      }
      if (r.ok()) {
        recent_[e->content_key()] =
            Recent{*r, e->id(), e->worker(), e->worker_credential(), e->build_id()};
      }
    }
    if (leads && r.ok()) {
      // Its row is queued before this: once committed, the store answers.
      store_->AfterCommit([this, key = e->content_key(), id = e->id()] {
        core::MutexLock lock(&inflight_mu_);
        auto it = recent_.find(key);
        if (it != recent_.end() && it->second.source_id == id) recent_.erase(it);
      });
    }
    done(outcome);
    for (Waiter& wt : waiters) wt(outcome, e->id());
  };
  pool_->Submit(std::move(task));
}

void JobManager::Run(std::shared_ptr<JobState> state) {
  JobState& s = *state;
  const v1::TrimRequest request = s.request();
  const std::string job_id = s.id();
  absl::StatusOr<convert::ValidatedRequest> valid = convert::ValidateRequest(request);

  // trimd is stopping, not a user cancel: the job is not recorded as ended
  // (the store still has it queued or running) and the next trimd resumes it.
  auto leave_for_next_trimd = [&] {
    core::MutexLock lock(&s.mu);
    s.finished = true;
    s.cv.notify_all();
    s.summary_cv.notify_all();
  };
  auto finish = [&](v1::JobStatus status, const std::string& message) {
    v1::Job ended;
    {
      core::MutexLock lock(&s.mu);
      ended = s.job;
      ended.set_evaluations(s.done);
      ended.set_cache_hits(s.cache_hits);
    }
    ended.set_status(status);
    ended.set_message(message);
    ended.set_finished_unix_us(NowUs());
    Checked(store_->PutJob(ended), "job " + job_id);
    // The store is complete before anyone hears the job ended: while its
    // writes fail the job waits here (paused), and ends once they succeed.
    while (!store_->FlushFor(std::chrono::milliseconds(250))) {
      WaitForStore(s);
      if (shutdown_) return leave_for_next_trimd();
    }
    core::MutexLock lock(&s.mu);
    s.job = std::move(ended);
    s.finished = true;
    v1::JobEvent ev;
    ev.set_kind(v1::JobEvent::KIND_JOB_FINISHED);
    *ev.mutable_job() = s.job;
    Publish(s, std::move(ev));
  };
  if (!valid.ok()) {
    finish(v1::JOB_STATUS_FAILED, std::string(valid.status().message()));
    return;
  }
  if (s.cancel) {  // cancelled while it was queued
    // Shutdown cancels every job, also one a runner has just taken: that one
    // was not cancelled by its user.
    if (shutdown_) return leave_for_next_trimd();
    finish(v1::JOB_STATUS_CANCELLED, "cancelled by request");
    return;
  }
  const trim::TrimSpec& spec = valid->trim;
  {
    core::MutexLock lock(&s.mu);
    s.job.set_status(v1::JOB_STATUS_RUNNING);
    s.job.set_message("running");
    Checked(store_->PutJob(s.job), "job " + job_id);
  }

  // Per layer: evaluations whose time march ended before it was periodic.
  std::vector<int> not_periodic(spec.layers.size(), 0);
  std::vector<double> max_last_change(spec.layers.size(), 0.0);
  trim::LayerEvaluator evaluate = [&](int layer, int iteration,
                                      const std::vector<trim::PointRequest>& batch)
      -> absl::StatusOr<std::vector<trim::PointLoads>> {
    WaitForStore(s);  // no evaluation starts that the store cannot record
    auto latch = std::make_shared<BatchLatch>();
    latch->pending = static_cast<int>(batch.size());
    latch->results.assign(batch.size(), absl::UnknownError("not evaluated"));
    for (size_t j = 0; j < batch.size(); ++j) {
      auto e = std::make_shared<v1::Evaluation>();
      {
        core::MutexLock lock(&s.mu);
        e->set_id(absl::StrFormat("%s-%05d", job_id, s.next_eval++));
      }
      e->set_job_id(job_id);
      e->set_layer(layer);
      e->set_iteration(iteration);
      e->set_point(batch[j].point);
      e->set_model(spec.layers[layer].model);
      *e->mutable_settings() = request.layers(layer);
      FillSlots(valid->case_spec, batch[j].slots_rad, e->mutable_controls());
      e->set_content_key(store::ContentKey(request.case_(), request.layers(layer), e->controls()));
      Evaluate(state, e, [latch, j](absl::StatusOr<v1::EvaluationResult> r) {
        std::lock_guard lock(latch->mu);
        latch->results[j] = std::move(r);
        if (--latch->pending == 0) latch->cv.notify_all();
      });
    }
    std::unique_lock lock(latch->mu);
    latch->cv.wait(lock, [&] { return latch->pending == 0; });
    std::vector<trim::PointLoads> out;
    for (auto& r : latch->results) {
      if (!r.ok()) return r.status();
      if (r->has_unsteady() && !r->unsteady().periodic()) {
        ++not_periodic[layer];
        max_last_change[layer] = std::max(max_last_change[layer], r->unsteady().last_change());
      }
      trim::PointLoads p;
      p.total = convert::LoadsFromProto(r->loads());
      for (const v1::RotorLoads& rl : r->rotor_loads()) {
        p.rotors.push_back(convert::LoadsFromProto(rl.loads()));
      }
      out.push_back(std::move(p));
    }
    return out;
  };

  trim::TrimCallbacks cb;
  cb.is_cancelled = [&] { return s.cancel.load(); };
  cb.on_iteration = [&](const trim::IterationEvent& ie) {
    v1::IterationRecord rec;
    rec.set_layer(ie.layer);
    rec.set_iteration(ie.record->iteration);
    FillControls(spec, ie.controls_rad, rec.mutable_controls());
    *rec.mutable_loads() = convert::LoadsToProto(ie.loads);
    for (int i = 0; i < ie.record->residual.size(); ++i) rec.add_residuals(ie.record->residual[i]);
    for (int i = 0; i < ie.record->step.size(); ++i)
      rec.add_step_deg(ie.record->step[i] * kRadToDeg);
    rec.set_residual_norm(ie.record->residual_norm);
    if (ie.record->jacobian_source != trim::JacobianSource::kNone) {
      rec.set_jacobian(trim::JacobianSourceName(ie.record->jacobian_source));
    }
    rec.set_evaluations(ie.record->evaluations);
    core::MutexLock lock(&s.mu);
    *s.job.mutable_controls() = rec.controls();
    *s.job.mutable_loads() = rec.loads();
    *s.job.mutable_residuals() = rec.residuals();
    *s.job.add_history() = rec;
    s.job.set_evaluations(s.done);
    s.job.set_cache_hits(s.cache_hits);
    // Job state and this iteration in one transaction (its evaluations are
    // already committed as they finished).
    Checked(store_->Checkpoint(s.job, rec), "job " + job_id);
    v1::JobEvent je;
    je.set_kind(v1::JobEvent::KIND_ITERATION_FINISHED);
    je.set_layer(ie.layer);
    je.set_iteration(rec.iteration());
    *je.mutable_record() = rec;
    Publish(s, std::move(je));
  };
  cb.on_layer = [&](int layer, const trim::LayerOutcome& lo) {
    v1::LayerSummary ls;
    ls.set_model(lo.model);
    ls.set_iterations(lo.newton.iterations);
    ls.set_evaluations(lo.newton.evaluations);
    ls.set_converged(lo.newton.converged());
    ls.set_message(lo.newton.message);
    ls.set_wall_seconds(lo.wall_seconds);
    ls.set_jacobian(trim::kLayerJacobianNames[static_cast<int>(lo.jacobian)]);
    ls.set_jacobian_evaluations(lo.newton.jacobian_evaluations);
    ls.set_termination(trim::TerminationName(lo.newton.termination));
    ls.set_not_periodic_evaluations(not_periodic[layer]);
    ls.set_max_last_change(max_last_change[layer]);
    // Where the layer ended and its last Jacobian, for warm starts of
    // neighbouring trims (trimctl sweep).
    for (Eigen::Index k = 0; k < lo.newton.x.size(); ++k) {
      ls.add_controls_deg(lo.newton.x[k] * kRadToDeg);
    }
    for (Eigen::Index r = 0; r < lo.newton.jacobian.rows(); ++r) {
      for (Eigen::Index c = 0; c < lo.newton.jacobian.cols(); ++c) {
        ls.add_jacobian_per_deg(lo.newton.jacobian(r, c) / kRadToDeg);
      }
    }
    core::MutexLock lock(&s.mu);
    *s.job.add_layers() = ls;
    Checked(store_->PutJob(s.job), "job " + job_id);
    v1::JobEvent je;
    je.set_kind(v1::JobEvent::KIND_LAYER_FINISHED);
    je.set_layer(layer);
    *je.mutable_layer_summary() = ls;
    Publish(s, std::move(je));
  };

  absl::StatusOr<trim::TrimSummary> summary = trim::RunTrim(spec, evaluate, cb);
  if (shutdown_) return leave_for_next_trimd();  // it stays "running" in the store
  if (!summary.ok()) {
    finish(v1::JOB_STATUS_FAILED, std::string(summary.status().message()));
    return;
  }
  {
    core::MutexLock lock(&s.mu);
    FillControls(spec, summary->controls_rad, s.job.mutable_controls());
    *s.job.mutable_loads() = convert::LoadsToProto(summary->loads);
    s.job.clear_residuals();
    for (double r : summary->residuals) s.job.add_residuals(r);
  }
  if (s.cancel || summary->termination == trim::Termination::kCancelled) {
    finish(v1::JOB_STATUS_CANCELLED, "cancelled by request");
  } else if (summary->converged) {
    finish(v1::JOB_STATUS_CONVERGED, summary->message);
  } else {
    finish(v1::JOB_STATUS_FAILED, summary->message);
  }
}

}  // namespace rotortrim::server
