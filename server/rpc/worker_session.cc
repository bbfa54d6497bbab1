#include "server/rpc/worker_session.h"

#include <utility>

#include "absl/status/status.h"
#include "server/rpc/status_convert.h"

namespace rotortrim::server {

WorkerSessionReactor::WorkerSessionReactor(grpc::CallbackServerContext* ctx, WorkerPool* pool,
                                           std::string credential)
    : ctx_(ctx),
      pool_(pool),
      credential_(std::move(credential)),
      shared_(std::make_shared<Shared>()) {
  StartRead(&in_);
}

void WorkerSessionReactor::OnReadDone(bool ok) {
  if (!ok) {
    End(grpc::Status::OK);
    return;
  }
  if (id_ == 0) {
    if (!in_.has_hello()) {
      End(ToGrpc(absl::InvalidArgumentError("worker session: first message must be hello")));
      return;
    }
    id_ = pool_->Register(
        in_.hello(), ctx_->peer(),
        [shared = shared_, self = this](const v1::CoordinatorMessage& m) {
          return Send(*shared, self, m);
        },
        [shared = shared_, ctx = ctx_] {
          std::lock_guard lock(shared->mu);
          if (shared->alive) ctx->TryCancel();
        },
        credential_);
  } else if (in_.has_result()) {
    pool_->OnResult(id_, in_.result());
  } else if (in_.has_drain()) {
    pool_->OnDrain(id_, in_.drain());
  } else {
    pool_->OnHeartbeat(id_);
  }
  StartRead(&in_);
}

bool WorkerSessionReactor::Send(Shared& shared, WorkerSessionReactor* self,
                                const v1::CoordinatorMessage& m) {
  const v1::CoordinatorMessage* first = nullptr;
  {
    std::lock_guard lock(shared.mu);
    // `self` exists while `alive` (OnDone clears it under this lock).
    if (!shared.alive || self->ending_) return false;
    self->out_.push_back(m);
    if (self->writing_) return true;  // OnWriteDone starts it
    // With writing_ set and ending_ clear, Finish (and so OnDone) waits for
    // this write's OnWriteDone: `self` stays valid through StartWrite.
    self->writing_ = true;
    first = &self->out_.front();  // a deque: stays put while later messages are pushed
  }
  self->StartWrite(first);
  return true;
}

void WorkerSessionReactor::OnWriteDone(bool ok) {
  const v1::CoordinatorMessage* next = nullptr;
  bool finish = false;
  grpc::Status status;
  {
    std::lock_guard lock(shared_->mu);
    out_.pop_front();
    if (!ok) {
      // The stream is broken; the reads end too, and End() unregisters.
      ending_ = true;
      out_.clear();
    }
    if (!ending_ && !out_.empty()) {
      next = &out_.front();
    } else {
      writing_ = false;
      if (ended_ && !finished_) {
        // End() ran while this write was in flight.
        finish = finished_ = true;
        status = final_status_;
      }
    }
  }
  if (next != nullptr) StartWrite(next);
  if (finish) Finish(status);
}

void WorkerSessionReactor::End(const grpc::Status& status) {
  // Unregister first: the pool sends nothing more, and the evaluation this
  // worker held goes back to the queue.
  if (id_ != 0) pool_->Unregister(id_);
  bool finish = false;
  id_ = 0;
  {
    std::lock_guard lock(shared_->mu);
    ended_ = true;
    ending_ = true;
    out_.erase(out_.begin() + (writing_ ? 1 : 0), out_.end());
    final_status_ = status;
    if (!writing_ && !finished_) finish = finished_ = true;
  }
  if (finish) Finish(status);
}

void WorkerSessionReactor::OnDone() {
  {
    std::lock_guard lock(shared_->mu);
    shared_->alive = false;
  }
  delete this;
}

}  // namespace rotortrim::server
