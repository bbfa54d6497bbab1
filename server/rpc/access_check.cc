#include "server/rpc/access_check.h"

#include <grpc/grpc_security_constants.h>
#include <openssl/bio.h>
#include <openssl/objects.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <memory>
#include <optional>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "core/names.h"
#include "proto/access_token.h"

namespace rotortrim::server {

AccessCheck::AccessCheck(const std::string& shared_token) {
  if (!shared_token.empty()) {
    credentials_.push_back({"shared", shared_token, kEveryRole, ""});
  }
}

std::string RoleNames(unsigned roles) {
  std::string out;
  for (auto [bit, name] :
       {std::pair{kClientRole, "client"}, {kWorkerRole, "worker"}, {kAdminRole, "admin"}}) {
    if (roles & bit) absl::StrAppend(&out, out.empty() ? "" : " or ", name);
  }
  return out;
}

std::string Principal::Describe() const {
  const unsigned shown = (roles & kAdminRole) ? kAdminRole : roles;  // an admin is a client too
  return absl::StrCat("the ", RoleNames(shown), " credential '", name, "'");
}

namespace {

// Each value of `nid` in the subject `name`, as UTF-8; nullopt if one
// cannot be decoded.
std::optional<std::vector<std::string>> SubjectEntries(X509_NAME* name, int nid) {
  std::vector<std::string> out;
  for (int i = X509_NAME_get_index_by_NID(name, nid, -1); i >= 0;
       i = X509_NAME_get_index_by_NID(name, nid, i)) {
    ASN1_STRING* data = X509_NAME_ENTRY_get_data(X509_NAME_get_entry(name, i));
    unsigned char* utf8 = nullptr;
    const int n = ASN1_STRING_to_UTF8(&utf8, data);
    if (n < 0) return std::nullopt;
    out.emplace_back(reinterpret_cast<const char*>(utf8), static_cast<size_t>(n));
    OPENSSL_free(utf8);
  }
  return out;
}

}  // namespace

absl::StatusOr<Principal> CertificatePrincipal(const std::string& pem) {
  std::unique_ptr<BIO, decltype(&BIO_free)> bio(
      BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())), BIO_free);
  if (!bio) return absl::ResourceExhaustedError("client certificate: out of memory");
  std::unique_ptr<X509, decltype(&X509_free)> cert(
      PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr), X509_free);
  if (!cert) return absl::InvalidArgumentError("client certificate: not a PEM certificate");
  X509_NAME* subject = X509_get_subject_name(cert.get());
  const std::optional<std::vector<std::string>> cn = SubjectEntries(subject, NID_commonName);
  const std::optional<std::vector<std::string>> ous =
      SubjectEntries(subject, NID_organizationalUnitName);
  if (!cn || !ous) {
    return absl::InvalidArgumentError("client certificate: a subject entry cannot be decoded");
  }
  if (cn->size() != 1 || cn->front().empty()) {
    return absl::InvalidArgumentError(
        "client certificate: its subject must have one common name (CN), the credential's name");
  }
  if (!core::IsCredentialName(cn->front())) {
    return absl::InvalidArgumentError(
        absl::StrCat("client certificate CN=", absl::CHexEscape(cn->front()), ": the name ",
                     core::kCredentialNameRule));
  }
  Principal p{cn->front(), 0};
  for (const std::string& ou : *ous) {
    if (ou == "client") p.roles |= kClientRole;
    if (ou == "worker") p.roles |= kWorkerRole;
    if (ou == "admin") p.roles |= kAdminRole | kClientRole;
  }
  if (p.roles == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("client certificate CN=", p.name,
                     " names no role: its subject needs OU=client, OU=worker or OU=admin"));
  }
  return p;
}

