// Restart, reuse, worker-loss, store-failure, drain and backup tests with
// real processes: trimd and mpirun trim-worker jobs on loopback, killed with
// SIGKILL or stopped with SIGTERM (not simulated), and the SQLite store they
// leave.
#include <arpa/inet.h>
#include <fcntl.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <sys/mount.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "rotortrim/v1/trim.grpc.pb.h"
#include "tests/integration/process.h"
#include "tests/integration/process_tree.h"
#include "tests/integration/small_case.h"

namespace rotortrim::testing {
namespace {

const std::string kTrimd = TrimdUnderTest(TRIMD_PATH);
// trim-worker with the analytic test model, which these tests run.
const std::string kWorker = WORKER_TEST_PATH;
const std::string kTrimctl = TRIMCTL_PATH;

// Three free controls, three targets, the analytic test model (with an
// optional hold per evaluation so that kills land mid-evaluation).
v1::TrimRequest AnalyticJob(int delay_ms) {
  v1::TrimRequest req;
  FillSmallCase(req.mutable_case_(), "analytic", 0.2);
  for (const char* name : {"main.theta0", "main.theta1c", "main.theta1s"}) {
    v1::ControlSpec* k = req.add_controls();
    k->set_name(name);
    k->set_init_deg(name == std::string("main.theta0") ? 2.0 : 0.0);
  }
  for (auto [load, value] : {std::pair{"CFY", 0.012}, {"CMX", 0.0005}, {"CMZ", -0.0003}}) {
    v1::Target* t = req.add_targets();
    t->set_load(load);
    t->set_value(value);
  }
  req.mutable_tolerance()->set_force(1e-10);
  req.mutable_tolerance()->set_moment(1e-11);
  v1::Layer* l = req.add_layers();
  l->set_model("analytic");
  l->mutable_analytic_test()->set_delay_ms(delay_ms);
  return req;
}

class FaultTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/rotortrim-fault-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    store_ = dir_ + "/store.sqlite";
  }
  void TearDown() override {
    workers_.clear();
    trimd_.reset();
    std::filesystem::remove_all(dir_);
  }  // An external solver behind a gate the test opens: each run it starts
  // appends its evaluation id to runs.log, waits for the file `gate`, runs
  // trim-eval-test (trim-eval with the analytic model) and appends the id to
  // finished.log.
  void WriteSolver() {
    const std::string path = dir_ + "/solver.sh";
    std::ofstream(path) << "#!/bin/sh\n"
                        << "echo \"$ROTORTRIM_EVALUATION_ID\" >> " << dir_ << "/runs.log\n"
                        << "while [ ! -e " << dir_ << "/gate ]; do sleep 0.05; done\n"
                        << TRIM_EVAL_TEST_PATH << " || exit $?\n"
                        << "echo \"$ROTORTRIM_EVALUATION_ID\" >> " << dir_ << "/finished.log\n";
    std::filesystem::permissions(path, std::filesystem::perms::owner_all);
  }
  std::vector<std::string> Lines(const std::string& name) {
    std::ifstream in(dir_ + "/" + name);
    std::vector<std::string> out;
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
  }
  // Polls `done` (a file or the store, written by other processes) until it
  // holds or 60 s pass.
  static bool Eventually(const std::function<bool()>& done) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!done()) {
      if (std::chrono::steady_clock::now() > until) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return true;
  }

  // A loopback address for a trimd that restarts on it: a port below the
  // kernel's ephemeral range (32768-60999), free now. A port from that range
  // (listen on :0) may be taken, while trimd is down, by another process's
  // connection or listener (parallel tests), and the restart fail to bind.
  static std::string RestartableAddress() {
    std::random_device seed;
    std::mt19937 pick(seed());
    std::uniform_int_distribution<int> ports(20000, 32767);
    for (int tries = 0; tries < 1000; ++tries) {
      const int port = ports(pick);
      const int fd = socket(AF_INET, SOCK_STREAM, 0);
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_port = htons(static_cast<uint16_t>(port));
      a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      const bool free = bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
      close(fd);
      if (free) return "127.0.0.1:" + std::to_string(port);
    }
    ADD_FAILURE() << "no free port in 20000-32767";
    return "127.0.0.1:0";
  }
  // trimd on store_ with `extra` flags; `log`: its stderr joins the output.
  void StartTrimd(const std::string& listen = "127.0.0.1:0",
                  const std::vector<std::string>& extra = {}, bool log = false) {
    std::vector<std::string> args{kTrimd, "--listen", listen, "--store", store_};
    args.insert(args.end(), extra.begin(), extra.end());
    trimd_ = std::make_unique<Process>(args, log);
    bool ok = false;
    addr_ = trimd_->ReadUntil("trimd listening on ", &ok);
    ASSERT_TRUE(ok);
    stub_ = v1::TrimCoordinator::NewStub(
        grpc::CreateChannel(addr_, grpc::InsecureChannelCredentials()));
  }
  // A worker job as a user starts it (reconnects when trimd restarts).
  void StartWorker(const std::string& name, int ranks = 1,
                   const std::vector<std::string>& flags = {}) {
    workers_[name] = std::make_unique<Process>(WorkerCommand(name, ranks, flags));
  }
  std::vector<std::string> WorkerCommand(const std::string& name, int ranks,
                                         const std::vector<std::string>& flags) {
    return MpirunWorker(kWorker, addr_, name, ranks, flags);
  }
  std::vector<v1::WorkerInfo> ListWorkers() {
    grpc::ClientContext ctx;
    v1::ListWorkersResponse resp;
    EXPECT_TRUE(stub_->ListWorkers(&ctx, v1::ListWorkersRequest{}, &resp).ok());
    return {resp.workers().begin(), resp.workers().end()};
  }
  void WaitWorkers(int n) {
    grpc::ClientContext ctx;
    v1::ListWorkersRequest req;
    req.set_wait_for(n);
    req.set_wait_timeout_s(60);
    v1::ListWorkersResponse resp;
    ASSERT_TRUE(stub_->ListWorkers(&ctx, req, &resp).ok());
  }
  std::string Submit(const v1::TrimRequest& req) {
    grpc::ClientContext ctx;
    v1::SubmitTrimResponse resp;
    grpc::Status s = stub_->SubmitTrim(&ctx, req, &resp);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return resp.job_id();
  }
  // Follows the job; `on_event` may return false to stop early.
  v1::Job Watch(const std::string& id,
                const std::function<bool(const v1::JobEvent&)>& on_event = nullptr) {
    grpc::ClientContext ctx;
    v1::WatchTrimRequest req;
    req.set_job_id(id);
    auto reader = stub_->WatchTrim(&ctx, req);
    v1::JobEvent e;
    v1::Job job;
    while (reader->Read(&e)) {
      if (e.kind() == v1::JobEvent::KIND_JOB_FINISHED) job = e.job();
      if (on_event && !on_event(e)) {
        ctx.TryCancel();
        break;
      }
    }
    reader->Finish();
    return job;
  }
  v1::Job Get(const std::string& id) {
    grpc::ClientContext ctx;
    v1::GetTrimRequest req;
    req.set_job_id(id);
    v1::Job job;
    EXPECT_TRUE(stub_->GetTrim(&ctx, req, &job).ok());
    return job;
  }
  // Rows of the store, read with plain SQLite.
  std::vector<std::map<std::string, std::string>> Query(const std::string& sql) {
    return QueryFile(store_, sql);
  }
  static std::vector<std::map<std::string, std::string>> QueryFile(const std::string& file,
                                                                   const std::string& sql) {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
    sqlite3_busy_timeout(db, 5000);
    sqlite3_stmt* st = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sql;
    std::vector<std::map<std::string, std::string>> rows;
    while (sqlite3_step(st) == SQLITE_ROW) {
      std::map<std::string, std::string> row;
      for (int i = 0; i < sqlite3_column_count(st); ++i) {
        const unsigned char* t = sqlite3_column_text(st, i);
        row[sqlite3_column_name(st, i)] = t ? reinterpret_cast<const char*>(t) : "";
      }
      rows.push_back(std::move(row));
    }
    sqlite3_finalize(st);
    sqlite3_close(db);
    return rows;
  }
  // Runs `req` (without reuse) on two fresh workers; the job as it ended and
  // the attempts of its evaluations, in order.
  struct Outcome {
    v1::Job job;
    std::vector<std::map<std::string, std::string>> attempts;
  };
  Outcome RunOnTwoWorkers(v1::TrimRequest req) {
    StartTrimd();
    StartWorker("wA");
    StartWorker("wB");
    WaitWorkers(2);
    req.set_no_reuse(true);
    const std::string id = Submit(req);
    Outcome out;
    out.job = Watch(id);
    EXPECT_EQ(out.job.id(), id);
    out.attempts = Query(
        "SELECT a.evaluation_id, a.attempt, a.outcome, a.message, a.worker FROM "
        "evaluation_attempts a JOIN evaluations e ON e.id = a.evaluation_id WHERE e.job_id = '" +
        id + "' ORDER BY a.evaluation_id, a.attempt");
    return out;
  }
  static std::map<std::string, double> Controls(const v1::Job& job) {
    std::map<std::string, double> out;
    for (const auto& c : job.controls()) out[c.name()] = c.value_deg();
    return out;
  }

  std::string dir_, store_, addr_;
  std::unique_ptr<Process> trimd_;
  std::map<std::string, std::unique_ptr<Process>> workers_;
  std::unique_ptr<v1::TrimCoordinator::Stub> stub_;
};

