// How a client or a worker secures its channel to trimd: the access token
// (proto/access_token.h) and TLS (proto/tls.h), from --token-file and
// --tls-ca, or ROTORTRIM_TOKEN_FILE and ROTORTRIM_TLS_CA when not given.
#pragma once

#include <grpcpp/security/credentials.h>

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <memory>
#include <string>

#include "absl/status/statusor.h"

namespace rotortrim {

struct ChannelSecurityFlags {
  std::string token_file;       // empty: no token
  std::string tls_ca;           // empty: plain text
  std::string tls_client_cert;  // with tls_client_key: a client certificate; empty: none
  std::string tls_client_key;
};

struct ChannelSecurity {
  std::string token;                                      // empty: none
  std::shared_ptr<grpc::ChannelCredentials> credentials;  // null: plain text
};

// Adds --token-file, --tls-ca, --tls-client-cert and --tls-client-key to
// `app`, their defaults from the environment.
inline void AddChannelSecurityFlags(CLI::App& app, ChannelSecurityFlags* flags) {
  if (const char* env = std::getenv("ROTORTRIM_TOKEN_FILE"); env && *env) flags->token_file = env;
  if (const char* env = std::getenv("ROTORTRIM_TLS_CA"); env && *env) flags->tls_ca = env;
  if (const char* env = std::getenv("ROTORTRIM_TLS_CLIENT_CERT"); env && *env) {
    flags->tls_client_cert = env;
  }
  if (const char* env = std::getenv("ROTORTRIM_TLS_CLIENT_KEY"); env && *env) {
    flags->tls_client_key = env;
  }
  app.add_option("--tls-client-cert", flags->tls_client_cert,
                 "present this PEM client certificate, a credential of a trimd started with "
                 "--tls-client-ca (with --tls-client-key; env ROTORTRIM_TLS_CLIENT_CERT)");
  app.add_option("--tls-client-key", flags->tls_client_key,
                 "PEM private key of --tls-client-cert, mode 600 (env ROTORTRIM_TLS_CLIENT_KEY)");
  app.add_option("--token-file", flags->token_file,
                 "access token of a trimd started with --token-file (env ROTORTRIM_TOKEN_FILE)");
  app.add_option("--tls-ca", flags->tls_ca,
                 "connect with TLS, trusting these PEM CA certificates (env ROTORTRIM_TLS_CA)");
}

// Reads the files the flags name. Errors start with the flag
// ("--token-file: token file F: ...").
absl::StatusOr<ChannelSecurity> LoadChannelSecurity(const ChannelSecurityFlags& flags);

}  // namespace rotortrim
