// `trimctl sweep --local` end to end: a real trimd with mpirun workers, a
// real SQLite store and the sweep's state file, through a finished sweep, a
// rerun served from the state, a resume after a simulated crash, and an
// interrupt (SIGINT) in the middle of a sweep.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/file.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "tests/integration/process.h"
#include "tests/integration/small_case.h"

namespace rotortrim::testing {
namespace {

const std::string kTrimctl = TRIMCTL_PATH;
const std::string kTrimd = TrimdUnderTest(TRIMD_PATH);

class SweepServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/rotortrim-sweep-it-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    case_path_ = dir_ + "/forward.yaml";
    std::ofstream(case_path_) << kForwardCase;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::vector<std::string> Sweep(const std::vector<std::string>& extra) const {
    std::vector<std::string> args = {kTrimctl,    "sweep", case_path_, "--local",
                                     "--workers", "2",     "--store",  dir_ + "/store.sqlite"};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
  // The state file (JSON lines: header, then point records, the last one of
  // a point wins) as one object {"sweep": ..., "points": [...]}.
  nlohmann::json State(const std::string& name = "state.json") const {
    std::ifstream in(dir_ + "/" + name);
    std::string line;
    std::getline(in, line);
    const nlohmann::json header = nlohmann::json::parse(line);
    nlohmann::json state = {{"sweep", header["sweep"]}, {"points", nlohmann::json::array()}};
    for (int i = 0; i < header["points"].get<int>(); ++i) {
      state["points"].push_back({{"state", "pending"},
                                 {"job_id", ""},
                                 {"start", nlohmann::json::object()},
                                 {"start_from", ""},
                                 {"layer_starts", nlohmann::json::array()}});
    }
    while (std::getline(in, line)) {
      const nlohmann::json p = nlohmann::json::parse(line);
      state["points"][p["index"].get<int>()] = p;
    }
    return state;
  }
  // Writes `state` (as State returns it) back as a compacted state file.
  void WriteState(const nlohmann::json& state) const {
    std::ofstream out(dir_ + "/state.json");
    const nlohmann::json header = {{"format", "rotortrim-sweep/1"},
                                   {"sweep", state["sweep"]},
                                   {"points", state["points"].size()}};
    out << header.dump() << "\n";
    for (size_t i = 0; i < state["points"].size(); ++i) {
      nlohmann::json p = state["points"][i];
      p["index"] = i;
      out << p.dump() << "\n";
    }
  }

  std::string dir_, case_path_;
};

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

TEST_F(SweepServiceTest, RunsRerunsFromItsStateAndResumesAfterACrash) {
  const std::vector<std::string> sweep = {"--vary",   "flight.advance_ratio=0.1:0.3:0.1",
                                          "--state",  dir_ + "/state.json",
                                          "--format", "csv",
                                          "--quiet"};
  RunResult r = RunCommand(Sweep(sweep));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<std::string> lines = Lines(r.output);
  ASSERT_EQ(lines.size(), 4u) << r.output;
  EXPECT_EQ(lines[0].rfind("point,flight.advance_ratio,status,iterations,evaluations,reused,", 0),
            0u);
  for (int i = 1; i <= 3; ++i) EXPECT_NE(lines[i].find(",converged,"), std::string::npos);
  const nlohmann::json first = State();
  ASSERT_EQ(first["points"].size(), 3u);
  EXPECT_EQ(first["points"][0]["start_from"], "");  // the case's init values
  EXPECT_EQ(first["points"][1]["start_from"], "point 0");
  EXPECT_EQ(first["points"][2]["start_from"], "secant of points 0, 1");
  // Continuation: the second point starts at the first one's answer.
  EXPECT_DOUBLE_EQ(first["points"][1]["start"]["main.theta0"].get<double>(),
                   first["points"][0]["controls"]["main.theta0"].get<double>());

  // Every point finished: the rerun prints the results without any trimd.
  std::vector<std::string> again = Sweep(sweep);
  again.insert(again.end(), {"--trimd", "/nonexistent/trimd"});
  RunResult r2 = RunCommand(again);
  EXPECT_EQ(r2.exit_code, 0);
  EXPECT_EQ(r2.output, r.output);
  // The state file alone names the sweep.
  RunResult r2b = RunCommand({kTrimctl, "sweep", "--state", dir_ + "/state.json", "--format", "csv",
                              "--quiet", "--local", "--trimd", "/nonexistent/trimd"});
  EXPECT_EQ(r2b.exit_code, 0);
  EXPECT_EQ(r2b.output, r.output);

  // A crash while point 1 was being followed and before point 2 was
  // submitted: point 1's job is followed again, point 2 is submitted again
  // with the start it had, and the store serves all its evaluations.
  nlohmann::json crashed = first;
  for (const char* k : {"status", "message", "controls", "loads", "iterations", "evaluations",
                        "cache_hits", "wall_seconds"}) {
    crashed["points"][1].erase(k);
    crashed["points"][2].erase(k);
  }
  crashed["points"][1]["state"] = "submitted";
  crashed["points"][2]["state"] = "pending";
  crashed["points"][2]["job_id"] = "";
  WriteState(crashed);
  RunResult report = RunCommand(
      {kTrimctl, "sweep", "--state", dir_ + "/state.json", "--report", "--format", "csv"});
  EXPECT_EQ(report.exit_code, 1);  // not every point has converged (yet)
  const std::vector<std::string> rows = Lines(report.output);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_NE(rows[1].find(",converged,"), std::string::npos);
  EXPECT_NE(rows[2].find(",submitted,"), std::string::npos);
  EXPECT_NE(rows[3].find(",pending,"), std::string::npos);
  RunResult r3 = RunCommand(Sweep(sweep));
  ASSERT_EQ(r3.exit_code, 0) << r3.output;
  const nlohmann::json resumed = State();
  EXPECT_EQ(resumed["points"][1]["job_id"], first["points"][1]["job_id"]);
  EXPECT_EQ(resumed["points"][1]["status"], "converged");
  EXPECT_NE(resumed["points"][2]["job_id"], first["points"][2]["job_id"]);
  EXPECT_EQ(resumed["points"][2]["cache_hits"], resumed["points"][2]["evaluations"]);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(resumed["points"][i]["controls"], first["points"][i]["controls"]) << i;
  }

