// Service tests with real processes on loopback: trimd, mpirun trim-worker
// jobs, trimctl, and the SQLite store file they leave behind.
#include <arpa/inet.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "rotortrim/v1/trim.grpc.pb.h"
#include "tests/integration/process.h"
#include "tests/integration/small_case.h"

namespace rotortrim::testing {
namespace {

const std::string kTrimd = TrimdUnderTest(TRIMD_PATH);
const std::string kTrimctl = TRIMCTL_PATH;
const std::string kWorker = WORKER_PATH;

class ServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/rotortrim-it-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    case_path_ = dir_ + "/forward.yaml";
    std::ofstream(case_path_) << kForwardCase;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Starts trimd with `workers` local mpirun jobs; returns its address.
  std::string StartTrimd(int workers, int ranks = 1, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {kTrimd,
                                     "--listen",
                                     "127.0.0.1:0",
                                     "--store",
                                     dir_ + "/store.sqlite",
                                     "--local-workers",
                                     std::to_string(workers),
                                     "--worker-ranks",
                                     std::to_string(ranks)};
    args.insert(args.end(), extra.begin(), extra.end());
    trimd_ = std::make_unique<Process>(args);
    bool ok = false;
    const std::string addr = trimd_->ReadUntil("trimd listening on ", &ok);
    EXPECT_TRUE(ok) << "trimd did not become ready";
    if (workers > 0) {
      trimd_->ReadUntil("trimd workers ready", &ok);
      EXPECT_TRUE(ok) << "local workers did not connect";
    }
    return addr;
  }
  int StopTrimd() {
    trimd_->Signal(SIGTERM);
    return trimd_->Wait();
  }

  std::string dir_, case_path_;
  std::unique_ptr<Process> trimd_;
};

struct EvalRow {
  std::string worker;
  int layer, iteration, point, status;
  int64_t dispatched, finished;
};

std::vector<EvalRow> ReadEvaluations(const std::string& store, const std::string& job) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(store.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db,
                     "SELECT worker, layer, iteration, point, status, dispatched_us, finished_us "
                     "FROM evaluations WHERE job_id = ?1 ORDER BY seq",
                     -1, &st, nullptr);
  sqlite3_bind_text(st, 1, job.c_str(), -1, SQLITE_TRANSIENT);
  std::vector<EvalRow> rows;
  while (sqlite3_step(st) == SQLITE_ROW) {
    rows.push_back({reinterpret_cast<const char*>(sqlite3_column_text(st, 0)),
                    sqlite3_column_int(st, 1), sqlite3_column_int(st, 2), sqlite3_column_int(st, 3),
                    sqlite3_column_int(st, 4), sqlite3_column_int64(st, 5),
                    sqlite3_column_int64(st, 6)});
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return rows;
}

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

TEST_F(ServiceTest, ForwardFlightTrimsThroughTrimdAndTwoMpiWorkers) {
  const std::string addr = StartTrimd(2);
  RunResult submit = RunCommand({kTrimctl, "--server", addr, "submit", case_path_});
  ASSERT_EQ(submit.exit_code, 0) << submit.output;
  const std::string id = Trim(submit.output);
  ASSERT_FALSE(id.empty());

  RunResult watch = RunCommand({kTrimctl, "--server", addr, "watch", id}, true);
  EXPECT_EQ(watch.exit_code, 0) << watch.output;
  EXPECT_NE(watch.output.find("iter"), std::string::npos) << watch.output;

  RunResult show = RunCommand({kTrimctl, "--server", addr, "show", id, "--format", "json"});
  ASSERT_EQ(show.exit_code, 0) << show.output;
  const auto job = nlohmann::json::parse(show.output);
  EXPECT_EQ(job["status"], "converged");
  EXPECT_NEAR(job["loads"]["CFY"].get<double>(), 0.006, 1e-7);
  EXPECT_NEAR(job["loads"]["CMX"].get<double>(), 0.0, 1e-8);
  EXPECT_NEAR(job["loads"]["CMZ"].get<double>(), 0.0, 1e-8);
  EXPECT_DOUBLE_EQ(job["controls"]["main.shaft"].get<double>(), 4.0);
  ASSERT_EQ(job["layers"].size(), 1u);
  EXPECT_TRUE(job["layers"][0]["converged"].get<bool>());
  const int evaluations = job["evaluations"].get<int>();
  EXPECT_GE(evaluations, 4);

  RunResult converged =
      RunCommand({kTrimctl, "--server", addr, "jobs", "--status", "converged", "--format", "json"});
  EXPECT_EQ(converged.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(converged.output).size(), 1u) << converged.output;
  RunResult failed =
      RunCommand({kTrimctl, "--server", addr, "jobs", "--status", "failed", "--format", "json"});
  EXPECT_EQ(nlohmann::json::parse(failed.output).size(), 0u) << failed.output;
  RunResult bogus = RunCommand({kTrimctl, "--server", addr, "jobs", "--status", "done"}, true);
  EXPECT_EQ(bogus.exit_code, 2);
  EXPECT_NE(bogus.output.find("--status done: unknown (queued, running, converged, failed, "
                              "cancelled)"),
            std::string::npos)
      << bogus.output;

  RunResult workers = RunCommand({kTrimctl, "--server", addr, "workers"});
  EXPECT_EQ(workers.exit_code, 0);
  EXPECT_NE(workers.output.find("local-1"), std::string::npos) << workers.output;
  EXPECT_NE(workers.output.find("local-2"), std::string::npos) << workers.output;

  RunResult csv = RunCommand({kTrimctl, "--server", addr, "evals", "--job", id, "--format", "csv"});
  EXPECT_EQ(csv.exit_code, 0);
  EXPECT_EQ(std::count(csv.output.begin(), csv.output.end(), '\n'), evaluations + 1);

  EXPECT_EQ(StopTrimd(), 0);

  // One row per evaluation the summary reports, all done.
  const auto rows = ReadEvaluations(dir_ + "/store.sqlite", id);
  ASSERT_EQ(static_cast<int>(rows.size()), evaluations);
  for (const EvalRow& r : rows) EXPECT_EQ(r.status, 3 /* DONE */);

  // Evaluations of one iteration overlapped in time on the two workers.
  std::map<std::pair<int, int>, std::vector<EvalRow>> by_iteration;
  for (const EvalRow& r : rows) by_iteration[{r.layer, r.iteration}].push_back(r);
  bool overlapped = false;
  for (const auto& [key, group] : by_iteration) {
    for (size_t a = 0; a < group.size(); ++a) {
      for (size_t b = a + 1; b < group.size(); ++b) {
        if (group[a].worker != group[b].worker &&
            std::max(group[a].dispatched, group[b].dispatched) <
                std::min(group[a].finished, group[b].finished)) {
          overlapped = true;
        }
      }
    }
  }
  EXPECT_TRUE(overlapped) << "no two evaluations of an iteration ran at the same time";
}

// A second trimd on the store of a running one is refused at start, naming
// the first (two coordinators would resume the same jobs twice).
TEST_F(ServiceTest, ASecondTrimdOnTheSameStoreIsRefused) {
  StartTrimd(0);
  RunResult second =
      RunCommand({kTrimd, "--listen", "127.0.0.1:0", "--store", dir_ + "/store.sqlite"}, true);
  EXPECT_EQ(second.exit_code, 2) << second.output;
  EXPECT_NE(
      second.output.find("trimd: " + dir_ + "/store.sqlite: store in use by another trimd (pid " +
                         std::to_string(trimd_->pid()) + " on "),
      std::string::npos)
      << second.output;
  // Also under another name: a symbolic or a hard link to the same file.
  const std::string symlink = dir_ + "/symlink.sqlite", hardlink = dir_ + "/hardlink.sqlite";
  ASSERT_EQ(::symlink((dir_ + "/store.sqlite").c_str(), symlink.c_str()), 0);
  ASSERT_EQ(::link((dir_ + "/store.sqlite").c_str(), hardlink.c_str()), 0);
  for (const std::string& other : {symlink, hardlink}) {
    RunResult linked = RunCommand({kTrimd, "--listen", "127.0.0.1:0", "--store", other}, true);
    EXPECT_EQ(linked.exit_code, 2) << linked.output;
    EXPECT_NE(linked.output.find(other + ": store in use by another trimd under another name"),
              std::string::npos)
        << linked.output;
  }
  EXPECT_EQ(StopTrimd(), 0);
  // Once it has stopped, the store opens again.
  StartTrimd(0);
  EXPECT_EQ(StopTrimd(), 0);
}

// trimd --token-file: clients and workers without the token are refused
// with a message that says what to give; with it everything works, and its
// own local workers get it.
TEST_F(ServiceTest, AnAccessTokenKeepsOutClientsAndWorkersWithoutIt) {
  const std::string token = dir_ + "/token", wrong = dir_ + "/wrong";
  std::ofstream(token) << "0123456789abcdef0123456789abcdef\n";
  std::ofstream(wrong) << "fedcba9876543210fedcba9876543210\n";
  ASSERT_EQ(chmod(token.c_str(), 0600), 0);
  ASSERT_EQ(chmod(wrong.c_str(), 0600), 0);
  const std::string addr = StartTrimd(1, 1, {"--token-file", token});

  RunResult none = RunCommand({kTrimctl, "--server", addr, "jobs"}, true);
  EXPECT_EQ(none.exit_code, 2) << none.output;
  EXPECT_NE(none.output.find("trimd requires an access token: give the client or worker "
                             "--token-file FILE or ROTORTRIM_TOKEN_FILE=FILE"),
            std::string::npos)
      << none.output;
  RunResult refused =
      RunCommand({kTrimctl, "--server", addr, "--token-file", wrong, "submit", case_path_}, true);
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("trimd refused the access token"), std::string::npos)
      << refused.output;

