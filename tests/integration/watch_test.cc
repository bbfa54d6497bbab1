// `trimctl watch` with time: a real trimd and mpirun worker run analytic jobs
// whose evaluations take 150 ms each; `watch --format json` reports elapsed
// and running times and the batch's expected end, from this layer's
// finished evaluations and, before the first, from the store's; without a
// terminal the lines are plain.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "rotortrim/v1/trim.grpc.pb.h"
#include "tests/integration/process.h"
#include "tests/integration/small_case.h"

namespace rotortrim::testing {
namespace {

const std::string kTrimctl = TRIMCTL_PATH;
const std::string kTrimd = TRIMD_PATH;
const std::string kWorkerTest = WORKER_TEST_PATH;  // offers the analytic model

class WatchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/rotortrim-watch-it-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    trimd_ = std::make_unique<Process>(std::vector<std::string>{
        kTrimd, "--listen", "127.0.0.1:0", "--store", dir_ + "/store.sqlite", "--local-workers",
        "1", "--worker-binary", kWorkerTest});
    bool ok = false;
    addr_ = trimd_->ReadUntil("trimd listening on ", &ok);
    ASSERT_TRUE(ok) << "trimd did not become ready";
    trimd_->ReadUntil("trimd workers ready", &ok);
    ASSERT_TRUE(ok) << "the local worker did not connect";
    stub_ = v1::TrimCoordinator::NewStub(
        grpc::CreateChannel(addr_, grpc::InsecureChannelCredentials()));
  }
  void TearDown() override {
    if (trimd_) {
      trimd_->Signal(SIGTERM);
      trimd_->Wait();
    }
    std::filesystem::remove_all(dir_);
  }

  // An analytic job (three controls, three targets) held 150 ms an evaluation.
  std::string Submit() {
    v1::TrimRequest req;
    FillSmallCase(req.mutable_case_(), "watched", 0.2);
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
    l->mutable_analytic_test()->set_delay_ms(150);
    req.set_no_reuse(true);
    grpc::ClientContext ctx;
    v1::SubmitTrimResponse resp;
    const grpc::Status s = stub_->SubmitTrim(&ctx, req, &resp);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return resp.job_id();
  }

  std::vector<nlohmann::json> WatchJson(const std::string& job) {
    RunResult r = RunCommand({kTrimctl, "watch", job, "--format", "json", "--server", addr_});
    EXPECT_EQ(r.exit_code, 0) << r.output;
    std::vector<nlohmann::json> events;
    std::istringstream lines(r.output);
    for (std::string line; std::getline(lines, line);) {
      events.push_back(nlohmann::json::parse(line));  // throws (fails) on a non-JSON line
    }
    return events;
  }

  std::string dir_, addr_;
  std::unique_ptr<Process> trimd_;
  std::unique_ptr<v1::TrimCoordinator::Stub> stub_;
};

TEST_F(WatchTest, JsonEventsCarryTimesAndEstimates) {
  const std::vector<nlohmann::json> first = WatchJson(Submit());
  ASSERT_GE(first.size(), 3u);
  EXPECT_EQ(first.front()["event"], "snapshot");
  EXPECT_EQ(first.back()["event"], "job_finished");
  EXPECT_EQ(first.back()["status"], "converged");
  double elapsed = 0;
  int finished = 0;
  bool estimated = false;
  for (const auto& e : first) {
    EXPECT_GE(e["elapsed_s"].get<double>(), elapsed) << e.dump();
    elapsed = e["elapsed_s"].get<double>();
    if (e["event"] == "evaluation_finished") {
      ++finished;
      EXPECT_GE(e["compute_s"].get<double>(), 0.14) << e.dump();
    }
    // After the layer's first finished evaluation, a running one has an
    // expected time, and the batch an expected end.
    if (finished > 0 && e["event"] == "evaluation_dispatched") {
      ASSERT_FALSE(e["running"].empty()) << e.dump();
      EXPECT_NEAR(e["running"][0]["expected_s"].get<double>(), 0.15, 0.1) << e.dump();
      EXPECT_TRUE(e["batch_remaining_s"].is_number()) << e.dump();
      estimated = true;
    }
  }
  EXPECT_GE(finished, 4);
  EXPECT_TRUE(estimated);
  EXPECT_GT(elapsed, 0.15 * finished * 0.9);

  // A second job's first evaluation is expected from the stored ones.
  const std::vector<nlohmann::json> second = WatchJson(Submit());
  bool seen = false;
  for (const auto& e : second) {
    if (e["event"] != "evaluation_dispatched") continue;
    EXPECT_NEAR(e["running"][0]["expected_s"].get<double>(), 0.15, 0.1) << e.dump();
    seen = true;
    break;
  }
  EXPECT_TRUE(seen);
}

TEST_F(WatchTest, PlainLinesWhenNotATerminal) {
  const std::string job = Submit();
  RunResult r = RunCommand({kTrimctl, "watch", job, "--server", addr_}, true);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find('\r'), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("\033["), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("job " + job + " converged"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(elapsed "), std::string::npos) << r.output;
  RunResult bad = RunCommand({kTrimctl, "watch", job, "--format", "yaml", "--server", addr_}, true);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--format yaml: unknown format"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace rotortrim::testing
