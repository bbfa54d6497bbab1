// Rank 0's link to trimd: dials the coordinator (compute nodes need no
// inbound port), holds the WorkerSession stream, queues the assignments it
// receives, sends results and a heartbeat every second, and reconnects with
// exponential backoff when the stream drops.
#pragma once

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "rotortrim/v1/trim.grpc.pb.h"

namespace rotortrim::worker {

struct SessionOptions {
  std::string coordinator;  // HOST:PORT
  std::string name;
  std::vector<std::string> models;
  int ranks = 1;
  std::string build_id;
  bool exit_on_disconnect = false;  // end the session when the stream drops
};

class CoordinatorSession {
 public:
  explicit CoordinatorSession(SessionOptions options) : options_(std::move(options)) {}
  ~CoordinatorSession() { Join(); }

  void Start();
  // Blocks until an assignment arrives (returns it) or Stop() (nullopt).
  std::optional<v1::Assignment> Next();
  // Sends a result on the current stream; dropped if the stream is gone (the
  // coordinator re-queues evaluations of a lost worker).
  void SendResult(const v1::EvaluationResult& result);
  // True once the coordinator cancelled this evaluation.
  bool IsCancelled(const std::string& evaluation_id);
  // Asks the session to end (any thread, idempotent, does not block).
  void Stop();
  // Stop() and wait for the session's threads (one thread only).
  void Join();

 private:
  void Loop();
  bool Write(const v1::WorkerMessage& m);

  const SessionOptions options_;
  std::thread thread_;
  std::thread heartbeat_;
  std::mutex mu_;
  std::condition_variable cv_;       // work queued, or stopping (Next and the reconnect wait)
  std::condition_variable stop_cv_;  // stopping only (the heartbeat thread): a message
                                     // arriving must not wake the heartbeat thread too
  std::deque<v1::Assignment> queue_;
  std::set<std::string> cancelled_;
  bool stopping_ = false;
  // Current stream, guarded by mu_ (writes serialized by write_mu_).
  std::mutex write_mu_;
  grpc::ClientContext* context_ = nullptr;
  grpc::ClientReaderWriter<v1::WorkerMessage, v1::CoordinatorMessage>* stream_ = nullptr;
};

}  // namespace rotortrim::worker
