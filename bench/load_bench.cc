// A shared trimd under load, with faults (a program printing figures, not a
// timed test): `clients` clients each submit `jobs` analytic-model jobs one
// after another and follow each to its end, on `workers` MPI worker jobs; one
// worker job is killed (SIGKILL, all its processes) once a third of the jobs
// have finished, and started again; meanwhile one more client sends garbage
// (bytes that are no protobuf, and well-formed requests that break every
// rule trimd checks). Then it checks, from the store trimd leaves:
//   - every good job converged, and its store row agrees with the summary
//     the client was sent (status, evaluations);
//   - each job's evaluations are in the store, none was computed twice (one
//     'done' attempt each, a retry only after a lost attempt, one computation
//     per content key across all jobs);
//   - every garbage request was refused, and trimd kept serving.
// and prints p50/p99 job latency (submit to finished), throughput and trimd's
// peak RSS. Exits 1 if a check fails.
//   load_bench [--clients 20] [--jobs 25] [--workers 4] [--delay-ms 20]
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdlib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "bench/bench_args.h"
#include "rotortrim/v1/trim.grpc.pb.h"
#include "tests/integration/process.h"
#include "tests/integration/process_tree.h"
#include "tests/integration/small_case.h"

using namespace rotortrim;
using Clock = std::chrono::steady_clock;
using rotortrim::bench::Arg;
using rotortrim::bench::Percentile;

namespace {

// Three free controls and targets on the analytic model; distinct targets
// per job (the jobs share their first points, which are computed once and
// reused).
v1::TrimRequest GoodJob(int k, int delay_ms) {
  v1::TrimRequest req;
  rotortrim::testing::FillSmallCase(req.mutable_case_(), "load", 0.2);
  for (const char* name : {"main.theta0", "main.theta1c", "main.theta1s"}) {
    v1::ControlSpec* s = req.add_controls();
    s->set_name(name);
    s->set_init_deg(1.0);
  }
  for (auto [load, value] : {std::pair{"CFY", 0.010 + 1e-5 * k}, {"CMX", 0.0004}, {"CMZ", 0.0}}) {
    v1::Target* t = req.add_targets();
    t->set_load(load);
    t->set_value(value);
  }
  req.mutable_tolerance()->set_force(1e-10);
  req.mutable_tolerance()->set_moment(1e-11);
  v1::Layer* l = req.add_layers();
  l->set_model("analytic");
  l->mutable_analytic_test()->set_delay_ms(delay_ms);
  return req;
}

// A well-formed request that breaks a rule: which one cycles with k.
v1::TrimRequest BadJob(int k) {
  v1::TrimRequest req = GoodJob(100000 + k, 0);
  switch (k % 8) {
    case 0:
      req.mutable_case_()->clear_rotors();
      break;
    case 1:
      req.mutable_targets(0)->set_value(std::nan(""));
      break;
    case 2:
      req.mutable_controls(0)->set_name("nosuchrotor.theta0");
      break;
    case 3:
      req.clear_layers();
      break;
    case 4:
      req.mutable_layers(0)->set_model("no-such-model");
      break;
    case 5:
      req.mutable_case_()->mutable_rotors(0)->set_radius_m(-1);
      break;
    case 6:
      req.mutable_targets(0)->set_load("CFQ");
      break;
    default:
      req.mutable_controls(0)->set_init_deg(1e300);
      break;
  }
  return req;
}

// trimd's peak resident memory (VmHWM, MiB).
double PeakRssMib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::atof(line.c_str() + 6) / 1024.0;
  }
  return 0;
}

struct Row {
  std::vector<std::string> v;
};
std::vector<Row> Query(const std::string& store, const std::string& sql) {
  sqlite3* db = nullptr;
  std::vector<Row> rows;
  if (sqlite3_open_v2(store.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    std::fprintf(stderr, "load_bench: cannot open %s\n", store.c_str());
    std::exit(1);
  }
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
    std::fprintf(stderr, "load_bench: %s: %s\n", sql.c_str(), sqlite3_errmsg(db));
    std::exit(1);
  }
  while (sqlite3_step(st) == SQLITE_ROW) {
    Row r;
    for (int i = 0; i < sqlite3_column_count(st); ++i) {
      const unsigned char* t = sqlite3_column_text(st, i);
      r.v.push_back(t ? reinterpret_cast<const char*>(t) : "");
    }
    rows.push_back(std::move(r));
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return rows;
}

struct JobOutcome {
  std::string id;
  v1::Job summary;
  double latency_s = 0;
  bool finished = false;
};

}  // namespace