  // --retry runs a point that ended without converging (here: cancelled)
  // again; the store has all of its evaluations.
  nlohmann::json cancelled = resumed;
  cancelled["points"][0]["status"] = "cancelled";
  WriteState(cancelled);
  RunResult plain = RunCommand(Sweep(sweep));
  EXPECT_EQ(plain.exit_code, 1);  // without --retry a cancelled point stays so
  std::vector<std::string> retry = Sweep(sweep);
  retry.push_back("--retry");
  RunResult retried = RunCommand(retry);
  ASSERT_EQ(retried.exit_code, 0) << retried.output;
  const nlohmann::json after = State();
  EXPECT_EQ(after["points"][0]["status"], "converged");
  EXPECT_NE(after["points"][0]["job_id"], resumed["points"][0]["job_id"]);
  EXPECT_EQ(after["points"][0]["cache_hits"], after["points"][0]["evaluations"]);
  EXPECT_EQ(after["points"][1]["job_id"], resumed["points"][1]["job_id"]);  // untouched

  // One sweep at a time on a state file: a held lock (as by a running
  // trimctl sweep) turns another one away.
  {
    const int fd = ::open((dir_ + "/state.json.lock").c_str(), O_RDWR | O_CREAT, 0644);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
    RunResult busy = RunCommand(Sweep(sweep), /*capture_stderr=*/true);
    ::close(fd);
    EXPECT_EQ(busy.exit_code, 2);
    EXPECT_NE(busy.output.find("is in use by another trimctl sweep"), std::string::npos)
        << busy.output;
  }

