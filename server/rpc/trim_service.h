// gRPC adapter: the rotortrim.v1.TrimCoordinator service on top of the
// JobManager, the WorkerPool and the store.
#pragma once

#include "rotortrim/v1/trim.grpc.pb.h"
#include "server/rpc/access_check.h"
#include "server/rpc/job_manager.h"
#include "server/rpc/worker_pool.h"
#include "server/store/evaluation_store.h"

namespace rotortrim::server {

// WorkerSession is served by a callback reactor (server/rpc/worker_session.h);
// the other methods are synchronous. Every method first checks `access`.
class TrimService final
    : public v1::TrimCoordinator::WithCallbackMethod_WorkerSession<v1::TrimCoordinator::Service> {
 public:
  TrimService(JobManager* jobs, WorkerPool* pool, store::EvaluationStore* store,
              AccessCheck access = AccessCheck())
      : jobs_(jobs), pool_(pool), store_(store), access_(std::move(access)) {}

  grpc::Status SubmitTrim(grpc::ServerContext*, const v1::TrimRequest*,
                          v1::SubmitTrimResponse*) override;
  grpc::Status GetTrim(grpc::ServerContext*, const v1::GetTrimRequest*, v1::Job*) override;
  grpc::Status WatchTrim(grpc::ServerContext*, const v1::WatchTrimRequest*,
                         grpc::ServerWriter<v1::JobEvent>*) override;
  grpc::Status CancelTrim(grpc::ServerContext*, const v1::CancelTrimRequest*,
                          v1::CancelTrimResponse*) override;
  grpc::Status ListTrims(grpc::ServerContext*, const v1::ListTrimsRequest*,
                         v1::ListTrimsResponse*) override;
  grpc::Status QueryEvaluations(grpc::ServerContext*, const v1::QueryEvaluationsRequest*,
                                v1::QueryEvaluationsResponse*) override;
  grpc::Status ListWorkers(grpc::ServerContext*, const v1::ListWorkersRequest*,
                           v1::ListWorkersResponse*) override;
  grpc::Status InvalidateEvaluations(grpc::ServerContext*, const v1::InvalidateEvaluationsRequest*,
                                     v1::InvalidateEvaluationsResponse*) override;
  grpc::ServerBidiReactor<v1::WorkerMessage, v1::CoordinatorMessage>* WorkerSession(
      grpc::CallbackServerContext* ctx) override;

 private:
  JobManager* jobs_;
  WorkerPool* pool_;
  store::EvaluationStore* store_;
  const AccessCheck access_;
};

}  // namespace rotortrim::server
