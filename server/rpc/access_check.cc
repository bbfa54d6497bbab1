#include "server/rpc/access_check.h"

#include "proto/access_token.h"

namespace rotortrim::server {

grpc::Status AccessCheck::Check(const grpc::ServerContextBase& ctx) const {
  if (!enabled()) return grpc::Status::OK;
  const auto& metadata = ctx.client_metadata();
  const auto it = metadata.find(kAuthorizationKey);
  if (it == metadata.end()) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                        "trimd requires an access token: give the client or worker "
                        "--token-file FILE or ROTORTRIM_TOKEN_FILE=FILE (the file trimd was "
                        "started with)");
  }
  const std::string got(it->second.data(), it->second.size());
  if (!TokensEqual(got, BearerValue(token_))) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                        "trimd refused the access token: it is not the one in trimd's "
                        "--token-file");
  }
  return grpc::Status::OK;
}

}  // namespace rotortrim::server
