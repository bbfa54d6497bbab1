#include "server/rpc/trim_service.h"

#include <cmath>
#include <mutex>

#include "absl/strings/str_cat.h"
#include "server/log/event_log.h"
#include "server/rpc/status_convert.h"
#include "server/rpc/worker_session.h"

namespace rotortrim::server {
namespace {

// Request bounds: a page of rows, and how long ListWorkers may wait for how
// many workers.
constexpr int kMaxPageSize = 10'000;
constexpr int kMaxWaitForWorkers = 100'000;
constexpr double kMaxWaitTimeoutS = 3600;

absl::Status CheckPageSize(int page_size) {
  if (page_size < 0 || page_size > kMaxPageSize) {
    return absl::InvalidArgumentError(
        absl::StrCat("page_size: must be in [0, ", kMaxPageSize, "] (got ", page_size, ")"));
  }
  return absl::OkStatus();
}

// OK if `who` may act on `job`: an admin on any, a client on those it
// submitted.
grpc::Status CheckOwner(const Principal& who, const v1::Job& job) {
  if (who.ActsOnEveryJob() || job.owner() == who.name) return grpc::Status::OK;
  return grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                      absl::StrCat("trimd: job ", job.id(), " was submitted by another client; ",
                                   who.Describe(), " may act only on its own jobs"));
}

// A worker stream refused at its start (the access check failed).
class RefusedSession final
    : public grpc::ServerBidiReactor<v1::WorkerMessage, v1::CoordinatorMessage> {
 public:
  explicit RefusedSession(const grpc::Status& status) { Finish(status); }
  void OnDone() override { delete this; }
};

}  // namespace

grpc::Status TrimService::SubmitTrim(grpc::ServerContext* ctx, const v1::TrimRequest* req,
                                     v1::SubmitTrimResponse* resp) {
  Principal who;
  if (grpc::Status a = access_.Check(*ctx, Rpc::kSubmitTrim, &who); !a.ok()) return a;
  if (!req->hint_job_id().empty()) {
    // Hints come from that job's evaluations: a client's own jobs only.
    absl::StatusOr<v1::Job> hint = jobs_->Get(req->hint_job_id());
    if (hint.ok()) {
      if (grpc::Status o = CheckOwner(who, *hint); !o.ok()) {
        return grpc::Status(o.error_code(), absl::StrCat("hint_job_id: ", o.error_message()));
      }
    } else if (!absl::IsNotFound(hint.status()) && !who.ActsOnEveryJob()) {
      // Its owner cannot be told: no hints from it.
      return ToGrpc(absl::UnavailableError(
          absl::StrCat("hint_job_id: job ", req->hint_job_id(), ": ", hint.status().message())));
    }
  }
  absl::StatusOr<std::string> id = jobs_->Submit(*req, who.name);
  if (!id.ok()) return ToGrpc(id.status());
  resp->set_job_id(*id);
  return grpc::Status::OK;
}

grpc::Status TrimService::GetTrim(grpc::ServerContext* ctx, const v1::GetTrimRequest* req,
                                  v1::Job* resp) {
  Principal who;
  if (grpc::Status a = access_.Check(*ctx, Rpc::kGetTrim, &who); !a.ok()) return a;
  if (req->job_id().empty()) return ToGrpc(absl::InvalidArgumentError("job_id: empty"));
  absl::StatusOr<v1::Job> job = jobs_->Get(req->job_id());
  if (!job.ok()) return ToGrpc(job.status());
  if (grpc::Status o = CheckOwner(who, *job); !o.ok()) return o;
  *resp = std::move(*job);
  return grpc::Status::OK;
}

grpc::Status TrimService::WatchTrim(grpc::ServerContext* ctx, const v1::WatchTrimRequest* req,
                                    grpc::ServerWriter<v1::JobEvent>* writer) {
  Principal who;
  if (grpc::Status a = access_.Check(*ctx, Rpc::kWatchTrim, &who); !a.ok()) return a;
  if (req->job_id().empty()) return ToGrpc(absl::InvalidArgumentError("job_id: empty"));
  if (!who.ActsOnEveryJob()) {
    absl::StatusOr<v1::Job> job = jobs_->Get(req->job_id());
    if (!job.ok()) return ToGrpc(job.status());
    if (grpc::Status o = CheckOwner(who, *job); !o.ok()) return o;
  }
  const bool summary_only = req->summary_only();
  return ToGrpc(jobs_->Watch(
      req->job_id(), [&](const v1::JobEvent& e) { return writer->Write(e); },
      [&] { return ctx->IsCancelled(); }, summary_only));
}

