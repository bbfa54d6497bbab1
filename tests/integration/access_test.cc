// Who may do what on a shared trimd (docs/deployment.md, "Roles"), with real
// processes on loopback: a client acts only on its own jobs, an admin on
// every one; a worker's results are attributed to its credential and can be
// undone by it; TLS client certificates are credentials.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "rotortrim/v1/trim.grpc.pb.h"
#include "tests/integration/process.h"
#include "tests/integration/small_case.h"

namespace rotortrim::testing {
namespace {

const std::string kTrimd = TrimdUnderTest(TRIMD_PATH);
const std::string kTrimctl = TRIMCTL_PATH;
const std::string kWorker = WORKER_PATH;

class AccessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/rotortrim-access-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    case_path_ = dir_ + "/forward.yaml";
    std::ofstream(case_path_) << kForwardCase;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // A token file of its own (mode 600) at `path`; returns the path.
  std::string Token(const std::string& path, const std::string& token) {
    std::ofstream(path) << token << "\n";
    EXPECT_EQ(chmod(path.c_str(), 0600), 0);
    return path;
  }
  // trimd with `extra` flags and `workers` local workers; its address.
  std::string StartTrimd(int workers, const std::vector<std::string>& extra) {
    std::vector<std::string> args = {kTrimd,
                                     "--listen",
                                     "127.0.0.1:0",
                                     "--store",
                                     dir_ + "/s.sqlite",
                                     "--local-workers",
                                     std::to_string(workers)};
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
  // A worker started by hand (one mpirun rank) with these security flags.
  std::unique_ptr<Process> StartWorker(const std::string& addr, const std::string& name,
                                       const std::vector<std::string>& security) {
    return std::make_unique<Process>(MpirunWorker(kWorker, addr, name, 1, security),
                                     /*capture_stderr=*/true);
  }
  // trimctl as the holder of `token_file`.
  RunResult Trimctl(const std::string& addr, const std::string& token_file,
                    std::vector<std::string> args) {
    std::vector<std::string> all = {kTrimctl, "--server", addr, "--token-file", token_file};
    all.insert(all.end(), args.begin(), args.end());
    return RunCommand(all, /*capture_stderr=*/true);
  }
  nlohmann::json Json(const RunResult& r) {
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return nlohmann::json::parse(r.output, nullptr, false);
  }

  std::string dir_, case_path_;
  std::unique_ptr<Process> trimd_;
};

// A client sees and acts on its own jobs only (show, watch, cancel, jobs,
// evals, restart hints); an admin on every job. Each client is a token file
// of a directory given to --client-token-file, named after its file.
TEST_F(AccessTest, AClientActsOnlyOnItsOwnJobsAndAnAdminOnEvery) {
  std::filesystem::create_directory(dir_ + "/clients");
  const std::string alice = Token(dir_ + "/clients/alice.token", "alice-0123456789abcdef");
  const std::string bob = Token(dir_ + "/clients/bob.token", "bob-0123456789abcdef");
  const std::string ops = Token(dir_ + "/ops.token", "ops-0123456789abcdef");
  const std::string worker = Token(dir_ + "/cluster.token", "cluster-0123456789abcdef");
  const std::string addr =
      StartTrimd(1, {"--client-token-file", dir_ + "/clients", "--admin-token-file", ops,
                     "--worker-token-file", worker});

  RunResult submit = Trimctl(addr, alice, {"submit", case_path_, "--watch"});
  ASSERT_EQ(submit.exit_code, 0) << submit.output;
  const auto alices_jobs = Json(Trimctl(addr, alice, {"jobs", "--format", "json"}));
  ASSERT_EQ(alices_jobs.size(), 1u);
  const std::string id = alices_jobs[0]["id"];
  EXPECT_EQ(alices_jobs[0]["owner"], "alice");
  EXPECT_EQ(alices_jobs[0]["status"], "converged");
  const auto alices_evals = Json(Trimctl(addr, alice, {"evals", "--job", id, "--format", "json"}));
  ASSERT_GE(alices_evals.size(), 4u);
  for (const auto& e : alices_evals) EXPECT_EQ(e["worker_credential"], "cluster");

  // Bob: none of alice's job.
  const std::string denied = "job " + id +
                             " was submitted by another client; the client credential 'bob' may "
                             "act only on its own jobs";
  for (const std::vector<std::string>& command :
       {std::vector<std::string>{"show", id}, {"watch", id}, {"cancel", id}}) {
    RunResult r = Trimctl(addr, bob, command);
    EXPECT_EQ(r.exit_code, 2) << command[0] << ": " << r.output;
    EXPECT_NE(r.output.find(denied), std::string::npos) << command[0] << ": " << r.output;
  }
  EXPECT_TRUE(Json(Trimctl(addr, bob, {"jobs", "--format", "json"})).empty());
  EXPECT_TRUE(Json(Trimctl(addr, bob, {"evals", "--format", "json"})).empty());
  EXPECT_TRUE(Json(Trimctl(addr, bob, {"evals", "--job", id, "--format", "json"})).empty());
  // Nor its evaluations as a restart hint.
  auto stub =
      v1::TrimCoordinator::NewStub(grpc::CreateChannel(addr, grpc::InsecureChannelCredentials()));
  grpc::ClientContext ctx;
  ctx.AddMetadata("authorization", "Bearer bob-0123456789abcdef");
  v1::TrimRequest hinted;
  hinted.set_hint_job_id(id);
  v1::SubmitTrimResponse resp;
  const grpc::Status hint = stub->SubmitTrim(&ctx, hinted, &resp);
  EXPECT_EQ(hint.error_code(), grpc::StatusCode::PERMISSION_DENIED) << hint.error_message();
  EXPECT_EQ(hint.error_message(), "hint_job_id: trimd: " + denied);
  // The cancel was refused: the job is as it ended.
  const auto shown = Json(Trimctl(addr, alice, {"show", id, "--format", "json"}));
  EXPECT_EQ(shown["status"], "converged");
  EXPECT_EQ(shown["owner"], "alice");

  // The admin sees every job and its evaluations.
  RunResult bobs = Trimctl(addr, bob, {"submit", case_path_, "--watch"});
  ASSERT_EQ(bobs.exit_code, 0) << bobs.output;
  const auto every = Json(Trimctl(addr, ops, {"jobs", "--format", "json"}));
  ASSERT_EQ(every.size(), 2u);
  EXPECT_EQ(every[0]["owner"], "alice");
  EXPECT_EQ(every[1]["owner"], "bob");
  EXPECT_EQ(Json(Trimctl(addr, ops, {"show", id, "--format", "json"}))["status"], "converged");
  EXPECT_EQ(Json(Trimctl(addr, ops, {"evals", "--job", id, "--format", "json"})).size(),
            alices_evals.size());
  trimd_->Signal(SIGTERM);
  EXPECT_EQ(trimd_->Wait(), 0);
}

// A bad worker's results are undone by its credential: `evals invalidate
// --worker-credential` (admin) marks what it computed and names the jobs
// that used it; the same case submitted again is computed afresh by a good
// worker instead of reusing them. Worker names prove nothing (a worker names
// itself), so the rogue here takes the good worker's name.
TEST_F(AccessTest, AWorkerCredentialsResultsAreUndoneByInvalidatingThem) {
  std::filesystem::create_directory(dir_ + "/workers");
  const std::string rogue = Token(dir_ + "/workers/rogue.token", "rogue-0123456789abcdef");
  const std::string good = Token(dir_ + "/workers/good.token", "good-0123456789abcdef");
  const std::string alice = Token(dir_ + "/alice.token", "alice-0123456789abcdef");
  const std::string ops = Token(dir_ + "/ops.token", "ops-0123456789abcdef");
  const std::string addr = StartTrimd(0, {"--client-token-file", alice, "--admin-token-file", ops,
                                          "--worker-token-file", dir_ + "/workers"});
  auto stub =
      v1::TrimCoordinator::NewStub(grpc::CreateChannel(addr, grpc::InsecureChannelCredentials()));
  auto wait_for_a_worker = [&] {
    grpc::ClientContext ctx;
    ctx.AddMetadata("authorization", "Bearer alice-0123456789abcdef");
    v1::ListWorkersRequest req;
    req.set_wait_for(1);
    req.set_wait_timeout_s(120);
    v1::ListWorkersResponse resp;
    const grpc::Status s = stub->ListWorkers(&ctx, req, &resp);
    EXPECT_TRUE(s.ok()) << s.error_message();
  };

  auto bad = StartWorker(addr, "node-1", {"--token-file", rogue, "--exit-on-disconnect"});
  wait_for_a_worker();
  const auto workers = Json(Trimctl(addr, alice, {"workers", "--format", "json"}));
  ASSERT_EQ(workers.size(), 1u);
  EXPECT_EQ(workers[0]["credential"], "rogue");
  RunResult first = Trimctl(addr, alice, {"submit", case_path_, "--watch"});
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const auto jobs = Json(Trimctl(addr, alice, {"jobs", "--format", "json"}));
  ASSERT_EQ(jobs.size(), 1u);
  const std::string first_id = jobs[0]["id"];
  const auto by_rogue = Json(
      Trimctl(addr, alice,
              {"evals", "--worker-credential", "rogue", "--status", "done", "--format", "json"}));
  ASSERT_GE(by_rogue.size(), 4u);
  size_t computed = 0;  // not reused within the job
  for (const auto& e : by_rogue) computed += e["cache_hit"].get<bool>() ? 0 : 1;
  bad->Signal(SIGTERM);  // mpirun passes it on; the worker drains and leaves
  bad->Wait();

  // Only an admin may invalidate; it names the job that used the results.
  RunResult as_client =
      Trimctl(addr, alice, {"evals", "invalidate", "--worker-credential", "rogue"});
  EXPECT_EQ(as_client.exit_code, 2) << as_client.output;
  EXPECT_NE(as_client.output.find("may not call InvalidateEvaluations"), std::string::npos)
      << as_client.output;
  RunResult undone = Trimctl(addr, ops, {"evals", "invalidate", "--worker-credential", "rogue"});
  ASSERT_EQ(undone.exit_code, 0) << undone.output;
  EXPECT_EQ(undone.output, std::to_string(computed) +
                               " evaluations invalidated\n1 jobs used them: " + first_id + "\n");

  auto fine = StartWorker(addr, "node-1", {"--token-file", good, "--exit-on-disconnect"});
  wait_for_a_worker();
  RunResult again = Trimctl(addr, alice, {"submit", case_path_, "--watch"});
  ASSERT_EQ(again.exit_code, 0) << again.output;
  const auto all_jobs = Json(Trimctl(addr, alice, {"jobs", "--format", "json"}));
  ASSERT_EQ(all_jobs.size(), 2u);
  const std::string second_id = all_jobs[1]["id"];
  const auto second = Json(Trimctl(addr, alice, {"evals", "--job", second_id, "--format", "json"}));
  ASSERT_EQ(second.size(), by_rogue.size());  // the same points, none reused
  for (const auto& e : second) {
    EXPECT_FALSE(e["cache_hit"].get<bool>()) << e.dump();
    EXPECT_EQ(e["worker_credential"], "good") << e.dump();
  }
  trimd_->Signal(SIGTERM);
  EXPECT_EQ(trimd_->Wait(), 0);
}

// trimd --tls-client-ca: a client certificate signed by that CA is a
// credential, named by its CN, with the role of its OU. A certificate of
// another CA does not get through the TLS handshake; one with no role OU,
// or no credential at all, is refused naming what to give.
TEST_F(AccessTest, ClientCertificatesAreCredentialsNamedByTheirCommonName) {
  auto openssl = [&](std::vector<std::string> args) {
    args.insert(args.begin(), "/usr/bin/openssl");
    RunResult r = RunCommand(args, true);
    EXPECT_EQ(r.exit_code, 0) << r.output;
  };
  const std::string server = dir_ + "/server.pem", server_key = dir_ + "/server-key.pem";
  openssl({"req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes",
           "-keyout", server_key, "-out", server, "-days", "1", "-subj", "/CN=localhost", "-addext",
           "subjectAltName=DNS:localhost,IP:127.0.0.1"});
  // Two CAs: the one trimd trusts for clients, and another.
  for (const std::string ca : {"ca", "other-ca"}) {
    openssl({"req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes",
             "-keyout", dir_ + "/" + ca + "-key.pem", "-out", dir_ + "/" + ca + ".pem", "-days",
             "1", "-subj", "/CN=" + ca});
  }
  // A certificate (and its key, mode 600) for `subject`, signed by `ca`.
  auto issue = [&](const std::string& name, const std::string& subject, const std::string& ca) {
    const std::string key = dir_ + "/" + name + "-key.pem", csr = dir_ + "/" + name + ".csr";
    openssl({"req", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes",
             "-keyout", key, "-out", csr, "-subj", subject});
    openssl({"x509", "-req", "-in", csr, "-CA", dir_ + "/" + ca + ".pem", "-CAkey",
             dir_ + "/" + ca + "-key.pem", "-CAcreateserial", "-out", dir_ + "/" + name + ".pem",
             "-days", "1"});
    EXPECT_EQ(chmod(key.c_str(), 0600), 0);
    return std::vector<std::string>{"--tls-ca",          server,
                                    "--tls-client-cert", dir_ + "/" + name + ".pem",
                                    "--tls-client-key",  key};
  };
  const auto alice = issue("alice", "/CN=alice/OU=client", "ca");
  const auto node = issue("node", "/CN=node-1/OU=worker", "ca");
  const auto nobody = issue("nobody", "/CN=nobody", "ca");
  const auto stranger = issue("stranger", "/CN=mallory/OU=admin", "other-ca");
  ASSERT_EQ(chmod(server_key.c_str(), 0600), 0);
  const std::string addr = StartTrimd(
      0, {"--tls-cert", server, "--tls-key", server_key, "--tls-client-ca", dir_ + "/ca.pem"});
  auto trimctl = [&](const std::vector<std::string>& security, std::vector<std::string> args) {
    std::vector<std::string> all = {kTrimctl, "--server", addr};
    all.insert(all.end(), security.begin(), security.end());
    all.insert(all.end(), args.begin(), args.end());
    return RunCommand(all, true);
  };

  auto worker = StartWorker(addr, "node-1", node);
  {
    auto stub = v1::TrimCoordinator::NewStub(grpc::CreateChannel(
        addr, grpc::SslCredentials([&] {
          grpc::SslCredentialsOptions o;
          std::ifstream ca(server), cert(dir_ + "/alice.pem"), key(dir_ + "/alice-key.pem");
          o.pem_root_certs.assign(std::istreambuf_iterator<char>(ca), {});
          o.pem_cert_chain.assign(std::istreambuf_iterator<char>(cert), {});
          o.pem_private_key.assign(std::istreambuf_iterator<char>(key), {});
          return o;
        }())));
    grpc::ClientContext ctx;
    v1::ListWorkersRequest req;
    req.set_wait_for(1);
    req.set_wait_timeout_s(120);
    v1::ListWorkersResponse resp;
    const grpc::Status s = stub->ListWorkers(&ctx, req, &resp);
    ASSERT_TRUE(s.ok()) << s.error_message();
    ASSERT_EQ(resp.workers_size(), 1);
    EXPECT_EQ(resp.workers(0).credential(), "node-1");
  }
  RunResult submit = trimctl(alice, {"submit", case_path_, "--watch"});
  ASSERT_EQ(submit.exit_code, 0) << submit.output;
  const auto jobs = Json(trimctl(alice, {"jobs", "--format", "json"}));
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0]["owner"], "alice");
  const auto evals = Json(trimctl(alice, {"evals", "--format", "json"}));
  ASSERT_GE(evals.size(), 4u);
  for (const auto& e : evals) EXPECT_EQ(e["worker_credential"], "node-1");

