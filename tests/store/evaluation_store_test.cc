// SQLite store: round trips, filters, paging, and refusal of files it must
// not touch (newer schema, not a database).
#include "server/store/evaluation_store.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/model_catalogue.h"
#include "server/store/content_key.h"

namespace rotortrim::store {
namespace {

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/rotortrim-store-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    path_ = dir_ + "/s.sqlite";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_, path_;
};

v1::Evaluation MakeEval(const std::string& id, const std::string& job, const std::string& model) {
  v1::Evaluation e;
  e.set_id(id);
  e.set_job_id(job);
  e.set_model(model);
  e.set_layer(0);
  e.set_iteration(1);
  e.set_point(2);
  e.set_status(v1::EVALUATION_STATUS_RUNNING);
  v1::ControlValue* c = e.add_controls();
  c->set_name("main.theta0");
  c->set_value_deg(7.25);
  e.mutable_settings()->set_model(model);
  e.mutable_settings()->set_radial(40);
  e.set_worker("w1");
  e.set_dispatched_unix_us(100);
  return e;
}

EvaluationFilter Filter(const std::string& job, v1::EvaluationStatus status,
                        const std::string& model) {
  EvaluationFilter f;
  f.job_id = job;
  f.status = status;
  f.model = model;
  return f;
}

RangeFilter Range(const std::string& field, std::optional<double> min, std::optional<double> max) {
  RangeFilter r;
  r.field = field;
  r.min = min;
  r.max = max;
  return r;
}

TEST_F(StoreTest, EvaluationRoundTripWithFiltersAndPaging) {
  auto store = EvaluationStore::Open(path_);
  ASSERT_TRUE(store.ok()) << store.status();
  for (int i = 0; i < 25; ++i) {
    v1::Evaluation e =
        MakeEval("e" + std::to_string(i), i % 2 ? "jobA" : "jobB", i % 5 ? "actuator" : "analytic");
    ASSERT_TRUE((*store)->RecordDispatched(e).ok());
    if (i % 3 == 0) {
      e.set_status(v1::EVALUATION_STATUS_DONE);
      e.mutable_loads()->set_cfy(0.001 * i);
      e.set_finished_unix_us(200);
      e.set_compute_seconds(0.5);
      e.set_build_id("b1");
      ASSERT_TRUE((*store)->RecordFinished(e).ok());
    }
  }
  EXPECT_EQ(*(*store)->CountEvaluations({}), 25);
  EXPECT_EQ(*(*store)->CountEvaluations(Filter("jobA", v1::EVALUATION_STATUS_UNSPECIFIED, "")), 12);
  EXPECT_EQ(*(*store)->CountEvaluations(Filter("", v1::EVALUATION_STATUS_DONE, "")), 9);
  EXPECT_EQ(*(*store)->CountEvaluations(Filter("", v1::EVALUATION_STATUS_UNSPECIFIED, "analytic")),
            5);

  // Paging visits every row once, in insertion order.
  std::vector<std::string> seen;
  std::string token;
  do {
    auto page = (*store)->QueryEvaluations({}, 7, token);
    ASSERT_TRUE(page.ok());
    for (const auto& e : page->evaluations) seen.push_back(e.id());
    token = page->next_page_token;
  } while (!token.empty());
  ASSERT_EQ(seen.size(), 25u);
  EXPECT_EQ(seen.front(), "e0");
  EXPECT_EQ(seen.back(), "e24");

  auto done = (*store)->QueryEvaluations(Filter("", v1::EVALUATION_STATUS_DONE, ""), 100, "");
  ASSERT_TRUE(done.ok());
  const v1::Evaluation& e3 = done->evaluations[1];
  EXPECT_EQ(e3.id(), "e3");
  EXPECT_DOUBLE_EQ(e3.loads().cfy(), 0.003);
  EXPECT_EQ(e3.controls(0).name(), "main.theta0");
  EXPECT_DOUBLE_EQ(e3.controls(0).value_deg(), 7.25);
  EXPECT_EQ(e3.settings().radial(), 40);
  EXPECT_EQ(e3.build_id(), "b1");
  EXPECT_EQ(e3.point(), 2);

  EXPECT_FALSE((*store)->RecordFinished(MakeEval("never", "j", "m")).ok());
  EXPECT_EQ((*store)->QueryEvaluations({}, 100, "garbage").status().code(),
            absl::StatusCode::kInvalidArgument);
}

// job_ids (a sweep's jobs): any of them, with the other filters; a
// control range then goes row by row (narrowed), with the same answer.
TEST_F(StoreTest, AListOfJobsSelectsTheirEvaluationsOnly) {
  auto store = EvaluationStore::Open(path_);
  ASSERT_TRUE(store.ok()) << store.status();
  for (int i = 0; i < 30; ++i) {
    v1::Evaluation e =
        MakeEval(absl::StrCat("e", i), absl::StrCat("job", i % 3), i % 2 ? "actuator" : "analytic");
    e.mutable_controls(0)->set_value_deg(i);
    ASSERT_TRUE((*store)->RecordDispatched(e).ok());
  }
  auto count = [&](const EvaluationFilter& f) {
    auto n = (*store)->CountEvaluations(f);
    EXPECT_TRUE(n.ok()) << n.status();
    return n.ok() ? *n : -1;
  };
  EvaluationFilter f;
  f.job_ids = {"job0", "job2"};
  EXPECT_EQ(count(f), 20);
  f.job_ids = {"job1", "job1", "nosuchjob"};
  EXPECT_EQ(count(f), 10);
  f.job_ids = {"nosuchjob"};
  EXPECT_EQ(count(f), 0);
  f.job_ids = {"job0", "job2"};
  f.model = "actuator";
  EXPECT_EQ(count(f), 10);
  f.model.clear();
  f.job_id = "job1";  // both must hold
  EXPECT_EQ(count(f), 0);
  f.job_id = "job2";
  EXPECT_EQ(count(f), 10);
  f = {};
  f.job_ids = {"job0", "job1"};
  f.ranges.push_back(Range("main.theta0", 10, 19));  // e10 .. e19, of jobs 0 and 1
  EXPECT_EQ(count(f), 7);
  auto page = (*store)->QueryEvaluations(f, 100, "");
  ASSERT_TRUE(page.ok()) << page.status();
  for (const v1::Evaluation& e : page->evaluations) EXPECT_NE(e.job_id(), "job2") << e.id();
  f = {};
  f.job_ids.assign(kMaxFilterJobIds + 1, "job0");
  auto many = (*store)->CountEvaluations(f);
  EXPECT_EQ(many.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(many.status().message().find("job_ids: at most 10000"), std::string::npos)
      << many.status();
  f.job_ids.resize(kMaxFilterJobIds);
  EXPECT_EQ(count(f), 10);
}

TEST_F(StoreTest, JobsSurviveReopenWithHistory) {
  {
    auto store = EvaluationStore::Open(path_);
    ASSERT_TRUE(store.ok());
    v1::Job job;
    job.set_id("j1");
    job.set_status(v1::JOB_STATUS_RUNNING);
    job.mutable_request()->mutable_case_()->set_name("c");
    ASSERT_TRUE((*store)->PutJob(job).ok());
    v1::IterationRecord rec;
    rec.set_iteration(0);
    rec.set_residual_norm(3.5);
    ASSERT_TRUE((*store)->RecordIteration("j1", rec).ok());
    rec.set_iteration(1);
    ASSERT_TRUE((*store)->RecordIteration("j1", rec).ok());
  }
  auto store = EvaluationStore::Open(path_);
  ASSERT_TRUE(store.ok());
  auto job = (*store)->GetJob("j1");
  ASSERT_TRUE(job.ok());
  EXPECT_EQ(job->request().case_().name(), "c");
  EXPECT_EQ(job->history_size(), 2);
  EXPECT_EQ(*(*store)->UnfinishedJobIds(), std::vector<std::string>{"j1"});
  EXPECT_EQ((*store)->GetJob("nope").status().code(), absl::StatusCode::kNotFound);
}

TEST_F(StoreTest, ListsJobsInSubmissionOrderByStatusAndPage) {
  auto store = EvaluationStore::Open(path_);
  ASSERT_TRUE(store.ok());
  const v1::JobStatus statuses[] = {v1::JOB_STATUS_CONVERGED, v1::JOB_STATUS_FAILED,
                                    v1::JOB_STATUS_CONVERGED, v1::JOB_STATUS_RUNNING,
                                    v1::JOB_STATUS_CONVERGED};
  for (int i = 0; i < 5; ++i) {
    v1::Job job;
    job.set_id("j" + std::to_string(i));
    job.set_status(statuses[i]);
    ASSERT_TRUE((*store)->PutJob(job).ok());
  }
  auto ids = [&](v1::JobStatus status, int page_size) {
    std::vector<std::string> out;
    std::string token;
    do {
      auto page = (*store)->ListJobs(page_size, token, status);
      EXPECT_TRUE(page.ok()) << page.status();
      if (!page.ok()) break;
      for (const auto& j : page->jobs) out.push_back(j.id());
      token = page->next_page_token;
    } while (!token.empty());
    return out;
  };
  using V = std::vector<std::string>;
  EXPECT_EQ(ids(v1::JOB_STATUS_UNSPECIFIED, 100), (V{"j0", "j1", "j2", "j3", "j4"}));
  EXPECT_EQ(ids(v1::JOB_STATUS_CONVERGED, 100), (V{"j0", "j2", "j4"}));
  EXPECT_EQ(ids(v1::JOB_STATUS_CONVERGED, 1), (V{"j0", "j2", "j4"}));  // paged
  EXPECT_EQ(ids(v1::JOB_STATUS_FAILED, 2), (V{"j1"}));
  EXPECT_EQ(ids(v1::JOB_STATUS_CANCELLED, 2), V{});
}

TEST_F(StoreTest, RefusesNewerSchema) {
  { ASSERT_TRUE(EvaluationStore::Open(path_).ok()); }
  sqlite3* db;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
  sqlite3_exec(db, "PRAGMA user_version=99", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  auto store = EvaluationStore::Open(path_);
  ASSERT_FALSE(store.ok());
  EXPECT_NE(store.status().message().find("newer"), std::string::npos) << store.status();
}

TEST_F(StoreTest, RefusesAFileThatIsNotAStoreAndLeavesItAlone) {
  const std::string junk(8192, 'x');
  std::ofstream(path_) << junk;
  auto store = EvaluationStore::Open(path_);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), absl::StatusCode::kFailedPrecondition);
  std::ifstream in(path_);
  std::string content((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(content, junk);
}

// A store written by schema version 1 (before evaluation reuse): opened by
// today's trimd it migrates forward and keeps its rows.
TEST_F(StoreTest, MigratesAVersionOneStore) {
  sqlite3* db;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
  const char* v1 = R"sql(
CREATE TABLE jobs (id TEXT PRIMARY KEY, status INTEGER NOT NULL, message TEXT NOT NULL,
  created_us INTEGER NOT NULL, finished_us INTEGER NOT NULL, evaluations INTEGER NOT NULL,
  job BLOB NOT NULL);
CREATE TABLE iterations (job_id TEXT NOT NULL, layer INTEGER NOT NULL, iteration INTEGER NOT NULL,
  record BLOB NOT NULL, PRIMARY KEY (job_id, layer, iteration));
CREATE TABLE evaluations (seq INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT NOT NULL UNIQUE,
  job_id TEXT NOT NULL, layer INTEGER NOT NULL, iteration INTEGER NOT NULL, point INTEGER NOT NULL,
  model TEXT NOT NULL, model_settings TEXT NOT NULL, status INTEGER NOT NULL, controls TEXT NOT NULL,
  cfx REAL, cfy REAL, cfz REAL, cmx REAL, cmy REAL, cmz REAL, rotor_loads BLOB,
  worker TEXT NOT NULL DEFAULT '', message TEXT NOT NULL DEFAULT '',
  dispatched_us INTEGER NOT NULL DEFAULT 0, finished_us INTEGER NOT NULL DEFAULT 0,
  compute_s REAL NOT NULL DEFAULT 0, build_id TEXT NOT NULL DEFAULT '');
INSERT INTO evaluations (id, job_id, layer, iteration, point, model, model_settings, status,
  controls, cfy) VALUES ('old-1', 'oldjob', 0, 0, 0, 'actuator', '{}', 3,
  '{"main.theta0": 8.0}', 0.0042);
PRAGMA user_version = 1;
)sql";
  ASSERT_EQ(sqlite3_exec(db, v1, nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);

  auto store = EvaluationStore::Open(path_);
  ASSERT_TRUE(store.ok()) << store.status();
  auto old = (*store)->GetEvaluation("old-1");
  ASSERT_TRUE(old.ok());
  ASSERT_TRUE(old->has_value());
  EXPECT_DOUBLE_EQ((**old).loads().cfy(), 0.0042);
  EXPECT_EQ((**old).content_key(), "");  // unknown identity: never reused
  EXPECT_EQ((**old).attempts(), 0);

  ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st;
  sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(st, 0), kSchemaVersion);
  sqlite3_finalize(st);
  sqlite3_close(db);
}

// Each finished result carries a SHA-256 checked when it is read for reuse
// or replay: a stored value changed afterwards (here CFY x 10, as a flipped
// byte would) is not served, and an older intact copy is.
TEST_F(StoreTest, AResultThatFailsItsChecksumIsNotReused) {
  std::vector<std::string> log;
  auto store = EvaluationStore::Open(path_);
  ASSERT_TRUE(store.ok());
  for (const char* id : {"older", "newer"}) {
    v1::Evaluation e = MakeEval(id, "j1", "actuator");
    e.set_content_key("k1");
    ASSERT_TRUE((*store)->RecordDispatched(e).ok());
    e.set_status(v1::EVALUATION_STATUS_DONE);
    e.mutable_loads()->set_cfy(0.005);
    e.add_rotor_loads()->mutable_loads()->set_cfy(0.005);
    ASSERT_TRUE((*store)->RecordFinished(e).ok());
  }
  EXPECT_EQ((**(*store)->FindReusable("k1")).id(), "newer");
  store->reset();
  {
    sqlite3* db;
    ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "UPDATE evaluations SET cfy = cfy * 10 WHERE id = 'newer'", nullptr,
                           nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(db);
  }
  store = EvaluationStore::Open(path_);
  ASSERT_TRUE(store.ok());
  (*store)->EnableGroupCommit({[&](const std::string& line) { log.push_back(line); }});
  auto hit = (*store)->FindReusable("k1");
  ASSERT_TRUE(hit.ok() && hit->has_value());
  EXPECT_EQ((**hit).id(), "older");
  EXPECT_DOUBLE_EQ((**hit).loads().cfy(), 0.005);
  EXPECT_FALSE((*(*store)->GetEvaluation("newer")).has_value());
  EXPECT_TRUE((*(*store)->GetEvaluation("older")).has_value());
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log[0], "store " + path_ +
                        ": evaluation newer's stored result fails its checksum (changed since it "
                        "was written): not reused, computed again");
}

TEST_F(StoreTest, ReusableLookupIgnoresCacheHitsAndInvalidated) {
  auto store = EvaluationStore::Open(path_);
  ASSERT_TRUE(store.ok());
  v1::Evaluation e = MakeEval("a", "j1", "actuator");
  e.set_content_key("k1");
  ASSERT_TRUE((*store)->RecordDispatched(e).ok());
  EXPECT_FALSE((*(*store)->FindReusable("k1")).has_value());  // not finished yet
  e.set_status(v1::EVALUATION_STATUS_DONE);
  e.mutable_loads()->set_cfy(0.5);
  ASSERT_TRUE((*store)->RecordFinished(e).ok());
  auto hit = (*store)->FindReusable("k1");
  ASSERT_TRUE(hit.ok() && hit->has_value());
  EXPECT_EQ((**hit).id(), "a");
  InvalidateFilter of_job;
  of_job.job_id = "j1";
  EXPECT_EQ((*store)->Invalidate(of_job)->invalidated, 1);
  EXPECT_FALSE((*(*store)->FindReusable("k1")).has_value());
  EXPECT_FALSE((*store)->Invalidate(InvalidateFilter{}).ok());
}

// Each result is attributed to the credential of the worker that computed
// it; invalidating a credential's results marks exactly those, and names
// the jobs that computed or reused one of them.
TEST_F(StoreTest, AWorkerCredentialsResultsAreInvalidatedWithTheJobsThatUsedThem) {
  auto store = EvaluationStore::Open(path_);
  ASSERT_TRUE(store.ok());
  auto finish = [&](v1::Evaluation e) {
    ASSERT_TRUE((*store)->RecordDispatched(e).ok());
    e.set_status(v1::EVALUATION_STATUS_DONE);
    e.mutable_loads()->set_cfy(0.5);
    ASSERT_TRUE((*store)->RecordFinished(e).ok());
  };
  v1::Evaluation bad = MakeEval("bad", "j1", "actuator");
  bad.set_content_key("k-bad");
  bad.set_worker("node-7");
  bad.set_worker_credential("rogue");
  finish(bad);
  v1::Evaluation good = MakeEval("good", "j1", "actuator");
  good.set_content_key("k-good");
  good.set_worker("node-7");  // the same self-given name, another credential
  good.set_worker_credential("cluster");
  finish(good);
  v1::Evaluation reused = MakeEval("reused", "j2", "actuator");
  reused.set_content_key("k-bad");
  reused.set_cache_hit(true);
  reused.set_source_evaluation_id("bad");
  reused.set_worker_credential("rogue");
  finish(reused);
  v1::Evaluation other = MakeEval("other", "j3", "actuator");
  other.set_content_key("k-good");
  other.set_worker_credential("cluster");
  finish(other);

  EvaluationFilter by_credential;
  by_credential.worker_credential = "rogue";
  auto rows = (*store)->QueryEvaluations(by_credential, 10, "");
  ASSERT_TRUE(rows.ok()) << rows.status();
  ASSERT_EQ(rows->evaluations.size(), 2u);
  EXPECT_EQ(rows->evaluations[0].worker_credential(), "rogue");

  InvalidateFilter f;
  f.worker_credential = "rogue";
  auto r = (*store)->Invalidate(f);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->invalidated, 1);  // the computed one; the cache hit is a copy
  EXPECT_EQ(r->affected_job_ids, (std::vector<std::string>{"j1", "j2"}));
  EXPECT_FALSE((*(*store)->FindReusable("k-bad")).has_value());
  EXPECT_TRUE((*(*store)->FindReusable("k-good")).has_value());
  // Every given filter must hold.
  InvalidateFilter both;
  both.worker = "node-7";
  both.worker_credential = "nobody";
  EXPECT_EQ((*store)->Invalidate(both)->invalidated, 0);
}