  // The state file belongs to this sweep only.
  RunResult other = RunCommand(Sweep({"--vary", "flight.advance_ratio=0.1,0.2", "--state",
                                      dir_ + "/state.json", "--trimd", "/nonexistent/trimd"}),
                               /*capture_stderr=*/true);
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.output.find("holds another sweep (--vary flight.advance_ratio=0.1,0.2,0.3 "
                              "against flight.advance_ratio=0.1,0.2)"),
            std::string::npos)
      << other.output;
}

// The `job` column of each row of `trimctl evals --format csv` (the header
// checked and left out).
std::vector<std::string> CsvJobs(const std::string& csv) {
  std::vector<std::string> jobs;
  const std::vector<std::string> lines = Lines(csv);
  EXPECT_FALSE(lines.empty());
  if (lines.empty()) return jobs;
  EXPECT_EQ(lines[0].rfind("id,job,layer,", 0), 0u) << lines[0];
  for (size_t i = 1; i < lines.size(); ++i) {
    const size_t a = lines[i].find(','), b = lines[i].find(',', a + 1);
    EXPECT_NE(b, std::string::npos) << lines[i];
    if (b != std::string::npos) jobs.push_back(lines[i].substr(a + 1, b - a - 1));
  }
  return jobs;
}

// `trimctl evals --sweep STATE` through a shared trimd: the evaluations of
// the jobs the sweep's state file records, those only, with the other
// filters; a missing or malformed state file is bad input naming it.
TEST_F(SweepServiceTest, EvalsOfASweepAreThoseOfTheJobsItsStateFileRecords) {
  Process trimd({kTrimd, "--listen", "127.0.0.1:0", "--store", dir_ + "/store.sqlite",
                 "--local-workers", "2"});
  bool ok = false;
  const std::string addr = trimd.ReadUntil("trimd listening on ", &ok);
  ASSERT_TRUE(ok) << "trimd did not become ready";
  trimd.ReadUntil("trimd workers ready", &ok);
  ASSERT_TRUE(ok) << "local workers did not connect";
  auto trimctl = [&](std::vector<std::string> args, bool capture_stderr = false) {
    args.insert(args.begin(), {kTrimctl, "--server", addr});
    return RunCommand(args, capture_stderr);
  };
  // A job of the same case outside the sweep (advance ratio 0.2).
  RunResult outsider = trimctl({"submit", "--watch", case_path_});
  ASSERT_EQ(outsider.exit_code, 0) << outsider.output;
  const std::string outsider_id = Lines(outsider.output).at(0);
  const std::string state = dir_ + "/state.json";
  RunResult sweep = trimctl({"sweep", case_path_, "--vary", "flight.advance_ratio=0.25,0.3",
                             "--state", state, "--quiet"});
  ASSERT_EQ(sweep.exit_code, 0) << sweep.output;
  const nlohmann::json st = State();
  ASSERT_EQ(st["points"].size(), 2u);
  std::vector<std::string> sweep_jobs;
  for (const nlohmann::json& p : st["points"]) sweep_jobs.push_back(p["job_id"]);
  ASSERT_NE(sweep_jobs[0], sweep_jobs[1]);

  // Each job's evaluations, one query per job, are the reference.
  std::map<std::string, int> per_job;
  for (const std::string& job : sweep_jobs) {
    RunResult r = trimctl({"evals", "--job", job, "--format", "csv"});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    per_job[job] = static_cast<int>(CsvJobs(r.output).size());
    EXPECT_GE(per_job[job], 4) << job;  // N + 1 evaluations at least
  }
  RunResult all = trimctl({"evals", "--format", "csv"});
  ASSERT_EQ(all.exit_code, 0) << all.output;
  const std::vector<std::string> all_jobs = CsvJobs(all.output);
  ASSERT_GT(std::count(all_jobs.begin(), all_jobs.end(), outsider_id), 0) << all.output;

  RunResult of_sweep = trimctl({"evals", "--sweep", state, "--format", "csv"});
  ASSERT_EQ(of_sweep.exit_code, 0) << of_sweep.output;
  std::map<std::string, int> got;
  for (const std::string& job : CsvJobs(of_sweep.output)) ++got[job];
  EXPECT_EQ(got, per_job) << of_sweep.output;
  EXPECT_EQ(got.count(outsider_id), 0u);
  EXPECT_EQ(static_cast<size_t>(per_job[sweep_jobs[0]] + per_job[sweep_jobs[1]]),
            all_jobs.size() - std::count(all_jobs.begin(), all_jobs.end(), outsider_id));

  // With the other filters: all must hold.
  RunResult one = trimctl({"evals", "--sweep", state, "--where", "advance_ratio=0.3", "--layer",
                           "1", "--status", "done", "--format", "csv"});
  ASSERT_EQ(one.exit_code, 0) << one.output;
  EXPECT_EQ(CsvJobs(one.output), std::vector<std::string>(per_job[sweep_jobs[1]], sweep_jobs[1]));
  RunResult job = trimctl({"evals", "--sweep", state, "--job", sweep_jobs[0], "--format", "csv"});
  ASSERT_EQ(job.exit_code, 0) << job.output;
  EXPECT_EQ(CsvJobs(job.output).size(), static_cast<size_t>(per_job[sweep_jobs[0]]));
  RunResult none = trimctl({"evals", "--sweep", state, "--job", outsider_id, "--format", "csv"});
  ASSERT_EQ(none.exit_code, 0) << none.output;
  EXPECT_TRUE(CsvJobs(none.output).empty()) << none.output;
  RunResult limited =
      trimctl({"evals", "--sweep", state, "--sort", "-CFY", "--limit", "3", "--format", "csv"});
  ASSERT_EQ(limited.exit_code, 0) << limited.output;
  EXPECT_EQ(CsvJobs(limited.output).size(), 3u);

  // A state file whose points are all pending: no jobs, so no rows (not
  // every evaluation of the store).
  nlohmann::json pending = st;
  for (nlohmann::json& p : pending["points"]) {
    p = {{"state", "pending"},
         {"job_id", ""},
         {"start", nlohmann::json::object()},
         {"start_from", ""},
         {"layer_starts", nlohmann::json::array()}};
  }
  WriteState(pending);
  RunResult empty = trimctl({"evals", "--sweep", state, "--format", "csv"}, true);
  EXPECT_EQ(empty.exit_code, 0) << empty.output;
  EXPECT_NE(empty.output.find("no point has been submitted yet"), std::string::npos)
      << empty.output;
  EXPECT_EQ(empty.output.find(outsider_id), std::string::npos) << empty.output;

  // Bad state files: exit 2, the file named, nothing asked of trimd.
  const std::string missing = dir_ + "/no-such-state.json";
  const std::string garbage = dir_ + "/garbage.json";
  std::ofstream(garbage) << "this is not JSON\n";
  const std::string not_sweep = dir_ + "/not-a-sweep.json";
  std::ofstream(not_sweep) << "{\"points\": 3}\n";
  for (const std::string& bad : {missing, garbage, not_sweep, dir_}) {
    RunResult r = RunCommand(
        {kTrimctl, "--server", "127.0.0.1:1", "evals", "--sweep", bad, "--format", "csv"},
        /*capture_stderr=*/true);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find("--sweep " + bad + ":"), std::string::npos) << r.output;
  }
  trimd.Signal(SIGTERM);
  EXPECT_EQ(trimd.Wait(), 0);
}

