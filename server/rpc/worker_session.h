// The coordinator's end of one worker's WorkerSession stream, as a gRPC
// callback reactor: results and heartbeats are handled on the thread that
// read them from the socket (no hand-off to a thread per stream), and
// assignments are written asynchronously, queued while a write is in flight.
//
// Life cycle: the first message must be a hello; the worker is then
// registered with the WorkerPool, which sends through Send() from any thread
// and may drop the stream (TryCancel). When the reads end (worker gone,
// cancelled, shutdown) the worker is unregistered (its evaluation goes back
// to the queue) and the RPC is finished once no write is in flight.
#pragma once

#include <deque>
#include <memory>
#include <mutex>

#include "rotortrim/v1/trim.grpc.pb.h"
#include "server/rpc/worker_pool.h"

namespace rotortrim::server {

class WorkerSessionReactor final
    : public grpc::ServerBidiReactor<v1::WorkerMessage, v1::CoordinatorMessage> {
 public:
  // Starts reading; deletes itself when gRPC reports the RPC done.
  // `credential`: the name of the credential the worker connected with.
  WorkerSessionReactor(grpc::CallbackServerContext* ctx, WorkerPool* pool, std::string credential);

  void OnReadDone(bool ok) override;
  void OnWriteDone(bool ok) override;
  void OnDone() override;

 private:
  // Outlives the reactor: the pool's send and drop functions hold it and
  // touch the reactor or its context only while `alive`, under `mu`.
  struct Shared {
    std::mutex mu;
    bool alive = true;
  };

  // Queues `m` on `self`; starts the write when none is in flight. False
  // once the stream is ending, broken or gone. Any thread.
  static bool Send(Shared& shared, WorkerSessionReactor* self, const v1::CoordinatorMessage& m);
  // The reads are over: unregister, then finish (now, or when the write in
  // flight completes).
  void End(const grpc::Status& status);

  grpc::CallbackServerContext* const ctx_;
  WorkerPool* const pool_;
  const std::string credential_;
  const std::shared_ptr<Shared> shared_;
  v1::WorkerMessage in_;
  int64_t id_ = 0;  // the pool's id once the hello is read; reader side only

  // Guarded by shared_->mu.
  std::deque<v1::CoordinatorMessage> out_;  // front() is being written while writing_
  bool writing_ = false;
  bool ending_ = false;    // End() called, or the stream broke: no more writes
  bool ended_ = false;     // End() called: Finish when no write is in flight
  bool finished_ = false;  // Finish() called
  grpc::Status final_status_;
};

}  // namespace rotortrim::server