grpc::Status TrimService::CancelTrim(grpc::ServerContext* ctx, const v1::CancelTrimRequest* req,
                                     v1::CancelTrimResponse* resp) {
  Principal who;
  if (grpc::Status a = access_.Check(*ctx, Rpc::kCancelTrim, &who); !a.ok()) return a;
  if (req->job_id().empty()) return ToGrpc(absl::InvalidArgumentError("job_id: empty"));
  if (!who.ActsOnEveryJob()) {
    absl::StatusOr<v1::Job> owned = jobs_->Get(req->job_id());
    if (!owned.ok()) return ToGrpc(owned.status());
    if (grpc::Status o = CheckOwner(who, *owned); !o.ok()) return o;
  }
  absl::StatusOr<v1::Job> job = jobs_->Cancel(req->job_id());
  if (!job.ok()) return ToGrpc(job.status());
  *resp->mutable_job() = std::move(*job);
  return grpc::Status::OK;
}

grpc::Status TrimService::ListTrims(grpc::ServerContext* ctx, const v1::ListTrimsRequest* req,
                                    v1::ListTrimsResponse* resp) {
  Principal who;
  if (grpc::Status a = access_.Check(*ctx, Rpc::kListTrims, &who); !a.ok()) return a;
  if (absl::Status s = CheckPageSize(req->page_size()); !s.ok()) return ToGrpc(s);
  if (req->created_since_unix_us() < 0 || req->created_until_unix_us() < 0) {
    return ToGrpc(absl::InvalidArgumentError(
        absl::StrCat("created_since_unix_us, created_until_unix_us: must be >= 0 (got ",
                     req->created_since_unix_us(), ", ", req->created_until_unix_us(), ")")));
  }
  store::JobFilter filter;
  filter.status = req->status();
  filter.case_name = req->case_name();
  filter.created_since_us = req->created_since_unix_us();
  filter.created_until_us = req->created_until_unix_us();
  if (!who.ActsOnEveryJob()) filter.owner = who.name;
  absl::StatusOr<store::JobPage> page =
      store_->ListJobs(req->page_size(), req->page_token(), filter);
  if (!page.ok()) return ToGrpc(page.status());
  for (v1::Job& j : page->jobs) {
    // Active jobs: the live state is fresher than the stored row.
    absl::StatusOr<v1::Job> live = jobs_->Get(j.id());
    // A job that changed state since its row was read is not in that state.
    if (live.ok() && req->status() != v1::JOB_STATUS_UNSPECIFIED &&
        live->status() != req->status()) {
      continue;
    }
    v1::Job* out = resp->add_jobs();
    const std::string case_name = j.case_name();
    *out = live.ok() ? std::move(*live) : std::move(j);
    out->set_case_name(case_name);
    out->clear_history();
    out->clear_request();
  }
  resp->set_next_page_token(page->next_page_token);
  return grpc::Status::OK;
}

grpc::Status TrimService::QueryEvaluations(grpc::ServerContext* ctx,
                                           const v1::QueryEvaluationsRequest* req,
                                           v1::QueryEvaluationsResponse* resp) {
  Principal who;
  if (grpc::Status a = access_.Check(*ctx, Rpc::kQueryEvaluations, &who); !a.ok()) return a;
  if (absl::Status s = CheckPageSize(req->page_size()); !s.ok()) return ToGrpc(s);
  store::EvaluationFilter f;
  f.job_id = req->job_id();
  for (int i = 0; i < req->job_ids_size(); ++i) {
    if (req->job_ids(i).empty()) {
      return ToGrpc(absl::InvalidArgumentError(absl::StrCat("job_ids[", i, "]: empty")));
    }
  }
  f.job_ids.assign(req->job_ids().begin(), req->job_ids().end());
  f.status = req->status();
  f.model = req->model();
  if (req->layer_number() < 0) {
    return ToGrpc(absl::InvalidArgumentError(
        absl::StrCat("layer_number: 1-based, or 0 for any layer (got ", req->layer_number(), ")")));
  }
  if (req->finished_since_unix_us() < 0 || req->finished_until_unix_us() < 0) {
    return ToGrpc(absl::InvalidArgumentError(
        absl::StrCat("finished_since_unix_us, finished_until_unix_us: must be >= 0 (got ",
                     req->finished_since_unix_us(), ", ", req->finished_until_unix_us(), ")")));
  }
  f.case_name = req->case_name();
  f.layer = req->layer_number() - 1;
  f.worker = req->worker();
  f.worker_credential = req->worker_credential();
  if (!who.ActsOnEveryJob()) f.owner = who.name;
  f.finished_since_us = req->finished_since_unix_us();
  f.finished_until_us = req->finished_until_unix_us();
  f.sort = req->sort();
  for (const v1::Range& r : req->ranges()) {
    store::RangeFilter rf;
    rf.field = r.field();
    if (r.has_min()) rf.min = r.min();
    if (r.has_max()) rf.max = r.max();
    rf.min_inclusive = !r.min_exclusive();
    rf.max_inclusive = !r.max_exclusive();
    f.ranges.push_back(std::move(rf));
  }
  absl::StatusOr<store::EvaluationPage> page =
      store_->QueryEvaluations(f, req->page_size(), req->page_token());
  if (!page.ok()) return ToGrpc(page.status());
  for (v1::Evaluation& e : page->evaluations) *resp->add_evaluations() = std::move(e);
  resp->set_next_page_token(page->next_page_token);
  return grpc::Status::OK;
}

