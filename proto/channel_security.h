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
  std::string token_file;  // empty: no token
  std::string tls_ca;      // empty: plain text
};

struct ChannelSecurity {
  std::string token;                                      // empty: none
  std::shared_ptr<grpc::ChannelCredentials> credentials;  // null: plain text
};

// Adds --token-file and --tls-ca to `app`, their defaults from the
// environment.
inline void AddChannelSecurityFlags(CLI::App& app, ChannelSecurityFlags* flags) {
  if (const char* env = std::getenv("ROTORTRIM_TOKEN_FILE"); env && *env) flags->token_file = env;
  if (const char* env = std::getenv("ROTORTRIM_TLS_CA"); env && *env) flags->tls_ca = env;
  app.add_option("--token-file", flags->token_file,
                 "access token of a trimd started with --token-file (env ROTORTRIM_TOKEN_FILE)");
  app.add_option("--tls-ca", flags->tls_ca,
                 "connect with TLS, trusting these PEM CA certificates (env ROTORTRIM_TLS_CA)");
}

// Reads the files the flags name. Errors start with the flag
// ("--token-file: token file F: ...").
absl::StatusOr<ChannelSecurity> LoadChannelSecurity(const ChannelSecurityFlags& flags);

}  // namespace rotortrim