  // A worker without the token is refused and exits instead of retrying.
  Process intruder(MpirunWorker(WORKER_PATH, addr, "intruder"), true);
  const std::string said = intruder.ReadAll();
  EXPECT_NE(intruder.Wait(), 0);
  EXPECT_NE(
      said.find("trim-worker intruder: " + addr + " refused it: trimd requires an access token"),
      std::string::npos)
      << said;

  // With the token (here from the environment): submitted, computed by the
  // local worker trimd gave its token, converged.
  RunResult submit = RunCommand({"/usr/bin/env", "ROTORTRIM_TOKEN_FILE=" + token, kTrimctl,
                                 "--server", addr, "submit", case_path_, "--watch"},
                                true);
  EXPECT_EQ(submit.exit_code, 0) << submit.output;
  EXPECT_NE(submit.output.find("converged"), std::string::npos) << submit.output;
  RunResult workers = RunCommand(
      {kTrimctl, "--server", addr, "--token-file", token, "workers", "--format", "json"});
  ASSERT_EQ(workers.exit_code, 0) << workers.output;
  const auto w = nlohmann::json::parse(workers.output);
  ASSERT_EQ(w.size(), 1u) << workers.output;  // the intruder never registered
  EXPECT_EQ(w[0]["name"], "local-1");
  EXPECT_GE(w[0]["evaluations_done"].get<int>(), 4);
  EXPECT_EQ(StopTrimd(), 0);
}

// trimd --tls-cert/--tls-key: a plain-text client is told to give --tls-ca;
// with trimd's (self-signed) certificate as its CA it trims, computed by the
// local worker to which trimd gave the same CA.
// Roles (trimd --client-token-file / --worker-token-file / --admin-token-file):
// every credential against every RPC, on a real trimd. "allowed" means the
// call got past the access check (it may still fail for what it asked:
// an empty request, an unknown job); "denied" is PERMISSION_DENIED for a
// known token of the wrong role and UNAUTHENTICATED for none or an unknown one.
TEST_F(ServiceTest, EachRoleMayCallOnlyItsRpcs) {
  std::map<std::string, std::string> tokens = {{"client", "client-0123456789abcdef"},
                                               {"worker", "worker-0123456789abcdef"},
                                               {"admin", "admin-0123456789abcdef"}};
  std::vector<std::string> flags;
  for (const auto& [role, token] : tokens) {
    const std::string file = dir_ + "/" + role + ".token";
    std::ofstream(file) << token << "\n";
    ASSERT_EQ(chmod(file.c_str(), 0600), 0);
    flags.push_back("--" + role + "-token-file");
    flags.push_back(file);
  }
  // Its local worker connects with the worker token.
  const std::string addr = StartTrimd(1, 1, flags);
  auto stub =
      v1::TrimCoordinator::NewStub(grpc::CreateChannel(addr, grpc::InsecureChannelCredentials()));
  tokens["none"] = "";
  tokens["unknown"] = "unknown-0123456789abcdef";
  using Call = std::function<grpc::Status(grpc::ClientContext*)>;
  const std::vector<std::pair<std::string, Call>> rpcs = {
      {"SubmitTrim",
       [&](grpc::ClientContext* c) {
         v1::SubmitTrimResponse r;
         return stub->SubmitTrim(c, v1::TrimRequest{}, &r);
       }},
      {"GetTrim",
       [&](grpc::ClientContext* c) {
         v1::Job r;
         return stub->GetTrim(c, v1::GetTrimRequest{}, &r);
       }},
      {"WatchTrim",
       [&](grpc::ClientContext* c) {
         auto reader = stub->WatchTrim(c, v1::WatchTrimRequest{});
         v1::JobEvent e;
         while (reader->Read(&e)) {
         }
         return reader->Finish();
       }},
      {"CancelTrim",
       [&](grpc::ClientContext* c) {
         v1::CancelTrimResponse r;
         return stub->CancelTrim(c, v1::CancelTrimRequest{}, &r);
       }},
      {"ListTrims",
       [&](grpc::ClientContext* c) {
         v1::ListTrimsResponse r;
         return stub->ListTrims(c, v1::ListTrimsRequest{}, &r);
       }},
      {"QueryEvaluations",
       [&](grpc::ClientContext* c) {
         v1::QueryEvaluationsResponse r;
         return stub->QueryEvaluations(c, v1::QueryEvaluationsRequest{}, &r);
       }},
      {"ListWorkers",
       [&](grpc::ClientContext* c) {
         v1::ListWorkersResponse r;
         return stub->ListWorkers(c, v1::ListWorkersRequest{}, &r);
       }},
      {"InvalidateEvaluations",
       [&](grpc::ClientContext* c) {
         v1::InvalidateEvaluationsRequest req;
         req.set_job_id("no-such-job");  // nothing to invalidate
         v1::InvalidateEvaluationsResponse r;
         return stub->InvalidateEvaluations(c, req, &r);
       }},
      {"WorkerSession",
       [&](grpc::ClientContext* c) {
         auto stream = stub->WorkerSession(c);
         v1::WorkerMessage hello;
         hello.mutable_hello()->set_name("role-probe");
         stream->Write(hello);
         stream->WritesDone();  // an admitted session then ends
         v1::CoordinatorMessage m;
         while (stream->Read(&m)) {
         }
         return stream->Finish();
       }},
  };
  // Who may call what: the table docs/deployment.md, "Roles", shows.
  const std::map<std::string, std::set<std::string>> allowed = {
      {"client",
       {"SubmitTrim", "GetTrim", "WatchTrim", "CancelTrim", "ListTrims", "QueryEvaluations",
        "ListWorkers"}},
      {"admin",
       {"SubmitTrim", "GetTrim", "WatchTrim", "CancelTrim", "ListTrims", "QueryEvaluations",
        "ListWorkers", "InvalidateEvaluations"}},
      {"worker", {"WorkerSession"}},
      {"none", {}},
      {"unknown", {}},
  };
  for (const auto& [role, token] : tokens) {
    for (const auto& [rpc, call] : rpcs) {
      grpc::ClientContext ctx;
      ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
      if (!token.empty()) ctx.AddMetadata("authorization", "Bearer " + token);
      const grpc::Status s = call(&ctx);
      const bool admitted = s.error_code() != grpc::StatusCode::PERMISSION_DENIED &&
                            s.error_code() != grpc::StatusCode::UNAUTHENTICATED;
      EXPECT_EQ(admitted, allowed.at(role).count(rpc) > 0)
          << role << " token, " << rpc << ": " << s.error_code() << " " << s.error_message();
      if (admitted) continue;
      const grpc::StatusCode want = role == "none" || role == "unknown"
                                        ? grpc::StatusCode::UNAUTHENTICATED
                                        : grpc::StatusCode::PERMISSION_DENIED;
      EXPECT_EQ(s.error_code(), want) << role << " token, " << rpc << ": " << s.error_message();
      if (want == grpc::StatusCode::PERMISSION_DENIED) {
        EXPECT_NE(s.error_message().find("the " + role + " credential '" + role +
                                         "' may not call " + rpc),
                  std::string::npos)
            << s.error_message();
      }
    }
  }
  // The token files must differ: one token for two roles is refused.
  RunResult same = RunCommand(
      {kTrimd, "--listen", "127.0.0.1:0", "--store", dir_ + "/other.sqlite", "--client-token-file",
       dir_ + "/client.token", "--admin-token-file", dir_ + "/client.token"},
      true);
  EXPECT_EQ(same.exit_code, 2) << same.output;
  EXPECT_NE(same.output.find("holds the same token as " + dir_ +
                             "/client.token (--client-token-file): each credential needs a "
                             "token of its own"),
            std::string::npos)
      << same.output;
}

