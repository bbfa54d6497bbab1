// The external-solver runner against real shell-command solvers: the request
// it writes, the result it reads, every way a solver can fail, and
// cancellation of a running solver and of what it started.
#include "worker/external_solver.h"

#include <gmock/gmock.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace rotortrim::worker {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

class ExternalSolverTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/external_solver_test.XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    root_ = tmpl;
    options_.work_root = (root_ / "work").string();
    options_.kill_grace = std::chrono::milliseconds(2000);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }

  // Registers solver `name` running `command`.
  void Solver(const std::string& name, const std::string& command) {
    options_.solvers.push_back({name, command});
  }

  v1::Assignment Assignment(const std::string& solver) const {
    v1::Assignment a;
    a.set_evaluation_id("t1-00007");
    a.set_attempt(2);
    a.mutable_case_()->set_name("probe");
    a.mutable_case_()->add_rotors()->set_name("main");
    a.mutable_layer()->set_model("external");
    a.mutable_layer()->mutable_external()->set_solver(solver);
    (*a.mutable_layer()->mutable_external()->mutable_settings())["grid"] = "L2";
    v1::ControlValue* c = a.add_controls();
    c->set_name("main.theta0");
    c->set_value_deg(8.25);
    c = a.add_controls();
    c->set_name("main.shaft");
    c->set_value_deg(0.0);
    c->set_frozen(true);
    return a;
  }

  std::string Read(const fs::path& p) const {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  // Directories left under the work root.
  int Directories() const {
    if (!fs::exists(options_.work_root)) return 0;
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(options_.work_root)) ++n;
    return n;
  }

  fs::path root_;
  ExternalOptions options_;
};

constexpr const char* kResult =
    R"({"loads": {"cfx": -1e-4, "cfy": 0.0089, "cfz": 2.5e-5, "cmx": 1e-6, "cmy": -4e-4,)"
    R"( "cmz": -2e-6}, "rotor_loads": [{"rotor": "main", "loads": {"cfy": 0.0089}, "ct": 0.009}],)"
    R"( "unsteady": {"revolutions": 12, "periodic": false, "last_change": 0.003}})";

TEST_F(ExternalSolverTest, WritesTheRequestRunsInItsDirectoryAndReadsTheLoads) {
  const fs::path seen = root_ / "seen";
  fs::create_directories(seen);
  // The solver keeps what it was given, then answers.
  Solver("cfd", "cp request.json " + (seen / "request.json").string() + " && pwd > " +
                    (seen / "pwd").string() + " && env > " + (seen / "env").string() +
                    " && echo 'solver chatter' && cat > result.json <<'EOF'\n" + kResult + "\nEOF");
  setenv("OMPI_COMM_WORLD_RANK", "0", 1);  // as under mpirun: not passed on
  setenv("PMIX_RANK", "0", 1);
  setenv("ROTORTRIM_RESULT", "/stale/result.json", 1);  // replaced
  setenv("ROTORTRIM_USER_SETTING", "kept", 1);
  v1::Assignment a = Assignment("cfd");
  a.mutable_nearest()->set_evaluation_id("t1-00003");
  a.mutable_nearest()->set_distance_deg(0.1);
  *a.mutable_nearest()->add_controls() = a.controls(0);
  const v1::EvaluationResult r = EvaluateExternal(a, options_);
  for (const char* v :
       {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "ROTORTRIM_RESULT", "ROTORTRIM_USER_SETTING"}) {
    unsetenv(v);
  }
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r.evaluation_id(), "t1-00007");
  EXPECT_DOUBLE_EQ(r.loads().cfx(), -1e-4);
  EXPECT_DOUBLE_EQ(r.loads().cfy(), 0.0089);
  EXPECT_DOUBLE_EQ(r.loads().cmz(), -2e-6);
  ASSERT_EQ(r.rotor_loads_size(), 1);
  EXPECT_EQ(r.rotor_loads(0).rotor(), "main");
  EXPECT_DOUBLE_EQ(r.rotor_loads(0).ct(), 0.009);
  ASSERT_TRUE(r.has_unsteady());  // a time-marching solver's own report
  EXPECT_EQ(r.unsteady().revolutions(), 12);
  EXPECT_FALSE(r.unsteady().periodic());
  EXPECT_DOUBLE_EQ(r.unsteady().last_change(), 0.003);
  EXPECT_GT(r.compute_seconds(), 0);

  v1::ExternalRequest request;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(Read(seen / "request.json"), &request).ok());
  EXPECT_EQ(request.evaluation_id(), "t1-00007");
  EXPECT_EQ(request.attempt(), 2);
  EXPECT_EQ(request.solver(), "cfd");
  EXPECT_EQ(request.settings().at("grid"), "L2");
  EXPECT_EQ(request.case_().rotors(0).name(), "main");
  ASSERT_EQ(request.controls_size(), 2);
  EXPECT_EQ(request.controls(0).name(), "main.theta0");
  EXPECT_DOUBLE_EQ(request.controls(0).value_deg(), 8.25);
  EXPECT_EQ(request.nearest().evaluation_id(), "t1-00003");
  EXPECT_DOUBLE_EQ(request.nearest().distance_deg(), 0.1);
  ASSERT_EQ(request.nearest().controls_size(), 1);
  // Zero values are written out too (a solver need not know proto3 defaults).
  EXPECT_THAT(Read(seen / "request.json"), HasSubstr("\"value_deg\": 0"));

  const std::string dir = Read(seen / "pwd");
  EXPECT_THAT(dir, HasSubstr(options_.work_root + "/t1-00007.2"));
  const std::string env = Read(seen / "env");
  EXPECT_THAT(env, HasSubstr("ROTORTRIM_EVALUATION_ID=t1-00007\n"));
  EXPECT_THAT(env, HasSubstr("ROTORTRIM_NEAREST_ID=t1-00003\n"));
  EXPECT_THAT(env,
              HasSubstr("ROTORTRIM_REQUEST=" + options_.work_root + "/t1-00007.2/request.json"));
  EXPECT_THAT(env, HasSubstr("ROTORTRIM_RESULT=" + options_.work_root + "/t1-00007.2/result.json"));
  EXPECT_THAT(env, Not(HasSubstr("OMPI_COMM_WORLD_RANK")));
  EXPECT_THAT(env, Not(HasSubstr("PMIX_RANK")));
  EXPECT_THAT(env, Not(HasSubstr("/stale/")));
  EXPECT_THAT(env, HasSubstr("ROTORTRIM_USER_SETTING=kept\n"));
  EXPECT_EQ(Directories(), 0);  // removed after a success
}

