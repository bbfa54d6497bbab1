#include "client/commands.h"

#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <chrono>
#include <iostream>

#include "absl/strings/str_cat.h"
#include "client/case_file.h"
#include "client/format.h"
#include "client/local_server.h"
#include "client/query_filters.h"
#include "client/store_backup.h"
#include "client/sweep_state.h"
#include "client/trimd_client.h"
#include "proto/convert/case_convert.h"
#include "rotortrim/v1/trim.grpc.pb.h"

namespace rotortrim::client {

int CmdStoreBackup(const std::string& store, const std::string& out, bool force) {
  absl::StatusOr<BackupSummary> s = BackupStore(store, out, force);
  if (!s.ok()) {
    std::cerr << "trimctl store backup: " << s.status().message() << "\n";
    const absl::StatusCode c = s.status().code();
    return c == absl::StatusCode::kNotFound || c == absl::StatusCode::kAlreadyExists ||
                   c == absl::StatusCode::kInvalidArgument
               ? kBadInput
               : kNotConverged;
  }
  std::cout << "backed up " << store << " to " << out << ": " << s->jobs << " jobs, "
            << s->evaluations << " evaluations, " << s->attempts << " evaluation attempts, "
            << s->bytes << " bytes; integrity_check ok\n";
  return kOk;
}

namespace {

// Parses and validates a case file; prints FILE:LINE errors.
int LoadCase(const std::string& path, v1::TrimRequest* out) {
  absl::StatusOr<v1::TrimRequest> req = ParseCaseFile(path);
  if (!req.ok()) {
    std::cerr << req.status().message() << "\n";
    return kBadInput;
  }
  if (absl::StatusOr<convert::ValidatedRequest> v = convert::ValidateRequest(*req); !v.ok()) {
    std::cerr << path << ": " << v.status().message() << "\n";
    return kBadInput;
  }
  *out = std::move(*req);
  return kOk;
}

void PrintJob(const v1::Job& job, const std::string& format) {
  if (format == "json") {
    std::cout << JobToJson(job).dump(2) << "\n";
  } else {
    std::cout << JobToTable(job);
  }
}

// Every evaluation `req` selects (at most `limit`; 0: all), page by page.
// Returns kOk, or the exit code of the RPC error it printed.
int FetchEvaluations(const GlobalOptions& g, v1::QueryEvaluationsRequest req, int limit,
                     std::vector<v1::Evaluation>* out) {
  auto stub = Connect(g.server);
  std::string token;
  do {
    grpc::ClientContext ctx;
    SetDeadline(ctx);
    req.set_page_size(1000);
    req.set_page_token(token);
    v1::QueryEvaluationsResponse resp;
    grpc::Status s = stub->QueryEvaluations(&ctx, req, &resp);
    if (!s.ok()) return RpcError(g.server, s);
    for (auto& e : *resp.mutable_evaluations()) {
      if (limit > 0 && static_cast<int>(out->size()) >= limit) break;
      out->push_back(std::move(e));
    }
    token = resp.next_page_token();
  } while (!token.empty() && (limit <= 0 || static_cast<int>(out->size()) < limit));
  return kOk;
}

}  // namespace

int CmdSubmit(const GlobalOptions& g, const std::string& case_path, bool watch, bool no_reuse) {
  v1::TrimRequest req;
  if (int rc = LoadCase(case_path, &req); rc != kOk) return rc;
  req.set_source(case_path);
  req.set_no_reuse(no_reuse);
  auto stub = Connect(g.server);
  grpc::ClientContext ctx;
  SetDeadline(ctx);
  v1::SubmitTrimResponse resp;
  grpc::Status s = stub->SubmitTrim(&ctx, req, &resp);
  if (!s.ok()) return RpcError(g.server, s);
  std::cout << resp.job_id() << "\n" << std::flush;
  if (!watch) return kOk;
  v1::Job job;
  return Follow(*stub, g.server, resp.job_id(), false, &job);
}

int CmdWatch(const GlobalOptions& g, const std::string& job_id, const std::string& format) {
  if (BadFormat(format, {"text", "json"})) return kBadInput;
  auto stub = Connect(g.server);
  v1::Job job;
  const int rc = Follow(*stub, g.server, job_id, false, &job, "", nullptr, format == "json");
  return rc;
}

int CmdShow(const GlobalOptions& g, const std::string& job_id, const std::string& format) {
  if (BadFormat(format, {"table", "json"})) return kBadInput;
  auto stub = Connect(g.server);
  grpc::ClientContext ctx;
  SetDeadline(ctx);
  v1::GetTrimRequest req;
  req.set_job_id(job_id);
  v1::Job job;
  grpc::Status s = stub->GetTrim(&ctx, req, &job);
  if (!s.ok()) return RpcError(g.server, s);
  PrintJob(job, format);
  return StatusExit(job.status());
}

namespace {

// `option`'s ISO 8601 time as Unix µs into *out (unset when empty); prints
// the error and returns kBadInput if it is not one.
int TimeOption(const std::string& option, const std::string& text, int64_t* out) {
  if (text.empty()) return kOk;
  absl::StatusOr<int64_t> t = ParseTimestamp(option, text);
  if (!t.ok()) {
    std::cerr << "trimctl: " << t.status().message() << "\n";
    return kBadInput;
  }
  if (*t <= 0) {
    std::cerr << "trimctl: " << option << " '" << text << "': before 1970\n";
    return kBadInput;
  }
  *out = *t;
  return kOk;
}

}  // namespace

int CmdJobs(const GlobalOptions& g, const JobsQuery& q) {
  if (BadFormat(q.format, {"table", "json"})) return kBadInput;
  v1::ListTrimsRequest filter;
  if (!q.status.empty()) {
    v1::JobStatus st = v1::JOB_STATUS_UNSPECIFIED;
    for (int s = v1::JOB_STATUS_QUEUED; s <= v1::JOB_STATUS_CANCELLED; ++s) {
      if (q.status == convert::JobStatusName(static_cast<v1::JobStatus>(s))) {
        st = static_cast<v1::JobStatus>(s);
      }
    }
    if (st == v1::JOB_STATUS_UNSPECIFIED) {
      std::cerr << "trimctl: --status " << q.status
                << ": unknown (queued, running, converged, failed, cancelled)\n";
      return kBadInput;
    }
    filter.set_status(st);
  }
  filter.set_case_name(q.case_name);
  int64_t since = 0, until = 0;
  if (int rc = TimeOption("--since", q.since, &since); rc != kOk) return rc;
  if (int rc = TimeOption("--until", q.until, &until); rc != kOk) return rc;
  filter.set_created_since_unix_us(since);
  filter.set_created_until_unix_us(until);
  auto stub = Connect(g.server);
  std::vector<v1::Job> jobs;
  std::string token;
  do {
    grpc::ClientContext ctx;
    SetDeadline(ctx);
    v1::ListTrimsRequest req = filter;
    req.set_page_size(500);
    req.set_page_token(token);
    v1::ListTrimsResponse resp;
    grpc::Status s = stub->ListTrims(&ctx, req, &resp);
    if (!s.ok()) return RpcError(g.server, s);
    for (auto& j : *resp.mutable_jobs()) jobs.push_back(std::move(j));
    token = resp.next_page_token();
  } while (!token.empty());
  if (q.format == "json") {
    std::cout << JobsToJson(jobs).dump(2) << "\n";
  } else {
    std::cout << JobsToTable(jobs);
  }
  return kOk;
}

int CmdEvals(const GlobalOptions& g, const EvalsQuery& q) {
  if (BadFormat(q.format, {"table", "csv", "json"})) return kBadInput;
  v1::EvaluationStatus st = v1::EVALUATION_STATUS_UNSPECIFIED;
  if (!q.status.empty()) {
    bool found = false;
    for (int s = v1::EVALUATION_STATUS_QUEUED; s <= v1::EVALUATION_STATUS_CANCELLED; ++s) {
      if (q.status == convert::EvaluationStatusName(static_cast<v1::EvaluationStatus>(s))) {
        st = static_cast<v1::EvaluationStatus>(s);
        found = true;
      }
    }
    if (!found) {
      std::cerr << "trimctl: --status " << q.status
                << ": unknown (queued, running, done, failed, cancelled)\n";
      return kBadInput;
    }
  }
  if (q.layer < 0) {
    std::cerr << "trimctl: --layer " << q.layer << ": layers are numbered from 1\n";
    return kBadInput;
  }
  if (q.limit < 0) {
    std::cerr << "trimctl: --limit " << q.limit << ": must be >= 0 (0: all)\n";
    return kBadInput;
  }
  v1::QueryEvaluationsRequest req;
  req.set_job_id(q.job_id);
  req.set_status(st);
  req.set_model(q.model);
  req.set_case_name(q.case_name);
  req.set_layer_number(q.layer);
  req.set_worker(q.worker);
  req.set_worker_credential(q.worker_credential);
  req.set_sort(q.sort);
  int64_t since = 0, until = 0;
  if (int rc = TimeOption("--since", q.since, &since); rc != kOk) return rc;
  if (int rc = TimeOption("--until", q.until, &until); rc != kOk) return rc;
  req.set_finished_since_unix_us(since);
  req.set_finished_until_unix_us(until);
  for (const std::string& clause : q.where) {
    absl::StatusOr<v1::Range> r = ParseWhere(clause);
    if (!r.ok()) {
      std::cerr << "trimctl: " << r.status().message() << "\n";
      return kBadInput;
    }
    *req.add_ranges() = std::move(*r);
  }
  bool no_jobs = false;  // a sweep whose state file records no job yet
  if (!q.sweep_state.empty()) {
    absl::StatusOr<std::vector<std::string>> ids = SweepJobIds(q.sweep_state);
    if (!ids.ok()) {
      std::cerr << "trimctl: --sweep " << ids.status().message() << "\n";
      return kBadInput;
    }
    no_jobs = ids->empty();
    for (std::string& id : *ids) req.add_job_ids(std::move(id));
  }
  std::vector<v1::Evaluation> evals;
  if (no_jobs) {
    std::cerr << "trimctl: --sweep " << q.sweep_state
              << ": no point has been submitted yet, so no evaluations\n";
  } else if (int rc = FetchEvaluations(g, req, q.limit, &evals); rc != kOk) {
    return rc;
  }
  if (q.format == "json") {
    nlohmann::ordered_json arr = nlohmann::ordered_json::array();
    for (const auto& e : evals) arr.push_back(EvaluationToJson(e));
    std::cout << arr.dump(2) << "\n";
  } else if (q.format == "csv") {
    std::cout << EvaluationsToCsv(evals);
  } else {
    std::cout << EvaluationsToTable(evals);
  }
  return kOk;
}

int CmdHistory(const GlobalOptions& g, const std::string& evaluation_id,
               const std::string& format) {
  if (BadFormat(format, {"csv", "json"})) return kBadInput;
  // An evaluation id is its job's id, '-', and its number in the job.
  const size_t dash = evaluation_id.rfind('-');
  if (dash == std::string::npos || dash == 0 || dash + 1 == evaluation_id.size()) {
    std::cerr << "trimctl: history: " << evaluation_id
              << ": not an evaluation id (JOB-NNNNN, as trimctl evals lists them)\n";
    return kBadInput;
  }
  v1::QueryEvaluationsRequest req;
  req.set_job_id(evaluation_id.substr(0, dash));
  std::vector<v1::Evaluation> evals;
  if (int rc = FetchEvaluations(g, req, 0, &evals); rc != kOk) return rc;
  const v1::Evaluation* e = nullptr;
  for (const auto& candidate : evals) {
    if (candidate.id() == evaluation_id) e = &candidate;
  }
  if (e == nullptr) {
    std::cerr << "trimctl: history: no evaluation " << evaluation_id << " in trimd's store\n";
    return kBadInput;
  }
  if (e->unsteady().histories_size() == 0) {
    std::cerr << "trimctl: history: evaluation " << evaluation_id << " ("
              << convert::EvaluationStatusName(e->status()) << ", model " << e->model()
              << ") has no blade load histories: they come from layers with "
                 "`model: unsteady` and `histories: true` (docs/case_file.md)\n";
    return kNotConverged;
  }
  if (format == "json") {
    std::cout << HistoriesToJson(*e).dump(2) << "\n";
  } else {
    std::cout << HistoriesToCsv(*e);
  }
  return kOk;
}

int CmdInvalidate(const GlobalOptions& g, const InvalidateQuery& q) {
  if (q.job_id.empty() && q.model.empty() && q.build_id.empty() && q.worker.empty() &&
      q.worker_credential.empty()) {
    std::cerr << "trimctl: evals invalidate: give --job, --model, --build, --worker or "
                 "--worker-credential\n";
    return kBadInput;
  }
  auto stub = Connect(g.server);
  grpc::ClientContext ctx;
  SetDeadline(ctx);
  v1::InvalidateEvaluationsRequest req;
  req.set_job_id(q.job_id);
  req.set_model(q.model);
  req.set_build_id(q.build_id);
  req.set_worker(q.worker);
  req.set_worker_credential(q.worker_credential);
  v1::InvalidateEvaluationsResponse resp;
  grpc::Status s = stub->InvalidateEvaluations(&ctx, req, &resp);
  if (!s.ok()) return RpcError(g.server, s);
  std::cout << resp.invalidated() << " evaluations invalidated\n";
  if (resp.affected_job_ids_size() > 0) {
    // Their answers rest on an invalidated result: submit them again.
    std::cout << resp.affected_job_ids_size() << " jobs used them:";
    for (const std::string& id : resp.affected_job_ids()) std::cout << " " << id;
    std::cout << "\n";
  }
  return kOk;
}

int CmdCancel(const GlobalOptions& g, const std::string& job_id) {
  auto stub = Connect(g.server);
  grpc::ClientContext ctx;
  SetDeadline(ctx);
  v1::CancelTrimRequest req;
  req.set_job_id(job_id);
  v1::CancelTrimResponse resp;
  grpc::Status s = stub->CancelTrim(&ctx, req, &resp);
  if (!s.ok()) return RpcError(g.server, s);
  std::cout << job_id << " " << convert::JobStatusName(resp.job().status()) << "\n";
  return kOk;
}

int CmdWorkers(const GlobalOptions& g, const std::string& format) {
  if (BadFormat(format, {"table", "json"})) return kBadInput;
  auto stub = Connect(g.server);
  grpc::ClientContext ctx;
  SetDeadline(ctx);
  v1::ListWorkersResponse resp;
  grpc::Status s = stub->ListWorkers(&ctx, v1::ListWorkersRequest{}, &resp);
  if (!s.ok()) return RpcError(g.server, s);
  std::vector<v1::WorkerInfo> workers(resp.workers().begin(), resp.workers().end());
  if (format == "json") {
    std::cout << WorkersToJson(workers).dump(2) << "\n";
  } else {
    std::cout << WorkersToTable(workers);
  }
  return kOk;
}

int CmdSolve(const SolveOptions& o) {
  if (BadFormat(o.format, {"table", "json"})) return kBadInput;
  v1::TrimRequest req;
  if (int rc = LoadCase(o.case_path, &req); rc != kOk) return rc;
  req.set_source(o.case_path);
  req.set_no_reuse(o.no_reuse);
  LocalServer server;
  const LocalServerOptions lo =
      LocalOptions(o.trimd, o.store, o.workers, o.ranks, o.quiet, o.external);
  const auto t0 = std::chrono::steady_clock::now();
  absl::StatusOr<std::string> address = server.Start(lo);
  if (!address.ok()) {
    std::cerr << "trimctl: " << address.status().message() << "\n";
    return kUnreachable;
  }
  if (!o.quiet) {
    std::cerr << "trimd on " << *address << " with " << o.workers << " local workers x " << o.ranks
              << " MPI ranks, store " << o.store << "\n";
  }
  auto stub = Connect(*address, /*private_trimd=*/true);
  grpc::ClientContext ctx;
  SetDeadline(ctx);
  v1::SubmitTrimResponse resp;
  grpc::Status s = stub->SubmitTrim(&ctx, req, &resp);
  if (!s.ok()) return RpcError(*address, s);
  v1::Job job;
  // Local workers that have all exited (crashed, killed) cannot be
  // replaced: the job would wait for a worker forever.
  FollowCancel cancel;
  server.OnWorkersExited([&cancel](const std::string& why) { cancel.Cancel(why); });
  const int rc = Follow(*stub, *address, resp.job_id(), o.quiet, &job, "", &cancel);
  if (cancel.cancelled() && rc != kOk) {
    server.Stop();
    std::cerr << "trimctl: solve --local: job " << resp.job_id()
              << " cannot progress: every local worker exited (" << cancel.reason()
              << "); the job stays resumable in " << o.store << "\n";
    return kNotConverged;
  }
  if (rc == kUnreachable || rc == kBadInput) return rc;
  server.Stop();
  PrintJob(job, o.format);
  if (!o.quiet) {
    std::cerr << "wall time "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
              << " s\n";
  }
  return StatusExit(job.status());
}

}  // namespace rotortrim::client