// Off loopback trimd needs TLS and a token: without them it refuses to
// start, naming what is missing, unless --insecure (then it warns).
TEST_F(ServiceTest, AnOpenBindWithoutTlsAndATokenIsRefusedUnlessInsecure) {
  const std::string token = dir_ + "/token";
  std::ofstream(token) << "0123456789abcdef0123456789abcdef\n";
  ASSERT_EQ(chmod(token.c_str(), 0600), 0);
  const std::vector<std::string> base = {kTrimd, "--listen", "0.0.0.0:0", "--store",
                                         dir_ + "/open.sqlite"};
  RunResult bare = RunCommand(base, true);
  EXPECT_EQ(bare.exit_code, 2) << bare.output;
  EXPECT_NE(bare.output.find("trimd: refusing to start: listening on 0.0.0.0:0 without TLS or an "
                             "access token"),
            std::string::npos)
      << bare.output;
  std::vector<std::string> with_token = base;
  with_token.insert(with_token.end(), {"--token-file", token});
  RunResult plain = RunCommand(with_token, true);
  EXPECT_EQ(plain.exit_code, 2) << plain.output;
  EXPECT_NE(plain.output.find("without TLS (tokens travel in plain text)"), std::string::npos)
      << plain.output;
  std::vector<std::string> insecure = base;
  insecure.push_back("--insecure");
  Process trimd(insecure, /*capture_stderr=*/true);
  bool ok = false;
  trimd.ReadUntil("trimd listening on ", &ok);
  EXPECT_TRUE(ok);
  trimd.Signal(SIGTERM);
  EXPECT_EQ(trimd.Wait(), 0);
  const std::string log = trimd.ReadAll();
  EXPECT_NE(log.find(" warning insecure listen=0.0.0.0:0 msg=\"listening on 0.0.0.0:0 without TLS "
                     "or an access token"),
            std::string::npos)
      << log;
}

// trimd --log-format json: every line of its log is a JSON object with the
// UTC time, the level and the event, and a job's life is there with its ids.
TEST_F(ServiceTest, TheJsonLogHasOneObjectPerEventWithIds) {
  Process trimd({kTrimd, "--listen", "127.0.0.1:0", "--store", dir_ + "/log.sqlite",
                 "--local-workers", "1", "--log-format", "json"},
                /*capture_stderr=*/true);
  bool ok = false;
  const std::string addr = trimd.ReadUntil("trimd listening on ", &ok);
  ASSERT_TRUE(ok);
  trimd.ReadUntil("trimd workers ready", &ok);
  ASSERT_TRUE(ok);
  RunResult submit =
      RunCommand({kTrimctl, "--server", addr, "submit", case_path_, "--watch"}, true);
  ASSERT_EQ(submit.exit_code, 0) << submit.output;
  const std::string job = submit.output.substr(0, submit.output.find('\n'));
  trimd.Signal(SIGTERM);
  ASSERT_EQ(trimd.Wait(), 0);
  std::istringstream lines(trimd.ReadAll());
  std::map<std::string, int> events;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("trimd ", 0) == 0) continue;    // the readiness lines on stdout
    if (line.empty() || line[0] != '{') continue;  // mpirun's and the workers' own output
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    ASSERT_FALSE(j.is_discarded()) << line;
    ASSERT_TRUE(j.contains("time") && j.contains("level") && j.contains("event")) << line;
    const std::string time = j["time"];
    EXPECT_EQ(time.size(), 27u) << time;  // 2026-12-24T12:28:25.485988Z
    EXPECT_EQ(time.back(), 'Z') << time;
    ++events[j["event"]];
    if (j["event"] == "evaluation_finished") {
      EXPECT_EQ(j["job"], job);
      EXPECT_EQ(j["worker"], "local-1");
      EXPECT_TRUE(j["compute_s"].is_number()) << line;
    }
  }
  for (const char* e :
       {"started", "worker_joined", "job_submitted", "evaluation_dispatched", "evaluation_finished",
        "iteration_finished", "layer_finished", "job_finished", "shutting_down", "stopped"}) {
    EXPECT_GT(events[e], 0) << e;
  }
  EXPECT_EQ(events["evaluation_dispatched"], events["evaluation_finished"]);
}