TEST_F(ExternalSolverTest, KeepsTheDirectoryWhenAsked) {
  Solver("cfd", std::string("cat > result.json <<'EOF'\n") + kResult + "\nEOF");
  options_.keep_directories = true;
  ASSERT_TRUE(EvaluateExternal(Assignment("cfd"), options_).ok());
  ASSERT_TRUE(EvaluateExternal(Assignment("cfd"), options_).ok());
  EXPECT_EQ(Directories(), 2);  // the second dispatch got a directory of its own
  EXPECT_TRUE(fs::exists(fs::path(options_.work_root) / "t1-00007.2-1" / "result.json"));
}

TEST_F(ExternalSolverTest, EveryFailureIsAnEvaluationErrorSayingWhatAndWhere) {
  struct Case {
    std::string command;
    std::vector<std::string> message;  // substrings
  };
  const std::vector<Case> cases = {
      {"echo 'mesh not found' >&2; exit 3",
       {"external solver 'cfd' exited with status 3", "/t1-00007.2", "mesh not found"}},
      {"kill -9 $$", {"was killed by signal 9"}},
      {"echo converged", {"exited 0 but wrote no result.json", "end of solver.log: converged"}},
      {"echo '{\"loads\": {\"CFY\": 1' > result.json", {"result.json is not an ExternalResult"}},
      {"echo '{\"loads\": {\"cfy\": 0.01}, \"thrust\": 1}' > result.json",
       {"result.json is not an ExternalResult", "thrust"}},
      {"echo '{\"error\": \"CFL blew up at step 412\"}' > result.json",
       {"external solver 'cfd': CFL blew up at step 412", "(directory "}},
      {"echo '{}' > result.json", {"has neither \"loads\" nor \"error\""}},
      {"echo '{\"loads\": {\"cfy\": \"NaN\"}}' > result.json", {"loads are not finite"}},
      {"echo '{\"loads\": {\"cfy\": 0.01}, \"rotor_loads\": [{\"rotor\": \"tail\"}]}' > "
       "result.json",
       {"rotor_loads[0].rotor: unknown rotor 'tail'"}},
  };
  for (const Case& c : cases) {
    options_.solvers.clear();
    Solver("cfd", c.command);
    const v1::EvaluationResult r = EvaluateExternal(Assignment("cfd"), options_);
    EXPECT_FALSE(r.ok()) << c.command;
    // Only the solver's own "error" is final; the rest may be the machine's.
    EXPECT_EQ(r.final(), c.command.find("\"error\"") != std::string::npos) << c.command;
    for (const std::string& m : c.message) EXPECT_THAT(r.error(), HasSubstr(m)) << c.command;
  }
  EXPECT_EQ(Directories(), static_cast<int>(cases.size()));  // kept for a post-mortem

  const v1::EvaluationResult r = EvaluateExternal(Assignment("les"), options_);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error(),
            "layer.external.solver: this worker has no external solver 'les' (trim-worker "
            "--external les=COMMAND)");
}

