#include "client/trimd_client.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <iostream>
#include <optional>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "client/commands.h"
#include "client/format.h"
#include "client/watch_progress.h"
#include "proto/access_token.h"
#include "proto/convert/wire.h"

namespace rotortrim::client {

namespace {

struct ChannelSecurity {
  std::string token;
  std::shared_ptr<grpc::ChannelCredentials> credentials;
};

ChannelSecurity& Security() {
  static ChannelSecurity security;
  return security;
}

// Adds the authorization metadata to every call of a channel.
class TokenInterceptor final : public grpc::experimental::Interceptor {
 public:
  explicit TokenInterceptor(std::string value) : value_(std::move(value)) {}
  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      methods->GetSendInitialMetadata()->insert({kAuthorizationKey, value_});
    }
    methods->Proceed();
  }

 private:
  std::string value_;
};

class TokenInterceptorFactory final : public grpc::experimental::ClientInterceptorFactoryInterface {
 public:
  explicit TokenInterceptorFactory(std::string value) : value_(std::move(value)) {}
  grpc::experimental::Interceptor* CreateClientInterceptor(
      grpc::experimental::ClientRpcInfo*) override {
    return new TokenInterceptor(value_);
  }

 private:
  std::string value_;
};

}  // namespace

void SetChannelSecurity(const std::string& token,
                        std::shared_ptr<grpc::ChannelCredentials> credentials) {
  Security() = {token, std::move(credentials)};
}

std::unique_ptr<v1::TrimCoordinator::Stub> Connect(const std::string& server, bool private_trimd) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(256 << 20);
  const ChannelSecurity& security = Security();
  std::shared_ptr<grpc::ChannelCredentials> credentials = private_trimd || !security.credentials
                                                              ? grpc::InsecureChannelCredentials()
                                                              : security.credentials;
  if (private_trimd || security.token.empty()) {
    return v1::TrimCoordinator::NewStub(grpc::CreateCustomChannel(server, credentials, args));
  }
  std::vector<std::unique_ptr<grpc::experimental::ClientInterceptorFactoryInterface>> factories;
  factories.push_back(std::make_unique<TokenInterceptorFactory>(BearerValue(security.token)));
  return v1::TrimCoordinator::NewStub(grpc::experimental::CreateCustomChannelWithInterceptors(
      server, credentials, args, std::move(factories)));
}

void SetDeadline(grpc::ClientContext& ctx, int seconds) {
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(seconds));
}

int RpcError(const std::string& server, const grpc::Status& s) {
  switch (s.error_code()) {
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      std::cerr << "trimctl: cannot reach trimd at " << server << ": " << s.error_message();
      // The symptoms of a plain-text client of a TLS trimd, and the reverse.
      if (!Security().credentials && s.error_message().find("Socket closed") != std::string::npos) {
        std::cerr << " (if trimd serves TLS, give --tls-ca or ROTORTRIM_TLS_CA)";
      } else if (Security().credentials &&
                 (s.error_message().find("andshake") != std::string::npos ||
                  s.error_message().find("SSL") != std::string::npos)) {
        std::cerr << " (TLS failed: does trimd serve TLS, with a certificate that --tls-ca "
                     "trusts and that names this host?)";
      }
      std::cerr << "\n";
      return kUnreachable;
    case grpc::StatusCode::UNAUTHENTICATED:
    case grpc::StatusCode::PERMISSION_DENIED:  // this credential may not do it
      std::cerr << "trimctl: " << server << ": " << s.error_message() << "\n";
      return kBadInput;
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::NOT_FOUND:
    case grpc::StatusCode::FAILED_PRECONDITION:
      std::cerr << "trimctl: " << s.error_message() << "\n";
      return kBadInput;
    default:
      std::cerr << "trimctl: trimd error (" << s.error_code() << "): " << s.error_message() << "\n";
      return kNotConverged;
  }
}

int StatusExit(v1::JobStatus s) { return s == v1::JOB_STATUS_CONVERGED ? kOk : kNotConverged; }

bool BadFormat(const std::string& format, std::initializer_list<const char*> allowed) {
  for (const char* a : allowed) {
    if (format == a) return false;
  }
  std::cerr << "trimctl: --format " << format << ": unknown format\n";
  return true;
}

void FollowCancel::Cancel(const std::string& reason) {
  std::lock_guard<std::mutex> lock(mu_);
  if (cancelled_) return;
  cancelled_ = true;
  reason_ = reason;
  if (ctx_ != nullptr) ctx_->TryCancel();
}

bool FollowCancel::cancelled() {
  std::lock_guard<std::mutex> lock(mu_);
  return cancelled_;
}

std::string FollowCancel::reason() {
  std::lock_guard<std::mutex> lock(mu_);
  return reason_;
}

void FollowCancel::Attach(grpc::ClientContext* ctx) {
  std::lock_guard<std::mutex> lock(mu_);
  ctx_ = ctx;
  if (cancelled_) ctx_->TryCancel();
}

void FollowCancel::Detach() {
  std::lock_guard<std::mutex> lock(mu_);
  ctx_ = nullptr;
}