// After every point: points done of the total, failures, elapsed, ETA.
TEST_F(SweepServiceTest, ProgressLinesCountPointsFailuresAndTime) {
  const std::vector<std::string> sweep = {"--vary", "flight.advance_ratio=0.1:0.3:0.1", "--state",
                                          dir_ + "/state.json"};
  RunResult r = RunCommand(Sweep(sweep), /*capture_stderr=*/true);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::vector<std::string> progress;
  for (const std::string& l : Lines(r.output)) {
    if (l.rfind("progress: ", 0) == 0) progress.push_back(l);
  }
  ASSERT_EQ(progress.size(), 3u) << r.output;
  EXPECT_EQ(progress[0].rfind("progress: 1/3 points done, 0 failed, elapsed ", 0), 0u)
      << progress[0];
  EXPECT_EQ(progress[0].find("ETA unknown"), std::string::npos) << progress[0];
  EXPECT_EQ(progress[2].rfind("progress: 3/3 points done, 0 failed, elapsed ", 0), 0u)
      << progress[2];
  EXPECT_NE(progress[2].find(", ETA 0.0 s"), std::string::npos) << progress[2];

  // A carried-on sweep counts the points finished before; a point that did
  // not converge is a failure until --retry runs it again.
  nlohmann::json state = State();
  state["points"][1]["status"] = "cancelled";
  WriteState(state);
  std::vector<std::string> retry = Sweep(sweep);
  retry.push_back("--retry");
  RunResult retried = RunCommand(retry, /*capture_stderr=*/true);
  ASSERT_EQ(retried.exit_code, 0) << retried.output;
  EXPECT_NE(retried.output.find("progress: 3/3 points done, 0 failed, elapsed "), std::string::npos)
      << retried.output;
  EXPECT_EQ(retried.output.find("progress: 1/3"), std::string::npos) << retried.output;
}

