// TLS for the channels to trimd (docs/deployment.md, "TLS"): trimd serves
// with a certificate and key (--tls-cert, --tls-key); clients and workers
// verify it against CA certificates (--tls-ca, ROTORTRIM_TLS_CA), and the
// certificate must name the host they dial (a subjectAltName DNS or IP
// entry). Without these, channels are plain text.
#pragma once

#include <grpcpp/security/credentials.h>
#include <grpcpp/security/server_credentials.h>

#include <memory>
#include <string>

#include "absl/status/statusor.h"

namespace rotortrim {

// TLS channel credentials trusting the PEM certificates in `ca_file`, or
// plain-text ones when `ca_file` is empty. With `cert_file` and `key_file`
// (both or neither; the key readable by its owner only) the channel
// presents that client certificate, which a trimd started with
// --tls-client-ca takes as a credential (docs/deployment.md, "Client
// certificates").
absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> ClientCredentials(
    const std::string& ca_file, const std::string& cert_file = "",
    const std::string& key_file = "");

// TLS server credentials from PEM files (the key readable by its owner
// only), or plain-text ones when both are empty. With `client_ca_file`,
// clients are asked for a certificate, and one they present must be signed
// by those CA certificates (a client without one may still give a token).
// Errors name the file.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> ServerCredentials(
    const std::string& cert_file, const std::string& key_file,
    const std::string& client_ca_file = "");

}  // namespace rotortrim
