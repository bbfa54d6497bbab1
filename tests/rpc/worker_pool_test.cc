// WorkerPool: which models a worker is sent, by name and by built-in model
// revision (core/model_catalogue.h). Messages are sent during the call that
// decides them, and a call returns once the callbacks it caused have run, so
// each check follows the call that caused it without waiting.
#include "server/rpc/worker_pool.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/model_catalogue.h"

namespace rotortrim::server {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

// A worker as the pool sees it: its hello and the assignments sent to it.
struct FakeWorker {
  v1::WorkerHello hello;
  std::vector<std::string> received;  // evaluation ids
  int64_t id = 0;

  void Connect(WorkerPool& pool) {
    id = pool.Register(
        hello, "ipv4:127.0.0.1:1",
        [this](const v1::CoordinatorMessage& m) {
          if (m.has_assignment()) received.push_back(m.assignment().evaluation_id());
          return true;
        },
        [] {});
  }
};

FakeWorker Worker(const std::string& name, const std::vector<std::string>& models,
                  const std::vector<std::pair<std::string, int>>& revisions) {
  FakeWorker w;
  w.hello.set_name(name);
  w.hello.set_ranks(1);
  for (const auto& m : models) w.hello.add_models(m);
  for (const auto& [m, r] : revisions) (*w.hello.mutable_model_revisions())[m] = r;
  return w;
}

std::optional<v1::WorkerInfo> Find(WorkerPool& pool, const std::string& name) {
  for (const auto& w : pool.Workers()) {
    if (w.name() == name) return w;
  }
  return std::nullopt;
}

struct Outcome {
  std::optional<absl::StatusOr<v1::EvaluationResult>> result;
  std::string worker;
};

EvalTask Task(const std::string& id, const std::string& model, Outcome* out) {
  EvalTask t;
  t.job_id = "JOB";
  t.model = model;
  t.assignment.set_evaluation_id(id);
  t.on_done = [out](absl::StatusOr<v1::EvaluationResult> r, const v1::WorkerInfo& w) {
    out->result = std::move(r);
    out->worker = w.name();
  };
  return t;
}

TEST(WorkerPoolTest, ABuiltInModelAtAnotherRevisionIsNotSentToThatWorker) {
  const int unsteady = core::kUnsteadyModelRevision;
  WorkerPool pool;
  FakeWorker old = Worker("old", {"actuator", "unsteady"},
                          {{"actuator", core::kActuatorModelRevision}, {"unsteady", unsteady + 1}});
  old.Connect(pool);

  const std::optional<v1::WorkerInfo> info = Find(pool, "old");
  ASSERT_TRUE(info.has_value());
  EXPECT_THAT(info->models(), ElementsAre("actuator"));
  ASSERT_EQ(info->refused_models_size(), 1);
  EXPECT_EQ(info->refused_models(0), "unsteady: worker old computes revision " +
                                         std::to_string(unsteady + 1) +
                                         ", this coordinator revision " + std::to_string(unsteady));
  EXPECT_TRUE(pool.OffersModel("actuator"));
  EXPECT_FALSE(pool.OffersModel("unsteady"));
  EXPECT_THAT(pool.RefusedOffer("unsteady"), HasSubstr("worker old computes revision"));
  EXPECT_EQ(pool.RefusedOffer("actuator"), "");

  Outcome out;
  pool.Submit(Task("JOB-1", "unsteady", &out));
  EXPECT_THAT(old.received, IsEmpty());
  EXPECT_EQ(pool.QueuedCount(), 1);

  // A worker at the coordinator's revision takes it.
  FakeWorker current = Worker("current", {"unsteady"}, {{"unsteady", unsteady}});
  current.Connect(pool);
  EXPECT_THAT(current.received, ElementsAre("JOB-1"));
  EXPECT_THAT(old.received, IsEmpty());
  v1::EvaluationResult r;
  r.set_evaluation_id("JOB-1");
  r.set_ok(true);
  pool.OnResult(current.id, r);
  ASSERT_TRUE(out.result.has_value());
  EXPECT_TRUE(out.result->ok()) << out.result->status();
  EXPECT_EQ(out.worker, "current");
}

TEST(WorkerPoolTest, AWorkerWithoutRevisionsIsSentExternalSolversOnly) {
  WorkerPool pool;
  FakeWorker legacy = Worker("legacy", {"actuator", "external:cfd"}, {});
  legacy.Connect(pool);
  const std::optional<v1::WorkerInfo> info = Find(pool, "legacy");
  ASSERT_TRUE(info.has_value());
  EXPECT_THAT(info->models(), ElementsAre("external:cfd"));
  EXPECT_THAT(info->refused_models(),
              ElementsAre("actuator: worker legacy reports no revision of it (a build older "
                          "than this coordinator's revision " +
                          std::to_string(core::kActuatorModelRevision) + ")"));

  Outcome built_in, external;
  pool.Submit(Task("JOB-1", "actuator", &built_in));
  pool.Submit(Task("JOB-2", "external:cfd", &external));
  EXPECT_THAT(legacy.received, ElementsAre("JOB-2"));
  EXPECT_FALSE(built_in.result.has_value());
  EXPECT_EQ(pool.QueuedCount(), 1);
}

// A worker that registers with the analytic model; records the attempts
// of the assignments it is sent, and wakes waiters on each.
struct RecordingWorker {
  std::mutex mu;
  std::condition_variable cv;
  std::vector<std::pair<std::string, int>> received;  // evaluation id, attempt
  int64_t id = 0;