// A client sees only the jobs it submitted and their evaluations.
TEST_F(StoreTest, AnOwnersJobsAndEvaluationsAreSelectedByOwner) {
  auto store = EvaluationStore::Open(path_);
  ASSERT_TRUE(store.ok());
  for (const auto& [id, owner] : {std::pair{"ja", "alice"}, {"jb", "bob"}, {"ja2", "alice"}}) {
    v1::Job job;
    job.set_id(id);
    job.set_owner(owner);
    job.set_status(v1::JOB_STATUS_RUNNING);
    ASSERT_TRUE((*store)->PutJob(job).ok());
    ASSERT_TRUE((*store)->RecordDispatched(MakeEval(std::string(id) + "-e", id, "actuator")).ok());
  }
  JobFilter jobs_of_alice;
  jobs_of_alice.owner = "alice";
  auto page = (*store)->ListJobs(10, "", jobs_of_alice);
  ASSERT_TRUE(page.ok()) << page.status();
  ASSERT_EQ(page->jobs.size(), 2u);
  EXPECT_EQ(page->jobs[0].id(), "ja");
  EXPECT_EQ(page->jobs[0].owner(), "alice");
  EXPECT_EQ(page->jobs[1].id(), "ja2");
  EXPECT_EQ((*store)->ListJobs(10, "", JobFilter{})->jobs.size(), 3u);
  EvaluationFilter evals_of_bob;
  evals_of_bob.owner = "bob";
  auto rows = (*store)->QueryEvaluations(evals_of_bob, 10, "");
  ASSERT_TRUE(rows.ok()) << rows.status();
  ASSERT_EQ(rows->evaluations.size(), 1u);
  EXPECT_EQ(rows->evaluations[0].job_id(), "jb");
  // The owner is a typed column of job_table too.
  sqlite3* db;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT count(*) FROM job_table WHERE owner = 'alice'", -1, &st,
                               nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(st, 0), 2);
  sqlite3_finalize(st);
  sqlite3_close(db);
}

