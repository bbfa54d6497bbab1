#include "proto/channel_security.h"

#include "absl/strings/str_cat.h"
#include "proto/access_token.h"
#include "proto/tls.h"

namespace rotortrim {

absl::StatusOr<ChannelSecurity> LoadChannelSecurity(const ChannelSecurityFlags& flags) {
  ChannelSecurity out;
  if (!flags.token_file.empty()) {
    absl::StatusOr<std::string> token = ReadTokenFile(flags.token_file);
    if (!token.ok()) {
      return absl::Status(token.status().code(),
                          absl::StrCat("--token-file: ", token.status().message()));
    }
    out.token = *token;
  }
  if (!flags.tls_ca.empty()) {
    absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> c = ClientCredentials(flags.tls_ca);
    if (!c.ok()) {
      return absl::Status(c.status().code(), absl::StrCat("--tls-ca: ", c.status().message()));
    }
    out.credentials = *c;
  }
  return out;
}

}  // namespace rotortrim