unsigned AccessCheck::RolesFor(Rpc rpc) {
  switch (rpc) {
    case Rpc::kSubmitTrim:
    case Rpc::kGetTrim:
    case Rpc::kWatchTrim:
    case Rpc::kCancelTrim:
    case Rpc::kListTrims:
    case Rpc::kQueryEvaluations:
    case Rpc::kListWorkers:
      return kClientRole | kAdminRole;
    case Rpc::kInvalidateEvaluations:
      return kAdminRole;
    case Rpc::kWorkerSession:
      return kWorkerRole;
  }
  return 0;
}

const char* AccessCheck::Name(Rpc rpc) {
  switch (rpc) {
    case Rpc::kSubmitTrim:
      return "SubmitTrim";
    case Rpc::kGetTrim:
      return "GetTrim";
    case Rpc::kWatchTrim:
      return "WatchTrim";
    case Rpc::kCancelTrim:
      return "CancelTrim";
    case Rpc::kListTrims:
      return "ListTrims";
    case Rpc::kQueryEvaluations:
      return "QueryEvaluations";
    case Rpc::kListWorkers:
      return "ListWorkers";
    case Rpc::kInvalidateEvaluations:
      return "InvalidateEvaluations";
    case Rpc::kWorkerSession:
      return "WorkerSession";
  }
  return "?";
}

grpc::Status AccessCheck::Check(const grpc::ServerContextBase& ctx, Rpc rpc, Principal* who) const {
  Principal caller;  // without access control: anyone, every role
  if (enabled()) {
    const auto& metadata = ctx.client_metadata();
    const auto it = metadata.find(kAuthorizationKey);
    if (it != metadata.end() && !credentials_.empty()) {
      const std::string got(it->second.data(), it->second.size());
      const Credential* match = nullptr;
      for (const Credential& c : credentials_) {  // all of them: no early exit
        if (TokensEqual(got, BearerValue(c.token)) && match == nullptr) match = &c;
      }
      if (match == nullptr) {
        return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                            "trimd refused the access token: it is none of trimd's token files'");
      }
      caller = {match->name, match->roles};
    } else {
      // A verified client certificate (gRPC checked it against the client CA).
      std::string pem;
      if (client_certificates_ && ctx.auth_context() != nullptr) {
        const auto certs = ctx.auth_context()->FindPropertyValues(GRPC_X509_PEM_CERT_PROPERTY_NAME);
        if (!certs.empty()) pem.assign(certs.front().data(), certs.front().size());
      }
      if (pem.empty()) {
        return grpc::Status(
            grpc::StatusCode::UNAUTHENTICATED,
            absl::StrCat("trimd requires an access token",
                         client_certificates_ ? " or a client certificate" : "",
                         ": give the client or worker --token-file FILE or "
                         "ROTORTRIM_TOKEN_FILE=FILE (a token file of trimd's, for this role)",
                         client_certificates_
                             ? ", or --tls-client-cert/--tls-client-key (a certificate signed "
                               "by trimd's --tls-client-ca)"
                             : ""));
      }
      absl::StatusOr<Principal> p = CertificatePrincipal(pem);
      if (!p.ok()) {
        return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                            absl::StrCat("trimd refused the ", p.status().message()));
      }
      // One namespace: a certificate cannot take a token credential's name
      // (its jobs, its workers' dispatches).
      for (const Credential& c : credentials_) {
        if (c.name == p->name) {
          return grpc::Status(
              grpc::StatusCode::UNAUTHENTICATED,
              absl::StrCat("trimd refused the client certificate CN=", p->name,
                           ": a token file of trimd's has that name; certificates and token "
                           "files name different credentials"));
        }
      }
      caller = std::move(*p);
    }
    if ((caller.roles & RolesFor(rpc)) == 0) {
      return grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                          absl::StrCat("trimd: ", caller.Describe(), " may not call ", Name(rpc),
                                       " (it needs a ", RoleNames(RolesFor(rpc)), " credential)"));
    }
  }
  if (who != nullptr) *who = std::move(caller);
  return grpc::Status::OK;
}

}  // namespace rotortrim::server