// One trimd per store: a second open of the same file is refused, naming the
// holder, until the first one closes it (the kernel drops the lock with it).
TEST_F(StoreTest, ASecondOpenOfTheSameStoreIsRefusedUntilTheFirstCloses) {
  auto first = EvaluationStore::Open(path_);
  ASSERT_TRUE(first.ok()) << first.status();
  auto second = EvaluationStore::Open(path_);
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), absl::StatusCode::kFailedPrecondition);
  const std::string pid = "pid " + std::to_string(getpid()) + " on ";
  EXPECT_NE(std::string(second.status().message())
                .find(path_ + ": store in use by another trimd (" + pid),
            std::string::npos)
      << second.status();
  EXPECT_NE(std::string(second.status().message()).find("give this trimd another --store"),
            std::string::npos);
  first->reset();
  auto again = EvaluationStore::Open(path_);
  EXPECT_TRUE(again.ok()) << again.status();
}

// The lock is on the database file's identity, not its name: a symbolic or
// a hard link to an open store is refused too (two trimds would otherwise
// resume the same jobs, each with a WAL of its own name).
// A SQLite file of another program is refused, not taken over; a store
// from before application ids (rotortrim's tables, application_id 0) is
// adopted and marked; a new file becomes a store.
TEST_F(StoreTest, AnotherProgramsDatabaseIsRefusedAndOurOwnIsMarked) {
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE accounts (id INTEGER, owner TEXT)", nullptr, nullptr,
                           nullptr),
              SQLITE_OK);
    sqlite3_close(db);
  }
  auto other = EvaluationStore::Open(path_);
  ASSERT_FALSE(other.ok());
  EXPECT_EQ(other.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(std::string(other.status().message())
                .find(path_ + ": not a rotortrim store (SQLite application_id 0, 1 schema "
                              "entries, not rotortrim's tables)"),
            std::string::npos)
      << other.status();
  std::remove(path_.c_str());

  auto fresh = EvaluationStore::Open(path_);
  ASSERT_TRUE(fresh.ok()) << fresh.status();
  EXPECT_TRUE((*fresh)->CheckIntegrity().ok());
  fresh->reset();
  auto application_id = [&] {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(db, "PRAGMA application_id", -1, &st, nullptr);
    int64_t id = -1;
    if (sqlite3_step(st) == SQLITE_ROW) id = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    sqlite3_close(db);
    return id;
  };
  EXPECT_EQ(application_id(), kApplicationId);
  {  // as a store written before application ids
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "PRAGMA application_id=0", nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  }
  EXPECT_EQ(application_id(), 0);
  auto older = EvaluationStore::Open(path_);
  ASSERT_TRUE(older.ok()) << older.status();
  older->reset();
  EXPECT_EQ(application_id(), kApplicationId);
}

