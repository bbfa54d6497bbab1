// The job manager's orchestration in one process, in milliseconds: a real
// store (a SQLite file), a real worker pool and scripted workers that answer
// assignments from a thread of their own with a linear stand-in model. What
// is tested is what the job manager decides: reuse, joining an evaluation in
// flight, cancellation, replay after a restart, ownership records.
#include "server/rpc/job_manager.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <condition_variable>
#include <deque>
#include <filesystem>
#include <mutex>
#include <thread>

#include "core/model_catalogue.h"
#include "server/log/event_log.h"
#include "server/rpc/worker_pool.h"
#include "server/store/evaluation_store.h"
#include "tests/integration/small_case.h"

namespace rotortrim::server {
namespace {

// The stand-in model (for the model "analytic", which the pool sends to
// workers offering it at its revision): linear in the controls, so Newton
// converges in one step. CFY = 1e-3 θ0, CMX = 1e-4 θ1s, CMZ = 1e-4 θ1c (deg).
v1::Loads LinearLoads(const v1::Assignment& a) {
  v1::Loads l;
  for (const v1::ControlValue& c : a.controls()) {
    if (c.name() == "main.theta0") l.set_cfy(1e-3 * c.value_deg());
    if (c.name() == "main.theta1s") l.set_cmx(1e-4 * c.value_deg());
    if (c.name() == "main.theta1c") l.set_cmz(1e-4 * c.value_deg());
  }
  return l;
}

// A worker connected to the pool in-process. It answers each assignment
// from its own thread, unless held: then assignments wait until Release. It
// answers at most `answer_limit` of them (-1: all); later ones stay unanswered.
class ScriptedWorker {
 public:
  ScriptedWorker(WorkerPool* pool, const std::string& name, bool held = false,
                 int answer_limit = -1, std::string rotor = "main")
      : pool_(pool), held_(held), answer_limit_(answer_limit), rotor_(std::move(rotor)) {
    v1::WorkerHello hello;
    hello.set_name(name);
    hello.set_ranks(1);
    hello.add_models("analytic");
    (*hello.mutable_model_revisions())["analytic"] = core::kAnalyticModelRevision;
    thread_ = std::thread([this] { Loop(); });
    id_ = pool_->Register(
        hello, "in-process",
        [this](const v1::CoordinatorMessage& m) {
          std::lock_guard lock(mu_);
          if (m.has_assignment()) {
            inbox_.push_back(m.assignment());
            ++received_;
          }
          if (m.has_cancellation()) cancelled_.push_back(m.cancellation().evaluation_id());
          cv_.notify_all();
          return true;
        },
        [] {}, "workers");
  }
  ~ScriptedWorker() {
    {
      std::lock_guard lock(mu_);
      stop_ = true;
      held_ = false;
    }
    cv_.notify_all();
    thread_.join();
    pool_->Unregister(id_);
  }
  void Release() {
    std::lock_guard lock(mu_);
    held_ = false;
    cv_.notify_all();
  }
  // Blocks until `n` assignments have been received in all.
  void WaitReceived(int n) {
    std::unique_lock lock(mu_);
    cv_.wait(lock, [&] { return received_ >= n; });
  }
  void WaitCancelled(size_t n) {
    std::unique_lock lock(mu_);
    cv_.wait(lock, [&] { return cancelled_.size() >= n; });
  }
  int received() {
    std::lock_guard lock(mu_);
    return received_;
  }
  int answered() {
    std::lock_guard lock(mu_);
    return answered_;
  }

 private:
  void Loop() {
    std::unique_lock lock(mu_);
    while (true) {
      cv_.wait(lock,
               [&] { return stop_ || (!held_ && !inbox_.empty() && answered_ != answer_limit_); });
      if (stop_) return;
      ++answered_;
      const v1::Assignment a = inbox_.front();
      inbox_.pop_front();
      lock.unlock();
      v1::EvaluationResult r;
      r.set_evaluation_id(a.evaluation_id());
      r.set_attempt(a.attempt());
      r.set_content_key(a.content_key());
      r.set_ok(true);
      *r.mutable_loads() = LinearLoads(a);
      v1::RotorLoads* rl = r.add_rotor_loads();
      rl->set_rotor(rotor_);
      *rl->mutable_loads() = r.loads();
      pool_->OnResult(id_, r);
      lock.lock();
    }
  }