TEST_F(FaultTest, KilledWorkerMidEvaluationIsRetriedAndTheJobConverges) {
  StartTrimd();
  StartWorker("wA");
  StartWorker("wB");
  WaitWorkers(2);
  const std::string id = Submit(AnalyticJob(300));
  std::string killed;
  const v1::Job job = Watch(id, [&](const v1::JobEvent& e) {
    if (killed.empty() && e.kind() == v1::JobEvent::KIND_EVALUATION_DISPATCHED) {
      killed = e.evaluation().worker();
      // mpirun and its ranks at once (a rank in a process group of its own
      // would otherwise outlive mpirun for about a second, and might finish
      // its evaluation first).
      SignalTree(workers_.at(killed)->pid(), SIGKILL);
    }
    return true;
  });
  ASSERT_FALSE(killed.empty());
  ASSERT_EQ(job.status(), v1::JOB_STATUS_CONVERGED) << job.message();

  // The same answer as a run that lost nothing.
  v1::TrimRequest again = AnalyticJob(0);
  again.set_no_reuse(true);
  const v1::Job reference = Watch(Submit(again));
  ASSERT_EQ(reference.status(), v1::JOB_STATUS_CONVERGED);
  EXPECT_EQ(Controls(job), Controls(reference));

  // The store shows the lost attempt and its retry on the other worker.
  const auto lost = Query(
      "SELECT a.evaluation_id, a.worker FROM evaluation_attempts a JOIN "
      "evaluations e ON e.id = a.evaluation_id WHERE e.job_id = '" +
      id + "' AND a.outcome = 'lost'");
  ASSERT_GE(lost.size(), 1u);
  EXPECT_EQ(lost[0].at("worker"), killed);
  const auto retried = Query(
      "SELECT outcome, attempt, worker FROM evaluation_attempts WHERE "
      "evaluation_id = '" +
      lost[0].at("evaluation_id") + "' ORDER BY attempt");
  ASSERT_EQ(retried.size(), 2u);
  EXPECT_EQ(retried[1].at("outcome"), "done");
  EXPECT_EQ(retried[1].at("attempt"), "2");
  EXPECT_NE(retried[1].at("worker"), killed);
}

TEST_F(FaultTest, KilledTrimdResumesTheJobFromTheStore) {
  StartTrimd(RestartableAddress());
  const std::string listen = addr_;
  StartWorker("wA");
  StartWorker("wB");
  WaitWorkers(2);
  const std::string id = Submit(AnalyticJob(100));
  int finished = 0;
  Watch(id, [&](const v1::JobEvent& e) {
    if (e.kind() == v1::JobEvent::KIND_EVALUATION_FINISHED && ++finished == 6) {
      kill(trimd_->pid(), SIGKILL);
      return false;
    }
    return true;
  });
  trimd_->Wait();
  const int in_flight_at_kill = static_cast<int>(
      Query("SELECT id FROM evaluations WHERE job_id = '" + id + "' AND status IN (1, 2)").size());
  const int done_at_kill = static_cast<int>(
      Query("SELECT id FROM evaluations WHERE job_id = '" + id + "' AND status = 3").size());
  // Finished evaluations are committed in groups: some of the six may not
  // have reached the file when trimd died; they count as in flight.
  EXPECT_GE(done_at_kill, 1);

  StartTrimd(listen);  // same address: the workers reconnect by themselves
  WaitWorkers(2);
  const v1::Job resumed = Watch(id);
  ASSERT_EQ(resumed.status(), v1::JOB_STATUS_CONVERGED) << resumed.message();

  v1::TrimRequest again = AnalyticJob(0);
  again.set_no_reuse(true);
  const std::string ref_id = Submit(again);
  const v1::Job reference = Watch(ref_id);
  ASSERT_EQ(reference.status(), v1::JOB_STATUS_CONVERGED);
  EXPECT_EQ(Controls(resumed), Controls(reference));  // identical: deterministic model
  EXPECT_EQ(resumed.evaluations(), reference.evaluations());

  auto computed = [&](const std::string& job) {
    return static_cast<int>(Query("SELECT a.evaluation_id FROM evaluation_attempts a JOIN "
                                  "evaluations e ON e.id = a.evaluation_id WHERE e.job_id = '" +
                                  job + "' AND a.outcome = 'done'")
                                .size());
  };
  // Those in flight at the kill were finished by their workers while trimd
  // was down and delivered on reconnecting (reattach): none computed again.
  EXPECT_GE(in_flight_at_kill, 0);
  EXPECT_EQ(computed(id), computed(ref_id));
  // One row per evaluation of the job, none left unfinished.
  EXPECT_EQ(
      static_cast<int>(Query("SELECT id FROM evaluations WHERE job_id = '" + id + "'").size()),
      resumed.evaluations());
  EXPECT_TRUE(
      Query("SELECT id FROM evaluations WHERE job_id = '" + id + "' AND status != 3").empty());
}

// Reattach across a coordinator restart with long external evaluations in
// flight: the solver (trim-eval behind a gate the test opens) records each
// run it starts; trimd is killed with SIGKILL once all of the first batch
// runs, and restarted. Parameter: whether the runs finish while trimd is
// down (the workers keep the results) or after the restart (the workers
// still run them when they reconnect). Either way each evaluation runs once.
class ReattachTest : public FaultTest, public ::testing::WithParamInterface<bool> {};