TEST_F(SweepServiceTest, InterruptStopsTheLocalTrimdAndARerunFinishesTheSweep) {
  const std::vector<std::string> sweep = {"--vary",
                                          "targets.CFY=0.004:0.0079:0.0001",
                                          "--no-continuation",
                                          "--parallel",
                                          "1",
                                          "--state",
                                          dir_ + "/state.json",
                                          "--format",
                                          "csv"};
  {
    Process p(Sweep(sweep), /*capture_stderr=*/true);
    bool ok = false;
    p.ReadUntil("[1/40] targets.CFY=0.004: converged", &ok);
    ASSERT_TRUE(ok) << p.ReadAll();
    p.Signal(SIGINT);
    EXPECT_EQ(p.Wait(), 128 + SIGINT);
    // End of output means every process holding the pipe (trimd, mpirun,
    // the workers) has exited; trimd (logging warnings and errors here)
    // stopped them in order: no worker died, no write failed.
    const std::string output = p.ReadAll();
    EXPECT_EQ(output.find("Z error "), std::string::npos) << output;
  }
  const nlohmann::json stopped = State();
  EXPECT_EQ(stopped["points"][0]["state"], "finished");
  EXPECT_EQ(stopped["points"][39]["state"], "pending");

  std::vector<std::string> rerun = Sweep(sweep);
  rerun.push_back("--quiet");
  RunResult r = RunCommand(rerun);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<std::string> lines = Lines(r.output);
  ASSERT_EQ(lines.size(), 41u);
  for (size_t i = 1; i < lines.size(); ++i) {
    EXPECT_NE(lines[i].find(",converged,"), std::string::npos) << lines[i];
  }
}