grpc::Status TrimService::ListWorkers(grpc::ServerContext* ctx, const v1::ListWorkersRequest* req,
                                      v1::ListWorkersResponse* resp) {
  if (grpc::Status a = access_.Check(*ctx, Rpc::kListWorkers); !a.ok()) return a;
  if (req->wait_for() < 0 || req->wait_for() > kMaxWaitForWorkers) {
    return ToGrpc(absl::InvalidArgumentError(absl::StrCat(
        "wait_for: must be in [0, ", kMaxWaitForWorkers, "] (got ", req->wait_for(), ")")));
  }
  if (!std::isfinite(req->wait_timeout_s()) || req->wait_timeout_s() < 0 ||
      req->wait_timeout_s() > kMaxWaitTimeoutS) {
    return ToGrpc(
        absl::InvalidArgumentError(absl::StrCat("wait_timeout_s: must be in [0, ", kMaxWaitTimeoutS,
                                                "] s (got ", req->wait_timeout_s(), ")")));
  }
  if (req->wait_for() > 0) {
    const double t = req->wait_timeout_s() > 0 ? req->wait_timeout_s() : 60.0;
    if (!pool_->WaitForWorkers(req->wait_for(),
                               std::chrono::milliseconds(static_cast<int64_t>(t * 1000)))) {
      return ToGrpc(absl::DeadlineExceededError(
          absl::StrCat("fewer than ", req->wait_for(), " workers connected within ", t, " s")));
    }
  }
  for (v1::WorkerInfo& w : pool_->Workers()) *resp->add_workers() = std::move(w);
  return grpc::Status::OK;
}

grpc::Status TrimService::InvalidateEvaluations(grpc::ServerContext* ctx,
                                                const v1::InvalidateEvaluationsRequest* req,
                                                v1::InvalidateEvaluationsResponse* resp) {
  Principal who;
  if (grpc::Status a = access_.Check(*ctx, Rpc::kInvalidateEvaluations, &who); !a.ok()) return a;
  store::InvalidateFilter f;
  f.job_id = req->job_id();
  f.model = req->model();
  f.build_id = req->build_id();
  f.worker = req->worker();
  f.worker_credential = req->worker_credential();
  absl::StatusOr<store::InvalidateResult> r = store_->Invalidate(f);
  if (!r.ok()) return ToGrpc(r.status());
  LogEvent(LogLevel::kWarn, "evaluations_invalidated",
           {{"by", who.name},
            {"job", f.job_id},
            {"model", f.model},
            {"build", f.build_id},
            {"worker", f.worker},
            {"worker_credential", f.worker_credential},
            {"invalidated", r->invalidated},
            {"jobs_affected", static_cast<int64_t>(r->affected_job_ids.size())}});
  resp->set_invalidated(r->invalidated);
  for (std::string& id : r->affected_job_ids) resp->add_affected_job_ids(std::move(id));
  return grpc::Status::OK;
}

grpc::ServerBidiReactor<v1::WorkerMessage, v1::CoordinatorMessage>* TrimService::WorkerSession(
    grpc::CallbackServerContext* ctx) {
  Principal who;
  if (grpc::Status a = access_.Check(*ctx, Rpc::kWorkerSession, &who); !a.ok())
    return new RefusedSession(a);
  return new WorkerSessionReactor(ctx, pool_, who.name);
}

}  // namespace rotortrim::server