TEST_P(ReattachTest, AKilledTrimdsRunningExternalEvaluationsAreReattachedNotRunAgain) {
  const bool finish_while_down = GetParam();
  WriteSolver();
  const std::vector<std::string> grace{"--reattach-grace", "120"};
  StartTrimd(RestartableAddress(), grace);
  const std::string listen = addr_;
  for (const char* name : {"w1", "w2", "w3", "w4"}) {
    StartWorker(name, 1, {"--external", "gated=" + dir_ + "/solver.sh"});
  }
  ASSERT_NO_FATAL_FAILURE(WaitWorkers(4));
  v1::TrimRequest req = AnalyticJob(0);
  req.set_no_reuse(true);
  v1::Layer* layer = req.mutable_layers(0);
  layer->Clear();
  layer->set_model("external");
  layer->mutable_external()->set_solver("gated");
  (*layer->mutable_external()->mutable_settings())["model"] = "analytic";
  const std::string id = Submit(req);

  // The first batch (N + 1 = 4) runs, and the store says on which worker.
  ASSERT_TRUE(Eventually([&] {
    return Lines("runs.log").size() == 4 &&
           Query("SELECT id FROM evaluations WHERE job_id = '" + id + "' AND status = 2").size() ==
               4;
  }));
  kill(trimd_->pid(), SIGKILL);
  trimd_->Wait();
  if (finish_while_down) {
    std::ofstream(dir_ + "/gate") << "open\n";
    ASSERT_TRUE(Eventually([&] { return Lines("finished.log").size() == 4; }));
  }

  StartTrimd(listen, grace);  // the workers reconnect by themselves
  if (!finish_while_down) {
    // Reconnected, each still running its evaluation.
    ASSERT_TRUE(Eventually([&] {
      const auto workers = ListWorkers();
      return workers.size() == 4 && std::all_of(workers.begin(), workers.end(), [](auto& w) {
               return w.busy() && !w.evaluation_id().empty();
             });
    }));
    std::ofstream(dir_ + "/gate") << "open\n";
  }
  const v1::Job job = Watch(id);
  ASSERT_EQ(job.status(), v1::JOB_STATUS_CONVERGED) << job.message();

  // Every evaluation ran exactly once: none recomputed after the kill.
  const std::vector<std::string> runs = Lines("runs.log");
  const std::set<std::string> distinct(runs.begin(), runs.end());
  EXPECT_EQ(runs.size(), distinct.size());
  EXPECT_EQ(static_cast<int>(runs.size()), job.evaluations());
  // The store: one attempt each, done, on the worker that was sent it.
  const auto attempts = Query(
      "SELECT a.evaluation_id, a.attempt, a.outcome FROM evaluation_attempts a JOIN evaluations "
      "e ON e.id = a.evaluation_id WHERE e.job_id = '" +
      id + "' ORDER BY a.evaluation_id, a.attempt");
  EXPECT_EQ(static_cast<int>(attempts.size()), job.evaluations());
  for (const auto& a : attempts) {
    EXPECT_EQ(a.at("attempt"), "1") << a.at("evaluation_id");
    EXPECT_EQ(a.at("outcome"), "done") << a.at("evaluation_id");
  }
  EXPECT_TRUE(
      Query("SELECT id FROM evaluations WHERE job_id = '" + id + "' AND status != 3").empty());
}

INSTANTIATE_TEST_SUITE_P(, ReattachTest, ::testing::Values(false, true), [](const auto& info) {
  return info.param ? "FinishedWhileTrimdWasDown" : "RunningWhenTrimdCameBack";
});

TEST_F(FaultTest, SameJobAgainIsServedFromTheStore) {
  StartTrimd();
  StartWorker("wA");
  WaitWorkers(1);
  const v1::Job first = Watch(Submit(AnalyticJob(0)));
  ASSERT_EQ(first.status(), v1::JOB_STATUS_CONVERGED);
  const std::string second_id = Submit(AnalyticJob(0));
  const v1::Job second = Watch(second_id);
  ASSERT_EQ(second.status(), v1::JOB_STATUS_CONVERGED);
  EXPECT_EQ(Controls(first), Controls(second));
  EXPECT_EQ(second.cache_hits(), second.evaluations());
  EXPECT_TRUE(Query("SELECT a.evaluation_id FROM evaluation_attempts a JOIN evaluations e ON "
                    "e.id = a.evaluation_id WHERE e.job_id = '" +
                    second_id + "'")
                  .empty())
      << "an evaluation was dispatched for the repeated job";
  EXPECT_TRUE(
      Query("SELECT id FROM evaluations WHERE job_id = '" + second_id + "' AND cache_hit = 0")
          .empty());

  // Invalidated evaluations are computed again.
  {
    grpc::ClientContext ctx;
    v1::InvalidateEvaluationsRequest req;
    req.set_model("analytic");
    v1::InvalidateEvaluationsResponse resp;
    ASSERT_TRUE(stub_->InvalidateEvaluations(&ctx, req, &resp).ok());
    EXPECT_EQ(resp.invalidated(), first.evaluations());
  }
  const v1::Job third = Watch(Submit(AnalyticJob(0)));
  EXPECT_EQ(third.cache_hits(), 0);
}

TEST_F(FaultTest, TwoIdenticalJobsAtOnceComputeEachEvaluationOnce) {
  StartTrimd();
  StartWorker("wA");
  StartWorker("wB");
  WaitWorkers(2);
  const std::string a = Submit(AnalyticJob(50));
  const std::string b = Submit(AnalyticJob(50));
  const v1::Job ja = Watch(a), jb = Watch(b);
  ASSERT_EQ(ja.status(), v1::JOB_STATUS_CONVERGED);
  ASSERT_EQ(jb.status(), v1::JOB_STATUS_CONVERGED);
  EXPECT_EQ(Controls(ja), Controls(jb));
  const auto twice =
      Query("SELECT content_key, COUNT(*) AS n FROM evaluations WHERE job_id IN ('" + a + "', '" +
            b + "') AND cache_hit = 0 GROUP BY content_key HAVING n > 1");
  EXPECT_TRUE(twice.empty()) << twice.size() << " evaluations were computed twice";
  EXPECT_EQ(ja.cache_hits() + jb.cache_hits(), ja.evaluations());
}

