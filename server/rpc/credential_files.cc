#include "server/rpc/credential_files.h"

#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <system_error>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "proto/access_token.h"

namespace rotortrim::server {
namespace {

constexpr std::string_view kSuffix = ".token";

// The token files `path` names: itself, or a directory's `*.token` files in
// name order (a directory is read once, at start).
absl::StatusOr<std::vector<std::string>> TokenFilesOf(const std::string& path) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return std::vector<std::string>{path};
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(path, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > kSuffix.size() && name.ends_with(kSuffix)) files.push_back(entry.path());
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
    absl::StatusOr<std::string> token = ReadTokenFile(file);
    if (!token.ok()) {
      return absl::Status(token.status().code(),
                          absl::StrCat(flag, ": ", token.status().message()));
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
