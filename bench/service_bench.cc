// End-to-end throughput of trimd: many trim jobs on the analytic test model
// (no physics, ~no compute) through a real trimd with K local MPI workers,
// then the store's query speed on a large table. Prints figures:
//   service_bench [--workers 4] [--jobs 200] [--concurrent 16] [--rows 1000000]
//                 [--rate R] [--token 1] [--report-every K]
// --token 1 starts trimd with --token-file and sends the token on every RPC
// (what the access check costs).
// Without --rate the load is closed-loop: `concurrent` clients each submit
// their next job when the previous one finished (throughput at saturation).
// With --rate R the load is open-loop: job k is submitted at t0 + k * 23 / R
// (about 23 evaluations per job, so about R evaluations/s offered), by whichever of
// `concurrent` clients is free; the latency is then that at R/s, and the
// bench reports how late the submissions ran against that schedule.
#include <grpcpp/grpcpp.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "bench/bench_args.h"
#include "proto/access_token.h"
#include "rotortrim/v1/trim.grpc.pb.h"
#include "server/store/evaluation_store.h"
#include "tests/integration/process.h"
#include "tests/integration/small_case.h"

using namespace rotortrim;
using Clock = std::chrono::steady_clock;
using rotortrim::bench::Arg;
using rotortrim::bench::Percentile;

namespace {

// Evaluations of one Job(k), about: 22.8 on average (measured; 5-6 Newton
// iterations of N + 1 = 4 points). Only sets the open-loop schedule; the
// figures printed are the achieved ones.
constexpr double kEvaluationsPerJob = 23.0;

v1::TrimRequest Job(int k) {
  v1::TrimRequest req;
  rotortrim::testing::FillSmallCase(req.mutable_case_(), "bench", 0.2);
  for (const char* name : {"main.theta0", "main.theta1c", "main.theta1s"}) {
    v1::ControlSpec* s = req.add_controls();
    s->set_name(name);
    s->set_init_deg(1.0);
  }
  // Distinct targets per job (nothing is reused between jobs), all within
  // the analytic model's reach however many jobs run.
  for (auto [load, value] : {std::pair{"CFY", 0.010 + 1e-5 * (k % 1000)},
                             {"CMX", 0.0004 + 1e-7 * (k / 1000 % 1000)},
                             {"CMZ", 0.0}}) {
    v1::Target* t = req.add_targets();
    t->set_load(load);
    t->set_value(value);
  }
  req.mutable_tolerance()->set_force(1e-12);
  req.mutable_tolerance()->set_moment(1e-13);
  req.add_layers()->set_model("analytic");
  req.set_no_reuse(true);
  return req;
}

// trimd's resident memory (MiB) and thread count, from /proc/PID/status.
std::pair<double, int> RssAndThreads(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  double rss_mib = 0;
  int threads = 0;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) rss_mib = std::atof(line.c_str() + 6) / 1024.0;
    if (line.rfind("Threads:", 0) == 0) threads = std::atoi(line.c_str() + 8);
  }
  return {rss_mib, threads};
}

}  // namespace