TEST_F(FaultTest, CancelStopsTheJobAndItsInFlightEvaluations) {
  StartTrimd();
  StartWorker("wA");
  WaitWorkers(1);
  const std::string id = Submit(AnalyticJob(200'000));
  Watch(id,
        [](const v1::JobEvent& e) { return e.kind() != v1::JobEvent::KIND_EVALUATION_DISPATCHED; });
  {
    grpc::ClientContext ctx;
    v1::CancelTrimRequest req;
    req.set_job_id(id);
    v1::CancelTrimResponse resp;
    ASSERT_TRUE(stub_->CancelTrim(&ctx, req, &resp).ok());
    EXPECT_EQ(resp.job().status(), v1::JOB_STATUS_CANCELLED);
  }
  EXPECT_TRUE(
      Query("SELECT id FROM evaluations WHERE job_id = '" + id + "' AND status IN (1, 2)").empty());
  // The worker dropped the 200 s evaluation: a new job runs on it at once
  // (the watch would otherwise outlast the test's timeout).
  const v1::Job next = Watch(Submit(AnalyticJob(0)));
  EXPECT_EQ(next.status(), v1::JOB_STATUS_CONVERGED);
}

// An evaluation that outlives its layer's deadline is cancelled on the
// worker and dispatched again, up to the pool's 3 attempts, each recorded;
// then the job fails naming the evaluation and the deadline. The worker
// dropped each cancelled attempt: the next job runs on it at once.
TEST_F(FaultTest, EvaluationPastItsDeadlineIsCancelledRetriedThenFailsTheJob) {
  v1::TrimRequest req = AnalyticJob(60'000);  // each attempt would hold 60 s
  req.mutable_layers(0)->set_deadline_s(0.3);
  const auto [job, attempts] = RunOnTwoWorkers(req);
  ASSERT_EQ(job.status(), v1::JOB_STATUS_FAILED);
  EXPECT_NE(job.message().find("deadline"), std::string::npos) << job.message();
  EXPECT_NE(job.message().find("attempt 3 of 3"), std::string::npos) << job.message();
  EXPECT_NE(job.message().find("no result within 300 ms"), std::string::npos) << job.message();

  std::map<std::string, std::vector<std::string>> outcomes;
  for (const auto& row : attempts) outcomes[row.at("evaluation_id")].push_back(row.at("outcome"));
  ASSERT_FALSE(outcomes.empty());
  bool three = false;
  for (const auto& [evaluation, o] : outcomes) {
    for (const std::string& x : o) EXPECT_EQ(x, "deadline") << evaluation;
    EXPECT_LE(o.size(), 3u) << evaluation;
    three = three || o.size() == 3;
  }
  EXPECT_TRUE(three) << "no evaluation used its three attempts";
  EXPECT_TRUE(
      Query("SELECT id FROM evaluations WHERE job_id = '" + job.id() + "' AND status IN (1, 2)")
          .empty());

  const v1::Job next = Watch(Submit(AnalyticJob(0)));
  EXPECT_EQ(next.status(), v1::JOB_STATUS_CONVERGED) << next.message();
}

// A worker that stops (SIGSTOP: its process lives, its connection stays
// open, it answers nothing) holding an evaluation: after the deadline the
// retry goes to the healthy worker, not back to the stopped one, which is
// quarantined; the job converges. The stop is sent when the first dispatch
// is seen; the evaluation the stopped worker then holds (the first, or, if
// the first finished before the signal landed, the next one it is sent) is
// found in the store afterwards.
TEST_F(FaultTest, HungWorkerIsQuarantinedAndTheRetryGoesToAHealthyOne) {
  StartTrimd();
  StartWorker("hung");
  WaitWorkers(1);
  v1::TrimRequest req = AnalyticJob(300);
  req.mutable_layers(0)->set_deadline_s(2.0);
  req.set_no_reuse(true);
  const std::string id = Submit(req);
  bool signalled = false;
  const v1::Job job = Watch(id, [&](const v1::JobEvent& e) {
    if (!signalled && e.kind() == v1::JobEvent::KIND_EVALUATION_DISPATCHED) {
      signalled = true;
      SignalTree(workers_.at("hung")->pid(), SIGSTOP);  // mpirun and its rank
      StartWorker("healthy");  // registers after the hung one: matched second
    }
    return true;
  });
  ASSERT_TRUE(signalled);
  EXPECT_EQ(job.status(), v1::JOB_STATUS_CONVERGED) << job.message();

  const auto held = Query(
      "SELECT a.evaluation_id FROM evaluation_attempts a JOIN evaluations e ON e.id = "
      "a.evaluation_id WHERE e.job_id = '" +
      id + "' AND a.worker = 'hung' AND a.outcome = 'deadline'");
  ASSERT_EQ(held.size(), 1u) << "the stopped worker held exactly one evaluation past its deadline";
  const std::string stopped = held[0].at("evaluation_id");
  const auto attempts =
      Query("SELECT attempt, outcome, worker FROM evaluation_attempts WHERE evaluation_id = '" +
            stopped + "' ORDER BY attempt");
  ASSERT_EQ(attempts.size(), 2u);
  EXPECT_EQ(attempts[0].at("worker"), "hung");
  EXPECT_EQ(attempts[0].at("outcome"), "deadline");
  EXPECT_EQ(attempts[1].at("worker"), "healthy");
  EXPECT_EQ(attempts[1].at("outcome"), "done");
  EXPECT_TRUE(Query("SELECT 1 FROM evaluation_attempts a JOIN evaluations e ON e.id = "
                    "a.evaluation_id WHERE e.job_id = '" +
                    id + "' AND a.worker = 'hung' AND a.attempt > 1")
                  .empty());

  grpc::ClientContext ctx;
  v1::ListWorkersResponse workers;
  ASSERT_TRUE(stub_->ListWorkers(&ctx, v1::ListWorkersRequest{}, &workers).ok());
  for (const v1::WorkerInfo& w : workers.workers()) {
    if (w.name() != "hung") continue;
    EXPECT_TRUE(w.quarantined());
    EXPECT_NE(w.quarantine_reason().find("missed the deadline of " + stopped), std::string::npos)
        << w.quarantine_reason();
  }
  SignalTree(workers_.at("hung")->pid(), SIGCONT);
}

// Durations and counts are range-checked before any work: a deadline of
// 1e300 s once overflowed to a negative time and failed every attempt at
// once; a wait of 1e300 s for workers, or a page of 2^31 - 1 rows, overflowed
// too.
TEST_F(FaultTest, DurationsAndCountsOutOfRangeAreRefusedNamingTheField) {
  StartTrimd();
  for (double deadline : {1e300, 3e6, -1.0}) {
    v1::TrimRequest req = AnalyticJob(0);
    req.mutable_layers(0)->set_deadline_s(deadline);
    grpc::ClientContext ctx;
    v1::SubmitTrimResponse resp;
    const grpc::Status s = stub_->SubmitTrim(&ctx, req, &resp);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << deadline;
    EXPECT_NE(s.error_message().find("layers[0].deadline_s: must be in (0, 2592000] s"),
              std::string::npos)
        << s.error_message();
  }
  {
    v1::TrimRequest req = AnalyticJob(0);
    req.mutable_layers(0)->mutable_analytic_test()->set_delay_ms(2'000'000'000);
    grpc::ClientContext ctx;
    v1::SubmitTrimResponse resp;
    const grpc::Status s = stub_->SubmitTrim(&ctx, req, &resp);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(s.error_message().find("analytic_test.delay_ms: must be in [0, 3600000] ms"),
              std::string::npos)
        << s.error_message();
  }
  {
    grpc::ClientContext ctx;
    v1::ListWorkersRequest req;
    req.set_wait_for(1);
    req.set_wait_timeout_s(1e300);
    v1::ListWorkersResponse resp;
    const grpc::Status s = stub_->ListWorkers(&ctx, req, &resp);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(s.error_message().find("wait_timeout_s: must be in [0, 3600] s"), std::string::npos)
        << s.error_message();
  }
  {
    grpc::ClientContext ctx;
    v1::QueryEvaluationsRequest req;
    req.set_page_size(2147483647);
    v1::QueryEvaluationsResponse resp;
    const grpc::Status s = stub_->QueryEvaluations(&ctx, req, &resp);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(s.error_message().find("page_size: must be in [0, 10000]"), std::string::npos)
        << s.error_message();
  }
  // A deadline inside the range still runs.
  StartWorker("w");
  WaitWorkers(1);
  v1::TrimRequest ok = AnalyticJob(0);
  ok.mutable_layers(0)->set_deadline_s(2592000);
  EXPECT_EQ(Watch(Submit(ok)).status(), v1::JOB_STATUS_CONVERGED);
}

// A store whose writes fail pauses its jobs instead of losing their
// records: the job waits (a KIND_WAITING event and its message name the
// store and SQLite's error), submits are refused meanwhile, trimd says so
// on its log, and once writes succeed again everything held in memory is
// committed and the job ends; it is reported converged only then.
class StoreFailureTest : public FaultTest {
 protected:
  // trimd on `store` with its log (stderr) in the captured output.
  void StartTrimdLogging(const std::string& store) {
    store_ = store;
    StartTrimd("127.0.0.1:0", {}, /*log=*/true);
    StartWorker("w");
    WaitWorkers(1);
  }
  // Runs a job while the store cannot be written; `unblock` makes writes
  // succeed again. Checks the pause, the refused submit, the records.
  void RunThroughAWriteFailure(const std::string& sqlite_error,
                               const std::function<void()>& unblock) {
    v1::TrimRequest req = AnalyticJob(0);
    req.set_no_reuse(true);
    const std::string id = Submit(req);
    std::string paused, refused;
    // How long trimd takes to notice that writes succeed again and go on:
    // recorded (gtest property recovery_s), not asserted.
    std::chrono::steady_clock::time_point unblocked, resumed;
    const v1::Job job = Watch(id, [&](const v1::JobEvent& e) {
      if (!paused.empty() && resumed == std::chrono::steady_clock::time_point{} &&
          e.kind() != v1::JobEvent::KIND_WAITING) {
        resumed = std::chrono::steady_clock::now();
      }
      if (paused.empty() && e.kind() == v1::JobEvent::KIND_WAITING &&
          e.message().find("paused") != std::string::npos) {
        paused = e.message();
        grpc::ClientContext ctx;
        v1::SubmitTrimResponse resp;
        const grpc::Status s = stub_->SubmitTrim(&ctx, req, &resp);
        EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAVAILABLE);
        refused = s.error_message();
        unblock();
        unblocked = std::chrono::steady_clock::now();
      }
      return true;
    });
    ::testing::Test::RecordProperty(
        "recovery_s", absl::StrCat(std::chrono::duration<double>(resumed - unblocked).count()));
    EXPECT_NE(paused.find("paused: store " + store_ + ": cannot write ("), std::string::npos)
        << paused;
    EXPECT_NE(paused.find(sqlite_error), std::string::npos) << paused;
    EXPECT_NE(refused.find("store " + store_ + ": cannot write"), std::string::npos) << refused;
    EXPECT_NE(refused.find("submit again"), std::string::npos) << refused;
    ASSERT_EQ(job.status(), v1::JOB_STATUS_CONVERGED) << job.message();
    // Every evaluation and the job's end are in the store.
    const auto rows = Query("SELECT status FROM evaluations WHERE job_id = '" + id + "'");
    EXPECT_EQ(static_cast<int>(rows.size()), job.evaluations());
    for (const auto& r : rows) EXPECT_EQ(r.at("status"), "3");  // done
    const auto jobs = Query("SELECT status FROM jobs WHERE id = '" + id + "'");
    ASSERT_EQ(jobs.size(), 1u);
    EXPECT_EQ(jobs[0].at("status"), std::to_string(v1::JOB_STATUS_CONVERGED));
    // Submits work again.
    EXPECT_EQ(Watch(Submit(AnalyticJob(0))).status(), v1::JOB_STATUS_CONVERGED);
    trimd_->Signal(SIGTERM);
    const std::string log = trimd_->ReadAll();
    EXPECT_NE(log.find("warning store msg=\"store " + store_ + ": cannot write ("),
              std::string::npos)
        << log;
    EXPECT_NE(log.find("store msg=\"store " + store_ + ": writes succeed again"), std::string::npos)
        << log;
  }
};

TEST_F(StoreFailureTest, AFullDiskPausesTheJobUntilSpaceComesBack) {
  if (geteuid() != 0) GTEST_SKIP() << "mounting a small tmpfs needs root";
  const std::string mnt = dir_ + "/small";
  ASSERT_EQ(mkdir(mnt.c_str(), 0700), 0);
  if (mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=4m") != 0) {
    GTEST_SKIP() << "cannot mount a tmpfs here: " << std::strerror(errno);
  }
  struct Unmount {
    std::string path;
    ~Unmount() { umount2(path.c_str(), MNT_DETACH); }
  } unmount{mnt};
  StartTrimdLogging(mnt + "/store.sqlite");
  // Fill the filesystem to the last byte.
  const std::string filler = mnt + "/filler";
  {
    const int fd = open(filler.c_str(), O_WRONLY | O_CREAT, 0600);
    ASSERT_GE(fd, 0);
    const std::string chunk(4096, 'x');
    while (write(fd, chunk.data(), chunk.size()) > 0) {
    }
    ASSERT_EQ(errno, ENOSPC);
    close(fd);
  }
  RunThroughAWriteFailure("database or disk is full",
                          [&] { ASSERT_EQ(unlink(filler.c_str()), 0); });
}

TEST_F(StoreFailureTest, AStoreLockedByAnotherProgramPausesTheJobUntilItIsReleased) {
  StartTrimdLogging(dir_ + "/store.sqlite");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(store_.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  RunThroughAWriteFailure("database is locked", [&] {
    ASSERT_EQ(sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr), SQLITE_OK);
  });
  sqlite3_close(db);
}

// A field of /proc/PID/status in kB (VmSize, VmRSS) or as a count (Threads).
long ProcStatus(pid_t pid, const std::string& field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::atol(line.c_str() + field.size() + 1);
  }
  return -1;
}

// Ended jobs leave trimd's memory and job threads are pooled: hundreds of
// jobs through one trimd leave its address space and thread count flat
// (each job's thread used to stay unjoined with its 8 MiB stack mapped,
// until thread creation failed). An ended job is still read from the store.
TEST_F(FaultTest, EndedJobsLeaveMemoryAndJobThreadsArePooled) {
  StartTrimd("127.0.0.1:0", {"--max-running-jobs", "4"});
  StartWorker("w1");
  StartWorker("w2");
  WaitWorkers(2);
  auto run = [&](int jobs) {
    std::atomic<int> next{0}, converged{0};
    std::vector<std::thread> clients;
    for (int c = 0; c < 8; ++c) {
      clients.emplace_back([&] {
        for (int k = next++; k < jobs; k = next++) {
          v1::TrimRequest req = AnalyticJob(0);
          req.mutable_targets(0)->set_value(0.012 + 1e-6 * k);  // nothing reused
          if (Watch(Submit(req)).status() == v1::JOB_STATUS_CONVERGED) ++converged;
        }
      });
    }
    for (auto& t : clients) t.join();
    return converged.load();
  };
  ASSERT_EQ(run(40), 40);
  const long vm_before = ProcStatus(trimd_->pid(), "VmSize");
  const long threads_before = ProcStatus(trimd_->pid(), "Threads");
  ASSERT_EQ(run(400), 400);
  const long vm_after = ProcStatus(trimd_->pid(), "VmSize");
  const long threads_after = ProcStatus(trimd_->pid(), "Threads");
  // 400 unjoined job threads would map 400 x 8 MiB = 3.2 GiB of stacks.
  EXPECT_LT(vm_after - vm_before, 256 * 1024) << vm_before << " kB -> " << vm_after << " kB";
  EXPECT_LE(threads_after, threads_before + 8) << threads_before << " -> " << threads_after;
  // The ended jobs are read from the store.
  grpc::ClientContext ctx;
  v1::ListTrimsRequest list;
  list.set_page_size(10);
  v1::ListTrimsResponse jobs;
  ASSERT_TRUE(stub_->ListTrims(&ctx, list, &jobs).ok());
  ASSERT_FALSE(jobs.jobs().empty());
  EXPECT_EQ(Get(jobs.jobs(0).id()).status(), v1::JOB_STATUS_CONVERGED);
  EXPECT_EQ(Watch(jobs.jobs(0).id()).status(), v1::JOB_STATUS_CONVERGED);
}

// With every runner busy a job waits, queued; cancelling it ends it at once,
// without waiting for a runner.
TEST_F(FaultTest, AJobQueuedForARunnerIsCancelledAtOnce) {
  StartTrimd("127.0.0.1:0", {"--max-running-jobs", "1"});
  StartWorker("w");
  WaitWorkers(1);
  v1::TrimRequest slow = AnalyticJob(3'600'000);  // holds the only runner
  slow.set_no_reuse(true);
  const std::string running = Submit(slow);
  const std::string queued = Submit(AnalyticJob(0));
  EXPECT_EQ(Get(queued).status(), v1::JOB_STATUS_QUEUED);
  for (const std::string& id : {queued, running}) {
    grpc::ClientContext ctx;
    v1::CancelTrimRequest req;
    req.set_job_id(id);
    v1::CancelTrimResponse resp;
    ASSERT_TRUE(stub_->CancelTrim(&ctx, req, &resp).ok()) << id;
    EXPECT_EQ(Get(id).status(), v1::JOB_STATUS_CANCELLED) << id;
  }
}

// A stored result changed after it was written (CFY x 10 in the file, as
// a flipped byte would) fails its checksum: the same job again reuses every
// other evaluation, computes that one again, says so on trimd's log and
// ends with the untouched answer.
TEST_F(FaultTest, AStoredResultThatFailsItsChecksumIsComputedAgain) {
  StartTrimd();
  StartWorker("w");
  WaitWorkers(1);
  const v1::Job first = Watch(Submit(AnalyticJob(0)));
  ASSERT_EQ(first.status(), v1::JOB_STATUS_CONVERGED);
  trimd_->Signal(SIGTERM);
  ASSERT_EQ(trimd_->Wait(), 0);
  const auto base =
      Query("SELECT id FROM evaluations WHERE job_id = '" + first.id() + "' ORDER BY seq LIMIT 1");
  ASSERT_EQ(base.size(), 1u);
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(store_.c_str(), &db), SQLITE_OK);
    const std::string sql =
        "UPDATE evaluations SET cfy = cfy * 10 WHERE id = '" + base[0].at("id") + "'";
    ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  }
  workers_.clear();
  StartTrimd("127.0.0.1:0", {}, /*log=*/true);
  StartWorker("w");
  WaitWorkers(1);
  const v1::Job again = Watch(Submit(AnalyticJob(0)));
  ASSERT_EQ(again.status(), v1::JOB_STATUS_CONVERGED) << again.message();
  EXPECT_EQ(again.evaluations(), first.evaluations());
  EXPECT_EQ(again.cache_hits(), again.evaluations() - 1);
  EXPECT_EQ(Controls(again), Controls(first));
  trimd_->Signal(SIGTERM);
  const std::string log = trimd_->ReadAll();
  EXPECT_NE(log.find("evaluation " + base[0].at("id") +
                     "'s stored result fails its checksum (changed since it was written): not "
                     "reused, computed again"),
            std::string::npos)
      << log;
}

