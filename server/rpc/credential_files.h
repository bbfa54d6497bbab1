// trimd's token credentials from its token-file flags (docs/deployment.md,
// "Roles"): each flag may be given several times, and each value is a token
// file or a directory whose `*.token` files are each one credential. A
// credential is named after its file without ".token" (alice.token ->
// alice); the shared --token-file is named "shared".
#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/rpc/access_check.h"

namespace rotortrim::server {

struct CredentialFiles {
  std::string shared;  // --token-file: every role
  std::vector<std::string> client, worker, admin;
};

// Every credential the files name, in flag order. Errors start with the
// flag and name the file: an unreadable or unsafe token file
// (ReadTokenFile), a directory without token files, two credentials of one
// name, or one token in two files.
absl::StatusOr<std::vector<Credential>> LoadCredentials(const CredentialFiles& files);

}  // namespace rotortrim::server