int main(int argc, char** argv) {
  const int clients = Arg(argc, argv, "--clients", 20);
  const int jobs_per_client = Arg(argc, argv, "--jobs", 25);
  const int workers = Arg(argc, argv, "--workers", 4);
  const int delay_ms = Arg(argc, argv, "--delay-ms", 20);
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  char tmpl[] = "/tmp/rotortrim-load-XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  const std::string store = dir + "/load.sqlite";

  rotortrim::testing::Process trimd(
      {TRIMD_PATH, "--listen", "127.0.0.1:0", "--store", store, "--log-level", "warn"});
  const std::string addr = trimd.ReadUntil("trimd listening on ");
  auto worker_cmd = [&](int w) {
    return std::vector<std::string>{"/usr/bin/mpirun",
                                    "--oversubscribe",
                                    "--bind-to",
                                    "none",
                                    "-np",
                                    "1",
                                    WORKER_TEST_PATH,
                                    "--coordinator",
                                    addr,
                                    "--name",
                                    "w" + std::to_string(w)};
  };
  std::vector<std::unique_ptr<rotortrim::testing::Process>> worker_jobs;
  for (int w = 0; w < workers; ++w) {
    worker_jobs.push_back(std::make_unique<rotortrim::testing::Process>(worker_cmd(w)));
  }
  auto channel = grpc::CreateChannel(addr, grpc::InsecureChannelCredentials());
  auto stub = v1::TrimCoordinator::NewStub(channel);

  const int total = clients * jobs_per_client;
  std::vector<JobOutcome> outcomes(total);
  std::atomic<int> finished{0}, submit_errors{0};
  std::atomic<bool> good_done{false};
  const auto t0 = Clock::now();

  // The worker kill: once a third of the jobs have finished.
  std::thread killer([&] {
    while (finished.load() < total / 3 && !good_done.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (good_done.load()) return;
    const pid_t victim = worker_jobs[1]->pid();
    rotortrim::testing::SignalTree(victim, SIGKILL);
    worker_jobs[1]->Wait();
    std::printf("killed worker job w1 (SIGKILL) after %d jobs; started it again\n",
                finished.load());
    worker_jobs[1] = std::make_unique<rotortrim::testing::Process>(worker_cmd(1));
  });

  // The garbage client: until the good clients are done.
  std::map<grpc::StatusCode, int> garbage_codes;
  int garbage_sent = 0, garbage_accepted = 0;
  std::thread garbage([&] {
    grpc::GenericStub generic(channel);
    std::mt19937 rng(7);
    for (int k = 0; !good_done.load(); ++k) {
      grpc::ClientContext ctx;
      ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
      grpc::Status status;
      if (k % 2 == 0) {
        std::string bytes(1 + rng() % 512, '\0');
        for (char& c : bytes) c = static_cast<char>(rng());
        grpc::Slice slice(bytes);
        grpc::ByteBuffer request(&slice, 1), response;
        std::mutex mu;
        std::condition_variable cv;
        bool done = false;
        generic.UnaryCall(&ctx, "/rotortrim.v1.TrimCoordinator/SubmitTrim", grpc::StubOptions(),
                          &request, &response, [&](grpc::Status s) {
                            std::lock_guard<std::mutex> lock(mu);
                            status = s;
                            done = true;
                            cv.notify_one();
                          });
        std::unique_lock<std::mutex> lock(mu);
        cv.wait(lock, [&] { return done; });
      } else {
        v1::SubmitTrimResponse resp;
        status = stub->SubmitTrim(&ctx, BadJob(k / 2), &resp);
      }
      ++garbage_sent;
      ++garbage_codes[status.error_code()];
      if (status.ok()) ++garbage_accepted;
    }
  });

  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c) {
    threads.emplace_back([&, c] {
      for (int j = 0; j < jobs_per_client; ++j) {
        const int k = c * jobs_per_client + j;
        JobOutcome& out = outcomes[k];
        const auto start = Clock::now();
        grpc::ClientContext sctx;
        v1::SubmitTrimResponse sresp;
        if (!stub->SubmitTrim(&sctx, GoodJob(k, delay_ms), &sresp).ok()) {
          ++submit_errors;
          continue;
        }
        out.id = sresp.job_id();
        grpc::ClientContext wctx;
        v1::WatchTrimRequest w;
        w.set_job_id(out.id);
        w.set_summary_only(true);
        auto reader = stub->WatchTrim(&wctx, w);
        v1::JobEvent e;
        while (reader->Read(&e)) {
          if (e.kind() == v1::JobEvent::KIND_JOB_FINISHED) {
            out.summary = e.job();
            out.finished = true;
          }
        }
        reader->Finish();
        out.latency_s = std::chrono::duration<double>(Clock::now() - start).count();
        ++finished;
      }
    });
  }
  for (auto& t : threads) t.join();
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  good_done = true;
  killer.join();
  garbage.join();
  const double peak_rss = PeakRssMib(trimd.pid());
  trimd.Signal(SIGTERM);
  const int trimd_exit = trimd.Wait();
  for (auto& w : worker_jobs) rotortrim::testing::SignalTree(w->pid(), SIGTERM);
  for (auto& w : worker_jobs) w->Wait();

  // Checks against the store.
  int failures = 0;
  auto fail = [&](const std::string& what) {
    if (++failures <= 20) std::printf("CHECK FAILED: %s\n", what.c_str());
  };
  std::map<std::string, std::pair<std::string, std::string>> job_rows;  // id -> status, evals
  for (const Row& r : Query(store,
                            "SELECT id, status, (SELECT count(*) FROM evaluations e WHERE "
                            "e.job_id = j.id) FROM jobs j")) {
    job_rows[r.v[0]] = {r.v[1], r.v[2]};
  }
  std::vector<double> latency;
  int evaluations = 0;
  for (const JobOutcome& o : outcomes) {
    if (o.id.empty()) continue;
    latency.push_back(o.latency_s);
    evaluations += o.summary.evaluations();
    if (!o.finished) fail(o.id + ": the watch ended without the job's end");
    if (o.summary.status() != v1::JOB_STATUS_CONVERGED) {
      fail(o.id + ": " + o.summary.message());
    }
    const auto it = job_rows.find(o.id);
    if (it == job_rows.end()) {
      fail(o.id + ": no row in the store");
      continue;
    }
    if (it->second.first != std::to_string(static_cast<int>(o.summary.status()))) {
      fail(o.id + ": store status " + it->second.first + ", summary " +
           std::to_string(static_cast<int>(o.summary.status())));
    }
    if (it->second.second != std::to_string(o.summary.evaluations())) {
      fail(o.id + ": " + it->second.second + " evaluations in the store, " +
           std::to_string(o.summary.evaluations()) + " in the summary");
    }
  }
  if (submit_errors > 0) fail(std::to_string(submit_errors.load()) + " good submits refused");
  if (static_cast<int>(job_rows.size()) != total) {
    fail(std::to_string(job_rows.size()) + " jobs in the store, " + std::to_string(total) +
         " good ones submitted (a garbage request made a job)");
  }
  // Computed twice: two 'done' attempts, or a retry after anything but a lost attempt.
  for (const Row& r : Query(store,
                            "SELECT evaluation_id, sum(outcome = 'done'), sum(outcome != 'done' "
                            "AND outcome != 'lost'), count(*) FROM evaluation_attempts GROUP BY "
                            "evaluation_id HAVING sum(outcome = 'done') != 1 OR count(*) > 1")) {
    if (r.v[1] != "1" || r.v[2] != "0") {
      fail(r.v[0] + ": " + r.v[1] + " done attempts, " + r.v[2] + " failed ones, " + r.v[3] +
           " in all");
    }
  }
  const std::vector<Row> retried = Query(
      store, "SELECT count(DISTINCT evaluation_id) FROM evaluation_attempts WHERE attempt > 1");
  const std::vector<Row> done_rows =
      Query(store, "SELECT count(*) FROM evaluations WHERE status = 3");
  if (done_rows.empty() || done_rows[0].v[0] != std::to_string(evaluations)) {
    fail("evaluations done in the store " + (done_rows.empty() ? "?" : done_rows[0].v[0]) +
         ", in the summaries " + std::to_string(evaluations));
  }
  // Computed twice across jobs: one computation per content key (later
  // jobs reuse it or join it in flight).
  for (const Row& r : Query(store,
                            "SELECT content_key, count(*) FROM evaluations WHERE status = 3 AND "
                            "cache_hit = 0 GROUP BY content_key HAVING count(*) > 1")) {
    fail("content key " + r.v[0] + " computed " + r.v[1] + " times");
  }
  const std::vector<Row> computed =
      Query(store, "SELECT count(*) FROM evaluations WHERE status = 3 AND cache_hit = 0");
  if (garbage_accepted > 0) fail(std::to_string(garbage_accepted) + " garbage requests accepted");
  if (trimd_exit != 0) fail("trimd exited " + std::to_string(trimd_exit) + " on SIGTERM");

  std::printf(
      "load: %d clients x %d jobs (analytic, %d ms per evaluation), %d workers: %d jobs, %d "
      "evaluations in %.1f s (%.0f evaluations/s)\n",
      clients, jobs_per_client, delay_ms, workers, static_cast<int>(latency.size()), evaluations,
      wall, evaluations / wall);
  std::printf("job latency (submit to finished): p50 %.3f s, p99 %.3f s, max %.3f s\n",
              Percentile(latency, 0.5), Percentile(latency, 0.99), Percentile(latency, 1.0));
  std::printf("evaluations computed %s (the others reused), retried after the worker kill %s\n",
              computed.empty() ? "?" : computed[0].v[0].c_str(),
              retried.empty() ? "?" : retried[0].v[0].c_str());
  std::printf("garbage requests: %d, refused with:", garbage_sent);
  for (const auto& [code, n] : garbage_codes) std::printf(" code %d x %d", code, n);
  std::printf("\ntrimd peak RSS: %.1f MiB\n", peak_rss);
  std::printf("%s\n", failures == 0 ? "all checks passed" : "CHECKS FAILED");
  if (failures == 0) std::filesystem::remove_all(dir);
  return failures == 0 ? 0 : 1;
}
