// trimd: the trim coordinator. Wiring only: store, worker pool, job manager,
// gRPC service (+ health, reflection), optional local MPI workers, signals.
#include <google/protobuf/stubs/logging.h>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <signal.h>
#include <sys/stat.h>
#include <systemd/sd-daemon.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "absl/strings/str_cat.h"
#include "proto/access_token.h"
#include "proto/build_info.h"
#include "proto/tls.h"
#include "server/local_workers.h"
#include "server/log/event_log.h"
#include "server/metrics/metrics.h"
#include "server/metrics/metrics_http.h"
#include "server/rpc/credential_files.h"
#include "server/rpc/job_manager.h"
#include "server/rpc/trim_service.h"
#include "server/rpc/worker_pool.h"
#include "server/store/evaluation_store.h"

int main(int argc, char** argv) {
  CLI::App app{"trimd: rotortrim coordinator (gRPC)"};
  app.set_version_flag("--version", std::string("trimd ") + rotortrim::BuildId());
  // Every flag may come from a TOML file (key = the flag without "--");
  // flags on the command line win. deploy/trimd.toml is an example.
  app.set_config("--config", "",
                 "read flags from FILE (TOML: listen = \"...\", local-workers = 2)");
  std::string listen = "localhost:50051";
  std::string store_path = "rotortrim.sqlite";
  int local_workers = 0, worker_ranks = 1;
  std::string worker_binary, mpirun = "mpirun";
  app.add_option("--listen", listen, "address to serve on (HOST:PORT; port 0 picks one)");
  app.add_option("--store", store_path, "SQLite store file");
  app.add_option("--local-workers", local_workers, "start K local mpirun trim-worker jobs")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--worker-ranks", worker_ranks, "MPI ranks per local worker")
      ->check(CLI::PositiveNumber);
  app.add_option("--worker-binary", worker_binary, "trim-worker path (default: beside trimd)");
  app.add_option("--mpirun", mpirun, "mpirun command for local workers");
  std::vector<std::string> worker_external;
  app.add_option("--worker-external", worker_external,
                 "an external solver NAME=COMMAND of the local workers (repeatable; "
                 "docs/external_solvers.md)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  std::string tls_cert, tls_key;
  app.add_option("--tls-cert", tls_cert,
                 "serve TLS with this PEM certificate (with --tls-key; docs/deployment.md)");
  app.add_option("--tls-key", tls_key, "PEM private key of --tls-cert (mode 600)");
  std::string tls_client_ca;
  app.add_option("--tls-client-ca", tls_client_ca,
                 "take TLS client certificates signed by these PEM CA certificates as "
                 "credentials: the subject's CN names it, OU=client|worker|admin its role "
                 "(docs/deployment.md, \"Client certificates\")");
  rotortrim::server::CredentialFiles token_files;
  app.add_option("--token-file", token_files.shared,
                 "require the access token in FILE (mode 600) of every client and worker: one "
                 "shared token for every role (docs/deployment.md, \"Roles\")");
  for (auto [flag, files, doc] :
       {std::tuple{"--client-token-file", &token_files.client,
                   "a client's token: it may submit and act on its own jobs, query their "
                   "evaluations and list workers"},
        {"--worker-token-file", &token_files.worker,
         "a worker's token: it may only connect a worker (WorkerSession)"},
        {"--admin-token-file", &token_files.admin,
         "an admin's token: it may act on every job and invalidate stored evaluations"}}) {
    app.add_option(flag, *files,
                   std::string(doc) +
                       ". FILE, or a directory of NAME.token files; repeatable; the credential "
                       "is named after the file (alice.token: alice)")
        ->expected(1)
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  }
  std::string log_level = "info", log_format = "text";
  app.add_option("--log-level", log_level,
                 "least level written to the log (stderr): debug, info, warn, error")
      ->capture_default_str();
  app.add_option("--log-format", log_format,
                 "log lines as text (logfmt) or json (docs/deployment.md, \"Logs\")")
      ->capture_default_str();
  std::string metrics_listen;
  app.add_option("--metrics-listen", metrics_listen,
                 "serve Prometheus metrics at http://HOST:PORT/metrics (e.g. localhost:9464; "
                 "default: off; docs/deployment.md, \"Metrics\")");
  bool insecure = false;
  app.add_flag("--insecure", insecure,
               "listen off loopback without TLS and an access token (warned at start and every "
               "hour)");
  bool reflection = false;
  app.add_flag("--reflection", reflection,
               "serve gRPC server reflection (the whole API, to anyone who can connect; "
               "default: off)");
  rotortrim::server::JobManagerOptions job_options;
  app.add_option("--max-running-jobs", job_options.max_running_jobs,
                 "jobs whose Newton loops run at once (one thread each); later ones wait, queued")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  rotortrim::server::WorkerPoolOptions pool_options;
  double reattach_grace_s = std::chrono::duration<double>(pool_options.reattach_grace).count();
  app.add_option("--reattach-grace", reattach_grace_s,
                 "seconds a restarted trimd waits for workers to report the evaluations it had "
                 "dispatched before dispatching them again (docs/architecture.md, \"Reattach\")")
      ->check(CLI::Range(0.0, 86400.0))
      ->capture_default_str();
  app.add_option("--walltime-factor", pool_options.walltime_factor,
                 "send a worker whose batch allocation ends (Slurm) only evaluations expected to "
                 "take at most 1/FACTOR of its time left (docs/deployment.md, \"Walltime\")")
      ->check(CLI::Range(1.0, 1e6))
      ->capture_default_str();
  app.allow_config_extras(false);  // an unknown key in the file is an error
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help, --version: 0; a bad flag or file: 2
  }
  {
    absl::StatusOr<rotortrim::server::LogLevel> level = rotortrim::server::ParseLogLevel(log_level);
    absl::StatusOr<bool> json = rotortrim::server::ParseLogFormatIsJson(log_format);
    if (!level.ok() || !json.ok()) {
      std::cerr << "trimd: " << (level.ok() ? json.status() : level.status()).message() << "\n";
      return 2;
    }
    rotortrim::server::ConfigureLog({*level, *json});
    // protobuf's own messages (e.g. a request off the wire with a string
    // that is not UTF-8, refused anyway) go to the event log at debug level,
    // not to stderr unformatted: a client cannot flood the log with them.
    google::protobuf::SetLogHandler([](google::protobuf::LogLevel severity, const char* file,
                                       int line, const std::string& message) {
      rotortrim::server::LogEvent(severity >= google::protobuf::LOGLEVEL_FATAL
                                      ? rotortrim::server::LogLevel::kError
                                      : rotortrim::server::LogLevel::kDebug,
                                  "protobuf_message", {{"file", file}, {"line", line}}, message);
    });
  }
  using rotortrim::server::LogEvent;
  using rotortrim::server::LogLevel;
  pool_options.reattach_grace =
      std::chrono::milliseconds(static_cast<int64_t>(reattach_grace_s * 1000));

  // Signals are taken synchronously by the main thread; block them before
  // anything can start a thread (the first gRPC call starts gRPC's), so that
  // every thread inherits the mask.
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);
  signal(SIGPIPE, SIG_IGN);

  // The credentials: each token file names a role (docs/deployment.md, "Roles").
  absl::StatusOr<std::vector<rotortrim::server::Credential>> loaded =
      rotortrim::server::LoadCredentials(token_files);
  if (!loaded.ok()) {
    std::cerr << "trimd: " << loaded.status().message() << "\n";
    return 2;
  }
  const std::vector<rotortrim::server::Credential>& credentials_by_role = *loaded;
  const bool client_certificates = !tls_client_ca.empty();
  // The token trimd's own local workers connect with: the first worker
  // credential's, or the shared one.
  std::string local_worker_token_file = token_files.shared;
  for (const auto& c : credentials_by_role) {
    if (c.roles == rotortrim::server::kWorkerRole) {
      local_worker_token_file = c.file;
      break;
    }
  }
  if (local_workers > 0 && (!credentials_by_role.empty() || client_certificates) &&
      local_worker_token_file.empty()) {
    std::cerr << "trimd: --local-workers: with role token files or client certificates, give "
                 "--worker-token-file (or --token-file) for the local workers to connect with\n";
    return 2;
  }
  std::string token_summary;
  for (const auto& c : credentials_by_role) {
    using rotortrim::server::kAdminRole;
    const std::string role = c.roles == rotortrim::server::kEveryRole ? "every role"
                             : (c.roles & kAdminRole)                 ? "admin"
                                                      : rotortrim::server::RoleNames(c.roles);
    absl::StrAppend(&token_summary, token_summary.empty() ? "" : ", ", c.name, " (", role, ")");
  }
  if (client_certificates) {
    absl::StrAppend(&token_summary, token_summary.empty() ? "" : ", ", "client certificates of ",
                    tls_client_ca);
  }
  const bool access_checked = !credentials_by_role.empty() || client_certificates;
  // Off loopback, trimd needs TLS and tokens, or --insecure.
  const std::string host = listen.substr(0, listen.rfind(':'));
  const bool loopback = host == "localhost" || host.rfind("127.", 0) == 0 || host == "[::1]";
  std::string exposed;  // what is open to the network, for the warnings
  if (!loopback && (tls_cert.empty() || !access_checked)) {
    exposed = absl::StrCat("listening on ", listen, " without ",
                           tls_cert.empty() && !access_checked ? "TLS or an access token"
                           : tls_cert.empty()                  ? "TLS (tokens travel in plain text)"
                                                               : "an access token",
                           ": anyone who can reach this port can ",
                           !access_checked ? "submit and cancel jobs and connect workers"
                                           : "read the tokens on the wire",
                           " (docs/deployment.md, \"Access token\", \"TLS\")");
    if (!insecure) {
      std::cerr << "trimd: refusing to start: " << exposed
                << "; give --tls-cert/--tls-key and token files, listen on localhost, or "
                   "accept it with --insecure\n";
      return 2;
    }
  }
  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials =
      rotortrim::ServerCredentials(tls_cert, tls_key, tls_client_ca);
  if (!credentials.ok()) {
    std::cerr << "trimd: " << credentials.status().message() << "\n";
    return 2;
  }

  auto store = rotortrim::store::EvaluationStore::Open(store_path);
  if (!store.ok()) {
    std::cerr << "trimd: " << store.status().message() << "\n";
    return 2;
  }
  rotortrim::store::StoreWriterOptions writer;
  writer.log = [](const std::string& line) { LogEvent(LogLevel::kWarn, "store", {}, line); };
  (*store)->EnableGroupCommit(std::move(writer));
  if (const std::string& fs = (*store)->network_filesystem(); !fs.empty()) {
    LogEvent(LogLevel::kWarn, "store_on_network_filesystem",
             {{"store", store_path}, {"filesystem", fs}},
             "trimd holds the store exclusively, so sqlite3 readers wait until trimd stops "
             "(trimctl reads it any time); a local disk is faster");
  }
  rotortrim::server::WorkerPool pool(pool_options);
  rotortrim::server::JobManager jobs(store->get(), &pool, job_options);
  rotortrim::server::TrimService service(
      &jobs, &pool, store->get(),
      rotortrim::server::AccessCheck(credentials_by_role, client_certificates));

  grpc::EnableDefaultHealthCheckService(true);
  if (reflection) grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(listen, *credentials, &port);
  builder.RegisterService(&service);
  builder.SetMaxReceiveMessageSize(64 << 20);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || port == 0) {
    std::cerr << "trimd: cannot listen on " << listen << "\n";
    return 3;
  }
  if (!exposed.empty()) LogEvent(LogLevel::kWarn, "insecure", {{"listen", listen}}, exposed);
  const std::string bound = host + ":" + std::to_string(port);
  if (auto s = jobs.ResumeUnfinished(); !s.ok()) {
    LogEvent(LogLevel::kError, "resume_failed", {}, s.message());
  }

  rotortrim::server::LocalWorkers workers;
  if (local_workers > 0) {
    rotortrim::server::LocalWorkerOptions o;
    o.count = local_workers;
    o.ranks = worker_ranks;
    o.coordinator = (host == "0.0.0.0" || host == "[::]" ? std::string("127.0.0.1") : host) + ":" +
                    std::to_string(port);
    o.worker_binary =
        worker_binary.empty() ? rotortrim::server::ExecutableDir() + "/trim-worker" : worker_binary;
    o.mpirun = mpirun;
    o.external = worker_external;
    o.token_file = local_worker_token_file;
    if (!tls_cert.empty()) {
      const char* ca = std::getenv("ROTORTRIM_TLS_CA");
      o.tls_ca = ca && *ca ? ca : tls_cert;  // trimd's own certificate when self-signed
    }
    // Every local worker gone: say so on stdout, where `trimctl solve
    // --local` reads it (its job cannot progress without them); trimd keeps
    // serving for workers started by hand.
    auto exits = std::make_shared<std::vector<std::string>>();
    auto exits_mu = std::make_shared<std::mutex>();
    o.on_exit = [exits, exits_mu, &pool](const rotortrim::server::WorkerExit& e, int running) {
      pool.OnWorkerExited(e.name, e.Describe());  // into its lost evaluations' messages
      std::lock_guard<std::mutex> lock(*exits_mu);
      exits->push_back(e.Describe());
      if (running > 0) return;
      std::string all;
      for (const std::string& d : *exits) all += (all.empty() ? "" : "; ") + d;
      exits->clear();
      std::printf("trimd workers exited: %s\n", all.c_str());
      std::fflush(stdout);
      LogEvent(LogLevel::kError, "local_workers_exited", {},
               "every local worker has exited; jobs wait for a worker to connect");
    };
    if (auto s = workers.Start(o); !s.ok()) {
      std::cerr << "trimd: " << s.message() << "\n";
      server->Shutdown();
      return 3;
    }
  }
  // Metrics: counters and histograms move with events; gauges are read here.
  std::unique_ptr<rotortrim::server::MetricsServer> metrics_server;
  if (!metrics_listen.empty()) {
    using rotortrim::server::Metrics;
    Metrics& m = Metrics::Global();
    m.Describe("rotortrim_jobs_submitted_total", "counter", "jobs accepted by SubmitTrim");
    m.Describe("rotortrim_jobs_finished_total", "counter", "jobs ended, by status");
    m.Describe("rotortrim_evaluations_total", "counter",
               "evaluations ended, by model and outcome (done, reused, failed, cancelled)");
    m.Describe("rotortrim_evaluation_attempts_total", "counter",
               "dispatches that ended otherwise than with a result, by outcome");
    m.Describe("rotortrim_evaluation_compute_seconds", "histogram",
               "compute time of evaluations computed by workers, by model");
    m.Describe("rotortrim_dispatch_latency_seconds", "histogram",
               "time from an evaluation entering the queue to its dispatch, by model");
    m.Gauge("rotortrim_jobs_active", "jobs in trimd's memory: queued or running", [&jobs] {
      return std::map<std::string, double>{
          {"state=\"running\"", jobs.RunningJobs()},
          {"state=\"queued\"", jobs.ActiveJobs() - jobs.RunningJobs()}};
    });
    m.Gauge("rotortrim_evaluations_queued", "evaluations waiting for a worker", [&pool] {
      return std::map<std::string, double>{{"", pool.QueuedCount()}};
    });
    m.Gauge("rotortrim_workers", "connected workers by state", [&pool] {
      std::map<std::string, double> by{{"state=\"idle\"", 0},
                                       {"state=\"busy\"", 0},
                                       {"state=\"quarantined\"", 0},
                                       {"state=\"draining\"", 0}};
      for (const auto& w : pool.Workers()) {
        const char* state = w.draining()      ? "draining"
                            : w.quarantined() ? "quarantined"
                            : w.busy()        ? "busy"
                                              : "idle";
        by[absl::StrCat("state=\"", state, "\"")] += 1;
      }
      return by;
    });
    m.Gauge("rotortrim_store_bytes", "size of the store's database and WAL files",
            [path = store_path] {
              double bytes = 0;
              for (const std::string& f : {path, path + "-wal"}) {
                struct stat st {};
                if (stat(f.c_str(), &st) == 0) bytes += static_cast<double>(st.st_size);
              }
              return std::map<std::string, double>{{"", bytes}};
            });
    m.Gauge("rotortrim_store_write_failing",
            "1 while the store cannot be written (jobs paused), else 0", [s = store->get()] {
              return std::map<std::string, double>{{"", s->WriteError().ok() ? 0.0 : 1.0}};
            });
    absl::StatusOr<std::unique_ptr<rotortrim::server::MetricsServer>> started =
        rotortrim::server::MetricsServer::Start(metrics_listen);
    if (!started.ok()) {
      std::cerr << "trimd: " << started.status().message() << "\n";
      server->Shutdown();
      return 2;
    }
    metrics_server = std::move(*started);
    const std::string metrics_host = metrics_listen.substr(0, metrics_listen.rfind(':'));
    std::printf("trimd metrics on %s:%d\n", metrics_host.c_str(), metrics_server->port());
  }
  // The readiness line: tools (trimctl solve, tests) wait for it; and
  // systemd's (Type=notify; nothing without NOTIFY_SOCKET).
  std::printf("trimd listening on %s\n", bound.c_str());
  std::fflush(stdout);
  sd_notifyf(0, "READY=1\nSTATUS=listening on %s", bound.c_str());
  LogEvent(LogLevel::kInfo, "started",
           {{"listen", bound},
            {"store", store_path},
            {"local_workers", local_workers},
            {"worker_ranks", worker_ranks},
            {"tokens", token_summary.empty() ? std::string("none") : token_summary},
            {"tls", tls_cert.empty() ? "no" : "yes"},
            {"build", rotortrim::BuildId()}});
  // SQLite's integrity check is linear in the store's size: in the
  // background, on a connection of its own, so start-up does not wait for it.
  std::thread integrity([store = store->get()] {
    const auto t0 = std::chrono::steady_clock::now();
    const absl::Status s = store->CheckIntegrity();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (s.ok()) {
      LogEvent(LogLevel::kInfo, "store_integrity_ok",
               {{"store", store->path()}, {"seconds", seconds}},
               "the store passed SQLite's integrity check");
    } else {
      LogEvent(LogLevel::kError, "store_integrity_failed", {{"store", store->path()}}, s.message());
    }
  });
  std::thread ready;
  if (local_workers > 0) {
    // Second readiness line, for tools that want every local worker connected.
    ready = std::thread([&pool, local_workers] {
      if (pool.WaitForWorkers(local_workers, std::chrono::seconds(120))) {
        std::printf("trimd workers ready %d\n", local_workers);
        std::fflush(stdout);
      } else if (pool.Workers().size() < static_cast<size_t>(local_workers)) {
        std::printf("trimd workers failed: fewer than %d connected within 120 s\n", local_workers);
        std::fflush(stdout);
      }
    });
  }

  int sig = 0;
  while (true) {
    const timespec hour{3600, 0};
    sig = sigtimedwait(&sigs, nullptr, &hour);
    if (sig > 0) break;
    if (!exposed.empty()) LogEvent(LogLevel::kWarn, "insecure", {{"listen", listen}}, exposed);
  }
  LogEvent(LogLevel::kInfo, "shutting_down", {{"signal", sig}});
  sd_notify(0, "STOPPING=1");
  workers.MarkStopping();  // closing the server ends them: not a failure
  jobs.Shutdown();         // running jobs stay resumable; wakes the readiness thread
  if (ready.joinable()) ready.join();
  integrity.join();
  // Worker sessions and watches never end by themselves: a short deadline
  // cancels them, which tells local workers to exit.
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::milliseconds(200));
  server->Wait();
  workers.Stop();
  LogEvent(LogLevel::kInfo, "stopped", {});
  return 0;
}
