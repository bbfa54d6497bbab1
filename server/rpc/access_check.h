// trimd's access control: which credential may call which RPC
// (docs/deployment.md, "Roles"). A credential is an access token
// (proto/access_token.h) or a TLS client certificate, and grants roles: a
// client may submit, watch, cancel and query its own jobs and list workers;
// a worker may only open a WorkerSession; an admin may do what a client
// does, on every job, and invalidate stored evaluations. The shared token of
// `trimd --token-file` grants every role. Without credentials (no token
// files, no client CA) every caller is admitted, with every role.
#pragma once

#include <grpcpp/grpcpp.h>

#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace rotortrim::server {

enum Role : unsigned { kClientRole = 1, kWorkerRole = 2, kAdminRole = 4 };
inline constexpr unsigned kEveryRole = kClientRole | kWorkerRole | kAdminRole;

// "client", "worker or admin", ...
std::string RoleNames(unsigned roles);

// The TrimCoordinator RPCs, each with the roles that may call it (RolesFor).
enum class Rpc {
  kSubmitTrim,
  kGetTrim,
  kWatchTrim,
  kCancelTrim,
  kListTrims,
  kQueryEvaluations,
  kListWorkers,
  kInvalidateEvaluations,
  kWorkerSession,
};

// A token credential: one token file of trimd's.
struct Credential {
  std::string name;  // the file's name without ".token"; "shared" for --token-file
  std::string token;
  unsigned roles = 0;  // Role bits
  std::string file;    // where it was read (for messages)
};

// Who made a call: the credential it presented.
struct Principal {
  std::string name;  // the token's or the certificate's (its CN); "" without access control
  unsigned roles = kEveryRole;
  // An admin (or any caller when trimd checks no credentials) acts on
  // every job; a client only on those it submitted.
  bool ActsOnEveryJob() const { return (roles & kAdminRole) != 0; }
  // "the client credential 'alice'" (for messages).
  std::string Describe() const;
};

// The name and roles a TLS client certificate (PEM) grants: its subject's
// common name (CN), and each organizational unit (OU) that names a role
// (client, worker, admin). InvalidArgument when it has no CN or no role.
absl::StatusOr<Principal> CertificatePrincipal(const std::string& pem);

class AccessCheck {
 public:
  AccessCheck() = default;
  // One shared token for every role (empty: no check).
  explicit AccessCheck(const std::string& shared_token);
  // `client_certificates`: trimd verifies TLS client certificates
  // (--tls-client-ca), which are credentials too.
  explicit AccessCheck(std::vector<Credential> credentials, bool client_certificates = false)
      : credentials_(std::move(credentials)), client_certificates_(client_certificates) {}
  bool enabled() const { return !credentials_.empty() || client_certificates_; }
  // OK, with the caller in `who` (if given); UNAUTHENTICATED when the call
  // carries neither a known token nor a certificate that names a role;
  // PERMISSION_DENIED when its credential's roles may not call `rpc`. A
  // token, when sent, decides; otherwise the certificate. Every token
  // credential is compared, in constant time, whatever matches.
  grpc::Status Check(const grpc::ServerContextBase& ctx, Rpc rpc, Principal* who = nullptr) const;

  static unsigned RolesFor(Rpc rpc);
  static const char* Name(Rpc rpc);

 private:
  std::vector<Credential> credentials_;
  bool client_certificates_ = false;
};

}  // namespace rotortrim::server