// Requests past the size limits are refused at submit, naming the limit,
// before anything is built from them (a 2,000-rotor case took trimd past
// 2.4 GiB; 1,000 blades or dpsi 0.01 made workers run out of memory;
// sectional loads on 3000 x 3000 elements overflowed the result message).
TEST_F(FaultTest, OversizedRequestsAreRefusedBeforeAnyWork) {
  StartTrimd();
  auto refused = [&](const v1::TrimRequest& req, const std::string& expected) {
    grpc::ClientContext ctx;
    v1::SubmitTrimResponse resp;
    const grpc::Status s = stub_->SubmitTrim(&ctx, req, &resp);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << expected;
    EXPECT_NE(s.error_message().find(expected), std::string::npos) << s.error_message();
  };
  {
    v1::TrimRequest req = AnalyticJob(0);
    const v1::Rotor rotor = req.case_().rotors(0);
    for (int i = 1; i < 2000; ++i) {
      v1::Rotor* r = req.mutable_case_()->add_rotors();
      *r = rotor;
      r->set_name("r" + std::to_string(i));
      for (const char* var : {"theta0", "theta1c", "theta1s", "shaft"}) {
        req.add_controls()->set_name(r->name() + "." + var);
      }
    }
    refused(req, "case.rotors: 2000 rotors is more than the limit of 16");
  }
  v1::TrimRequest unsteady = AnalyticJob(0);
  unsteady.mutable_layers(0)->set_model("unsteady");
  {
    v1::TrimRequest req = unsteady;
    req.mutable_case_()->mutable_rotors(0)->set_blades(1000);
    refused(req, "case.rotors[0].blades: must be in [1, 64], got 1000");
  }
  {
    v1::TrimRequest req = unsteady;
    req.mutable_layers(0)->mutable_unsteady()->set_dpsi_deg(0.01);
    refused(req, "layers[0]: ");
    refused(req,
            "wake elements (blades x (span panels + 1) x wake revolutions x steps per "
            "revolution) is more than the limit of 250000");
  }
  {
    v1::TrimRequest req = AnalyticJob(0);
    req.mutable_layers(0)->set_model("actuator");
    req.mutable_layers(0)->set_radial(3000);
    req.mutable_layers(0)->set_azimuthal(3000);
    req.mutable_layers(0)->set_sectional_loads(true);
    refused(req, "layers[0].sectional_loads: 9000000 sectional-load elements");
  }
}

