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
// plain-text ones when `ca_file` is empty.
absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> ClientCredentials(
    const std::string& ca_file);

// TLS server credentials from PEM files (the key readable by its owner
// only), or plain-text ones when both are empty. Errors name the file.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> ServerCredentials(
    const std::string& cert_file, const std::string& key_file);

}  // namespace rotortrim
