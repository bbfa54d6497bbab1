// The Slurm deployment, for real: trimd and a 2-rank trim-worker submitted as
// Slurm jobs with deploy/slurm/*.sbatch to the one-node cluster that
// scripts/slurm-local starts (scripts/test exports its SLURM_CONF), and a
// trim submitted with trimctl that the Slurm worker computes.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/integration/process.h"
#include "tests/integration/small_case.h"

namespace rotortrim::testing {
namespace {

const std::string kTrimctl = TRIMCTL_PATH;
const std::string kBin = BIN_DIR;
const std::string kDeploy = std::string(ROTORTRIM_SOURCE_DIR) + "/deploy/slurm";

std::string Trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// Waits up to `seconds` for `done` (an external system's state: a Slurm job
// starting, a file it writes), checking every 100 ms.
template <typename F>
bool WaitFor(F done, int seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return done();
}

class SlurmTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (getenv("SLURM_CONF") == nullptr) {
      GTEST_SKIP() << "SLURM_CONF is not set: run the suite with scripts/test, which starts "
                      "a one-node Slurm cluster (scripts/slurm-local)";
    }
    char tmpl[] = "/tmp/rotortrim-slurm-it-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    case_path_ = dir_ + "/forward.yaml";
    std::ofstream(case_path_) << kForwardCase;
  }
  void TearDown() override {
    for (const std::string& id : jobs_) RunCommand({"/usr/bin/scancel", id});
    for (const std::string& id : jobs_) {
      WaitFor(
          [&] {
            return Trimmed(RunCommand({"/usr/bin/squeue", "-h", "-j", id}).output).empty();
          },
          30);
    }
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }
  std::string Submit(const std::vector<std::string>& args) {
    std::vector<std::string> cmd = {"/usr/bin/sbatch", "--parsable"};
    cmd.insert(cmd.end(), args.begin(), args.end());
    RunResult r = RunCommand(cmd, /*capture_stderr=*/true);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    const std::string id = Trimmed(r.output);
    if (r.exit_code == 0) jobs_.push_back(id);
    return id;
  }

  std::string dir_, case_path_;
  std::vector<std::string> jobs_;
};

TEST_F(SlurmTest, TrimdAndAnMpiWorkerAsSlurmJobsTrimACase) {
  const std::string env = "--export=ALL,ROTORTRIM_DIR=" + dir_ + ",ROTORTRIM_BIN=" + kBin +
                          ",ROTORTRIM_ADVERTISE_HOST=127.0.0.1,TRIMD_FILE=" + dir_ +
                          "/trimd.address";
  const std::string trimd_job =
      Submit({env, "--time=10", "--output=" + dir_ + "/trimd-%j.out", kDeploy + "/trimd.sbatch"});
  const std::string worker_job =
      Submit({env, "--ntasks=2", "--time=10", "--output=" + dir_ + "/worker-%j.out",
              kDeploy + "/trim-worker.sbatch"});
  ASSERT_FALSE(trimd_job.empty());
  ASSERT_FALSE(worker_job.empty());
  const std::string address_file = dir_ + "/trimd.address";
  ASSERT_TRUE(WaitFor([&] { return std::filesystem::exists(address_file); }, 60))
      << "trimd's Slurm job wrote no address";
  std::string address;
  std::getline(std::ifstream(address_file), address);

  // Queued until the Slurm worker connects, then computed by it.
  RunResult submit =
      RunCommand({kTrimctl, "--server", address, "submit", case_path_, "--watch"}, true);
  ASSERT_EQ(submit.exit_code, 0) << submit.output;
  const std::string job_id = submit.output.substr(0, submit.output.find('\n'));

  RunResult workers = RunCommand({kTrimctl, "--server", address, "workers", "--format", "json"});
  ASSERT_EQ(workers.exit_code, 0);
  const nlohmann::json w = nlohmann::json::parse(workers.output);
  ASSERT_EQ(w.size(), 1u) << workers.output;
  EXPECT_EQ(w[0]["name"], "slurm-" + worker_job);
  EXPECT_EQ(w[0]["ranks"], 2);

  RunResult evals =
      RunCommand({kTrimctl, "--server", address, "evals", "--job", job_id, "--format", "json"});
  ASSERT_EQ(evals.exit_code, 0);
  const nlohmann::json e = nlohmann::json::parse(evals.output);
  ASSERT_GT(e.size(), 3u);
  for (const auto& row : e) EXPECT_EQ(row["worker"], "slurm-" + worker_job);
}