// trimd --config and trim-worker --config: flags from a TOML file, the
// command line overriding it; an unknown key is refused (exit 2) naming it.
TEST_F(ServiceTest, ConfigFilesGiveFlagsAndTheCommandLineOverridesThem) {
  const std::string config = dir_ + "/trimd.toml";
  std::ofstream(config) << "listen = \"127.0.0.1:0\"\nstore = \"" << dir_
                        << "/from-config.sqlite\"\nlog-format = \"json\"\n";
  Process trimd({kTrimd, "--config", config, "--store", dir_ + "/from-flag.sqlite"},
                /*capture_stderr=*/true);
  bool ok = false;
  const std::string addr = trimd.ReadUntil("trimd listening on ", &ok);
  ASSERT_TRUE(ok);
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/from-flag.sqlite"));
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/from-config.sqlite"));
  const std::string worker_config = dir_ + "/worker.toml";
  std::ofstream(worker_config) << "coordinator = \"" << addr << "\"\nname = \"configured\"\n";
  Process worker(
      {"/usr/bin/mpirun", "--oversubscribe", "-np", "1", kWorker, "--config", worker_config});
  RunResult workers;
  for (int i = 0; i < 600; ++i) {  // up to a minute for mpirun to start it
    workers = RunCommand({kTrimctl, "--server", addr, "workers", "--format", "json"});
    if (workers.exit_code == 0 && workers.output.find("configured") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const nlohmann::json listed = nlohmann::json::parse(workers.output, nullptr, false);
  ASSERT_TRUE(listed.is_array()) << workers.output;
  ASSERT_EQ(listed.size(), 1u) << workers.output;
  EXPECT_EQ(listed[0]["name"], "configured");
  trimd.Signal(SIGTERM);
  EXPECT_EQ(trimd.Wait(), 0);
  EXPECT_NE(trimd.ReadAll().find("{\"time\":\""), std::string::npos);  // log-format from the file

  const std::string bad = dir_ + "/bad.toml";
  std::ofstream(bad) << "listen = \"127.0.0.1:0\"\nstroe = \"typo.sqlite\"\n";
  RunResult refused = RunCommand({kTrimd, "--config", bad}, true);
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("stroe"), std::string::npos) << refused.output;
}

// Type=notify: trimd tells systemd it is ready once it listens (READY=1 on
// $NOTIFY_SOCKET, with the address in STATUS) and that it stops (STOPPING=1).
TEST_F(ServiceTest, TrimdNotifiesSystemdWhenItListensAndWhenItStops) {
  const std::string path = dir_ + "/notify.sock";
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  ASSERT_LT(path.size(), sizeof addr.sun_path);
  std::strcpy(addr.sun_path, path.c_str());
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  auto receive = [&] {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 30'000) != 1) return std::string();
    char buf[512];
    const ssize_t n = recv(fd, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, n) : std::string();
  };
  setenv("NOTIFY_SOCKET", path.c_str(), 1);
  Process trimd({kTrimd, "--listen", "127.0.0.1:0", "--store", dir_ + "/notify.sqlite"});
  unsetenv("NOTIFY_SOCKET");
  bool ok = false;
  const std::string listening = trimd.ReadUntil("trimd listening on ", &ok);
  ASSERT_TRUE(ok);
  const std::string ready = receive();
  EXPECT_NE(ready.find("READY=1"), std::string::npos) << ready;
  EXPECT_NE(ready.find("STATUS=listening on " + listening), std::string::npos) << ready;
  trimd.Signal(SIGTERM);
  EXPECT_NE(receive().find("STOPPING=1"), std::string::npos);
  EXPECT_EQ(trimd.Wait(), 0);
  close(fd);
}

// The shipped units pass `systemd-analyze verify`, and trimd's scores at
// most 3.0 in `systemd-analyze security` (where systemd-analyze exists).
TEST_F(ServiceTest, TheSystemdUnitsVerifyAndTrimdsIsHardened) {
  if (access("/usr/bin/systemd-analyze", X_OK) != 0) {
    GTEST_SKIP() << "systemd-analyze is not installed";
  }
  const std::string units = std::string(ROTORTRIM_SOURCE_DIR) + "/deploy/systemd";
  const std::string bin = std::filesystem::path(kTrimd).parent_path();
  for (const std::string name : {"trimd.service", "trim-worker@.service"}) {
    std::ifstream in(units + "/" + name);
    std::stringstream text;
    text << in.rdbuf();
    std::string unit = text.str();  // installed paths -> this build's binaries
    for (const std::string program : {"trimd", "trim-worker"}) {
      const std::string from = "/usr/local/bin/" + program + " ";
      for (size_t at; (at = unit.find(from)) != std::string::npos;) {
        unit.replace(at, from.size(), bin + "/" + program + " ");
      }
    }
    std::ofstream(dir_ + "/" + name) << unit;
  }
  RunResult verify = RunCommand({"/usr/bin/systemd-analyze", "verify", dir_ + "/trimd.service",
                                 dir_ + "/trim-worker@.service"},
                                true);
  EXPECT_EQ(verify.exit_code, 0) << verify.output;
  RunResult security = RunCommand({"/usr/bin/systemd-analyze", "security", "--offline=yes",
                                   "--threshold=30", dir_ + "/trimd.service"},
                                  true);
  EXPECT_EQ(security.exit_code, 0) << security.output;  // exposure above 3.0 fails
  EXPECT_NE(security.output.find("Overall exposure level for trimd.service"), std::string::npos)
      << security.output;
}

// GET http://127.0.0.1:PORT/metrics with a plain socket; the body.
std::string HttpGet(int port, const std::string& path) {
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (fd < 0 || connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    if (fd >= 0) close(fd);
    return "";
  }
  const std::string request = "GET " + path + " HTTP/1.0\r\nHost: localhost\r\n\r\n";
  if (write(fd, request.data(), request.size()) != static_cast<ssize_t>(request.size())) {
    close(fd);
    return "";
  }
  std::string response;
  char buf[4096];
  for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;) response.append(buf, n);
  close(fd);
  const size_t body = response.find("\r\n\r\n");
  return body == std::string::npos ? "" : response.substr(body + 4);
}

// The value of the sample `series` (name and labels, as exposed); -1 if absent.
double Sample(const std::string& text, const std::string& series) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(series + " ", 0) == 0) return std::stod(line.substr(series.size() + 1));
  }
  return -1;
}