// A damaged file is reported by the integrity check (run by trimd in the
// background, so that opening a large store does not wait for it).
TEST_F(StoreTest, TheIntegrityCheckReportsADamagedStore) {
  {
    auto store = EvaluationStore::Open(path_);
    ASSERT_TRUE(store.ok()) << store.status();
    v1::Job job;
    for (int i = 0; i < 200; ++i) {
      job.set_id("job-" + std::to_string(i));
      job.set_message(std::string(2000, 'x'));
      ASSERT_TRUE((*store)->PutJob(job).ok());
    }
  }
  {  // overwrite a page in the middle of the file
    std::FILE* f = std::fopen(path_.c_str(), "r+b");
    ASSERT_NE(f, nullptr);
    std::fseek(f, 8 * 4096, SEEK_SET);
    const std::string junk(4096, '\x5a');
    std::fwrite(junk.data(), 1, junk.size(), f);
    std::fclose(f);
  }
  auto store = EvaluationStore::Open(path_);
  ASSERT_TRUE(store.ok()) << store.status();
  const absl::Status s = (*store)->CheckIntegrity();
  EXPECT_EQ(s.code(), absl::StatusCode::kDataLoss) << s;
  EXPECT_NE(std::string(s.message()).find(path_ + ": SQLite's integrity check fails ("),
            std::string::npos)
      << s;
}