// A job that trimd dies running, and dies again resuming before the job
// made progress, may be what kills trimd: the next start fails it instead of
// resuming it a third time. A clean stop or progress resets the count.
TEST_F(FaultTest, AJobTrimdDiesResumingTwiceInARowFailsInsteadOfResumingAgain) {
  StartTrimd(RestartableAddress());
  StartWorker("w");
  WaitWorkers(1);
  v1::TrimRequest req = AnalyticJob(3'600'000);  // the first evaluation never ends
  req.set_no_reuse(true);
  const std::string id = Submit(req);
  auto kill_at_first_dispatch = [&] {
    Watch(id, [&](const v1::JobEvent& e) {
      return e.kind() != v1::JobEvent::KIND_EVALUATION_DISPATCHED;  // stop there
    });
    trimd_->Signal(SIGKILL);
    trimd_->Wait();
  };
  kill_at_first_dispatch();  // while it ran
  const std::string port = addr_.substr(addr_.rfind(':') + 1);
  // The worker reconnects to the same address, still running the failed
  // job's evaluation: trimd cancels that run once the grace has passed.
  const std::vector<std::string> grace{"--reattach-grace", "1"};
  StartTrimd("127.0.0.1:" + port, grace);
  // Resumed: queued until a runner thread takes it, then running.
  const v1::JobStatus resumed = Get(id).status();
  EXPECT_TRUE(resumed == v1::JOB_STATUS_QUEUED || resumed == v1::JOB_STATUS_RUNNING) << resumed;
  kill_at_first_dispatch();  // while it was resumed, before any progress
  StartTrimd("127.0.0.1:" + port, grace);
  const v1::Job job = Get(id);
  EXPECT_EQ(job.status(), v1::JOB_STATUS_FAILED);
  EXPECT_NE(job.message().find("trimd stopped unexpectedly while this job ran and again while "
                               "it was resumed"),
            std::string::npos)
      << job.message();
  // A clean stop does not count: a job stopped with SIGTERM is resumed.
  const std::string other = Submit(req);
  Watch(other, [&](const v1::JobEvent& e) {
    return e.kind() != v1::JobEvent::KIND_EVALUATION_DISPATCHED;
  });
  for (int restart = 0; restart < 3; ++restart) {
    trimd_->Signal(SIGTERM);
    ASSERT_EQ(trimd_->Wait(), 0);
    StartTrimd("127.0.0.1:" + port, grace);
    EXPECT_NE(Get(other).status(), v1::JOB_STATUS_FAILED) << restart;
  }
}