// trimd --metrics-listen: Prometheus text on its own port, whose counters,
// histograms and gauges move with a trim and its rerun from the store.
TEST_F(ServiceTest, MetricsMoveWithTheLoad) {
  Process trimd({kTrimd, "--listen", "127.0.0.1:0", "--store", dir_ + "/metrics.sqlite",
                 "--local-workers", "1", "--metrics-listen", "127.0.0.1:0"});
  bool ok = false;
  const std::string metrics_at = trimd.ReadUntil("trimd metrics on 127.0.0.1:", &ok);
  ASSERT_TRUE(ok);
  const int port = std::stoi(metrics_at);
  const std::string addr = trimd.ReadUntil("trimd listening on ", &ok);
  ASSERT_TRUE(ok);
  trimd.ReadUntil("trimd workers ready", &ok);
  ASSERT_TRUE(ok);
  const std::string before = HttpGet(port, "/metrics");
  EXPECT_NE(before.find("# TYPE rotortrim_workers gauge"), std::string::npos) << before;
  EXPECT_EQ(Sample(before, "rotortrim_workers{state=\"idle\"}"), 1) << before;
  EXPECT_EQ(Sample(before, "rotortrim_evaluations_total{model=\"actuator\",outcome=\"done\"}"), -1);
  EXPECT_GT(Sample(before, "rotortrim_store_bytes"), 0);
  EXPECT_EQ(Sample(before, "rotortrim_store_write_failing"), 0);

  for (int run = 0; run < 2; ++run) {  // the second is served from the store
    RunResult r = RunCommand({kTrimctl, "--server", addr, "submit", case_path_, "--watch"}, true);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const std::string after = HttpGet(port, "/metrics");
  const double done =
      Sample(after, "rotortrim_evaluations_total{model=\"actuator\",outcome=\"done\"}");
  EXPECT_GT(done, 3) << after;
  EXPECT_EQ(Sample(after, "rotortrim_evaluations_total{model=\"actuator\",outcome=\"reused\"}"),
            done)
      << after;
  EXPECT_EQ(Sample(after, "rotortrim_evaluation_compute_seconds_count{model=\"actuator\"}"), done);
  EXPECT_EQ(
      Sample(after, "rotortrim_evaluation_compute_seconds_bucket{model=\"actuator\",le=\"+Inf\"}"),
      done);
  EXPECT_EQ(Sample(after, "rotortrim_dispatch_latency_seconds_count{model=\"actuator\"}"), done);
  EXPECT_EQ(Sample(after, "rotortrim_jobs_submitted_total"), 2);
  EXPECT_EQ(Sample(after, "rotortrim_jobs_finished_total{status=\"converged\"}"), 2);
  EXPECT_EQ(Sample(after, "rotortrim_jobs_active{state=\"running\"}"), 0);
  EXPECT_EQ(Sample(after, "rotortrim_evaluations_queued"), 0);
  EXPECT_NE(HttpGet(port, "/other").find("see /metrics"), std::string::npos);
  trimd.Signal(SIGTERM);
  EXPECT_EQ(trimd.Wait(), 0);
}

TEST_F(ServiceTest, ATlsTrimdServesClientsAndWorkersThatTrustItsCertificate) {
  const std::string cert = dir_ + "/cert.pem", key = dir_ + "/key.pem";
  RunResult made = RunCommand(
      {"/usr/bin/openssl", "req", "-x509", "-newkey", "ec", "-pkeyopt",
       "ec_paramgen_curve:prime256v1", "-nodes", "-keyout", key, "-out", cert, "-days", "1",
       "-subj", "/CN=localhost", "-addext", "subjectAltName=DNS:localhost,IP:127.0.0.1"},
      true);
  ASSERT_EQ(made.exit_code, 0) << made.output;
  ASSERT_EQ(chmod(key.c_str(), 0600), 0);
  const std::string addr = StartTrimd(1, 1, {"--tls-cert", cert, "--tls-key", key});

  RunResult plain = RunCommand({kTrimctl, "--server", addr, "jobs"}, true);
  EXPECT_EQ(plain.exit_code, 3) << plain.output;
  EXPECT_NE(plain.output.find("(if trimd serves TLS, give --tls-ca or ROTORTRIM_TLS_CA)"),
            std::string::npos)
      << plain.output;
  RunResult submit = RunCommand(
      {kTrimctl, "--server", addr, "--tls-ca", cert, "submit", case_path_, "--watch"}, true);
  EXPECT_EQ(submit.exit_code, 0) << submit.output;
  EXPECT_NE(submit.output.find("converged"), std::string::npos) << submit.output;
  RunResult workers = RunCommand({"/usr/bin/env", "ROTORTRIM_TLS_CA=" + cert, kTrimctl, "--server",
                                  addr, "workers", "--format", "json"});
  ASSERT_EQ(workers.exit_code, 0) << workers.output;
  const auto w = nlohmann::json::parse(workers.output);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_GE(w[0]["evaluations_done"].get<int>(), 4);
  // A plain-text worker cannot connect to it, and says so instead of
  // waiting in silence (after 10 s, then every minute).
  Process plain_worker({kWorker, "--coordinator", addr, "--name", "plain"},
                       /*capture_stderr=*/true);
  bool said = false;
  const std::string note =
      plain_worker.ReadUntil("trim-worker plain: no connection to trimd at " + addr, &said);
  EXPECT_TRUE(said) << plain_worker.ReadAll();
  EXPECT_NE(note.find("this worker speaks plain text: a TLS trimd needs --tls-ca"),
            std::string::npos)
      << note;
  EXPECT_EQ(StopTrimd(), 0);
}

// The forward case trimmed by the actuator model, then by a coarse unsteady
// free-wake layer with a Broyden-updated Jacobian, through trimd and two
// mpirun workers of two ranks each.
// kForwardCase with a second, coarse unsteady layer (Broyden Jacobian, blade
// load histories returned; the truncated wake with root/tip roll-up, the
// defaults, spelled out: its coarse march becomes periodic).
std::string TwoLayerCase() {
  std::string text = kForwardCase;
  const std::string layer1 =
      "  - {model: actuator, inflow: uniform, radial: 24, azimuthal: 36, jacobian_step: 0.1, "
      "max_iterations: 20}\n";
  const size_t at = text.find(layer1);
  EXPECT_NE(at, std::string::npos);
  if (at == std::string::npos) return text;
  text.replace(at, layer1.size(),
               "  - {model: actuator, inflow: uniform, radial: 24, azimuthal: 36, "
               "tolerance: {force: 1.0e-6, moment: 1.0e-7}}\n"
               "  - {model: unsteady, dpsi: 30, span_panels: 6, wake_revolutions: 1,\n"
               "     far_wake: false, rollup_at_centroids: false,\n"
               "     max_revolutions: 6, periodic_tolerance: 1.0e-6, jacobian: broyden,\n"
               "     histories: true, tolerance: {force: 2.0e-6, moment: 2.0e-7}}\n");
  return text;
}

TEST_F(ServiceTest, TwoLayerTrimActuatorThenUnsteadyWithBroyden) {
  const std::string text = TwoLayerCase();
  const std::string path = dir_ + "/two-layer.yaml";
  std::ofstream(path) << text;

  const std::string addr = StartTrimd(2, 2);
  RunResult submit = RunCommand({kTrimctl, "--server", addr, "submit", path, "--watch"}, true);
  ASSERT_EQ(submit.exit_code, 0) << submit.output;
  EXPECT_NE(submit.output.find("jacobian broyden"), std::string::npos) << submit.output;
  RunResult jobs = RunCommand({kTrimctl, "--server", addr, "jobs", "--format", "json"});
  ASSERT_EQ(jobs.exit_code, 0) << jobs.output;
  const auto list = nlohmann::json::parse(jobs.output);
  ASSERT_EQ(list.size(), 1u) << jobs.output;
  const std::string id = list[0]["id"].get<std::string>();

  RunResult show = RunCommand({kTrimctl, "--server", addr, "show", id, "--format", "json"});
  ASSERT_EQ(show.exit_code, 0) << show.output;
  const auto job = nlohmann::json::parse(show.output);
  EXPECT_EQ(job["status"], "converged") << show.output;
  ASSERT_EQ(job["layers"].size(), 2u);
  const auto& l2 = job["layers"][1];
  EXPECT_EQ(l2["model"], "unsteady");
  EXPECT_EQ(l2["jacobian"], "broyden");
  EXPECT_TRUE(l2["converged"].get<bool>());
  // Broyden: one forward-difference Jacobian (3 perturbations) at most once
  // unless a refresh was needed; the rest are base points.
  EXPECT_EQ(l2["jacobian_evaluations"].get<int>() % 3, 0);
  EXPECT_LE(l2["evaluations"].get<int>(), 3 + 1 + 4) << show.output;
  EXPECT_NEAR(job["loads"]["CFY"].get<double>(), 0.006, 2e-6);

  // The unsteady rows carry their diagnostics and the requested histories.
  RunResult evals =
      RunCommand({kTrimctl, "--server", addr, "evals", "--job", id, "--format", "json"});
  ASSERT_EQ(evals.exit_code, 0) << evals.output;
  const auto rows = nlohmann::json::parse(evals.output);
  int unsteady_rows = 0;
  for (const auto& e : rows) {
    if (e["model"] != "unsteady") continue;
    ++unsteady_rows;
    ASSERT_TRUE(e["unsteady"].is_object()) << e.dump();
    EXPECT_GE(e["unsteady"]["revolutions"].get<int>(), 1);
    EXPECT_EQ(e["unsteady"]["circulation_unconverged_steps"].get<int>(), 0) << e.dump();
    EXPECT_GE(e["unsteady"]["circulation_fallback_steps"].get<int>(), 0);
    EXPECT_EQ(e["unsteady"]["periodic"].get<bool>(),
              e["unsteady"]["period_revolutions"].get<int>() > 0);
    // The loads' averaging window: the period, or the last revolutions
    // averaged at the cap.
    const int averaged = e["unsteady"]["averaged_revolutions"].get<int>();
    if (e["unsteady"]["periodic"].get<bool>()) {
      EXPECT_EQ(averaged, e["unsteady"]["period_revolutions"].get<int>()) << e.dump();
    } else {
      EXPECT_GE(averaged, 1) << e.dump();
      EXPECT_LE(averaged, e["unsteady"]["revolutions"].get<int>()) << e.dump();
    }
    ASSERT_EQ(e["unsteady"]["histories"].size(), 4u);                 // 4 blades
    EXPECT_EQ(e["unsteady"]["histories"][0]["psi_deg"].size(), 12u);  // 360 / 30
    ASSERT_EQ(e["rotors"].size(), 1u);
    EXPECT_GT(e["rotors"][0]["ct"].get<double>(), 0.0);
  }
  EXPECT_EQ(unsteady_rows, l2["evaluations"].get<int>());

  // trimctl history: the same histories as CSV rows, whose revolution
  // average summed over the blades is the evaluation's loads (one rotor,
  // period one: wake_revolutions 1).
  const auto last = rows.back();
  ASSERT_EQ(last["model"], "unsteady");
  const std::string eval_id = last["id"].get<std::string>();
  RunResult csv = RunCommand({kTrimctl, "--server", addr, "history", eval_id});
  ASSERT_EQ(csv.exit_code, 0) << csv.output;
  std::istringstream lines(csv.output);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "evaluation,rotor,blade,psi_deg,CFX,CFY,CFZ,CMX,CMY,CMZ");
  int n = 0;
  std::array<double, 6> mean{};
  std::set<int> blades;
  while (std::getline(lines, line)) {
    std::vector<std::string> f;
    std::istringstream fields(line);
    for (std::string v; std::getline(fields, v, ',');) f.push_back(v);
    ASSERT_EQ(f.size(), 10u) << line;
    EXPECT_EQ(f[0], eval_id);
    blades.insert(std::stoi(f[2]));
    for (int q = 0; q < 6; ++q) mean[q] += std::stod(f[4 + q]) / 12.0;  // 12 steps a revolution
    ++n;
  }
  EXPECT_EQ(n, 4 * 12);
  EXPECT_EQ(blades.size(), 4u);
  const char* names[] = {"CFX", "CFY", "CFZ", "CMX", "CMY", "CMZ"};
  for (int q = 0; q < 6; ++q) {
    EXPECT_NEAR(mean[q], last["loads"][names[q]].get<double>(), 1e-12) << names[q];
  }
  RunResult json = RunCommand({kTrimctl, "--server", addr, "history", eval_id, "--format", "json"});
  ASSERT_EQ(json.exit_code, 0) << json.output;
  const auto h = nlohmann::json::parse(json.output);
  EXPECT_EQ(h["evaluation"], eval_id);
  EXPECT_EQ(h["histories"], last["unsteady"]["histories"]);
  // An actuator evaluation has none, and an unknown id is bad input.
  RunResult none =
      RunCommand({kTrimctl, "--server", addr, "history", rows[0]["id"].get<std::string>()}, true);
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.output.find("has no blade load histories"), std::string::npos) << none.output;
  RunResult unknown = RunCommand({kTrimctl, "--server", addr, "history", id + "-99999"}, true);
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.output.find("no evaluation " + id + "-99999"), std::string::npos)
      << unknown.output;
  EXPECT_EQ(StopTrimd(), 0);
}