  WorkerPool* pool_;
  int64_t id_ = 0;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<v1::Assignment> inbox_;
  std::vector<std::string> cancelled_;
  int received_ = 0;
  int answered_ = 0;
  bool held_;
  const int answer_limit_;
  const std::string rotor_;  // the rotor its results name
  bool stop_ = false;
  std::thread thread_;
};

double ControlDeg(const v1::Job& job, const std::string& name) {
  for (const v1::ControlValue& c : job.controls()) {
    if (c.name() == name) return c.value_deg();
  }
  ADD_FAILURE() << "no control " << name;
  return 0;
}

v1::TrimRequest Request(double cfy_target) {
  v1::TrimRequest req;
  testing::FillSmallCase(req.mutable_case_(), "linear", 0.2);
  for (const char* name : {"main.theta0", "main.theta1c", "main.theta1s"}) {
    v1::ControlSpec* s = req.add_controls();
    s->set_name(name);
    s->set_init_deg(1.0);
  }
  for (auto [load, value] : {std::pair{"CFY", cfy_target}, {"CMX", 0.0}, {"CMZ", 0.0}}) {
    v1::Target* t = req.add_targets();
    t->set_load(load);
    t->set_value(value);
  }
  req.mutable_tolerance()->set_force(1e-9);
  req.mutable_tolerance()->set_moment(1e-10);
  req.add_layers()->set_model("analytic");
  return req;
}

class JobManagerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/rotortrim-jm-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    OpenStore();
  }
  void TearDown() override {
    jobs_.reset();
    pool_.reset();
    store_.reset();
    std::filesystem::remove_all(dir_);
  }
  void OpenStore() {
    auto s = store::EvaluationStore::Open(dir_ + "/store.sqlite");
    ASSERT_TRUE(s.ok()) << s.status();
    store_ = std::move(*s);
    store_->EnableGroupCommit();
    ConfigureLog({LogLevel::kError});
    pool_ = std::make_unique<WorkerPool>();
    jobs_ = std::make_unique<JobManager>(store_.get(), pool_.get());
  }
  // Blocks until job `id` has ended; returns it as it ended.
  v1::Job WaitEnded(const std::string& id) {
    EXPECT_TRUE(jobs_
                    ->Watch(
                        id, [](const v1::JobEvent&) { return true; }, [] { return false; },
                        /*summary_only=*/true)
                    .ok());
    absl::StatusOr<v1::Job> job = jobs_->Get(id);
    EXPECT_TRUE(job.ok()) << job.status();
    return job.ok() ? *job : v1::Job{};
  }
  std::string Submit(const v1::TrimRequest& req, const std::string& owner = "") {
    absl::StatusOr<std::string> id = jobs_->Submit(req, owner);
    EXPECT_TRUE(id.ok()) << id.status();
    return id.ok() ? *id : "";
  }

  std::string dir_;
  std::unique_ptr<store::EvaluationStore> store_;
  std::unique_ptr<WorkerPool> pool_;
  std::unique_ptr<JobManager> jobs_;
};

TEST_F(JobManagerTest, AJobConvergesAndTheSameJobAgainIsServedFromTheStore) {
  ScriptedWorker worker(pool_.get(), "w1");
  const v1::Job first = WaitEnded(Submit(Request(0.006)));
  ASSERT_EQ(first.status(), v1::JOB_STATUS_CONVERGED) << first.message();
  EXPECT_EQ(first.cache_hits(), 0);
  EXPECT_NEAR(ControlDeg(first, "main.theta0"), 6.0, 1e-6);
  const int computed = worker.received();
  EXPECT_EQ(computed, first.evaluations());

  const v1::Job again = WaitEnded(Submit(Request(0.006)));
  ASSERT_EQ(again.status(), v1::JOB_STATUS_CONVERGED);
  EXPECT_EQ(again.evaluations(), first.evaluations());
  EXPECT_EQ(again.cache_hits(), again.evaluations());
  EXPECT_EQ(worker.received(), computed);  // nothing sent

  v1::TrimRequest fresh = Request(0.006);
  fresh.set_no_reuse(true);
  const v1::Job recomputed = WaitEnded(Submit(fresh));
  EXPECT_EQ(recomputed.cache_hits(), 0);
  EXPECT_EQ(worker.received(), 2 * computed);
}

// Two identical jobs at once: the second joins the first's evaluations in
// flight instead of computing them again.
TEST_F(JobManagerTest, TwoIdenticalJobsAtOnceComputeEachEvaluationOnce) {
  ScriptedWorker worker(pool_.get(), "w1", /*held=*/true);
  const std::string a = Submit(Request(0.004));
  worker.WaitReceived(1);  // a's first evaluation is out
  const std::string b = Submit(Request(0.004));
  worker.Release();
  const v1::Job ja = WaitEnded(a), jb = WaitEnded(b);
  ASSERT_EQ(ja.status(), v1::JOB_STATUS_CONVERGED) << ja.message();
  ASSERT_EQ(jb.status(), v1::JOB_STATUS_CONVERGED) << jb.message();
  // Each point computed once: whichever job asks first computes it, the
  // other joins it (they run side by side once the worker answers).
  EXPECT_EQ(ja.evaluations(), jb.evaluations());
  EXPECT_EQ(worker.received(), ja.evaluations());
  EXPECT_EQ(ja.cache_hits() + jb.cache_hits(), ja.evaluations());
  EXPECT_EQ(ControlDeg(ja, "main.theta0"), ControlDeg(jb, "main.theta0"));
}