int main(int argc, char** argv) {
  const int workers = Arg(argc, argv, "--workers", 4);
  const int jobs = Arg(argc, argv, "--jobs", 200);
  const int concurrent = Arg(argc, argv, "--concurrent", 16);
  const int rows = Arg(argc, argv, "--rows", 1'000'000);
  const int rate = Arg(argc, argv, "--rate", 0);  // evaluations/s offered; 0: closed loop
  const bool with_token = Arg(argc, argv, "--token", 0) != 0;  // trimd --token-file
  // Every K finished jobs: trimd's RSS and threads (a long-running trimd's
  // footprint must stay flat: ended jobs leave memory, job threads are pooled).
  const int report_every = Arg(argc, argv, "--report-every", 0);
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  char tmpl[] = "/tmp/rotortrim-bench-XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  const std::string store = dir + "/bench.sqlite";

  const std::string token = "bench-token-0123456789abcdef", token_file = dir + "/token";
  std::vector<std::string> trimd_args = {
      TRIMD_PATH,      "--listen",        "127.0.0.1:0",           "--store",
      store,           "--local-workers", std::to_string(workers), "--worker-binary",
      WORKER_TEST_PATH};
  if (with_token) {
    std::ofstream(token_file) << token << "\n";
    chmod(token_file.c_str(), 0600);
    trimd_args.insert(trimd_args.end(), {"--token-file", token_file});
  }
  // Every RPC carries the token when trimd requires it (the access check's cost).
  auto authorize = [&](grpc::ClientContext& ctx) {
    if (with_token) ctx.AddMetadata(rotortrim::kAuthorizationKey, rotortrim::BearerValue(token));
  };

  {
    rotortrim::testing::Process trimd(trimd_args);
    const std::string addr = trimd.ReadUntil("trimd listening on ");
    trimd.ReadUntil("trimd workers ready");
    auto stub =
        v1::TrimCoordinator::NewStub(grpc::CreateChannel(addr, grpc::InsecureChannelCredentials()));

    // Submit `jobs` jobs, keeping `concurrent` running; wait on each with a watch.
    std::atomic<int> next{0}, evaluations{0}, failed{0}, finished{0};
    std::atomic<int64_t> max_late_us{0};
    const auto t0 = Clock::now();
    std::vector<std::thread> clients;
    for (int c = 0; c < concurrent; ++c) {
      clients.emplace_back([&] {
        for (int k = next++; k < jobs; k = next++) {
          if (rate > 0) {
            // Open loop: job k's submission time is fixed by the schedule.
            const auto due = t0 + std::chrono::microseconds(
                                      static_cast<int64_t>(k * kEvaluationsPerJob * 1e6 / rate));
            std::this_thread::sleep_until(due);
            const int64_t late =
                std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - due).count();
            int64_t seen = max_late_us.load();
            while (late > seen && !max_late_us.compare_exchange_weak(seen, late)) {
            }
          }
          grpc::ClientContext sctx;
          authorize(sctx);
          v1::SubmitTrimResponse sresp;
          if (!stub->SubmitTrim(&sctx, Job(k), &sresp).ok()) {
            ++failed;
            continue;
          }
          grpc::ClientContext wctx;
          authorize(wctx);
          v1::WatchTrimRequest w;
          w.set_job_id(sresp.job_id());
          w.set_summary_only(true);
          auto reader = stub->WatchTrim(&wctx, w);
          v1::JobEvent e;
          while (reader->Read(&e)) {
            if (e.kind() == v1::JobEvent::KIND_JOB_FINISHED) {
              evaluations += e.job().evaluations();
              if (e.job().status() != v1::JOB_STATUS_CONVERGED) ++failed;
            }
          }
          reader->Finish();
          if (const int n = ++finished; report_every > 0 && n % report_every == 0) {
            const auto [rss, threads] = RssAndThreads(trimd.pid());
            std::printf("after %d jobs: trimd RSS %.1f MiB, %d threads\n", n, rss, threads);
            std::fflush(stdout);
          }
        }
      });
    }
    for (auto& t : clients) t.join();
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    trimd.Signal(SIGTERM);
    trimd.Wait();

    // Added latency per evaluation: dispatch -> recorded, less the worker's compute.
    sqlite3* db;
    sqlite3_open_v2(store.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
    sqlite3_stmt* st;
    sqlite3_prepare_v2(db,
                       "SELECT finished_us - dispatched_us, compute_s FROM evaluations "
                       "WHERE status = 3 AND cache_hit = 0",
                       -1, &st, nullptr);
    std::vector<double> added_ms;
    while (sqlite3_step(st) == SQLITE_ROW) {
      added_ms.push_back(sqlite3_column_int64(st, 0) / 1e3 - sqlite3_column_double(st, 1) * 1e3);
    }
    sqlite3_finalize(st);
    sqlite3_close(db);
    std::printf(
        "end-to-end: %d jobs (%d concurrent), %d workers, %d evaluations in %.2f s = %.0f "
        "evaluations/s, %d failed\n",
        jobs, concurrent, workers, evaluations.load(), wall, evaluations / wall, failed.load());
    if (rate > 0) {
      std::printf("open loop: %d evaluations/s offered, submissions at most %.1f ms late\n", rate,
                  max_late_us.load() / 1e3);
    }
    std::printf(
        "added latency per evaluation (dispatch -> recorded - compute): p50 %.3f ms, p99 "
        "%.3f ms, max %.3f ms (n = %zu)\n",
        Percentile(added_ms, 0.5), Percentile(added_ms, 0.99), Percentile(added_ms, 1.0),
        added_ms.size());
  }

  // QueryEvaluations on a large store: `rows` rows in 1000 jobs.
  if (rows > 0) {
    const std::string big = dir + "/big.sqlite";
    { auto s = store::EvaluationStore::Open(big); }
    sqlite3* db;
    sqlite3_open(big.c_str(), &db);
    sqlite3_exec(db, "BEGIN", nullptr, nullptr, nullptr);
    sqlite3_stmt* ins;
    sqlite3_prepare_v2(db,
                       "INSERT INTO evaluations (id, job_id, layer, iteration, point, model, "
                       "model_settings, status, controls, cfy, content_key) VALUES (?1, ?2, 0, ?3, "
                       "?4, 'actuator', '{}', 3, '{\"main.theta0\": 8.0}', 0.005, ?1)",
                       -1, &ins, nullptr);
    const auto tf = Clock::now();
    for (int i = 0; i < rows; ++i) {
      const std::string id = "e" + std::to_string(i), job = "job" + std::to_string(i % 1000);
      sqlite3_bind_text(ins, 1, id.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_text(ins, 2, job.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_int(ins, 3, i / 1000);
      sqlite3_bind_int(ins, 4, i % 4);
      sqlite3_step(ins);
      sqlite3_reset(ins);
    }
    sqlite3_finalize(ins);
    sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr);
    sqlite3_close(db);
    const double fill = std::chrono::duration<double>(Clock::now() - tf).count();
    // What trimd's start-up waits for: opening the store (size-independent)
    // and, in the background, SQLite's integrity check (linear).
    const auto to = Clock::now();
    auto s = store::EvaluationStore::Open(big);
    const double open_ms = std::chrono::duration<double, std::milli>(Clock::now() - to).count();
    const auto tc = Clock::now();
    const absl::Status integrity = (*s)->CheckIntegrity();
    const double check_s = std::chrono::duration<double>(Clock::now() - tc).count();
    std::printf("open of a %d-row store: %.1f ms; integrity check (background): %.2f s, %s\n", rows,
                open_ms, check_s, integrity.ok() ? "ok" : "FAILED");
    std::vector<double> ms;
    for (int q = 0; q < 50; ++q) {
      const auto tq = Clock::now();
      store::EvaluationFilter by_job;
      by_job.job_id = "job" + std::to_string(q * 17 % 1000);
      auto page = (*s)->QueryEvaluations(by_job, 1000, "");
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - tq).count());
      if (!page.ok() || page->evaluations.size() != 1000) std::printf("query failed\n");
    }
    std::printf(
        "QueryEvaluations filtered by job on %d rows (1000 rows returned): p50 %.2f ms, "
        "max %.2f ms (fill %.1f s)\n",
        rows, Percentile(ms, 0.5), Percentile(ms, 1.0), fill);
  }
  if (std::getenv("ROTORTRIM_BENCH_KEEP") != nullptr) {
    std::printf("store kept in %s\n", store.c_str());
  } else {
    std::filesystem::remove_all(dir);
  }
  return 0;
}