  std::vector<std::pair<std::string, int>> cancelled;  // evaluation id, attempt
  std::vector<v1::HeldEvaluation> held;                // named in the hello
  std::string credential = "workers";                  // the one it connects with

  void Connect(WorkerPool& pool, const std::string& name) {
    v1::WorkerHello hello;
    hello.set_name(name);
    for (const auto& h : held) *hello.add_held() = h;
    hello.add_models("analytic");
    (*hello.mutable_model_revisions())["analytic"] = core::kAnalyticModelRevision;
    id = pool.Register(
        hello, "peer",
        [this](const v1::CoordinatorMessage& m) {
          if (m.has_assignment()) {
            std::lock_guard lock(mu);
            received.emplace_back(m.assignment().evaluation_id(), m.assignment().attempt());
            cv.notify_all();
          }
          if (m.has_cancellation()) {
            std::lock_guard lock(mu);
            cancelled.emplace_back(m.cancellation().evaluation_id(), m.cancellation().attempt());
            cv.notify_all();
          }
          return true;
        },
        [] {}, credential);
  }
  size_t Count() {
    std::lock_guard lock(mu);
    return received.size();
  }
};

v1::EvaluationResult Result(const std::string& id, int attempt, bool ok) {
  v1::EvaluationResult r;
  r.set_evaluation_id(id);
  r.set_ok(ok);
  if (!ok) r.set_error("cancelled");
  r.set_attempt(attempt);
  return r;
}

// Waits (on the task's attempt callback, run by the pool's monitor) until
// `n` dispatches of it have ended.
struct AttemptLatch {
  std::mutex mu;
  std::condition_variable cv;
  std::vector<std::string> outcomes;
  bool WaitFor(size_t n) {
    std::unique_lock lock(mu);
    return cv.wait_for(lock, std::chrono::seconds(30), [&] { return outcomes.size() >= n; });
  }
  void Watch(EvalTask& task) {
    task.on_attempt = [this](const AttemptEnd& end) {
      std::lock_guard lock(mu);
      outcomes.push_back(end.outcome);
      cv.notify_all();
    };
  }
};

// An attempt past its deadline quarantines the (only) worker: nothing is
// sent to it until it answers. Its late answer for the first dispatch
// releases it, the evaluation is sent again, and that late result is not
// taken for the second dispatch's.
TEST(WorkerPoolTest, ALateResultOfAnEarlierAttemptIsIgnored) {
  WorkerPoolOptions options;
  options.monitor_period = std::chrono::milliseconds(10);
  WorkerPool pool(options);
  RecordingWorker only;
  only.Connect(pool, "only");
  Outcome out;
  AttemptLatch ended;
  EvalTask task = Task("JOB-1", "analytic", &out);
  task.deadline = std::chrono::milliseconds(200);
  ended.Watch(task);
  pool.Submit(std::move(task));
  ASSERT_TRUE(ended.WaitFor(1));
  EXPECT_EQ(ended.outcomes[0], "deadline");
  std::optional<v1::WorkerInfo> info = Find(pool, "only");
  ASSERT_TRUE(info.has_value());
  EXPECT_TRUE(info->quarantined());
  EXPECT_THAT(info->quarantine_reason(), HasSubstr("missed the deadline of JOB-1"));
  EXPECT_EQ(only.Count(), 1u);  // quarantined: not sent the retry

  pool.OnResult(only.id, Result("JOB-1", 1, false));  // the late answer
  EXPECT_FALSE(out.result.has_value());               // not the second attempt's result
  EXPECT_FALSE(Find(pool, "only")->quarantined());
  ASSERT_EQ(only.Count(), 2u);
  EXPECT_EQ(only.received[1].second, 2);
  pool.OnResult(only.id, Result("JOB-1", 2, true));
  ASSERT_TRUE(out.result.has_value());
  EXPECT_TRUE(out.result->ok()) << out.result->status();
}

// A retry after a deadline goes to the worker that has not had the
// evaluation, not back to the one that missed it (a stopped or hung worker
// would otherwise take every attempt while a healthy one sits idle).
TEST(WorkerPoolTest, ARetryAfterADeadlineGoesToAnotherWorker) {
  WorkerPoolOptions options;
  options.monitor_period = std::chrono::milliseconds(10);
  WorkerPool pool(options);
  RecordingWorker hung, healthy;
  hung.Connect(pool, "hung");
  Outcome out;
  AttemptLatch ended;
  EvalTask task = Task("JOB-1", "analytic", &out);
  task.deadline = std::chrono::milliseconds(100);
  ended.Watch(task);
  pool.Submit(std::move(task));
  ASSERT_EQ(hung.Count(), 1u);
  healthy.Connect(pool, "healthy");  // idle while the hung one has the evaluation
  ASSERT_TRUE(ended.WaitFor(1));
  {
    std::unique_lock lock(healthy.mu);
    ASSERT_TRUE(healthy.cv.wait_for(lock, std::chrono::seconds(30),
                                    [&] { return !healthy.received.empty(); }));
    EXPECT_EQ(healthy.received[0], std::make_pair(std::string("JOB-1"), 2));
  }
  EXPECT_EQ(hung.Count(), 1u);
  pool.OnResult(healthy.id, Result("JOB-1", 2, true));
  ASSERT_TRUE(out.result.has_value());
  EXPECT_TRUE(out.result->ok()) << out.result->status();
  EXPECT_EQ(out.worker, "healthy");
}

// A failed attempt (not final) is also tried on another idle worker first.
TEST(WorkerPoolTest, AFailedAttemptIsRetriedOnAnotherIdleWorkerFirst) {
  WorkerPool pool;
  RecordingWorker first, second;
  first.Connect(pool, "first");
  second.Connect(pool, "second");
  Outcome out;
  pool.Submit(Task("JOB-1", "analytic", &out));
  ASSERT_EQ(first.Count(), 1u);  // the lower id is matched first
  pool.OnResult(first.id, Result("JOB-1", 1, false));
  EXPECT_EQ(first.Count(), 1u);
  ASSERT_EQ(second.Count(), 1u);
  EXPECT_EQ(second.received[0].second, 2);
  EXPECT_FALSE(Find(pool, "first")->quarantined());  // a failure is an answer
  // Once every worker has had it, any may take it again.
  pool.OnResult(second.id, Result("JOB-1", 2, false));
  EXPECT_EQ(first.Count() + second.Count(), 3u);
}

v1::Drain DrainOf(const std::string& id, int attempt, bool hand_back) {
  v1::Drain d;
  d.set_evaluation_id(id);
  d.set_attempt(attempt);
  d.set_hand_back(hand_back);
  return d;
}

// A draining worker keeps the evaluation it runs (its result is taken) and
// is sent nothing more, even when it is the only idle worker.
TEST(WorkerPoolTest, ADrainingWorkerFinishesItsEvaluationAndIsSentNothingMore) {
  WorkerPool pool;
  RecordingWorker leaving, staying;
  leaving.Connect(pool, "leaving");
  Outcome first, second;
  AttemptLatch ended;
  EvalTask task = Task("JOB-1", "analytic", &first);
  ended.Watch(task);
  pool.Submit(std::move(task));
  ASSERT_EQ(leaving.Count(), 1u);
  pool.OnDrain(leaving.id, DrainOf("JOB-1", 1, false));
  EXPECT_TRUE(Find(pool, "leaving")->draining());
  EXPECT_TRUE(Find(pool, "leaving")->busy());
  pool.OnResult(leaving.id, Result("JOB-1", 1, true));
  ASSERT_TRUE(first.result.has_value());
  EXPECT_TRUE(first.result->ok()) << first.result->status();
  EXPECT_THAT(ended.outcomes, ElementsAre("done"));

  pool.Submit(Task("JOB-2", "analytic", &second));
  EXPECT_EQ(leaving.Count(), 1u);  // idle but draining: not sent JOB-2
  EXPECT_EQ(pool.QueuedCount(), 1);
  staying.Connect(pool, "staying");
  ASSERT_EQ(staying.Count(), 1u);
  EXPECT_EQ(staying.received[0], std::make_pair(std::string("JOB-2"), 1));
}

// A hand-back (or a dispatch the drain does not name: sent after the worker
// stopped taking work) goes to another worker at once, as an attempt not
// counted against max_attempts; the dropped run's late answer is ignored.
TEST(WorkerPoolTest, AHandedBackEvaluationIsRetriedElsewhereWithoutCountingTheAttempt) {
  WorkerPoolOptions options;
  options.max_attempts = 1;  // a counted hand-back would fail the evaluation
  WorkerPool pool(options);
  RecordingWorker leaving, staying, late;
  leaving.Connect(pool, "leaving");
  staying.Connect(pool, "staying");
  Outcome a, b;
  AttemptLatch ended_a, ended_b;
  EvalTask ta = Task("JOB-1", "analytic", &a), tb = Task("JOB-2", "analytic", &b);
  ended_a.Watch(ta);
  ended_b.Watch(tb);
  pool.Submit(std::move(ta));
  pool.Submit(std::move(tb));
  ASSERT_EQ(leaving.Count(), 1u);
  ASSERT_EQ(staying.Count(), 1u);
  late.Connect(pool, "late");

  pool.OnDrain(leaving.id, DrainOf("JOB-1", 1, true));
  EXPECT_THAT(ended_a.outcomes, ElementsAre("handed back"));
  EXPECT_FALSE(a.result.has_value());
  ASSERT_EQ(late.Count(), 1u);
  EXPECT_EQ(late.received[0], std::make_pair(std::string("JOB-1"), 2));
  pool.OnResult(leaving.id, Result("JOB-1", 1, false));  // the dropped run's answer
  EXPECT_FALSE(a.result.has_value());
  pool.OnResult(late.id, Result("JOB-1", 2, true));
  ASSERT_TRUE(a.result.has_value());
  EXPECT_TRUE(a.result->ok()) << a.result->status();
  EXPECT_EQ(a.worker, "late");

  // Idle in its own view (it names nothing) but sent JOB-2 meanwhile.
  pool.OnDrain(staying.id, DrainOf("", 0, false));
  EXPECT_THAT(ended_b.outcomes, ElementsAre("handed back"));
  ASSERT_EQ(late.Count(), 2u);
  EXPECT_EQ(late.received[1], std::make_pair(std::string("JOB-2"), 2));
  EXPECT_EQ(leaving.Count() + staying.Count(), 2u);
  pool.OnResult(late.id, Result("JOB-2", 2, true));
  ASSERT_TRUE(b.result.has_value());
  EXPECT_TRUE(b.result->ok()) << b.result->status();
}

// ---- Reattach: what a worker holds across a coordinator restart ----------

v1::HeldEvaluation Held(const std::string& id, int attempt, bool finished) {
  v1::HeldEvaluation h;
  h.set_evaluation_id(id);
  h.set_attempt(attempt);
  h.set_content_key("key-" + id);
  h.set_finished(finished);
  return h;
}

// A task of a resumed job whose store row says attempt `attempt` ran on
// `worker`; its assignment carries the content key the worker echoes.
EvalTask ResumedTask(const std::string& id, int attempt, Outcome* out) {
  EvalTask t = Task(id, "analytic", out);
  t.assignment.set_content_key("key-" + id);
  t.prior_attempts = attempt;
  t.reattach = EvalTask::Reattach{attempt, "w", 0, "workers"};
  return t;
}

v1::EvaluationResult KeyedResult(const std::string& id, int attempt, bool ok) {
  v1::EvaluationResult r = Result(id, attempt, ok);
  r.set_content_key("key-" + id);
  return r;
}

// The worker that still runs the dispatch names it on reconnecting: it is
// adopted (nothing is sent again), and its result ends the evaluation.
TEST(WorkerPoolTest, AResumedDispatchIsAdoptedByTheWorkerThatStillRunsIt) {
  WorkerPool pool;
  Outcome out;
  AttemptLatch ended;
  EvalTask task = ResumedTask("JOB-1", 1, &out);
  int reattached_attempt = 0;
  task.on_reattach = [&](const v1::WorkerInfo&, int attempt) { reattached_attempt = attempt; };
  ended.Watch(task);
  pool.Submit(std::move(task));
  EXPECT_EQ(pool.QueuedCount(), 0);  // waiting for its worker, not for any worker

  RecordingWorker other, holder;
  other.Connect(pool, "other");  // idle and offering the model: not sent it
  EXPECT_EQ(other.Count(), 0u);
  holder.held = {Held("JOB-1", 1, false)};
  holder.Connect(pool, "holder");
  EXPECT_EQ(holder.Count(), 0u);
  EXPECT_EQ(reattached_attempt, 1);
  EXPECT_TRUE(Find(pool, "holder")->busy());
  EXPECT_EQ(Find(pool, "holder")->evaluation_id(), "JOB-1");

  pool.OnResult(holder.id, KeyedResult("JOB-1", 1, true));
  ASSERT_TRUE(out.result.has_value());
  EXPECT_TRUE(out.result->ok()) << out.result->status();
  EXPECT_EQ(out.worker, "holder");
  EXPECT_THAT(ended.outcomes, ElementsAre("done"));
  EXPECT_EQ(other.Count() + holder.Count(), 0u);
}

// Only a worker of the credential the dispatch went to may take it over
// after a restart: another credential's worker that claims to hold it (or
// delivers a result for it) is not adopted, and the dispatch is not ended by
// it.
TEST(WorkerPoolTest, AResumedDispatchIsNotTakenOverByAWorkerOfAnotherCredential) {
  WorkerPool pool;
  Outcome out;
  EvalTask task = ResumedTask("JOB-1", 1, &out);
  pool.Submit(std::move(task));
  RecordingWorker impostor;
  impostor.credential = "rogue";
  impostor.held = {Held("JOB-1", 1, false)};
  impostor.Connect(pool, "w");  // the same name as the original worker
  EXPECT_FALSE(out.result.has_value());
  pool.OnResult(impostor.id, KeyedResult("JOB-1", 1, true));
  EXPECT_FALSE(out.result.has_value());
  EXPECT_EQ(Find(pool, "w")->credential(), "rogue");
  // Nor does one of the original name holding nothing release it to be
  // dispatched again (which would count a lost attempt).
  RecordingWorker namesake;
  namesake.credential = "rogue";
  namesake.Connect(pool, "w");
  EXPECT_EQ(namesake.Count(), 0u);

  RecordingWorker genuine;
  genuine.held = {Held("JOB-1", 1, false)};
  genuine.Connect(pool, "w2");
  pool.OnResult(genuine.id, KeyedResult("JOB-1", 1, true));
  ASSERT_TRUE(out.result.has_value());
  EXPECT_EQ(out.worker, "w2");
}

// The worker reconnected (and finished) before the restarted trimd resumed
// the job: the held run is claimed when the task comes, and a held result
// that arrived first completes it at once.
TEST(WorkerPoolTest, AHeldRunOrResultThatCameFirstIsClaimedByItsTask) {
  WorkerPool pool;
  RecordingWorker running, finished;
  running.held = {Held("JOB-1", 1, false)};
  running.Connect(pool, "running");
  finished.held = {Held("JOB-2", 2, true)};
  finished.Connect(pool, "finished");
  pool.OnResult(finished.id, KeyedResult("JOB-2", 2, true));

  Outcome a, b, c;
  pool.Submit(ResumedTask("JOB-1", 1, &a));
  pool.Submit(ResumedTask("JOB-2", 2, &b));
  ASSERT_TRUE(b.result.has_value());  // the kept result
  EXPECT_TRUE(b.result->ok()) << b.result->status();
  EXPECT_EQ(b.worker, "finished");
  EXPECT_FALSE(a.result.has_value());
  // Busy with JOB-1 all along: JOB-3 goes to the other worker.
  pool.Submit(Task("JOB-3", "analytic", &c));
  EXPECT_EQ(running.Count(), 0u);
  EXPECT_EQ(finished.Count(), 1u);
  pool.OnResult(running.id, KeyedResult("JOB-1", 1, true));
  ASSERT_TRUE(a.result.has_value());
  EXPECT_EQ(a.worker, "running");
}

// A dispatch whose worker does not come back within the grace period is
// dispatched again (the lost dispatch counts as an attempt); a held run no
// task claims within it is cancelled on its worker, which then takes work.
TEST(WorkerPoolTest, AfterTheGraceUnreportedDispatchesGoAgainAndUnclaimedRunsAreCancelled) {
  WorkerPoolOptions options;
  options.monitor_period = std::chrono::milliseconds(10);
  options.reattach_grace = std::chrono::milliseconds(200);
  WorkerPool pool(options);
  RecordingWorker stale;
  stale.held = {Held("OLD-9", 3, false)};  // of a job that has ended
  stale.Connect(pool, "stale");
  Outcome out;
  AttemptLatch ended;
  EvalTask task = ResumedTask("JOB-1", 1, &out);
  ended.Watch(task);
  pool.Submit(std::move(task));
  EXPECT_EQ(stale.Count(), 0u);
  ASSERT_TRUE(ended.WaitFor(1));
  EXPECT_EQ(ended.outcomes[0], "lost");
  {
    std::unique_lock lock(stale.mu);
    ASSERT_TRUE(
        stale.cv.wait_for(lock, std::chrono::seconds(30), [&] { return !stale.received.empty(); }));
    EXPECT_EQ(stale.received[0], std::make_pair(std::string("JOB-1"), 2));
    EXPECT_THAT(stale.cancelled, ElementsAre(std::make_pair(std::string("OLD-9"), 3)));
  }
  pool.OnResult(stale.id, KeyedResult("JOB-1", 2, true));
  ASSERT_TRUE(out.result.has_value());
  EXPECT_TRUE(out.result->ok()) << out.result->status();
  EXPECT_THAT(ended.outcomes, ElementsAre("lost", "done"));
}

// The worker the store names comes back without the dispatch (a restarted
// worker process; a restarted trimd's new local worker of the same name): it
// is dispatched again at once, not after the grace period.
TEST(WorkerPoolTest, AResumedDispatchWhoseWorkerCameBackWithoutItGoesAgainAtOnce) {
  WorkerPool pool;  // the default grace: a minute
  Outcome out;
  AttemptLatch ended;
  EvalTask task = ResumedTask("JOB-1", 1, &out);  // sent to "w"
  ended.Watch(task);
  pool.Submit(std::move(task));
  RecordingWorker w;
  w.Connect(pool, "w");
  EXPECT_THAT(ended.outcomes, ElementsAre("lost"));
  ASSERT_EQ(w.Count(), 1u);
  EXPECT_EQ(w.received[0], std::make_pair(std::string("JOB-1"), 2));
  pool.OnResult(w.id, KeyedResult("JOB-1", 2, true));
  ASSERT_TRUE(out.result.has_value());
  EXPECT_TRUE(out.result->ok()) << out.result->status();
}

// A worker whose stream dropped mid-run is lost and the evaluation goes to
// another worker; when the first delivers on reconnecting, its answer ends
// the evaluation and the second dispatch is cancelled.
TEST(WorkerPoolTest, AnEarlierDispatchsResultEndsAnEvaluationDispatchedAgain) {
  WorkerPool pool;
  RecordingWorker first, second;
  first.Connect(pool, "first");
  Outcome out;
  AttemptLatch ended;
  EvalTask task = Task("JOB-1", "analytic", &out);
  task.assignment.set_content_key("key-JOB-1");
  ended.Watch(task);
  pool.Submit(std::move(task));
  ASSERT_EQ(first.Count(), 1u);
  pool.Unregister(first.id);  // its stream ended
  second.Connect(pool, "second");
  ASSERT_EQ(second.Count(), 1u);
  EXPECT_EQ(second.received[0].second, 2);

  RecordingWorker back;
  back.held = {Held("JOB-1", 1, true)};
  back.Connect(pool, "first");
  pool.OnResult(back.id, KeyedResult("JOB-1", 1, true));
  ASSERT_TRUE(out.result.has_value());
  EXPECT_TRUE(out.result->ok()) << out.result->status();
  EXPECT_EQ(out.worker, "first");
  EXPECT_THAT(second.cancelled, ElementsAre(std::make_pair(std::string("JOB-1"), 2)));
  EXPECT_THAT(ended.outcomes, ElementsAre("lost", "cancelled", "done"));
  EXPECT_FALSE(Find(pool, "second")->busy());
}

// A dispatch's assignment and callback come before what a later decision
// about it causes, also when that decision is taken on another thread while
// the dispatch's callback is still running (a store write): here a worker
// reconnecting after a trimd restart delivers the result of the evaluation
// just dispatched to another idle worker. That worker must get the
// assignment before its cancellation (or it runs the evaluation again), and
// the evaluation's record must end done, not dispatched.
TEST(WorkerPoolTest, ADispatchIsRecordedAndSentBeforeAnotherThreadEndsIt) {
  WorkerPool pool;
  std::mutex mu;
  std::condition_variable cv;
  bool in_on_dispatch = false, released = false;
  std::vector<std::string> events;  // callbacks and messages, in order
  auto record = [&](const std::string& event) {
    std::lock_guard lock(mu);
    events.push_back(event);
    cv.notify_all();
  };

  v1::WorkerHello idle;
  idle.set_name("idle");
  idle.add_models("analytic");
  (*idle.mutable_model_revisions())["analytic"] = core::kAnalyticModelRevision;
  pool.Register(
      idle, "peer",
      [&](const v1::CoordinatorMessage& m) {
        if (m.has_assignment()) record("idle: assignment " + m.assignment().evaluation_id());
        if (m.has_cancellation()) record("idle: cancellation " + m.cancellation().evaluation_id());
        return true;
      },
      [] {}, "workers");

  Outcome out;
  EvalTask task = Task("JOB-1", "analytic", &out);
  task.assignment.set_content_key("key-JOB-1");
  task.on_dispatch = [&](const v1::WorkerInfo& w, int attempt) {
    std::unique_lock lock(mu);
    in_on_dispatch = true;
    cv.notify_all();
    // Bounded: the old order (the other thread's callbacks inline) does not
    // wait for this one, so it never needs the timeout.
    cv.wait_for(lock, std::chrono::seconds(30), [&] { return released; });
    events.push_back("dispatched to " + w.name() + " attempt " + std::to_string(attempt));
  };
  task.on_attempt = [&](const AttemptEnd& end) {
    record("attempt " + end.outcome + " on " + end.worker.name());
  };
  const auto done = std::move(task.on_done);
  task.on_done = [&, done](absl::StatusOr<v1::EvaluationResult> r, const v1::WorkerInfo& w) {
    record("done by " + w.name());
    done(std::move(r), w);
  };
  std::thread submitter([&] { pool.Submit(std::move(task)); });
  bool entered;
  {
    std::unique_lock lock(mu);
    entered = cv.wait_for(lock, std::chrono::seconds(30), [&] { return in_on_dispatch; });
  }

  // Meanwhile: the worker it ran on before the restart delivers it, and the
  // pool cancels the new dispatch (sent with the pool's lock held).
  RecordingWorker back;
  back.held = {Held("JOB-1", 1, true)};
  std::thread deliverer([&] {
    back.Connect(pool, "back");
    pool.OnResult(back.id, KeyedResult("JOB-1", 1, true));
  });
  bool cancelled;
  {
    std::unique_lock lock(mu);
    cancelled = cv.wait_for(lock, std::chrono::seconds(30), [&] {
      return std::count(events.begin(), events.end(), "idle: cancellation JOB-1") > 0;
    });
    released = true;
  }
  cv.notify_all();
  submitter.join();
  deliverer.join();
  ASSERT_TRUE(entered);
  ASSERT_TRUE(cancelled);

  std::lock_guard lock(mu);
  EXPECT_THAT(events, ElementsAre("idle: assignment JOB-1", "idle: cancellation JOB-1",
                                  "dispatched to idle attempt 1", "attempt cancelled on idle",
                                  "attempt done on back", "done by back"));
  ASSERT_TRUE(out.result.has_value());
  EXPECT_TRUE(out.result->ok()) << out.result->status();
  EXPECT_EQ(out.worker, "back");
}

// A callback that calls into the pool (a joined evaluation whose leader
// failed dispatches itself from its on_done) does not wait for its own
// batch: that runs after the current one, before the outer call returns.
TEST(WorkerPoolTest, ACallbackMaySubmitAndItsCallbacksRunBeforeTheCallReturns) {
  WorkerPool pool;
  RecordingWorker w;
  w.Connect(pool, "w");
  std::vector<std::string> events;
  Outcome first, second;
  EvalTask next = Task("JOB-2", "analytic", &second);
  next.on_dispatch = [&](const v1::WorkerInfo& info, int attempt) {
    events.push_back("JOB-2 dispatched to " + info.name() + " attempt " + std::to_string(attempt));
  };
  EvalTask task = Task("JOB-1", "analytic", &first);
  const auto done = std::move(task.on_done);
  task.on_done = [&, done](absl::StatusOr<v1::EvaluationResult> r, const v1::WorkerInfo& info) {
    done(std::move(r), info);
    events.push_back("JOB-1 done");
    pool.Submit(std::move(next));
    events.push_back("JOB-2 submitted");
  };
  pool.Submit(std::move(task));
  ASSERT_EQ(w.Count(), 1u);
  pool.OnResult(w.id, Result("JOB-1", 1, true));
  EXPECT_THAT(events,
              ElementsAre("JOB-1 done", "JOB-2 submitted", "JOB-2 dispatched to w attempt 1"));
  ASSERT_EQ(w.Count(), 2u);
  EXPECT_EQ(w.received[1].first, "JOB-2");
  pool.OnResult(w.id, Result("JOB-2", 1, true));
  ASSERT_TRUE(second.result.has_value());
  EXPECT_TRUE(second.result->ok()) << second.result->status();
}

// A lost dispatch's attempt says how its worker's process ended (trimd's
// local workers: the supervisor's exit report), whether the exit is seen
// after the stream ended (the attempt is reported again) or before.
TEST(WorkerPoolTest, ALostDispatchNamesHowItsWorkerExitedInEitherOrder) {
  WorkerPool pool;
  for (const bool exit_first : {false, true}) {
    const std::string name = exit_first ? "local-2" : "local-1";
    RecordingWorker w;
    w.Connect(pool, name);
    Outcome out;
    std::vector<std::string> messages;
    EvalTask task = Task("JOB-" + name, "analytic", &out);
    task.on_attempt = [&](const AttemptEnd& end) { messages.push_back(end.message); };
    pool.Submit(std::move(task));
    ASSERT_EQ(w.Count(), 1u);
    const std::string how = name + " (pid 7) killed by signal 9 (Killed)";
    if (exit_first) pool.OnWorkerExited(name, how);
    pool.Unregister(w.id);
    if (!exit_first) pool.OnWorkerExited(name, how);
    ASSERT_FALSE(messages.empty());
    EXPECT_EQ(messages.back(), "worker stream ended; worker " + how);
    EXPECT_EQ(messages.size(), exit_first ? 1u : 2u);
    RecordingWorker other;
    other.Connect(pool, "other-" + name);  // finishes it, so that nothing outlives the test
    pool.OnResult(other.id, Result("JOB-" + name, 2, true));
    ASSERT_TRUE(out.result.has_value());
    pool.Unregister(other.id);  // it goes out of scope
  }
}

TEST(WorkerPoolTest, BuiltInRevisionsAreNumberedFromOneAndUnknownNamesHaveNone) {
  EXPECT_GE(core::BuiltinModelRevision("actuator"), 1);
  EXPECT_GE(core::BuiltinModelRevision("unsteady"), 1);
  EXPECT_GE(core::BuiltinModelRevision("analytic"), 1);
  EXPECT_EQ(core::BuiltinModelRevision("external"), 0);
  EXPECT_EQ(core::BuiltinModelRevision("external:cfd"), 0);
  EXPECT_EQ(core::BuiltinModelRevision(""), 0);
}

}  // namespace
}  // namespace rotortrim::server