namespace {

int64_t NowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The mean compute time of the evaluations trimd has stored for each model
// of `request`'s layers (computed ones, not reuses; the first 200 of each).
void SeedComputeTimes(v1::TrimCoordinator::Stub& stub, const v1::TrimRequest& request,
                      WatchProgress* progress) {
  std::set<std::string> models;
  for (const v1::Layer& l : request.layers()) models.insert(l.model());
  for (const std::string& model : models) {
    grpc::ClientContext ctx;
    SetDeadline(ctx, 10);
    v1::QueryEvaluationsRequest req;
    req.set_model(model);
    req.set_status(v1::EVALUATION_STATUS_DONE);
    req.set_page_size(200);
    v1::QueryEvaluationsResponse resp;
    if (!stub.QueryEvaluations(&ctx, req, &resp).ok()) continue;  // no estimate, no harm
    double sum = 0;
    int n = 0;
    for (const v1::Evaluation& e : resp.evaluations()) {
      if (e.cache_hit() || e.compute_seconds() <= 0) continue;
      sum += e.compute_seconds();
      ++n;
    }
    if (n > 0) progress->StoredComputeTime(model, sum / n, n);
  }
}

// Redraws a terminal's progress bar twice a second while `draw` says there
// is one, so that it moves while a long evaluation runs.
class BarTicker {
 public:
  BarTicker(std::mutex* mu, std::function<void()> draw) : mu_(mu), draw_(std::move(draw)) {
    thread_ = std::thread([this] {
      std::unique_lock<std::mutex> lock(*mu_);
      while (!stop_) {
        cv_.wait_for(lock, std::chrono::milliseconds(500));
        if (!stop_) draw_();
      }
    });
  }
  ~BarTicker() {
    {
      std::lock_guard<std::mutex> lock(*mu_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }

 private:
  std::mutex* mu_;
  std::function<void()> draw_;
  std::condition_variable_any cv_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace

int Follow(v1::TrimCoordinator::Stub& stub, const std::string& server, const std::string& id,
           bool quiet, v1::Job* final_job, const std::string& prefix, FollowCancel* cancel,
           bool json) {
  grpc::ClientContext ctx;
  v1::WatchTrimRequest req;
  req.set_job_id(id);
  if (cancel != nullptr) cancel->Attach(&ctx);
  struct Detach {
    FollowCancel* c;
    ~Detach() {
      if (c != nullptr) c->Detach();
    }
  } detach{cancel};
  auto reader = stub.WatchTrim(&ctx, req);
  v1::JobEvent e;
  v1::TrimRequest request;
  const bool tty = prefix.empty() && !json && isatty(STDERR_FILENO);
  // The progress, the bar and stderr, shared with the ticker.
  std::mutex mu;
  WatchProgress progress;
  bool bar_shown = false;
  bool finished = false;
  auto clear_bar = [&] {
    if (bar_shown) std::cerr << "\r\033[K";
    bar_shown = false;
  };
  auto draw_bar = [&] {
    if (!bar_shown) return;
    std::cerr << "\r\033[K" << progress.BarLine(NowUs()) << std::flush;
  };
  std::optional<BarTicker> ticker;
  if (tty && !quiet) ticker.emplace(&mu, draw_bar);
  while (reader->Read(&e)) {
    std::lock_guard<std::mutex> lock(mu);
    const int64_t now = NowUs();
    switch (e.kind()) {
      case v1::JobEvent::KIND_SNAPSHOT:
        request = e.job().request();
        *final_job = e.job();
        progress.Snapshot(e.job(), now);
        if (!quiet && prefix.empty()) SeedComputeTimes(stub, request, &progress);
        if (!quiet && prefix.empty() && !json) {
          std::cerr << "job " << id << " (" << request.case_().name()
                    << "): " << convert::JobStatusName(e.job().status()) << "\n";
        }
        break;
      case v1::JobEvent::KIND_JOB_FINISHED:
        *final_job = e.job();
        finished = true;
        break;
      default:
        break;
    }
    progress.Event(e, now);
    if (quiet) continue;
    const std::string line = EventLine(e, request);
    if (json) {
      std::cout << progress.Json(e, line, now).dump() << "\n" << std::flush;
    } else if (!line.empty() && !prefix.empty()) {
      if (e.kind() == v1::JobEvent::KIND_JOB_FINISHED) continue;  // the caller says how it ended
      std::string out;
      for (const absl::string_view l : absl::StrSplit(line, '\n')) {
        absl::StrAppend(&out, prefix, l, "\n");
      }
      std::cerr << out;
    } else if (!line.empty()) {
      clear_bar();
      const bool timed = e.kind() == v1::JobEvent::KIND_ITERATION_FINISHED ||
                         e.kind() == v1::JobEvent::KIND_JOB_FINISHED;
      std::cerr << line << (timed ? progress.ElapsedSuffix(now) : "") << "\n";
    } else if (tty && (e.kind() == v1::JobEvent::KIND_EVALUATION_DISPATCHED ||
                       e.kind() == v1::JobEvent::KIND_EVALUATION_FINISHED)) {
      bar_shown = true;
      draw_bar();
    }
  }
  ticker.reset();
  clear_bar();
  const grpc::Status s = reader->Finish();
  if (cancel != nullptr && cancel->cancelled() && !finished) return kNotConverged;
  if (!s.ok()) return RpcError(server, s);
  if (!finished) {
    std::cerr << "trimctl: watch ended before the job finished\n";
    return kNotConverged;
  }
  // The finished event carries no history; fetch the full record.
  grpc::ClientContext gctx;
  SetDeadline(gctx);
  v1::GetTrimRequest g;
  g.set_job_id(id);
  v1::Job full;
  if (stub.GetTrim(&gctx, g, &full).ok()) *final_job = std::move(full);
  return StatusExit(final_job->status());
}

}  // namespace rotortrim::client