// Unsteady evaluations cut off by their revolution cap before they are
// periodic are counted per layer and reported as a warning.
TEST_F(ServiceTest, NotPeriodicUnsteadyEvaluationsAreCountedAndWarnedOf) {
  std::string text = TwoLayerCase();
  const std::string cap = "max_revolutions: 6";
  const size_t at = text.find(cap);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, cap.size(), "max_revolutions: 1");  // one revolution: never periodic
  const std::string path = dir_ + "/capped.yaml";
  std::ofstream(path) << text;
  const std::string addr = StartTrimd(2);
  RunResult submit = RunCommand({kTrimctl, "--server", addr, "submit", path, "--watch"}, true);
  const std::string id = submit.output.substr(0, submit.output.find('\n'));
  EXPECT_NE(submit.output.find("warning: layer 2 (unsteady): "), std::string::npos)
      << submit.output;
  EXPECT_NE(submit.output.find("evaluations stopped at max_revolutions before they were periodic"),
            std::string::npos);
  RunResult show = RunCommand({kTrimctl, "--server", addr, "show", id, "--format", "json"});
  const auto job = nlohmann::json::parse(show.output);
  ASSERT_EQ(job["layers"].size(), 2u) << show.output;
  EXPECT_EQ(job["layers"][0]["not_periodic_evaluations"], 0);  // the actuator
  EXPECT_GT(job["layers"][1]["evaluations"].get<int>(), 0);
  EXPECT_EQ(job["layers"][1]["not_periodic_evaluations"], job["layers"][1]["evaluations"]);
  RunResult table = RunCommand({kTrimctl, "--server", addr, "show", id});
  EXPECT_NE(table.output.find("warning: layer 2 (unsteady)"), std::string::npos) << table.output;
}

