// trim-openfoam with real OpenFOAM processes (blockMesh, topoSet, setFields,
// simpleFoam, postProcess) on a coarse mesh: the adapter alone (warm start,
// a non-converged run, SIGTERM) and the shipped hover case trimmed through
// real trimd and mpirun workers (trimctl solve --local). Skipped when
// OpenFOAM is not installed.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdlib.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "tests/integration/process.h"
#include "worker/solvers/openfoam/foam_runner.h"

namespace rotortrim::testing {
namespace {

namespace fs = std::filesystem;
const std::string kAdapter = TRIM_OPENFOAM_PATH;
const std::string kTrimctl = TRIMCTL_PATH;
const std::string kTrimd = TrimdUnderTest(TRIMD_PATH);
const std::string kWorker = WORKER_PATH;
const std::string kSource = ROTORTRIM_SOURCE_DIR;

// The coarse mesh of these tests: about 7,500 cells, 5-15 s per evaluation.
const char kCoarse[] = "{cells_per_radius: 4, domain_radii: 3, iterations: 800}";

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> Lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// The first column of each row of `sql` on the store file.
std::vector<std::string> Column(const fs::path& store, const std::string& sql) {
  sqlite3* db = nullptr;
  std::vector<std::string> out;
  if (sqlite3_open_v2(store.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_busy_timeout(db, 5000);
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK) {
      while (sqlite3_step(st) == SQLITE_ROW) {
        const unsigned char* t = sqlite3_column_text(st, 0);
        out.push_back(t ? reinterpret_cast<const char*>(t) : "");
      }
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return out;
}

// Polls `done` (files other processes write) until it holds or `limit` passes.
bool Eventually(const std::function<bool()>& done, std::chrono::seconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return true;
}

// request.json of the Caradonna-Tung rotor in hover at the controls (deg).
std::string HoverRequest(const std::string& id, double theta0, const std::string& settings,
                         double theta1c = 0, double theta1s = 0,
                         const std::string& rotation = "ROTATION_CCW") {
  std::ostringstream o;
  o << R"({"evaluation_id": ")" << id << R"(", "attempt": 1, "solver": "openfoam", "settings": )"
    << settings << R"(,
 "case": {"name": "ct", "flight": {"density_kg_m3": 1.225, "speed_of_sound_m_s": 340.3,
    "advance_ratio": 0},
  "reference": {"rotor": "rotor"},
  "rotors": [{"name": "rotor", "blades": 2, "radius_m": 1.143, "root_cutout": 0.16667,
    "airfoil": {"builtin": "naca0012"}, "rotation": ")"
    << rotation << R"(", "hub_m": [0, 0, 0],
    "flap": "FLAP_MODEL_RIGID", "chord_m": 0.1905, "tip_mach": 0.439}]},
 "controls": [{"name": "rotor.shaft", "value_deg": 0},
  {"name": "rotor.theta0", "value_deg": )"
    << theta0 << R"(}, {"name": "rotor.theta1c", "value_deg": )" << theta1c << R"(},
  {"name": "rotor.theta1s", "value_deg": )"
    << theta1s << R"(}]})";
  return o.str();
}

class OpenFoamTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!openfoam::FindOpenFoam().ok()) {
      GTEST_SKIP() << "OpenFOAM is not installed (apt-get install openfoam, scripts/setup): "
                   << openfoam::FindOpenFoam().status().message();
    }
    char tmpl[] = "/tmp/rotortrim-openfoam-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    setenv("ROTORTRIM_OPENFOAM_WARM_DIR", (dir_ / "warm").c_str(), 1);
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    unsetenv("ROTORTRIM_NEAREST_ID");
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  struct Run {
    int exit_code = -1;
    std::string stderr_text;
    nlohmann::json result;
    int iterations = -1;  // from "converged: ... N iterations"
  };
  // Runs the adapter as the worker would: its own directory, the env variables.
  Run Adapter(const std::string& id, double theta0, const std::string& settings,
              const std::string& nearest = "") {
    return AdapterRequest(id, HoverRequest(id, theta0, settings), nearest);
  }
  Run AdapterRequest(const std::string& id, const std::string& request,
                     const std::string& nearest = "") {
    const fs::path work = dir_ / id;
    fs::create_directories(work);
    std::ofstream(work / "request.json") << request;
    setenv("ROTORTRIM_WORKDIR", work.c_str(), 1);
    if (nearest.empty()) {
      unsetenv("ROTORTRIM_NEAREST_ID");
    } else {
      setenv("ROTORTRIM_NEAREST_ID", nearest.c_str(), 1);
    }
    RunResult r = RunCommand({kAdapter, "--request", (work / "request.json").string(), "--result",
                              (work / "result.json").string()},
                             /*capture_stderr=*/true);
    Run out;
    out.exit_code = r.exit_code;
    out.stderr_text = r.output;
    if (fs::exists(work / "result.json"))
      out.result = nlohmann::json::parse(Read(work / "result.json"));
    std::smatch m;
    if (std::regex_search(r.output, m, std::regex(R"(converged: \w+ start, (\d+) iterations)"))) {
      out.iterations = std::stoi(m[1]);
    }
    return out;
  }

  fs::path dir_;
};

TEST_F(OpenFoamTest, WarmStartGivesTheColdLoadsInFewerIterations) {
  const Run a = Adapter("warm-a", 8.0, R"({"cells_per_radius": "4", "domain_radii": "3"})");
  ASSERT_EQ(a.exit_code, 0) << a.stderr_text;
  ASSERT_TRUE(a.result.contains("loads")) << a.result.dump();
  const Run cold = Adapter("warm-b", 8.5, R"({"cells_per_radius": "4", "domain_radii": "3"})");
  ASSERT_TRUE(cold.result.contains("loads")) << cold.stderr_text;
  const Run warm =
      Adapter("warm-c", 8.5, R"({"cells_per_radius": "4", "domain_radii": "3"})", "warm-a");
  ASSERT_TRUE(warm.result.contains("loads")) << warm.stderr_text;
  EXPECT_NE(warm.stderr_text.find("warm start from warm-a"), std::string::npos) << warm.stderr_text;
  EXPECT_NE(cold.stderr_text.find("cold start"), std::string::npos);

  // Same loads within the convergence tolerance (load_tolerance 1e-4 of C_T,
  // the default): the answer does not depend on the start.
  const double ct_cold = cold.result["loads"]["cfy"];
  EXPECT_GT(ct_cold, 0.0);
  double largest = 0;  // of the six differences, relative to C_T
  for (const char* k : {"cfx", "cfy", "cfz", "cmx", "cmy", "cmz"}) {
    const double d = double(warm.result["loads"][k]) - double(cold.result["loads"][k]);
    EXPECT_LE(std::abs(d), 1e-4 * ct_cold) << k;
    largest = std::max(largest, std::abs(d) / ct_cold);
  }
  EXPECT_GT(double(a.result["loads"]["cfy"]), 0.0);
  EXPECT_LT(double(a.result["loads"]["cfy"]), ct_cold);  // less pitch, less thrust
  ASSERT_GT(cold.iterations, 0) << cold.stderr_text;
  ASSERT_GT(warm.iterations, 0) << warm.stderr_text;
  EXPECT_LT(warm.iterations, cold.iterations);
  std::cout << "cold " << cold.iterations << " iterations, warm " << warm.iterations
            << ", loads differ by " << largest << " of C_T at most\n";
  // Per-rotor loads as trim-eval writes them; CMY < 0 for a ccw rotor (torque opposes it).
  EXPECT_EQ(cold.result["rotor_loads"][0]["rotor"], "rotor");
  EXPECT_LT(double(cold.result["loads"]["cmy"]), 0.0);
  EXPECT_NEAR(double(cold.result["rotor_loads"][0]["cq"]), -double(cold.result["loads"]["cmy"]),
              1e-15);
}

// rotorDisk's azimuth and rotation sense against docs/conventions.md:
// theta1s > 0 adds pitch on the advancing side (starboard for ccw: CMZ up,
// port for cw: CMZ down), theta1c > 0 adds pitch over the tail (CMX down).
TEST_F(OpenFoamTest, CyclicPitchMovesTheMomentsAsTheConventionsSay) {
  const std::string s = R"({"cells_per_radius": "4", "domain_radii": "3"})";
  const Run base = Adapter("cyc-base", 8.0, s);
  ASSERT_TRUE(base.result.contains("loads")) << base.stderr_text;
  const Run lateral = AdapterRequest("cyc-1s", HoverRequest("cyc-1s", 8.0, s, 0, 2), "cyc-base");
  const Run longitudinal =
      AdapterRequest("cyc-1c", HoverRequest("cyc-1c", 8.0, s, 2, 0), "cyc-base");
  const Run cw = AdapterRequest("cyc-cw", HoverRequest("cyc-cw", 8.0, s, 0, 2, "ROTATION_CW"));
  for (const Run* r : {&lateral, &longitudinal, &cw}) {
    ASSERT_TRUE(r->result.contains("loads")) << r->stderr_text;
  }
  auto d = [&](const Run& r, const char* k) {
    return double(r.result["loads"][k]) - double(base.result["loads"][k]);
  };
  EXPECT_GT(d(lateral, "cmz"), 1e-5);
  EXPECT_LT(std::abs(d(lateral, "cmx")), 0.3 * d(lateral, "cmz"));
  EXPECT_LT(d(longitudinal, "cmx"), -1e-5);
  EXPECT_LT(std::abs(d(longitudinal, "cmz")), 0.3 * -d(longitudinal, "cmx"));
  // The cw rotor is the ccw one's mirror image: CFY, CMX equal, CMY, CMZ opposite.
  EXPECT_NEAR(double(cw.result["loads"]["cfy"]), double(lateral.result["loads"]["cfy"]),
              5e-4 * double(lateral.result["loads"]["cfy"]));
  EXPECT_NEAR(double(cw.result["loads"]["cmz"]), -double(lateral.result["loads"]["cmz"]),
              5e-4 * double(lateral.result["loads"]["cfy"]));
  EXPECT_GT(double(cw.result["loads"]["cmy"]), 0.0);
}

TEST_F(OpenFoamTest, ARunThatDoesNotConvergeIsAFailedEvaluationWithTheLogTail) {
  const Run r =
      Adapter("short", 8.0, R"({"cells_per_radius": "4", "domain_radii": "3", "iterations": "5"})");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  ASSERT_TRUE(r.result.contains("error")) << r.result.dump();
  EXPECT_FALSE(r.result.contains("loads"));
  const std::string e = r.result["error"];
  EXPECT_NE(e.find("simpleFoam did not converge in 5 iterations (budget 5)"), std::string::npos)
      << e;
  EXPECT_NE(e.find("log.simpleFoam:\n"), std::string::npos) << e;
  EXPECT_NE(e.find("Solving for p, Initial residual"), std::string::npos) << e;  // the tail
}

TEST_F(OpenFoamTest, ABadSettingIsAFailedEvaluationNamingIt) {
  const Run r = Adapter("bad", 8.0, R"({"cells_per_radius": "400"})");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_EQ(r.result["error"],
            "settings.cells_per_radius: \"400\" is out of range: must lie in [2, 64]");
}

TEST_F(OpenFoamTest, SigtermStopsTheAdapterAndItsSolver) {
  const fs::path work = dir_ / "term";
  fs::create_directories(work);
  std::ofstream(work / "request.json")
      << HoverRequest("term", 8.0, R"({"cells_per_radius": "6", "iterations": "100000"})");
  setenv("ROTORTRIM_WORKDIR", work.c_str(), 1);
  Process p({kAdapter, "--request", (work / "request.json").string(), "--result",
             (work / "result.json").string()},
            /*capture_stderr=*/true);
  bool ok = false;
  p.ReadUntil("trim-openfoam: simpleFoam started", &ok);  // its first output has arrived
  ASSERT_TRUE(ok) << p.ReadAll();
  p.Signal(SIGTERM);
  const pid_t group = p.pid();
  EXPECT_EQ(p.Wait(), 143) << p.ReadAll();
  // Nothing of the adapter's process group (bash, simpleFoam) is left.
  EXPECT_EQ(kill(-group, 0), -1);
  EXPECT_EQ(errno, ESRCH);
  EXPECT_FALSE(fs::exists(work / "result.json"));
}

TEST_F(OpenFoamTest, HoverCaseTrimsToTheMeasuredThrustThroughTrimdAndWorkers) {
  // The shipped case with the coarse mesh of these tests.
  std::string text = Read(fs::path(kSource) / "cases/openfoam-hover-caradonna-tung.yaml");
  const std::regex settings(R"(settings: \{[^}]*\})");
  ASSERT_TRUE(std::regex_search(text, settings));
  text = std::regex_replace(text, settings, std::string("settings: ") + kCoarse);
  const fs::path case_path = dir_ / "hover.yaml";
  std::ofstream(case_path) << text;
  RunResult r = RunCommand({kTrimctl, "solve", case_path.string(), "--local", "--workers", "2",
                            "--store", (dir_ / "store.sqlite").string(), "--format", "json",
                            "--quiet", "--external", "openfoam=" + kAdapter});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["status"], "converged") << r.output;
  EXPECT_NEAR(double(j["loads"]["CFY"]), 0.00459, 1e-5);
  ASSERT_EQ(j["layers"].size(), 2u);
  EXPECT_EQ(j["layers"][1]["model"], "external:openfoam");
  EXPECT_TRUE(j["layers"][1]["converged"]);
  EXPECT_GE(int(j["layers"][1]["evaluations"]), 2);
  // The coarse actuator disk needs more collective than the 8 deg of the test.
  const double theta0 = j["controls"]["rotor.theta0"];
  EXPECT_GT(theta0, 8.0);
  EXPECT_LT(theta0, 12.0);
}

// A coordinator killed (SIGKILL) while the OpenFOAM layer runs, one
// evaluation finished and one running, and restarted on its store: the trim
// converges and no OpenFOAM evaluation runs twice (the finished one is in the
// store, the running one is reattached to when its worker reconnects). The
// solver command records each run it starts.
TEST_F(OpenFoamTest, ATrimdKilledDuringTheOpenFoamLayerRunsNoEvaluationTwice) {
  std::string text = Read(fs::path(kSource) / "cases/openfoam-hover-caradonna-tung.yaml");
  text = std::regex_replace(text, std::regex(R"(settings: \{[^}]*\})"),
                            std::string("settings: ") + kCoarse);
  const fs::path case_path = dir_ / "hover.yaml";
  std::ofstream(case_path) << text;
  const fs::path solver = dir_ / "solver.sh";
  // The first run goes ahead; the others wait for the gate the test opens.
  std::ofstream(solver) << "#!/bin/sh\n"
                        << "echo \"$ROTORTRIM_EVALUATION_ID\" >> " << dir_ / "runs.log"
                        << "\n"
                        << "mkdir " << dir_ / "first"
                        << " 2>/dev/null || while [ ! -e " << dir_ / "gate"
                        << " ]; do sleep 0.1; done\n"
                        << kAdapter << " \"$@\" || exit $?\n"
                        << "echo \"$ROTORTRIM_EVALUATION_ID\" >> " << dir_ / "finished.log"
                        << "\n";
  fs::permissions(solver, fs::perms::owner_all);
  const fs::path store = dir_ / "store.sqlite";

  auto start_trimd = [&](const std::string& listen, std::string* addr) {
    auto p = std::make_unique<Process>(std::vector<std::string>{
        kTrimd, "--listen", listen, "--store", store.string(), "--reattach-grace", "600"});
    bool ok = false;
    *addr = p->ReadUntil("trimd listening on ", &ok);
    EXPECT_TRUE(ok);
    return p;
  };
  std::string addr;
  std::unique_ptr<Process> trimd = start_trimd("127.0.0.1:0", &addr);
  std::vector<std::unique_ptr<Process>> workers;
  for (const char* name : {"w1", "w2"}) {
    workers.push_back(std::make_unique<Process>(std::vector<std::string>{
        "/usr/bin/mpirun", "--oversubscribe", "--bind-to", "none", "-np", "1", kWorker,
        "--coordinator", addr, "--name", name, "--external", "openfoam=" + solver.string()}));
  }
  RunResult submitted = RunCommand({kTrimctl, "--server", addr, "submit", case_path.string()});
  ASSERT_EQ(submitted.exit_code, 0) << submitted.output;
  std::string id = submitted.output;
  while (!id.empty() && (id.back() == '\n' || id.back() == ' ')) id.pop_back();

  // The first OpenFOAM evaluation has finished (and is in the store), the
  // second of the layer's first batch waits at the gate.
  ASSERT_TRUE(Eventually(
      [&] {
        return Lines(dir_ / "finished.log").size() == 1 && Lines(dir_ / "runs.log").size() == 2 &&
               !Column(store, "SELECT id FROM evaluations WHERE job_id = '" + id +
                                  "' AND model LIKE 'external%' AND status = 3")
                    .empty();
      },
      std::chrono::seconds(600)));
  kill(trimd->pid(), SIGKILL);
  trimd->Wait();
  const size_t runs_before = Lines(dir_ / "runs.log").size();
  trimd = start_trimd(addr, &addr);  // the workers reconnect by themselves
  std::ofstream(dir_ / "gate") << "open\n";

  RunResult watched = RunCommand({kTrimctl, "--server", addr, "watch", id});
  EXPECT_EQ(watched.exit_code, 0) << watched.output;
  RunResult shown = RunCommand({kTrimctl, "--server", addr, "show", id, "--format", "json"});
  ASSERT_EQ(shown.exit_code, 0) << shown.output;
  const nlohmann::json j = nlohmann::json::parse(shown.output);
  EXPECT_EQ(j["status"], "converged") << shown.output;
  EXPECT_NEAR(double(j["loads"]["CFY"]), 0.00459, 1e-5);

  const std::vector<std::string> runs = Lines(dir_ / "runs.log");
  const std::set<std::string> distinct(runs.begin(), runs.end());
  EXPECT_EQ(runs.size(), distinct.size()) << "an OpenFOAM evaluation ran twice";
  EXPECT_GT(runs.size(), runs_before);  // the trim went on after the restart
  const std::vector<std::string> stored = Column(
      store, "SELECT id FROM evaluations WHERE job_id = '" + id + "' AND model LIKE 'external%'");
  EXPECT_EQ(stored.size(), runs.size());
  // One attempt each: nothing was dispatched again.
  EXPECT_TRUE(Column(store,
                     "SELECT a.evaluation_id FROM evaluation_attempts a JOIN evaluations e ON "
                     "e.id = a.evaluation_id WHERE e.job_id = '" +
                         id + "' AND a.attempt > 1")
                  .empty());
  for (auto& w : workers) w->Signal(SIGTERM);
  for (auto& w : workers) w->Wait();
}

}  // namespace
}  // namespace rotortrim::testing