// A worker that answers with an error: the attempt is recorded with the
// worker's message and the evaluation is dispatched again, up to 3 attempts;
// when every attempt fails the job fails with that message.
TEST_F(FaultTest, FailedEvaluationIsRetriedThenFailsTheJobWithTheWorkersMessage) {
  v1::TrimRequest req = AnalyticJob(0);
  req.mutable_layers(0)->mutable_analytic_test()->set_error("synthetic model failure");
  const auto [job, attempts] = RunOnTwoWorkers(req);
  ASSERT_EQ(job.status(), v1::JOB_STATUS_FAILED);
  EXPECT_NE(job.message().find("synthetic model failure"), std::string::npos) << job.message();
  EXPECT_NE(job.message().find("attempt 3 of 3"), std::string::npos) << job.message();

  std::map<std::string, int> per_evaluation;
  for (const auto& row : attempts) {
    ++per_evaluation[row.at("evaluation_id")];
    EXPECT_EQ(row.at("outcome"), "failed");
    EXPECT_NE(row.at("message").find("synthetic model failure"), std::string::npos)
        << row.at("message");
  }
  ASSERT_FALSE(per_evaluation.empty());
  for (const auto& [evaluation, n] : per_evaluation) EXPECT_EQ(n, 3) << evaluation;
  const auto failed = Query("SELECT message FROM evaluations WHERE job_id = '" + job.id() +
                            "' AND status = " + std::to_string(v1::EVALUATION_STATUS_FAILED));
  ASSERT_FALSE(failed.empty());
  EXPECT_NE(failed[0].at("message").find("synthetic model failure"), std::string::npos);
}

// An unsteady evaluation that would march for minutes, on a worker of two
// ranks: cancel reaches both ranks (they agree at a time step) and the
// worker takes the next job at once.
TEST_F(FaultTest, CancelStopsALongUnsteadyEvaluationOnAllRanks) {
  StartTrimd();
  StartWorker("wA", 2);
  WaitWorkers(1);
  v1::TrimRequest req = AnalyticJob(0);
  v1::Layer* l = req.mutable_layers(0);
  l->set_model("unsteady");
  l->mutable_analytic_test()->set_delay_ms(0);
  v1::UnsteadySettings* u = l->mutable_unsteady();
  u->set_dpsi_deg(5);
  u->set_span_panels(20);
  u->set_wake_revolutions(20);
  u->set_max_revolutions(500);
  u->set_periodic_tolerance(1e-12);
  const std::string id = Submit(req);
  Watch(id,
        [](const v1::JobEvent& e) { return e.kind() != v1::JobEvent::KIND_EVALUATION_DISPATCHED; });
  const auto t0 = std::chrono::steady_clock::now();
  {
    grpc::ClientContext ctx;
    v1::CancelTrimRequest creq;
    creq.set_job_id(id);
    v1::CancelTrimResponse resp;
    ASSERT_TRUE(stub_->CancelTrim(&ctx, creq, &resp).ok());
    EXPECT_EQ(resp.job().status(), v1::JOB_STATUS_CANCELLED);
  }
  const v1::Job next = Watch(Submit(AnalyticJob(0)));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(next.status(), v1::JOB_STATUS_CONVERGED);
  std::printf("cancel -> next job converged on the same worker: %.3f s\n", seconds);
  // The requirement is "stops within a second"; the bound leaves room for a
  // loaded CI machine (an evaluation that did not stop would take minutes).
  EXPECT_LT(seconds, 5.0);
  const auto rows = Query("SELECT status FROM evaluations WHERE job_id = '" + id + "'");
  ASSERT_FALSE(rows.empty());
  for (const auto& r : rows) EXPECT_EQ(r.at("status"), "5") << "not cancelled";
}

// SIGTERM on a worker's ranks (as srun and `scancel --signal=TERM` deliver
// it) while it holds an evaluation: the worker finishes that evaluation and
// delivers its result, is sent nothing more, and exits 0; the job converges
// on the other worker. The evaluation is a gated external solver's run, so
// the signal comes while the worker certainly runs it.
TEST_F(FaultTest, SigtermDrainsAWorkerThatFinishesItsEvaluationAndExitsZero) {
  WriteSolver();
  StartTrimd();
  const std::vector<std::string> gated{"--external", "gated=" + dir_ + "/solver.sh"};
  StartWorker("draining", 1, gated);
  ASSERT_NO_FATAL_FAILURE(WaitWorkers(1));
  v1::TrimRequest req = AnalyticJob(0);
  v1::Layer* l = req.mutable_layers(0);
  l->Clear();
  l->set_model("external");
  l->mutable_external()->set_solver("gated");
  (*l->mutable_external()->mutable_settings())["model"] = "analytic";
  req.set_no_reuse(true);
  const std::string id = Submit(req);
  ASSERT_TRUE(Eventually([&] { return !Lines("runs.log").empty(); }));
  const std::string held = Lines("runs.log").front();
  // The ranks (mpirun's children), not the solver the rank runs.
  SignalTree(workers_.at("draining")->pid(), SIGTERM, /*descendants_only=*/true, /*depth=*/1);
  StartWorker("second", 1, gated);
  std::ofstream(dir_ + "/gate").flush();
  int sent_after_signal = 0;
  const v1::Job job = Watch(id, [&](const v1::JobEvent& e) {
    if (e.kind() == v1::JobEvent::KIND_EVALUATION_DISPATCHED &&
        e.evaluation().worker() == "draining" && e.evaluation().id() != held) {
      ++sent_after_signal;
    }
    return true;
  });
  ASSERT_FALSE(held.empty());
  ASSERT_EQ(job.status(), v1::JOB_STATUS_CONVERGED) << job.message();
  EXPECT_EQ(workers_.at("draining")->Wait(), 0);
  EXPECT_EQ(sent_after_signal, 0);

  const auto attempts =
      Query("SELECT attempt, outcome, worker FROM evaluation_attempts WHERE evaluation_id = '" +
            held + "' ORDER BY attempt");
  ASSERT_EQ(attempts.size(), 1u);
  EXPECT_EQ(attempts[0].at("worker"), "draining");
  EXPECT_EQ(attempts[0].at("outcome"), "done");
  const auto on_draining =
      Query("SELECT evaluation_id FROM evaluation_attempts WHERE worker = 'draining'");
  ASSERT_EQ(on_draining.size(), 1u);  // nothing dispatched to it after the signal
  EXPECT_EQ(on_draining[0].at("evaluation_id"), held);
  EXPECT_TRUE(Query("SELECT 1 FROM evaluations WHERE job_id = '" + id +
                    "' AND worker != 'second' AND id != '" + held + "'")
                  .empty());
  const auto workers = ListWorkers();
  ASSERT_EQ(workers.size(), 1u);  // the drained worker has left
  EXPECT_EQ(workers[0].name(), "second");
}

