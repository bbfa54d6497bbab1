#include "server/rpc/trim_service.h"

#include <cmath>
#include <mutex>

#include "absl/strings/str_cat.h"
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
  if (grpc::Status a = access_.Check(*ctx, Rpc::kSubmitTrim); !a.ok()) return a;
  absl::StatusOr<std::string> id = jobs_->Submit(*req);
  if (!id.ok()) return ToGrpc(id.status());
  resp->set_job_id(*id);
  return grpc::Status::OK;
}

grpc::Status TrimService::GetTrim(grpc::ServerContext* ctx, const v1::GetTrimRequest* req,
                                  v1::Job* resp) {
  if (grpc::Status a = access_.Check(*ctx, Rpc::kGetTrim); !a.ok()) return a;
  if (req->job_id().empty()) return ToGrpc(absl::InvalidArgumentError("job_id: empty"));
  absl::StatusOr<v1::Job> job = jobs_->Get(req->job_id());
  if (!job.ok()) return ToGrpc(job.status());
  *resp = std::move(*job);
  return grpc::Status::OK;
}

grpc::Status TrimService::WatchTrim(grpc::ServerContext* ctx, const v1::WatchTrimRequest* req,
                                    grpc::ServerWriter<v1::JobEvent>* writer) {
  if (grpc::Status a = access_.Check(*ctx, Rpc::kWatchTrim); !a.ok()) return a;
  if (req->job_id().empty()) return ToGrpc(absl::InvalidArgumentError("job_id: empty"));
  const bool summary_only = req->summary_only();
  return ToGrpc(jobs_->Watch(
      req->job_id(), [&](const v1::JobEvent& e) { return writer->Write(e); },
      [&] { return ctx->IsCancelled(); }, summary_only));
}

grpc::Status TrimService::CancelTrim(grpc::ServerContext* ctx, const v1::CancelTrimRequest* req,
                                     v1::CancelTrimResponse* resp) {
  if (grpc::Status a = access_.Check(*ctx, Rpc::kCancelTrim); !a.ok()) return a;
  if (req->job_id().empty()) return ToGrpc(absl::InvalidArgumentError("job_id: empty"));
  absl::StatusOr<v1::Job> job = jobs_->Cancel(req->job_id());
  if (!job.ok()) return ToGrpc(job.status());
  *resp->mutable_job() = std::move(*job);
  return grpc::Status::OK;
}

grpc::Status TrimService::ListTrims(grpc::ServerContext* ctx, const v1::ListTrimsRequest* req,
                                    v1::ListTrimsResponse* resp) {
  if (grpc::Status a = access_.Check(*ctx, Rpc::kListTrims); !a.ok()) return a;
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
  if (grpc::Status a = access_.Check(*ctx, Rpc::kQueryEvaluations); !a.ok()) return a;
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
  if (grpc::Status a = access_.Check(*ctx, Rpc::kInvalidateEvaluations); !a.ok()) return a;
  absl::StatusOr<int64_t> n = store_->Invalidate(req->job_id(), req->model(), req->build_id());
  if (!n.ok()) return ToGrpc(n.status());
  resp->set_invalidated(*n);
  return grpc::Status::OK;
}

grpc::ServerBidiReactor<v1::WorkerMessage, v1::CoordinatorMessage>* TrimService::WorkerSession(
    grpc::CallbackServerContext* ctx) {
  if (grpc::Status a = access_.Check(*ctx, Rpc::kWorkerSession); !a.ok())
    return new RefusedSession(a);
  return new WorkerSessionReactor(ctx, pool_);
}

}  // namespace rotortrim::server