TEST_F(SweepServiceTest, WarmLayersStartFromThePreviousPointsShiftAndJacobian) {
  // A shared trimd (not --local), two actuator layers, the second Broyden.
  Process trimd({kTrimd, "--listen", "127.0.0.1:0", "--store", dir_ + "/shared.sqlite",
                 "--local-workers", "2"});
  bool ok = false;
  const std::string address = trimd.ReadUntil("trimd listening on ", &ok);
  ASSERT_TRUE(ok);
  trimd.ReadUntil("trimd workers ready", &ok);
  ASSERT_TRUE(ok);
  const std::string layers =
      "layers=[{model: actuator, inflow: uniform, radial: 24, azimuthal: 36}, "
      "{model: actuator, inflow: linear, radial: 24, azimuthal: 36, jacobian: broyden}]";
  auto sweep = [&](const std::string& state, bool cold) {
    std::vector<std::string> args = {kTrimctl,
                                     "--server",
                                     address,
                                     "sweep",
                                     case_path_,
                                     "--vary",
                                     "flight.advance_ratio=0.1:0.3:0.1",
                                     "--set",
                                     layers,
                                     "--state",
                                     dir_ + "/" + state,
                                     "--quiet",
                                     "--format",
                                     "json"};
    if (cold) args.push_back("--cold-layers");
    RunResult r = RunCommand(args);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return nlohmann::json::parse(r.output);
  };
  auto layer2_fd = [&](const std::string& job) {
    RunResult r = RunCommand({kTrimctl, "--server", address, "show", job, "--format", "json"});
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return nlohmann::json::parse(r.output)["layers"][1]["jacobian_evaluations"].get<int>();
  };
  const nlohmann::json warm = sweep("warm.json", false);
  const nlohmann::json cold = sweep("cold.json", true);
  ASSERT_EQ(warm.size(), 3u);
  const nlohmann::json state = State("warm.json");
  const nlohmann::json& starts = state["points"][1]["layer_starts"];
  ASSERT_EQ(starts.size(), 2u);
  EXPECT_TRUE(starts[0]["shift_deg"].empty());  // the first layer is seeded by init values
  ASSERT_EQ(starts[1]["shift_deg"].size(), 3u);
  EXPECT_EQ(starts[1]["jacobian_per_deg"].size(), 9u);  // 3 targets x 3 free controls
  // The shift is point 0's layer-2 answer minus its layer-1 answer.
  const nlohmann::json& l0 = state["points"][0]["layers"];
  EXPECT_NEAR(starts[1]["shift_deg"][0].get<double>(),
              l0[1]["controls_deg"][0].get<double>() - l0[0]["controls_deg"][0].get<double>(),
              1e-12);
  EXPECT_EQ(warm[1]["start_from"], "point 0; later layers from point 0");
  EXPECT_EQ(cold[1]["start_from"], "point 0");
  // The first point measures its layer-2 Jacobian; the warm ones do not.
  EXPECT_EQ(layer2_fd(warm[0]["job"]), 3);
  EXPECT_EQ(layer2_fd(warm[1]["job"]), 0);
  EXPECT_EQ(layer2_fd(warm[2]["job"]), 0);
  EXPECT_EQ(layer2_fd(cold[1]["job"]), 3);
  for (int i = 0; i < 3; ++i) {
    for (const auto& [name, v] : warm[i]["controls"].items()) {
      EXPECT_NEAR(v.get<double>(), cold[i]["controls"][name].get<double>(), 1e-4) << i << name;
    }
  }
  trimd.Signal(SIGTERM);
  EXPECT_EQ(trimd.Wait(), 0);
}

// An external layer over a sweep: each point's first runs restart from the
// previous point's evaluations (TrimRequest.hint_job_id), later ones from
// the point's own.
TEST_F(SweepServiceTest, ExternalSolverRunsOfAPointAreHintedAtThePreviousPoint) {
  std::ofstream(case_path_) << ExternalForwardCase("bemt");
  const std::string solver = dir_ + "/bemt.sh", runs = dir_ + "/runs.log";
  ASSERT_TRUE(WriteHintLoggingSolver(solver, runs, TRIM_EVAL_PATH));
  RunResult r = RunCommand(Sweep({"--vary", "flight.advance_ratio=0.1,0.2", "--external",
                                  "bemt=" + solver, "--quiet", "--format", "json"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json points = nlohmann::json::parse(r.output);
  ASSERT_EQ(points.size(), 2u);
  const std::string first = points[0]["job"], second = points[1]["job"];
  std::map<std::string, std::vector<std::string>> hints;  // job -> hints in run order
  std::set<std::string> computed;                         // runs logged so far
  std::ifstream log(runs);
  for (std::string id, nearest; log >> id >> nearest;) {
    const std::string job = id.substr(0, id.rfind('-'));
    if (hints[job].size() >= 4) {
      EXPECT_TRUE(computed.count(nearest)) << id << " hinted at " << nearest;
    }
    hints[job].push_back(nearest);
    computed.insert(id);
  }
  ASSERT_GE(hints[first].size(), 4u);
  ASSERT_GE(hints[second].size(), 4u);
  for (int k = 0; k < 4; ++k) {  // the first batch (N + 1 = 4), before any run of the point ends
    EXPECT_EQ(hints[first][k], "none") << k;
    EXPECT_EQ(hints[second][k].rfind(first + "-", 0), 0u) << hints[second][k];
  }
}

}  // namespace
}  // namespace rotortrim::testing