TEST_F(StoreTest, ALinkToAnOpenStoreIsRefused) {
  auto first = EvaluationStore::Open(path_);
  ASSERT_TRUE(first.ok()) << first.status();
  const std::string symlink = path_ + "-symlink", hardlink = path_ + "-hardlink";
  ASSERT_EQ(::symlink(path_.c_str(), symlink.c_str()), 0);
  ASSERT_EQ(::link(path_.c_str(), hardlink.c_str()), 0);
  for (const std::string& other : {symlink, hardlink}) {
    auto second = EvaluationStore::Open(other);
    ASSERT_FALSE(second.ok()) << other;
    EXPECT_EQ(second.status().code(), absl::StatusCode::kFailedPrecondition);
    EXPECT_NE(std::string(second.status().message())
                  .find(other + ": store in use by another trimd under another name"),
              std::string::npos)
        << second.status();
  }
  first->reset();
  auto again = EvaluationStore::Open(hardlink);
  EXPECT_TRUE(again.ok()) << again.status();
  std::remove(symlink.c_str());
  std::remove((symlink + ".lock").c_str());
  std::remove((hardlink + ".lock").c_str());
}

// Schema v4 from a store the previous trimd wrote (tests/store/fixtures/
// v3-ct-forward.sql: `sqlite3 .dump` of `trimctl solve cases/ct-forward.yaml
// --local` at schema v3): the job's case name and flight condition, every
// evaluation's controls and per-rotor results become readable by SQL alone,
// and they agree with what the store decodes from the blobs.
class MigrationTest : public StoreTest {
 protected:
  void LoadFixture() {
    std::ifstream in(std::string(ROTORTRIM_SOURCE_DIR) + "/tests/store/fixtures/v3-ct-forward.sql");
    ASSERT_TRUE(in) << "fixture missing";
    std::stringstream sql;
    sql << in.rdbuf();
    sqlite3* db;
    ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    char* err = nullptr;
    ASSERT_EQ(sqlite3_exec(db, sql.str().c_str(), nullptr, nullptr, &err), SQLITE_OK)
        << (err ? err : "");
    sqlite3_close(db);
  }
  // Runs `sql` on a connection of its own: the rows as text, "NULL" for null.
  std::vector<std::vector<std::string>> Query(const std::string& sql) {
    std::vector<std::vector<std::string>> rows;
    sqlite3* db;
    EXPECT_EQ(sqlite3_open_v2(path_.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
    sqlite3_stmt* st = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK)
        << sql << ": " << sqlite3_errmsg(db);
    while (st && sqlite3_step(st) == SQLITE_ROW) {
      std::vector<std::string> row;
      for (int i = 0; i < sqlite3_column_count(st); ++i) {
        if (sqlite3_column_type(st, i) == SQLITE_FLOAT) {  // every digit
          row.push_back(absl::StrFormat("%.17g", sqlite3_column_double(st, i)));
          continue;
        }
        const unsigned char* t = sqlite3_column_text(st, i);
        row.push_back(t ? reinterpret_cast<const char*>(t) : "NULL");
      }
      rows.push_back(std::move(row));
    }
    sqlite3_finalize(st);
    sqlite3_close(db);
    return rows;
  }
};

TEST_F(MigrationTest, AVersionThreeStoreOfTheLastTrimdMigratesWithItsData) {
  LoadFixture();
  ASSERT_EQ(Query("PRAGMA user_version")[0][0], "3");
  const int64_t evaluations = std::stoll(Query("SELECT count(*) FROM evaluations")[0][0]);
  ASSERT_GT(evaluations, 4);
  {
    auto store = EvaluationStore::Open(path_);
    ASSERT_TRUE(store.ok()) << store.status();
  }
  EXPECT_EQ(Query("PRAGMA user_version")[0][0], std::to_string(kSchemaVersion));

  // The job: its case name and flight condition, typed.
  auto job = Query(
      "SELECT case_name, status, layers, advance_ratio, speed_m_s, density_kg_m3, "
      "speed_of_sound_m_s, tip_speed_m_s, created, wall_s > 0 FROM job_table");
  ASSERT_EQ(job.size(), 1u);
  EXPECT_EQ(job[0][0], "ct-forward");
  EXPECT_EQ(job[0][1], "converged");
  EXPECT_EQ(job[0][2], "1");
  EXPECT_DOUBLE_EQ(std::stod(job[0][3]), 0.3);
  EXPECT_NEAR(std::stod(job[0][4]), 0.3 * 0.439 * 340.3, 1e-9);  // V = mu M_tip a
  EXPECT_DOUBLE_EQ(std::stod(job[0][5]), 1.225);
  EXPECT_DOUBLE_EQ(std::stod(job[0][6]), 340.3);
  EXPECT_NEAR(std::stod(job[0][7]), 0.439 * 340.3, 1e-9);
  EXPECT_EQ(job[0][8].back(), 'Z');  // ISO 8601, UTC
  EXPECT_EQ(job[0][9], "1");
  auto rotors = Query("SELECT rotor, radius_m, tip_mach, advance_ratio FROM job_rotors");
  ASSERT_EQ(rotors.size(), 1u);
  EXPECT_EQ(rotors[0][0], "main");
  EXPECT_DOUBLE_EQ(std::stod(rotors[0][1]), 1.143);
  EXPECT_NEAR(std::stod(rotors[0][2]), 0.439, 1e-12);
  EXPECT_NEAR(std::stod(rotors[0][3]), 0.3, 1e-12);

  // Every evaluation: four controls and one rotor as rows, and one row of
  // evaluation_table with a column for each.
  EXPECT_EQ(Query("SELECT count(*) FROM evaluation_controls")[0][0],
            std::to_string(4 * evaluations));
  EXPECT_EQ(Query("SELECT count(*) FROM evaluation_rotors")[0][0], std::to_string(evaluations));
  auto table = Query(
      "SELECT id, case_name, layer, advance_ratio, main_theta0_deg, main_theta1c_deg, "
      "main_theta1s_deg, main_shaft_deg, CFY, main_CT, main_CFY, main_beta1s_deg, finished FROM "
      "evaluation_table ORDER BY id");
  ASSERT_EQ(static_cast<int64_t>(table.size()), evaluations);

  auto store = EvaluationStore::Open(path_);
  ASSERT_TRUE(store.ok()) << store.status();
  for (const auto& row : table) {
    auto e = (*store)->GetEvaluation(row[0]);
    ASSERT_TRUE(e.ok() && e->has_value()) << row[0];
    const v1::Evaluation& ev = **e;
    EXPECT_EQ(row[1], "ct-forward");
    EXPECT_EQ(row[2], "1");  // 1-based, as trimctl shows it
    EXPECT_DOUBLE_EQ(std::stod(row[3]), 0.3);
    std::map<std::string, double> controls;
    for (const auto& c : ev.controls()) controls[c.name()] = c.value_deg();
    EXPECT_NEAR(std::stod(row[4]), controls.at("main.theta0"), 1e-12);
    EXPECT_NEAR(std::stod(row[5]), controls.at("main.theta1c"), 1e-12);
    EXPECT_NEAR(std::stod(row[6]), controls.at("main.theta1s"), 1e-12);
    EXPECT_NEAR(std::stod(row[7]), controls.at("main.shaft"), 1e-12);
    EXPECT_DOUBLE_EQ(std::stod(row[8]), ev.loads().cfy());
    ASSERT_EQ(ev.rotor_loads_size(), 1);
    EXPECT_DOUBLE_EQ(std::stod(row[9]), ev.rotor_loads(0).ct());
    EXPECT_DOUBLE_EQ(std::stod(row[10]), ev.rotor_loads(0).loads().cfy());
    EXPECT_NEAR(std::stod(row[11]), ev.rotor_loads(0).beta1s_deg(), 1e-12);
    EXPECT_EQ(row[12].back(), 'Z');
  }

  // The migrated rows answer flight-condition and control ranges.
  EvaluationFilter at_mu;
  at_mu.ranges.push_back(Range("advance_ratio", 0.3, 0.3));
  EXPECT_EQ(*(*store)->CountEvaluations(at_mu), evaluations);
  at_mu.ranges[0] = Range("advance_ratio", 0.31, std::nullopt);
  EXPECT_EQ(*(*store)->CountEvaluations(at_mu), 0);
  EvaluationFilter by_case;
  by_case.case_name = "ct-forward";
  EXPECT_EQ(*(*store)->CountEvaluations(by_case), evaluations);
  auto jobs = (*store)->ListJobs(10, "", JobFilter{});
  ASSERT_TRUE(jobs.ok());
  ASSERT_EQ(jobs->jobs.size(), 1u);
  EXPECT_EQ(jobs->jobs[0].case_name(), "ct-forward");
}

// A job whose rotors differ: each rotor's own tip Mach number and advance
// ratio, besides the job's (the reference rotor's) flight condition.
TEST_F(MigrationTest, EachRotorOfAJobHasItsOwnTipMachAndAdvanceRatio) {
  v1::Job job;
  job.set_id("tandem");
  v1::Case* c = job.mutable_request()->mutable_case_();
  c->set_name("tandem");
  c->mutable_flight()->set_speed_m_s(40);
  c->mutable_flight()->set_density_kg_m3(1.225);
  c->mutable_flight()->set_speed_of_sound_m_s(340);
  c->mutable_reference()->set_rotor("front");
  for (const auto& [name, radius, mach] : std::vector<std::tuple<std::string, double, double>>{
           {"front", 1.0, 0.5}, {"rear", 2.0, 0.6}}) {
    v1::Rotor* r = c->add_rotors();
    r->set_name(name);
    r->set_blades(2);
    r->set_radius_m(radius);
    r->set_chord_m(0.1);
    r->set_tip_mach(mach);
    r->mutable_airfoil()->set_builtin("naca0012");
    r->add_hub_m(name == "front" ? 0 : 3);
    r->add_hub_m(0);
    r->add_hub_m(0);
  }
  {
    auto store = EvaluationStore::Open(path_);
    ASSERT_TRUE(store.ok()) << store.status();
    ASSERT_TRUE((*store)->PutJob(job).ok());
  }
  auto j = Query("SELECT speed_m_s, advance_ratio, tip_speed_m_s FROM job_table");
  ASSERT_EQ(j.size(), 1u);
  EXPECT_DOUBLE_EQ(std::stod(j[0][0]), 40);
  EXPECT_NEAR(std::stod(j[0][1]), 40 / (0.5 * 340), 1e-12);  // the reference rotor's
  EXPECT_NEAR(std::stod(j[0][2]), 0.5 * 340, 1e-9);
  auto rotors = Query("SELECT rotor, tip_mach, advance_ratio FROM job_rotors ORDER BY rotor");
  ASSERT_EQ(rotors.size(), 2u);
  EXPECT_EQ(rotors[1][0], "rear");
  EXPECT_NEAR(std::stod(rotors[0][1]), 0.5, 1e-12);
  EXPECT_NEAR(std::stod(rotors[1][1]), 0.6, 1e-12);
  EXPECT_NEAR(std::stod(rotors[1][2]), 40 / (0.6 * 340), 1e-12);
}

// What trimd writes now fills the same tables, and the filters of
// QueryEvaluations select on them.
TEST_F(StoreTest, NewRecordsAreQueryableByCaseFlightControlsAndLoads) {
  auto store = EvaluationStore::Open(path_);
  ASSERT_TRUE(store.ok()) << store.status();
  for (int j = 0; j < 3; ++j) {
    v1::Job job;
    job.set_id("job" + std::to_string(j));
    job.set_status(v1::JOB_STATUS_CONVERGED);
    job.set_created_unix_us(1000 * (j + 1));
    v1::Case* c = job.mutable_request()->mutable_case_();
    c->set_name(j == 2 ? "other" : "sweep");
    c->mutable_flight()->set_advance_ratio(0.1 * (j + 1));
    c->mutable_flight()->set_density_kg_m3(1.2);
    c->mutable_flight()->set_speed_of_sound_m_s(340);
    job.mutable_request()->add_layers()->set_model("analytic");
    ASSERT_TRUE((*store)->PutJob(job).ok());
    for (int i = 0; i < 4; ++i) {
      v1::Evaluation e = MakeEval(absl::StrCat("job", j, "-", i), job.id(), "analytic");
      e.set_layer(i % 2);
      e.set_worker(i == 3 ? "w2" : "w1");
      e.mutable_controls(0)->set_value_deg(4.0 + i);  // main.theta0 4, 5, 6, 7
      ASSERT_TRUE((*store)->RecordDispatched(e).ok());
      e.set_status(v1::EVALUATION_STATUS_DONE);
      e.mutable_loads()->set_cfy(0.002 * (i + 1));
      v1::RotorLoads* r = e.add_rotor_loads();
      r->set_rotor("main");
      r->set_ct(0.001 * (i + 1));
      e.set_finished_unix_us(10'000 * (j + 1) + i);
      ASSERT_TRUE((*store)->RecordFinished(e).ok());
    }
  }
  auto count = [&](const EvaluationFilter& f) {
    auto n = (*store)->CountEvaluations(f);
    EXPECT_TRUE(n.ok()) << n.status();
    return n.ok() ? *n : -1;
  };
  auto where = [](std::string field, std::optional<double> lo, std::optional<double> hi) {
    EvaluationFilter f;
    f.ranges.push_back(Range(field, lo, hi));
    return f;
  };
  EvaluationFilter f;
  f.case_name = "sweep";
  EXPECT_EQ(count(f), 8);
  f = {};
  f.layer = 1;
  EXPECT_EQ(count(f), 6);
  f = {};
  f.worker = "w2";
  EXPECT_EQ(count(f), 3);
  f = {};
  f.finished_since_us = 20'000;
  f.finished_until_us = 30'000;
  EXPECT_EQ(count(f), 4);
  EXPECT_EQ(count(where("advance_ratio", 0.15, 0.25)), 4);
  EXPECT_EQ(count(where("speed_m_s", std::nullopt, 1e9)), 0);  // no rotor: no speed
  EXPECT_EQ(count(where("density_kg_m3", 1.2, 1.2)), 12);
  EXPECT_EQ(count(where("main.theta0", 5, 6)), 6);  // degrees
  EXPECT_EQ(count(where("CFY", 0.005, std::nullopt)), 6);
  EXPECT_EQ(count(where("main.CT", 0.0035, std::nullopt)), 3);
  EvaluationFilter open = where("main.theta0", 5, 6);
  open.ranges[0].min_inclusive = false;
  EXPECT_EQ(count(open), 3);
  auto bad = (*store)->CountEvaluations(where("main.theta9", 1, 2));
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("'main.theta9'"), std::string::npos) << bad.status();

  // Sorted, descending, paged by offset: every row once.
  f = {};
  f.sort = "-CFY";
  std::vector<double> cfy;
  std::string token;
  do {
    auto page = (*store)->QueryEvaluations(f, 5, token);
    ASSERT_TRUE(page.ok()) << page.status();
    for (const auto& e : page->evaluations) cfy.push_back(e.loads().cfy());
    token = page->next_page_token;
  } while (!token.empty());
  ASSERT_EQ(cfy.size(), 12u);
  EXPECT_TRUE(std::is_sorted(cfy.rbegin(), cfy.rend()));

  JobFilter jf;
  jf.case_name = "sweep";
  jf.created_since_us = 2000;
  auto jobs = (*store)->ListJobs(10, "", jf);
  ASSERT_TRUE(jobs.ok());
  ASSERT_EQ(jobs->jobs.size(), 1u);
  EXPECT_EQ(jobs->jobs[0].id(), "job1");
  EXPECT_EQ(jobs->jobs[0].case_name(), "sweep");

  // A case's name selects the points of a sweep of it too, not another case
  // whose name starts alike.
  for (const char* name : {"sweep [flight.advance_ratio=0.4]", "sweeper", "sweep[x]"}) {
    v1::Job job;
    job.set_id(name);
    job.set_created_unix_us(5000);
    job.mutable_request()->mutable_case_()->set_name(name);
    ASSERT_TRUE((*store)->PutJob(job).ok());
    v1::Evaluation e = MakeEval(absl::StrCat(name, "-e"), name, "analytic");
    ASSERT_TRUE((*store)->RecordDispatched(e).ok());
  }
  jobs = (*store)->ListJobs(10, "", jf);
  ASSERT_TRUE(jobs.ok());
  ASSERT_EQ(jobs->jobs.size(), 2u);
  EXPECT_EQ(jobs->jobs[1].case_name(), "sweep [flight.advance_ratio=0.4]");
  f = {};
  f.case_name = "sweep";
  EXPECT_EQ(count(f), 9);
}

TEST(StoreLockTest, NetworkFilesystemsAreToldFromLocalOnes) {
  EXPECT_EQ(NetworkFilesystemName(0x6969), "nfs");
  EXPECT_EQ(NetworkFilesystemName(0x0bd00bd0), "lustre");
  EXPECT_EQ(NetworkFilesystemName(0x47504653), "gpfs");
  EXPECT_EQ(NetworkFilesystemName(static_cast<long>(0xff534d42u)), "cifs");
  EXPECT_EQ(NetworkFilesystemName(0xef53), "");      // ext4
  EXPECT_EQ(NetworkFilesystemName(0x58465342), "");  // xfs
  EXPECT_EQ(NetworkFilesystemName(0x01021994), "");  // tmpfs
  EXPECT_EQ(NetworkFilesystemOf("/tmp/x.sqlite"), NetworkFilesystemOf("/tmp/y.sqlite"));
}

TEST(ContentKeyTest, Sha256MatchesKnownVectors) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex(std::string(1000, 'a')),
            "41edece42d63e8d9bf515a9ba6932e1c20cbc9f5a5d134645adb5db1b9737ea3");
}

