#include "server/rpc/credential_files.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <system_error>
#include <tuple>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "core/names.h"
#include "proto/access_token.h"

namespace rotortrim::server {
namespace {

constexpr std::string_view kSuffix = ".token";

// The token files `path` names: itself, or a directory's `*.token` files in
// name order (a directory is read once, at start). The directory must be
// this user's and writable by nobody else, and its token files regular
// files, not links: whoever can add a file to it could add a credential.
absl::StatusOr<std::vector<std::string>> TokenFilesOf(const std::string& path) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return std::vector<std::string>{path};
  if (st.st_uid != geteuid()) {
    return absl::PermissionDeniedError(absl::StrCat("token directory ", path, ": owned by uid ",
                                                    st.st_uid, ", not by this user (uid ",
                                                    geteuid(), ")"));
  }
  if (st.st_mode & (S_IWGRP | S_IWOTH)) {
    return absl::PermissionDeniedError(absl::StrCat(
        "token directory ", path, ": writable by group or others (chmod go-w ", path, ")"));
  }
  std::vector<std::string> files;
  std::error_code ec;
  std::filesystem::directory_iterator it(path, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= kSuffix.size() || !name.ends_with(kSuffix)) continue;
    struct stat entry;
    if (lstat(it->path().c_str(), &entry) != 0 || !S_ISREG(entry.st_mode)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "token directory ", path, ": ", name, " is not a regular file (a link or another kind)"));
    }
    files.push_back(it->path());
  }
  if (ec) {
    return absl::PermissionDeniedError(
        absl::StrCat("token directory ", path, ": cannot list: ", ec.message()));
  }
  if (files.empty()) {
    return absl::NotFoundError(
        absl::StrCat("token directory ", path, ": holds no NAME.token file"));
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string NameOf(const std::string& file) {
  std::string name = std::filesystem::path(file).filename().string();
  if (name.size() > kSuffix.size() && name.ends_with(kSuffix)) {
    name.resize(name.size() - kSuffix.size());
  }
  return name;
}

}  // namespace

absl::StatusOr<std::vector<Credential>> LoadCredentials(const CredentialFiles& files) {
  std::vector<Credential> out;
  std::vector<std::string> flags;  // the flag of each credential in `out`
  auto add = [&](const char* flag, const std::string& file, std::string name,
                 unsigned roles) -> absl::Status {
    if (!core::IsCredentialName(name)) {
      return absl::InvalidArgumentError(absl::StrCat(flag, ": ", file, ": the credential's name '",
                                                     absl::CHexEscape(name), "' ",
                                                     core::kCredentialNameRule));
    }
    absl::StatusOr<std::string> token = ReadTokenFile(file);
    if (!token.ok()) {
      return absl::Status(token.status().code(),
                          absl::StrCat(flag, ": ", token.status().message()));
    }
    if (token->rfind("-----BEGIN", 0) == 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(flag, ": ", file, " is a PEM file (a key or certificate), not a token"));
    }
    for (size_t i = 0; i < out.size(); ++i) {
      if (TokensEqual(out[i].token, *token)) {
        return absl::InvalidArgumentError(
            absl::StrCat(flag, ": ", file, " holds the same token as ", out[i].file, " (", flags[i],
                         "): each credential needs a token of its own"));
      }
      if (out[i].name == name) {
        return absl::InvalidArgumentError(
            absl::StrCat(flag, ": ", file, " names the credential '", name, "' as ", out[i].file,
                         " (", flags[i], ") does: name each token file after whom it identifies"));
      }
    }
    out.push_back({std::move(name), *token, roles, file});
    flags.push_back(flag);
    return absl::OkStatus();
  };
  if (!files.shared.empty()) {
    if (absl::Status s = add("--token-file", files.shared, "shared", kEveryRole); !s.ok()) return s;
  }
  for (const auto& [flag, paths, roles] :
       {std::tuple{"--client-token-file", &files.client, unsigned{kClientRole}},
        {"--worker-token-file", &files.worker, unsigned{kWorkerRole}},
        {"--admin-token-file", &files.admin, kClientRole | kAdminRole}}) {
    for (const std::string& path : *paths) {
      absl::StatusOr<std::vector<std::string>> each = TokenFilesOf(path);
      if (!each.ok()) {
        return absl::Status(each.status().code(),
                            absl::StrCat(flag, ": ", each.status().message()));
      }
      for (const std::string& file : *each) {
        if (absl::Status s = add(flag, file, NameOf(file), roles); !s.ok()) return s;
      }
    }
  }
  return out;
}

}  // namespace rotortrim::server
