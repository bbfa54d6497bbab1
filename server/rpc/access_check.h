// trimd's check of the access token (proto/access_token.h) at the start of
// every TrimCoordinator RPC, workers' streams included. With an empty token
// (trimd without --token-file) every caller is admitted.
#pragma once

#include <grpcpp/grpcpp.h>

#include <string>

namespace rotortrim::server {

class AccessCheck {
 public:
  explicit AccessCheck(std::string token = "") : token_(std::move(token)) {}
  bool enabled() const { return !token_.empty(); }
  // OK, or UNAUTHENTICATED saying whether the token was missing or wrong.
  grpc::Status Check(const grpc::ServerContextBase& ctx) const;

 private:
  std::string token_;
};

}  // namespace rotortrim::server