  RunResult as_worker = trimctl(node, {"submit", case_path_});
  EXPECT_EQ(as_worker.exit_code, 2) << as_worker.output;
  EXPECT_NE(as_worker.output.find("the worker credential 'node-1' may not call SubmitTrim (it "
                                  "needs a client or admin credential)"),
            std::string::npos)
      << as_worker.output;
  RunResult no_role = trimctl(nobody, {"jobs"});
  EXPECT_EQ(no_role.exit_code, 2) << no_role.output;
  EXPECT_NE(no_role.output.find("client certificate CN=nobody names no role: its subject needs "
                                "OU=client, OU=worker or OU=admin"),
            std::string::npos)
      << no_role.output;
  RunResult none = trimctl({"--tls-ca", server}, {"jobs"});
  EXPECT_EQ(none.exit_code, 2) << none.output;
  EXPECT_NE(none.output.find("trimd requires an access token or a client certificate"),
            std::string::npos)
      << none.output;
  RunResult foreign = trimctl(stranger, {"jobs"});
  EXPECT_EQ(foreign.exit_code, 3) << foreign.output;  // the handshake fails
  trimd_->Signal(SIGTERM);
  EXPECT_EQ(trimd_->Wait(), 0);
}

}  // namespace
}  // namespace rotortrim::testing