TEST_F(ExternalSolverTest, CancellationStopsTheSolverAndWhatItStarted) {
  const fs::path pid_file = root_ / "child.pid";
  // A solver that starts a long child (as a CFD wrapper starts mpirun) and
  // waits for it.
  Solver("cfd", "sleep 300 & echo $! > " + pid_file.string() + "; wait");
  int polls = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const v1::EvaluationResult r = EvaluateExternal(Assignment("cfd"), options_, [&] {
    // Cancel once the child is running.
    return ++polls > 1 && fs::exists(pid_file) && fs::file_size(pid_file) > 0;
  });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_FALSE(r.ok());
  EXPECT_THAT(r.error(), HasSubstr("cancelled by the coordinator"));
  EXPECT_LT(seconds, 10.0);  // the issue asks for a second; SIGTERM is immediate
  // The background child was in the solver's process group and got the
  // signal: it ends (it may still be dying when the shell has gone; a pidfd
  // becomes readable when it has exited, ESRCH when it is already gone).
  const pid_t child = std::stoi(Read(pid_file));
  const int pidfd = static_cast<int>(syscall(SYS_pidfd_open, child, 0));
  if (pidfd >= 0) {
    pollfd p{pidfd, POLLIN, 0};
    EXPECT_EQ(poll(&p, 1, 5000), 1) << "the solver's child " << child << " is still running";
    close(pidfd);
  } else {
    EXPECT_EQ(errno, ESRCH) << strerror(errno);
  }
}

TEST_F(ExternalSolverTest, AProgramNamedByARelativePathIsFoundFromWhereTheWorkerStarted) {
  // The command runs in its own directory, so `bin/solver.sh` (relative to
  // where the user started the worker) must be anchored there first.
  fs::create_directories(root_ / "bin");
  const fs::path script = root_ / "bin" / "solver.sh";
  {
    std::ofstream out(script);
    out << "#!/bin/sh\ncat > result.json <<'EOF'\n" << kResult << "\nEOF\n";
  }
  fs::permissions(script, fs::perms::owner_all);
  const std::string command = AnchorRelativeProgram("bin/solver.sh --grid L2", root_);
  EXPECT_EQ(command, script.string() + " --grid L2");
  Solver("cfd", command);
  const v1::EvaluationResult r = EvaluateExternal(Assignment("cfd"), options_);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_DOUBLE_EQ(r.loads().cfy(), 0.0089);
}

TEST(AnchorRelativeProgram, OnlyAFirstWordThatIsARelativePathChanges) {
  const fs::path cwd = "/home/me/campaign";
  EXPECT_EQ(AnchorRelativeProgram("build/bin/trim-eval", cwd),
            "/home/me/campaign/build/bin/trim-eval");
  EXPECT_EQ(AnchorRelativeProgram("./run.sh a/b", cwd), "/home/me/campaign/run.sh a/b");
  EXPECT_EQ(AnchorRelativeProgram("  ../tools/run x", cwd), "  /home/me/tools/run x");
  // Unchanged: a name found through PATH, an absolute path, shell syntax.
  for (const char* c : {"run_hmb --grid=L2", "/opt/hmb3/bin/run x/y", "~/bin/run",
                        "GRID=L2 bin/run", "\"my dir/run\"", "$HOME/bin/run", "cd case && ./run"}) {
    EXPECT_EQ(AnchorRelativeProgram(c, cwd), c);
  }
}

TEST(ParseExternalFlag, NameEqualsCommand) {
  absl::StatusOr<ExternalSolver> s = ParseExternalFlag("hmb3=run_hmb --grid=L2");
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->name, "hmb3");
  EXPECT_EQ(s->command, "run_hmb --grid=L2");
  EXPECT_EQ(ParseExternalFlag("hmb3").status().message(),
            "--external 'hmb3': expected NAME=COMMAND");
  EXPECT_THAT(std::string(ParseExternalFlag("a b=run").status().message()),
              HasSubstr("'a b' is not a solver name"));
  EXPECT_THAT(std::string(ParseExternalFlag("cfd=  ").status().message()),
              HasSubstr("the command is empty"));
}

}  // namespace
}  // namespace rotortrim::worker