TEST(ContentKeyTest, KeyDependsOnPhysicsAndControlsOnly) {
  v1::Case c;
  c.set_name("one");
  c.add_rotors()->set_radius_m(1.0);
  v1::Layer layer;
  layer.set_model("actuator");
  layer.set_radial(40);
  layer.set_max_iterations(20);
  google::protobuf::RepeatedPtrField<v1::ControlValue> controls;
  v1::ControlValue* t = controls.Add();
  t->set_name("main.theta0");
  t->set_value_deg(8.0);
  const std::string key = ContentKey(c, layer, controls);

  v1::Case renamed = c;
  renamed.set_name("two");
  v1::Layer newton = layer;
  newton.set_max_iterations(5);
  newton.set_jacobian_step_deg(0.2);
  newton.add_start_shift_deg(0.5);  // warm starts move the solve, not a result
  newton.add_initial_jacobian_per_deg(1e-3);
  newton.set_first_jacobian("fd");
  EXPECT_EQ(ContentKey(renamed, newton, controls), key);  // not physics
  t->set_value_deg(8.0 + 1e-12);
  EXPECT_EQ(ContentKey(c, layer, controls), key);  // equal to 1e-9 deg
  t->set_value_deg(8.0 + 1e-6);
  EXPECT_NE(ContentKey(c, layer, controls), key);
  t->set_value_deg(8.0);
  v1::Layer finer = layer;
  finer.set_radial(41);
  EXPECT_NE(ContentKey(c, finer, controls), key);
  v1::Case bigger = c;
  bigger.mutable_rotors(0)->set_radius_m(1.1);
  EXPECT_NE(ContentKey(bigger, layer, controls), key);
}

