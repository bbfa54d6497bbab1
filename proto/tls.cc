#include "proto/tls.h"

#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "proto/access_token.h"

namespace rotortrim {
namespace {

absl::StatusOr<std::string> ReadPem(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(what, " ", path, ": cannot read"));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  if (text.find("-----BEGIN ") == std::string::npos) {
    return absl::InvalidArgumentError(absl::StrCat(what, " ", path, ": not a PEM file"));
  }
  return text;
}

}  // namespace

absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> ClientCredentials(
    const std::string& ca_file, const std::string& cert_file, const std::string& key_file) {
  if (cert_file.empty() != key_file.empty()) {
    return absl::InvalidArgumentError(
        "--tls-client-cert and --tls-client-key: give both or neither");
  }
  if (ca_file.empty()) {
    if (!cert_file.empty()) {
      return absl::InvalidArgumentError(
          "--tls-client-cert: a client certificate needs TLS: give --tls-ca too");
    }
    return grpc::InsecureChannelCredentials();
  }
  absl::StatusOr<std::string> roots = ReadPem(ca_file, "TLS CA file");
  if (!roots.ok()) return roots.status();
  grpc::SslCredentialsOptions o;
  o.pem_root_certs = *roots;
  if (!cert_file.empty()) {
    if (absl::Status s = CheckOwnerOnly(key_file, "TLS client key file"); !s.ok()) return s;
    absl::StatusOr<std::string> cert = ReadPem(cert_file, "TLS client certificate file");
    if (!cert.ok()) return cert.status();
    absl::StatusOr<std::string> key = ReadPem(key_file, "TLS client key file");
    if (!key.ok()) return key.status();
    o.pem_cert_chain = *cert;
    o.pem_private_key = *key;
  }
  return grpc::SslCredentials(o);
}

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> ServerCredentials(
    const std::string& cert_file, const std::string& key_file, const std::string& client_ca_file) {
  if (cert_file.empty() && key_file.empty()) {
    if (!client_ca_file.empty()) {
      return absl::InvalidArgumentError(
          "--tls-client-ca: client certificates need TLS: give --tls-cert and --tls-key too");
    }
    return grpc::InsecureServerCredentials();
  }
  if (cert_file.empty() || key_file.empty()) {
    return absl::InvalidArgumentError("--tls-cert and --tls-key: give both or neither");
  }
  if (absl::Status s = CheckOwnerOnly(key_file, "TLS key file"); !s.ok()) return s;
  absl::StatusOr<std::string> cert = ReadPem(cert_file, "TLS certificate file");
  if (!cert.ok()) return cert.status();
  absl::StatusOr<std::string> key = ReadPem(key_file, "TLS key file");
  if (!key.ok()) return key.status();
  grpc::SslServerCredentialsOptions o(client_ca_file.empty()
                                          ? GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE
                                          : GRPC_SSL_REQUEST_CLIENT_CERTIFICATE_AND_VERIFY);
  o.pem_key_cert_pairs.push_back({*key, *cert});
  if (!client_ca_file.empty()) {
    absl::StatusOr<std::string> roots = ReadPem(client_ca_file, "TLS client CA file");
    if (!roots.ok()) return roots.status();
    o.pem_root_certs = *roots;
  }
  return grpc::SslServerCredentials(o);
}

}  // namespace rotortrim
