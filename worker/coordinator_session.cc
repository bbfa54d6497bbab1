#include "worker/coordinator_session.h"

#include <chrono>
#include <iostream>

namespace rotortrim::worker {
namespace {
int64_t NowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
}  // namespace

void CoordinatorSession::Start() {
  thread_ = std::thread([this] { Loop(); });
  heartbeat_ = std::thread([this] {
    std::unique_lock lock(mu_);
    while (!stopping_) {
      stop_cv_.wait_for(lock, std::chrono::seconds(1), [&] { return stopping_; });
      if (stopping_) break;
      lock.unlock();
      v1::WorkerMessage m;
      m.mutable_heartbeat()->set_unix_us(NowUs());
      Write(m);
      lock.lock();
    }
  });
}

bool CoordinatorSession::Write(const v1::WorkerMessage& m) {
  std::lock_guard lock(write_mu_);
  return stream_ != nullptr && stream_->Write(m);
}

void CoordinatorSession::SendResult(const v1::EvaluationResult& result) {
  {
    std::lock_guard lock(mu_);
    cancelled_.erase(result.evaluation_id());
  }
  v1::WorkerMessage m;
  *m.mutable_result() = result;
  Write(m);
}

bool CoordinatorSession::IsCancelled(const std::string& evaluation_id) {
  std::lock_guard lock(mu_);
  return stopping_ || cancelled_.count(evaluation_id) > 0;
}

std::optional<v1::Assignment> CoordinatorSession::Next() {
  std::unique_lock lock(mu_);
  while (true) {
    cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (stopping_) return std::nullopt;
    v1::Assignment a = std::move(queue_.front());
    queue_.pop_front();
    if (cancelled_.erase(a.evaluation_id())) continue;  // cancelled before it started
    return a;
  }
}

void CoordinatorSession::Stop() {
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  stop_cv_.notify_all();
  std::lock_guard lock(write_mu_);
  if (context_) context_->TryCancel();
}

void CoordinatorSession::Join() {
  Stop();
  if (thread_.joinable()) thread_.join();
  if (heartbeat_.joinable()) heartbeat_.join();
}

void CoordinatorSession::Loop() {
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, 10'000);
  args.SetInt(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, 5'000);
  args.SetInt(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  args.SetMaxReceiveMessageSize(64 << 20);
  auto channel =
      grpc::CreateCustomChannel(options_.coordinator, grpc::InsecureChannelCredentials(), args);
  auto stub = v1::TrimCoordinator::NewStub(channel);
  std::chrono::milliseconds backoff(100);
  while (true) {
    {
      std::lock_guard lock(mu_);
      if (stopping_) return;
    }
    grpc::ClientContext ctx;
    // A worker that lives and dies with its coordinator fails fast when the
    // coordinator is gone; others wait for it to come (back).
    ctx.set_wait_for_ready(!options_.exit_on_disconnect);
    std::unique_ptr<grpc::ClientReaderWriter<v1::WorkerMessage, v1::CoordinatorMessage>> stream;
    {
      // Publish the context first: opening the stream blocks until the
      // coordinator answers, and Stop() must be able to cancel that wait.
      std::lock_guard lock(write_mu_);
      std::lock_guard l2(mu_);
      if (stopping_) return;
      context_ = &ctx;
    }
    stream = stub->WorkerSession(&ctx);
    {
      std::lock_guard lock(write_mu_);
      stream_ = stream.get();
    }
    v1::WorkerMessage hello;
    v1::WorkerHello* h = hello.mutable_hello();
    h->set_name(options_.name);
    for (const auto& m : options_.models) h->add_models(m);
    h->set_ranks(options_.ranks);
    h->set_build_id(options_.build_id);
    bool connected = false;
    if (Write(hello)) {
      v1::CoordinatorMessage msg;
      while (stream->Read(&msg)) {
        if (!connected) {
          connected = true;
          backoff = std::chrono::milliseconds(100);
        }
        std::lock_guard lock(mu_);
        if (msg.has_assignment()) {
          queue_.push_back(std::move(*msg.mutable_assignment()));
        } else if (msg.has_cancellation()) {
          cancelled_.insert(msg.cancellation().evaluation_id());
        }
        cv_.notify_one();  // only Next() waits on it while connected
      }
    }
    {
      std::lock_guard lock(write_mu_);
      stream_ = nullptr;
      context_ = nullptr;
    }
    stream->WritesDone();
    const grpc::Status status = stream->Finish();
    std::unique_lock lock(mu_);
    queue_.clear();  // the coordinator re-queues what this session held
    if (options_.exit_on_disconnect) stopping_ = true;
    if (stopping_) {
      cv_.notify_all();
      stop_cv_.notify_all();
      return;
    }
    std::cerr << "trim-worker " << options_.name << ": coordinator stream ended ("
              << status.error_message() << "); reconnecting in " << backoff.count() << " ms\n";
    cv_.wait_for(lock, backoff, [&] { return stopping_; });
    backoff = std::min(backoff * 2, std::chrono::milliseconds(5000));
  }
}

}  // namespace rotortrim::worker