TEST(ContentKeyTest, KeyHoldsTheBuiltInModelsRevision) {
  v1::Case c;
  c.add_rotors()->set_radius_m(1.0);
  v1::Layer layer;
  layer.set_model("unsteady");
  google::protobuf::RepeatedPtrField<v1::ControlValue> controls;
  controls.Add()->set_name("main.theta0");
  const int now = core::BuiltinModelRevision("unsteady");
  ASSERT_GE(now, 1);
  // This build's key is the key at this build's revision, and a stored
  // evaluation of another revision has another key (it is never reused).
  EXPECT_EQ(ContentKey(c, layer, controls), ContentKey(c, layer, controls, now));
  EXPECT_NE(ContentKey(c, layer, controls, now + 1), ContentKey(c, layer, controls, now));
  EXPECT_NE(ContentKey(c, layer, controls, 0), ContentKey(c, layer, controls, now));
}

TEST(ContentKeyTest, ExternalSolverNameAndSettingsAreInTheKeyInAnyOrder) {
  v1::Case c;
  c.add_rotors()->set_radius_m(1.0);
  google::protobuf::RepeatedPtrField<v1::ControlValue> controls;
  controls.Add()->set_name("main.theta0");
  v1::Layer a;
  a.set_model("external");
  a.mutable_external()->set_solver("cfd");
  auto& sa = *a.mutable_external()->mutable_settings();
  sa["grid"] = "L2";
  sa["cfl"] = "5";
  sa["version"] = "3.1";
  v1::Layer b;  // the same settings inserted in another order
  b.set_model("external");
  b.mutable_external()->set_solver("cfd");
  auto& sb = *b.mutable_external()->mutable_settings();
  sb["version"] = "3.1";
  sb["cfl"] = "5";
  sb["grid"] = "L2";
  b.set_deadline_s(60);  // how long to wait is not what is computed
  const std::string key = ContentKey(c, a, controls);
  EXPECT_EQ(ContentKey(c, b, controls), key);
  sb["version"] = "3.2";
  EXPECT_NE(ContentKey(c, b, controls), key);
  v1::Layer other = a;
  other.mutable_external()->set_solver("cfd2");
  EXPECT_NE(ContentKey(c, other, controls), key);
}

}  // namespace
}  // namespace rotortrim::store