TEST_F(JobManagerTest, CancelEndsTheJobAndCancelsItsEvaluationOnTheWorker) {
  ScriptedWorker worker(pool_.get(), "w1", /*held=*/true);
  const std::string id = Submit(Request(0.006));
  worker.WaitReceived(1);
  absl::StatusOr<v1::Job> cancelled = jobs_->Cancel(id);
  ASSERT_TRUE(cancelled.ok()) << cancelled.status();
  worker.WaitCancelled(1);
  EXPECT_EQ(WaitEnded(id).status(), v1::JOB_STATUS_CANCELLED);
  absl::StatusOr<v1::Job> stored = store_->GetJob(id);
  ASSERT_TRUE(stored.ok());
  EXPECT_EQ(stored->status(), v1::JOB_STATUS_CANCELLED);
}

// A job stopped with its coordinator is resumed by the next one from the
// store: its finished evaluations are replayed, not computed again, and it
// converges to the answer.
TEST_F(JobManagerTest, AResumedJobReplaysItsFinishedEvaluations) {
  constexpr int kFinishedBefore = 3;
  std::string id;
  {
    ScriptedWorker worker(pool_.get(), "w1", /*held=*/false, kFinishedBefore);
    id = Submit(Request(0.007));
    worker.WaitReceived(kFinishedBefore + 1);  // three answered, the fourth out
    store_->Flush();
    jobs_->Shutdown();  // the coordinator stops: the job stays running in the store
    jobs_.reset();
    pool_->Shutdown();
  }
  jobs_.reset();
  pool_.reset();
  store_.reset();
  OpenStore();
  ScriptedWorker worker(pool_.get(), "w1");  // back, without the fourth
  ASSERT_TRUE(jobs_->ResumeUnfinished().ok());
  const v1::Job resumed = WaitEnded(id);
  ASSERT_EQ(resumed.status(), v1::JOB_STATUS_CONVERGED) << resumed.message();
  EXPECT_NEAR(ControlDeg(resumed, "main.theta0"), 7.0, 1e-6);
  EXPECT_EQ(worker.received(), resumed.evaluations() - kFinishedBefore);
}

// A result naming a rotor the case does not have (a bad worker; here with a
// NUL byte, which once wedged the store's writer) fails the evaluation with
// the reason and is not stored as a result; the store stays writable and the
// next job converges.
TEST_F(JobManagerTest, AResultForARotorTheCaseDoesNotHaveFailsAndTheStoreGoesOn) {
  {
    ScriptedWorker bad(pool_.get(), "bad", false, -1, std::string("ma\0in", 5));
    const v1::Job failed = WaitEnded(Submit(Request(0.006)));
    EXPECT_EQ(failed.status(), v1::JOB_STATUS_FAILED);
    EXPECT_NE(failed.message().find("worker bad returned loads of rotor 'ma\\x00in', which the "
                                    "case does not have"),
              std::string::npos)
        << failed.message();
  }
  EXPECT_TRUE(store_->WriteError().ok()) << store_->WriteError();
  ScriptedWorker good(pool_.get(), "good");
  EXPECT_EQ(WaitEnded(Submit(Request(0.005))).status(), v1::JOB_STATUS_CONVERGED);
  EXPECT_TRUE(store_->WriteError().ok());
}

// A resumed job does not replay its own evaluations that were invalidated
// meanwhile: they are computed again.
TEST_F(JobManagerTest, AResumedJobComputesItsInvalidatedEvaluationsAgain) {
  constexpr int kFinishedBefore = 3;
  std::string id;
  {
    ScriptedWorker worker(pool_.get(), "w1", /*held=*/false, kFinishedBefore);
    id = Submit(Request(0.007));
    worker.WaitReceived(kFinishedBefore + 1);
    store_->Flush();
    jobs_->Shutdown();
    jobs_.reset();
    pool_->Shutdown();
  }
  jobs_.reset();
  pool_.reset();
  store_.reset();
  OpenStore();
  store::InvalidateFilter f;
  f.job_id = id;
  ASSERT_EQ(store_->Invalidate(f)->invalidated, kFinishedBefore);
  ScriptedWorker worker(pool_.get(), "w1");
  ASSERT_TRUE(jobs_->ResumeUnfinished().ok());
  const v1::Job resumed = WaitEnded(id);
  ASSERT_EQ(resumed.status(), v1::JOB_STATUS_CONVERGED) << resumed.message();
  EXPECT_EQ(worker.received(), resumed.evaluations());  // none replayed
}

TEST_F(JobManagerTest, AJobRecordsItsOwnerAndItsEvaluationsTheWorkersCredential) {
  ScriptedWorker worker(pool_.get(), "w1");
  const std::string id = Submit(Request(0.006), "alice");
  ASSERT_EQ(WaitEnded(id).owner(), "alice");
  store_->Flush();
  absl::StatusOr<v1::Job> stored = store_->GetJob(id);
  ASSERT_TRUE(stored.ok());
  EXPECT_EQ(stored->owner(), "alice");
  store::EvaluationFilter f;
  f.job_id = id;
  auto rows = store_->QueryEvaluations(f, 100, "");
  ASSERT_TRUE(rows.ok()) << rows.status();
  ASSERT_FALSE(rows->evaluations.empty());
  for (const v1::Evaluation& e : rows->evaluations) EXPECT_EQ(e.worker_credential(), "workers");
}

}  // namespace
}  // namespace rotortrim::server