TEST_F(ServiceTest, SolveLocalPrintsJsonResult) {
  RunResult r = RunCommand({kTrimctl, "solve", case_path_, "--local", "--workers", "2", "--store",
                            dir_ + "/solve.sqlite", "--format", "json", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto job = nlohmann::json::parse(r.output);
  EXPECT_EQ(job["status"], "converged");
  for (const char* key :
       {"id", "message", "controls", "loads", "targets", "residuals", "layers", "evaluations"}) {
    EXPECT_TRUE(job.contains(key)) << key;
  }
  EXPECT_EQ(job["controls"].size(), 4u);  // frozen shaft included
  EXPECT_EQ(job["targets"]["CFY"].get<double>(), 0.006);
}

TEST_F(ServiceTest, OneAndTwoRanksGiveIdenticalTrims) {
  auto solve = [&](int ranks) {
    RunResult r = RunCommand({kTrimctl, "solve", case_path_, "--local", "--workers", "1", "--ranks",
                              std::to_string(ranks), "--store",
                              dir_ + "/ranks" + std::to_string(ranks) + ".sqlite", "--format",
                              "json", "--quiet"});
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return nlohmann::json::parse(r.output);
  };
  const auto one = solve(1), two = solve(2);
  EXPECT_EQ(one["controls"], two["controls"]);  // bitwise: JSON doubles round-trip exactly
  EXPECT_EQ(one["loads"], two["loads"]);
  EXPECT_EQ(one["evaluations"], two["evaluations"]);
}

// A layer run by an external flow solver: trim-eval, which runs the unsteady
// model behind the external-solver protocol (request.json / result.json in
// a directory per evaluation), registered with the local workers. The trim
// is bitwise the built-in one (JSON doubles round-trip exactly), and a rerun
// reuses every stored evaluation instead of running the solver again.
TEST_F(ServiceTest, ExternalSolverLayerTrimsAsTheBuiltInModelAndIsReused) {
  const std::string builtin = TwoLayerCase();
  std::string external = builtin;
  const std::string unsteady =
      "  - {model: unsteady, dpsi: 30, span_panels: 6, wake_revolutions: 1,\n"
      "     far_wake: false, rollup_at_centroids: false,\n"
      "     max_revolutions: 6, periodic_tolerance: 1.0e-6, jacobian: broyden,\n"
      "     histories: true, tolerance: {force: 2.0e-6, moment: 2.0e-7}}\n";
  const size_t at = external.find(unsteady);
  ASSERT_NE(at, std::string::npos);
  external.replace(
      at, unsteady.size(),
      "  - model: external\n"
      "    solver: fvw\n"
      "    settings: {model: unsteady, dpsi: 30, span_panels: 6, wake_revolutions: 1,\n"
      "               far_wake: false, rollup_at_centroids: false,\n"
      "               max_revolutions: 6, periodic_tolerance: 1.0e-6}\n"
      "    jacobian: broyden\n"
      "    tolerance: {force: 2.0e-6, moment: 2.0e-7}\n");
  std::ofstream(dir_ + "/builtin.yaml") << builtin;
  std::ofstream(dir_ + "/external.yaml") << external;
  auto solve = [&](const std::string& file, const std::string& store,
                   const std::vector<std::string>& extra) {
    std::vector<std::string> args = {kTrimctl,    "solve", dir_ + "/" + file, "--local",
                                     "--workers", "2",     "--store",         dir_ + "/" + store,
                                     "--format",  "json",  "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    RunResult r = RunCommand(args);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return nlohmann::json::parse(r.output);
  };
  const std::vector<std::string> fvw = {"--external", std::string("fvw=") + TRIM_EVAL_PATH};
  const auto a = solve("builtin.yaml", "builtin.sqlite", {});
  const auto b = solve("external.yaml", "external.sqlite", fvw);
  EXPECT_EQ(b["status"], "converged");
  ASSERT_EQ(b["layers"].size(), 2u);
  EXPECT_EQ(b["layers"][1]["model"], "external:fvw");
  EXPECT_EQ(b["layers"][1]["evaluations"], a["layers"][1]["evaluations"]);
  // trim-eval passes the time march's report on: the same periodicity count.
  EXPECT_EQ(b["layers"][1]["not_periodic_evaluations"], a["layers"][1]["not_periodic_evaluations"]);
  EXPECT_EQ(b["controls"], a["controls"]);
  EXPECT_EQ(b["loads"], a["loads"]);
  EXPECT_EQ(b["cache_hits"], 0);
  const auto again = solve("external.yaml", "external.sqlite", fvw);
  EXPECT_EQ(again["controls"], b["controls"]);
  EXPECT_EQ(again["cache_hits"], b["evaluations"]);  // no solver run
}

// Local workers that die on an evaluation (here the external solver kills
// its worker rank, as a crash would) cannot be replaced: `trimctl solve
// --local` ends with exit 1, saying that the local workers exited and how,
// instead of waiting for a worker forever (the bound is ctest's TIMEOUT).
TEST_F(ServiceTest, SolveLocalEndsWhenEveryLocalWorkerDies) {
  const std::string path = dir_ + "/crash.yaml";
  std::ofstream(path) << ExternalForwardCase("crash");
  // /bin/sh -c COMMAND runs as a child of the worker's rank 0: $PPID.
  RunResult r = RunCommand({kTrimctl, "solve", path, "--local", "--workers", "2", "--store",
                            dir_ + "/crash.sqlite", "--external", "crash=kill -KILL $PPID"},
                           true);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("cannot progress: every local worker exited (local-"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("local-1 (pid "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("local-2 (pid "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("exited with status"), std::string::npos) << r.output;
  // Each lost evaluation's attempt says how its worker ended.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2((dir_ + "/crash.sqlite").c_str(), &db, SQLITE_OPEN_READONLY, nullptr),
            SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT message FROM evaluation_attempts WHERE outcome = 'lost'",
                               -1, &st, nullptr),
            SQLITE_OK);
  int lost = 0;
  while (sqlite3_step(st) == SQLITE_ROW) {
    const std::string message = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    ++lost;
    EXPECT_NE(message.find("worker stream ended; worker local-"), std::string::npos) << message;
    EXPECT_NE(message.find(" exited with status "), std::string::npos) << message;
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  EXPECT_GE(lost, 2);  // one per local worker
}

// Local workers that die before they connect: solve --local says so at once
// (exit 3, nothing to submit to) instead of waiting 120 s for them.
TEST_F(ServiceTest, SolveLocalEndsWhenItsLocalWorkersDieBeforeConnecting) {
  // A trimd whose "mpirun" prints a line and exits with status 7.
  const std::string mpirun = dir_ + "/fake-mpirun", trimd = dir_ + "/trimd-wrapper";
  std::ofstream(mpirun) << "#!/bin/sh\necho 'fake-mpirun: no slots today' >&2\nexit 7\n";
  std::ofstream(trimd) << "#!/bin/sh\nexec " << kTrimd << " \"$@\" --mpirun " << mpirun << "\n";
  ASSERT_EQ(chmod(mpirun.c_str(), 0755), 0);
  ASSERT_EQ(chmod(trimd.c_str(), 0755), 0);
  RunResult r = RunCommand({kTrimctl, "solve", case_path_, "--local", "--workers", "2", "--trimd",
                            trimd, "--store", dir_ + "/early.sqlite"},
                           true);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("local workers not ready: trimd workers exited: local-"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("exited with status 7; last stderr: fake-mpirun: no slots today"),
            std::string::npos)
      << r.output;
}

// Local workers that fail before trimd says it listens (a slow trimd, fast
// failing workers): trimctl still reports them instead of waiting 120 s for
// workers that will not come. The trimd here prints the two lines in that
// order and then waits to be stopped.
TEST_F(ServiceTest, SolveLocalReportsWorkersThatExitedBeforeTrimdListened) {
  const std::string trimd = dir_ + "/early-trimd";
  std::ofstream(trimd) << "#!/bin/sh\n"
                       << "echo 'trimd workers exited: local-0 exited with status 7; last stderr: "
                          "no slots'\n"
                       << "echo 'trimd listening on 127.0.0.1:1'\n"
                       << "exec tail -f /dev/null\n";
  ASSERT_EQ(chmod(trimd.c_str(), 0755), 0);
  RunResult r = RunCommand({kTrimctl, "solve", case_path_, "--local", "--workers", "1", "--trimd",
                            trimd, "--store", dir_ + "/early2.sqlite"},
                           true);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("local workers not ready: trimd workers exited: local-0 exited with "
                          "status 7; last stderr: no slots"),
            std::string::npos)
      << r.output;
}

// A case file whose name is not UTF-8 cannot be the job's source (a
// protobuf string; serializing it failed as "trimd error (13)", exit 1):
// trimctl refuses it with exit 2, naming the path with its bytes escaped.
TEST_F(ServiceTest, NonUtf8CasePathIsRefusedWithExitTwo) {
  const std::string path = dir_ +
                           "/bad\xff"
                           "name.yaml";
  std::ofstream(path) << kForwardCase;
  RunResult r = RunCommand({kTrimctl, "solve", path, "--local", "--workers", "1", "--store",
                            dir_ + "/utf8.sqlite", "--quiet"},
                           true);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("/bad\\xffname.yaml: the case file path is not valid UTF-8 (byte 0xff"),
            std::string::npos)
      << r.output;
  RunResult submit = RunCommand({kTrimctl, "--server", "127.0.0.1:1", "submit", path}, true);
  EXPECT_EQ(submit.exit_code, 2) << submit.output;
}

// The analytic test model is in no production binary: trimd accepts an
// analytic layer (the catalogue knows the model), trim-worker does not offer
// it, so the job says which worker does and waits; a trim-worker-test runs it.
TEST_F(ServiceTest, AnAnalyticLayerWaitsForATestWorker) {
  std::string text = kForwardCase;
  const std::string layer =
      "  - {model: actuator, inflow: uniform, radial: 24, azimuthal: 36, jacobian_step: 0.1, "
      "max_iterations: 20}\n";
  text.replace(text.find(layer), layer.size(),
               "  - {model: analytic, jacobian_step: 0.1, max_iterations: 20}\n");
  const std::string path = dir_ + "/analytic.yaml";
  std::ofstream(path) << text;
  const std::string addr = StartTrimd(1);  // a trim-worker
  RunResult submit = RunCommand({kTrimctl, "--server", addr, "submit", path});
  ASSERT_EQ(submit.exit_code, 0) << submit.output;
  const std::string id = Trim(submit.output);
  Process watch({kTrimctl, "--server", addr, "watch", id}, true);
  bool ok = false;
  const std::string waiting = watch.ReadUntil("waiting: ", &ok);
  ASSERT_TRUE(ok) << watch.ReadAll();
  EXPECT_EQ(waiting,
            "no connected worker offers model 'analytic'; its evaluations wait for one (a test "
            "model: trim-worker-test offers it, docs/analytic_model.md)");
  Process worker(MpirunWorker(WORKER_TEST_PATH, addr, "test-worker", 1, {"--exit-on-disconnect"}));
  const std::string rest = watch.ReadAll();
  EXPECT_EQ(watch.Wait(), 0) << rest;
  EXPECT_NE(rest.find("converged"), std::string::npos) << rest;
  RunResult evals =
      RunCommand({kTrimctl, "--server", addr, "evals", "--job", id, "--format", "json"});
  ASSERT_EQ(evals.exit_code, 0) << evals.output;
  const auto rows = nlohmann::json::parse(evals.output);
  ASSERT_FALSE(rows.empty()) << evals.output;
  for (const auto& row : rows) EXPECT_EQ(row["worker"], "test-worker") << row;
  RunResult workers = RunCommand({kTrimctl, "--server", addr, "workers", "--format", "json"});
  for (const auto& row : nlohmann::json::parse(workers.output)) {
    EXPECT_EQ(row["models"], row["name"] == "test-worker"
                                 ? nlohmann::json::parse(R"(["actuator", "unsteady", "analytic"])")
                                 : nlohmann::json::parse(R"(["actuator", "unsteady"])"))
        << row;
  }
}

// A job whose external solver no connected worker has says so to its
// watchers, waits, and runs when a worker with that solver connects.
TEST_F(ServiceTest, ExternalLayerWaitsVisiblyForAWorkerWithItsSolver) {
  const std::string path = dir_ + "/external.yaml";
  std::ofstream(path) << ExternalForwardCase("bemt");
  // The solver logs each run and its restart hint, then runs trim-eval.
  const std::string solver = dir_ + "/bemt.sh", runs = dir_ + "/runs.log";
  ASSERT_TRUE(WriteHintLoggingSolver(solver, runs, TRIM_EVAL_PATH));
  const std::string addr = StartTrimd(1);  // its worker has no external solver
  RunResult submit = RunCommand({kTrimctl, "--server", addr, "submit", path});
  ASSERT_EQ(submit.exit_code, 0) << submit.output;
  const std::string id = Trim(submit.output);
  Process watch({kTrimctl, "--server", addr, "watch", id}, true);
  bool ok = false;
  const std::string waiting = watch.ReadUntil("waiting: ", &ok);
  ASSERT_TRUE(ok) << watch.ReadAll();
  EXPECT_EQ(waiting,
            "no connected worker offers model 'external:bemt'; its evaluations wait for one "
            "(trim-worker --external bemt=COMMAND)");
  Process worker(MpirunWorker(
      WORKER_PATH, addr, "with-bemt", 1,
      {"--exit-on-disconnect", "--external", "spare=/bin/false", "--external", "bemt=" + solver}));
  const std::string rest = watch.ReadAll();
  EXPECT_EQ(watch.Wait(), 0) << rest;
  EXPECT_NE(rest.find("converged"), std::string::npos) << rest;
  RunResult show = RunCommand({kTrimctl, "--server", addr, "show", id, "--format", "json"});
  const auto job = nlohmann::json::parse(show.output);
  EXPECT_EQ(job["status"], "converged");
  EXPECT_EQ(job["layers"][0]["model"], "external:bemt");
  RunResult workers = RunCommand({kTrimctl, "--server", addr, "workers", "--format", "json"});
  const auto w = nlohmann::json::parse(workers.output);
  bool found = false;
  for (const auto& row : w) {
    if (row["name"] != "with-bemt") continue;
    found = true;
    // trim-worker offers the built-in models (not the analytic test model).
    EXPECT_EQ(row["models"], nlohmann::json::parse(R"(["actuator", "unsteady",
                                                       "external:spare", "external:bemt"])"));
    EXPECT_EQ(row["refused_models"], nlohmann::json::array());
    // The worker's hello carries the build id every binary prints.
    RunResult version = RunCommand({kTrimctl, "--version"});
    EXPECT_EQ(version.exit_code, 0);
    EXPECT_EQ(Trim(version.output), "trimctl " + row["build_id"].get<std::string>());
  }
  EXPECT_TRUE(found) << workers.output;
  // Restart hints: none in the first batch (nothing has finished), then
  // always a run computed before.
  std::ifstream log(runs);
  std::set<std::string> computed;
  std::string id_run, nearest;
  int lines = 0, hinted = 0;
  while (log >> id_run >> nearest) {
    if (++lines <= 4) {
      EXPECT_EQ(nearest, "none") << id_run;  // N + 1 = 4 at once
    }
    if (nearest != "none") {
      ++hinted;
      EXPECT_TRUE(computed.count(nearest)) << id_run << " hinted at " << nearest;
    }
    computed.insert(id_run);
  }
  EXPECT_GT(lines, 4);
  EXPECT_EQ(hinted, lines - 4);
  StopTrimd();  // the worker exits with the coordinator's stream
  // It exits once the stream ends (its exit status is not checked: under
  // LeakSanitizer, Open MPI's unloaded plugins report leaks at exit).
  worker.Wait();
}

// A solver's own "error" is final: the job fails after one run, not after
// the three attempts that a crashed run gets.
TEST_F(ServiceTest, AnExternalSolversOwnErrorFailsTheJobWithoutRetries) {
  const std::string path = dir_ + "/external.yaml";
  std::ofstream(path) << ExternalForwardCase("cfd");
  const std::string solver = dir_ + "/cfd.sh", runs = dir_ + "/runs.log";
  std::ofstream(solver) << "#!/bin/sh\necho run >> " << runs
                        << "\necho '{\"error\": \"mesh L2 not found\"}' > result.json\n";
  ASSERT_EQ(chmod(solver.c_str(), 0755), 0);
  RunResult r = RunCommand({kTrimctl, "solve", path, "--local", "--workers", "1", "--store",
                            dir_ + "/failing.sqlite", "--format", "json", "--quiet", "--external",
                            "cfd=" + solver});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const auto job = nlohmann::json::parse(r.output);
  EXPECT_EQ(job["status"], "failed");
  const std::string message = job["message"];
  EXPECT_NE(message.find("external solver 'cfd': mesh L2 not found"), std::string::npos) << message;
  EXPECT_NE(message.find("(attempt 1 of 3)"), std::string::npos) << message;
  EXPECT_NE(message.find("not retried"), std::string::npos) << message;
  // The first batch's runs (N + 1 = 4 at most) each ran once.
  std::ifstream log(runs);
  int n = 0;
  for (std::string line; std::getline(log, line);) ++n;
  EXPECT_GE(n, 1);
  EXPECT_LE(n, 4);
}

// The unsteady model splits its wake-node velocities over the ranks: the
// whole two-layer trim is bitwise identical on 1, 2 and 3 ranks.
TEST_F(ServiceTest, TwoLayerTrimIsIdenticalOnOneTwoAndThreeRanks) {
  const std::string path = dir_ + "/two-layer.yaml";
  std::ofstream(path) << TwoLayerCase();
  auto solve = [&](int ranks) {
    RunResult r = RunCommand({kTrimctl, "solve", path, "--local", "--workers", "1", "--ranks",
                              std::to_string(ranks), "--store",
                              dir_ + "/u" + std::to_string(ranks) + ".sqlite", "--format", "json",
                              "--quiet"});
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return nlohmann::json::parse(r.output);
  };
  const auto one = solve(1), two = solve(2), three = solve(3);
  EXPECT_EQ(one["status"], "converged");
  EXPECT_EQ(one["controls"], two["controls"]);  // bitwise: JSON doubles round-trip exactly
  EXPECT_EQ(one["controls"], three["controls"]);
  EXPECT_EQ(one["loads"], two["loads"]);
  EXPECT_EQ(one["loads"], three["loads"]);
  EXPECT_EQ(one["evaluations"], three["evaluations"]);
}

TEST_F(ServiceTest, BadCaseFileExitsTwoWithFileAndLine) {
  const std::string bad = dir_ + "/bad.yaml";
  std::string text = kForwardCase;
  text.replace(text.find("radius: 5.0"), 11, "radius: -5.0");
  std::ofstream(bad) << text;
  RunResult r = RunCommand({kTrimctl, "--server", "127.0.0.1:1", "submit", bad}, true);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(bad + ":7:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("radius"), std::string::npos) << r.output;
}

TEST_F(ServiceTest, UnreachableServerExitsThree) {
  RunResult r = RunCommand({kTrimctl, "--server", "127.0.0.1:1", "jobs"}, true);
  EXPECT_EQ(r.exit_code, 3) << r.output;
}

TEST_F(ServiceTest, TrimdRejectsBadRequestsNamingTheField) {
  const std::string addr = StartTrimd(0);
  auto stub =
      v1::TrimCoordinator::NewStub(grpc::CreateChannel(addr, grpc::InsecureChannelCredentials()));
  auto base = [] {
    v1::TrimRequest req;
    FillSmallCase(req.mutable_case_(), "bad", 0.1);
    v1::ControlSpec* k = req.add_controls();
    k->set_name("main.theta0");
    k->set_init_deg(5);
    v1::Target* t = req.add_targets();
    t->set_load("CFY");
    t->set_value(0.005);
    req.mutable_tolerance()->set_force(1e-6);
    req.mutable_tolerance()->set_moment(1e-7);
    req.add_layers()->set_model("actuator");
    return req;
  };
  auto submit = [&](const v1::TrimRequest& req) {
    grpc::ClientContext ctx;
    v1::SubmitTrimResponse resp;
    return stub->SubmitTrim(&ctx, req, &resp);
  };
  {
    v1::TrimRequest req = base();
    req.mutable_case_()->mutable_rotors(0)->set_radius_m(-1);
    grpc::Status s = submit(req);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(s.error_message().find("case.rotors[0].radius_m"), std::string::npos)
        << s.error_message();
  }
  {
    v1::TrimRequest req = base();
    req.mutable_controls(0)->set_name("main.theta9");
    grpc::Status s = submit(req);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(s.error_message().find("controls[0].name"), std::string::npos) << s.error_message();
  }
  {
    v1::TrimRequest req = base();
    v1::Target* t = req.add_targets();
    t->set_load("CMX");
    grpc::Status s = submit(req);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(s.error_message().find("targets: 2 targets but only 1 free control"),
              std::string::npos)
        << s.error_message();
  }
  {
    v1::TrimRequest req = base();
    req.mutable_case_()->mutable_flight()->set_density_kg_m3(std::nan(""));
    grpc::Status s = submit(req);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(s.error_message().find("case.flight.density_kg_m3"), std::string::npos)
        << s.error_message();
  }
  {
    v1::TrimRequest req = base();
    req.mutable_layers(0)->set_model("cfd");
    grpc::Status s = submit(req);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(s.error_message().find("layers[0].model"), std::string::npos) << s.error_message();
  }
  {
    grpc::ClientContext ctx;
    v1::GetTrimRequest g;
    g.set_job_id("no-such-job");
    v1::Job job;
    EXPECT_EQ(stub->GetTrim(&ctx, g, &job).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  EXPECT_EQ(StopTrimd(), 0);
}

}  // namespace
}  // namespace rotortrim::testing