// A worker for an external solver as a Slurm job (ROTORTRIM_EXTERNAL): one
// process in the batch shell, its solver trim-eval, computing an external
// layer that trimd (another Slurm job) dispatches to it.
TEST_F(SlurmTest, AnExternalSolverWorkerAsASlurmJobComputesAnExternalLayer) {
  std::string text = kForwardCase;
  const std::string layer =
      "  - {model: actuator, inflow: uniform, radial: 24, azimuthal: 36, jacobian_step: 0.1, "
      "max_iterations: 20}\n";
  const size_t at = text.find(layer);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, layer.size(),
               "  - {model: external, solver: bemt, settings: {model: actuator, radial: 24, "
               "azimuthal: 36}}\n");
  const std::string path = dir_ + "/external.yaml";
  std::ofstream(path) << text;
  const std::string env = "--export=ALL,ROTORTRIM_DIR=" + dir_ + ",ROTORTRIM_BIN=" + kBin +
                          ",ROTORTRIM_ADVERTISE_HOST=127.0.0.1,TRIMD_FILE=" + dir_ +
                          "/trimd.address,ROTORTRIM_EXTERNAL_DIR=" + dir_ + "/external";
  // sbatch takes the solver from the environment (--export=ALL): a command
  // may hold commas, which --export=VAR=... would split.
  setenv("ROTORTRIM_EXTERNAL", ("bemt=" + kBin + "/trim-eval").c_str(), 1);
  const std::string trimd_job =
      Submit({env, "--time=10", "--output=" + dir_ + "/trimd-%j.out", kDeploy + "/trimd.sbatch"});
  const std::string worker_job =
      Submit({env, "--ntasks=1", "--time=10", "--output=" + dir_ + "/worker-%j.out",
              kDeploy + "/trim-worker.sbatch"});
  unsetenv("ROTORTRIM_EXTERNAL");
  ASSERT_FALSE(trimd_job.empty());
  ASSERT_FALSE(worker_job.empty());
  const std::string address_file = dir_ + "/trimd.address";
  ASSERT_TRUE(WaitFor([&] { return std::filesystem::exists(address_file); }, 60))
      << "trimd's Slurm job wrote no address";
  std::string address;
  std::getline(std::ifstream(address_file), address);
  RunResult submit = RunCommand({kTrimctl, "--server", address, "submit", path, "--watch"}, true);
  ASSERT_EQ(submit.exit_code, 0) << submit.output;
  const std::string job_id = submit.output.substr(0, submit.output.find('\n'));
  RunResult workers = RunCommand({kTrimctl, "--server", address, "workers", "--format", "json"});
  const nlohmann::json w = nlohmann::json::parse(workers.output);
  ASSERT_EQ(w.size(), 1u) << workers.output;
  EXPECT_EQ(w[0]["name"], "slurm-" + worker_job);
  EXPECT_EQ(w[0]["ranks"], 1);
  RunResult evals =
      RunCommand({kTrimctl, "--server", address, "evals", "--job", job_id, "--format", "json"});
  const nlohmann::json e = nlohmann::json::parse(evals.output);
  ASSERT_GT(e.size(), 3u);
  for (const auto& row : e) {
    EXPECT_EQ(row["worker"], "slurm-" + worker_job);
    EXPECT_EQ(row["model"], "external:bemt");
  }
  // Successful evaluations leave no directories behind.
  EXPECT_TRUE(std::filesystem::is_empty(dir_ + "/external"));
}

}  // namespace
}  // namespace rotortrim::testing