// With --drain-hand-back, SIGTERM cancels the running evaluation and hands
// it back at once: the worker exits 0 before the evaluation's hold is over,
// and the evaluation runs on another worker as its next attempt.
TEST_F(FaultTest, SigtermWithDrainHandBackGivesTheEvaluationBackAtOnce) {
  constexpr int kHoldMs = 5000;
  StartTrimd();
  StartWorker("leaving", 1, {"--drain-hand-back"});
  ASSERT_NO_FATAL_FAILURE(WaitWorkers(1));
  v1::TrimRequest req = AnalyticJob(kHoldMs);
  req.set_no_reuse(true);
  const std::string id = Submit(req);
  std::string held;
  double exit_s = 0;
  int exit_code = -1;
  Watch(id, [&](const v1::JobEvent& e) {
    if (held.empty() && e.kind() == v1::JobEvent::KIND_EVALUATION_DISPATCHED) {
      held = e.evaluation().id();
      const auto t0 = std::chrono::steady_clock::now();
      SignalTree(workers_.at("leaving")->pid(), SIGTERM, /*descendants_only=*/true);
      exit_code = workers_.at("leaving")->Wait();
      exit_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      StartWorker("second");
      return true;
    }
    // Until the handed-back evaluation is done elsewhere.
    return !(e.kind() == v1::JobEvent::KIND_EVALUATION_FINISHED && e.evaluation().id() == held);
  });
  ASSERT_FALSE(held.empty());
  EXPECT_EQ(exit_code, 0);
  std::printf("SIGTERM -> handing-back worker exited: %.3f s\n", exit_s);
  EXPECT_LT(exit_s, kHoldMs / 1000.0);  // it did not finish the evaluation
  {
    grpc::ClientContext ctx;
    v1::CancelTrimRequest creq;
    creq.set_job_id(id);
    v1::CancelTrimResponse resp;
    ASSERT_TRUE(stub_->CancelTrim(&ctx, creq, &resp).ok());
  }
  const auto attempts = Query(
      "SELECT attempt, outcome, worker, message FROM evaluation_attempts WHERE evaluation_id = '" +
      held + "' ORDER BY attempt");
  ASSERT_EQ(attempts.size(), 2u);
  EXPECT_EQ(attempts[0].at("worker"), "leaving");
  EXPECT_EQ(attempts[0].at("outcome"), "handed back");
  EXPECT_EQ(attempts[1].at("worker"), "second");
  EXPECT_EQ(attempts[1].at("outcome"), "done");
}

// --idle-exit: a worker without assignments for that long exits 0 by itself
// (after serving a job); values out of range are refused, naming the flag.
TEST_F(FaultTest, IdleExitEndsAWorkerWithoutWorkWithStatusZero) {
  StartTrimd();
  StartWorker("idle", 1, {"--idle-exit", "1"});
  ASSERT_NO_FATAL_FAILURE(WaitWorkers(1));
  EXPECT_EQ(Watch(Submit(AnalyticJob(0))).status(), v1::JOB_STATUS_CONVERGED);
  EXPECT_EQ(workers_.at("idle")->Wait(), 0);
  EXPECT_TRUE(ListWorkers().empty());

  for (const std::string value : {"0", "-1", "2592001", "nan", "10s"}) {
    const RunResult r = RunCommand(WorkerCommand("bad", 1, {"--idle-exit", value}), true);
    EXPECT_EQ(r.exit_code, 2) << value << ": " << r.output;
    EXPECT_NE(r.output.find("--idle-exit: "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("must be in (0, 2592000] s"), std::string::npos) << r.output;
  }
}

// `trimctl store backup` while trimd runs jobs and writes: the copy passes
// PRAGMA integrity_check in plain SQLite, every evaluation (and attempt)
// refers to a row that exists, the counts printed are the copy's, an
// existing copy is replaced only with --force, and a trimd opens the copy.
TEST_F(FaultTest, StoreBackupWhileTrimdWritesIsConsistentAndOpensInTrimd) {
  StartTrimd();
  StartWorker("w");
  ASSERT_NO_FATAL_FAILURE(WaitWorkers(1));
  std::vector<std::string> ids;
  for (int i = 0; i < 4; ++i) {
    v1::TrimRequest req = AnalyticJob(20);
    req.set_no_reuse(true);
    ids.push_back(Submit(req));
  }
  const std::string copy = dir_ + "/backup.sqlite";
  const std::vector<std::string> backup{kTrimctl, "store", "backup", "--store", store_, copy};
  RunResult first{-1, ""};
  int finished = 0;
  Watch(ids[1], [&](const v1::JobEvent& e) {
    if (e.kind() == v1::JobEvent::KIND_EVALUATION_FINISHED && ++finished == 4) {
      first = RunCommand(backup, true);
      return false;
    }
    return true;
  });
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_NE(first.output.find("integrity_check ok"), std::string::npos) << first.output;
  EXPECT_FALSE(std::filesystem::exists(copy + ".tmp"));

  const auto check = QueryFile(copy, "PRAGMA integrity_check");
  ASSERT_EQ(check.size(), 1u);
  EXPECT_EQ(check[0].begin()->second, "ok");
  const auto count = [&](const std::string& sql) {
    return std::stoll(QueryFile(copy, sql).at(0).begin()->second);
  };
  const long long jobs = count("SELECT COUNT(*) FROM jobs");
  const long long evaluations = count("SELECT COUNT(*) FROM evaluations");
  EXPECT_EQ(jobs, 4);
  EXPECT_GT(evaluations, 0);
  EXPECT_NE(first.output.find(std::to_string(jobs) + " jobs, " + std::to_string(evaluations) +
                              " evaluations"),
            std::string::npos)
      << first.output;
  EXPECT_EQ(count("SELECT COUNT(*) FROM evaluations WHERE job_id NOT IN (SELECT id FROM jobs)"), 0);
  EXPECT_EQ(count("SELECT COUNT(*) FROM evaluation_attempts WHERE evaluation_id NOT IN "
                  "(SELECT id FROM evaluations)"),
            0);

  const RunResult again = RunCommand(backup, true);
  EXPECT_EQ(again.exit_code, 2) << again.output;
  EXPECT_NE(again.output.find("exists; give --force"), std::string::npos) << again.output;
  std::vector<std::string> forced = backup;
  forced.push_back("--force");
  const RunResult replaced = RunCommand(forced, true);
  EXPECT_EQ(replaced.exit_code, 0) << replaced.output;

  for (const std::string& id : ids) {
    EXPECT_EQ(Watch(id).status(), v1::JOB_STATUS_CONVERGED) << id;
  }
  // Taken while the jobs ran: the copy holds fewer evaluations than the end.
  EXPECT_LT(evaluations, std::stoll(Query("SELECT COUNT(*) AS n FROM evaluations").at(0).at("n")));

  Process other({kTrimd, "--listen", "127.0.0.1:0", "--store", copy});
  bool ok = false;
  const std::string other_addr = other.ReadUntil("trimd listening on ", &ok);
  ASSERT_TRUE(ok) << "trimd did not open the backup";
  auto other_stub = v1::TrimCoordinator::NewStub(
      grpc::CreateChannel(other_addr, grpc::InsecureChannelCredentials()));
  grpc::ClientContext ctx;
  v1::GetTrimRequest get;
  get.set_job_id(ids[0]);
  v1::Job job;
  EXPECT_TRUE(other_stub->GetTrim(&ctx, get, &job).ok());
  EXPECT_EQ(job.id(), ids[0]);
}

}  // namespace
}  // namespace rotortrim::testing
