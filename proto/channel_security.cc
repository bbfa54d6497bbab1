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
  if (!flags.tls_ca.empty() || !flags.tls_client_cert.empty() || !flags.tls_client_key.empty()) {
    absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> c =
        ClientCredentials(flags.tls_ca, flags.tls_client_cert, flags.tls_client_key);
    if (!c.ok()) {
      const bool about_ca = c.status().message().find("TLS CA file") != std::string::npos;
      return absl::Status(c.status().code(), about_ca
                                                 ? absl::StrCat("--tls-ca: ", c.status().message())
                                                 : std::string(c.status().message()));
    }
    out.credentials = *c;
  }
  return out;
}

}  // namespace rotortrim
