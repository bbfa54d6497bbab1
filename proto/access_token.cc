#include "proto/access_token.h"

#include <sys/stat.h>

#include <fstream>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace rotortrim {

absl::Status CheckOwnerOnly(const std::string& path, const std::string& what) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    return absl::NotFoundError(absl::StrCat(what, " ", path, ": no such file"));
  }
  if ((st.st_mode & 077) != 0) {
    return absl::PermissionDeniedError(
        absl::StrFormat("%s %s: mode %04o lets group or others read or change it "
                        "(chmod 600 %s)",
                        what, path, st.st_mode & 07777, path));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> ReadTokenFile(const std::string& path) {
  if (absl::Status s = CheckOwnerOnly(path, "token file"); !s.ok()) return s;
  std::ifstream in(path);
  if (!in) return absl::PermissionDeniedError(absl::StrCat("token file ", path, ": cannot read"));
  std::string line;
  std::getline(in, line);  // an empty file leaves it empty
  const std::string token(absl::StripAsciiWhitespace(line));
  if (token.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("token file ", path, ": empty"));
  }
  if (token.size() < 16) {
    return absl::InvalidArgumentError(
        absl::StrCat("token file ", path, ": ", token.size(),
                     " characters, at least 16 needed (head -c 32 /dev/urandom | base64)"));
  }
  return token;
}

bool TokensEqual(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (size_t i = 0; i < a.size(); ++i) {
    diff |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : 0));
  }
  return diff == 0;
}

}  // namespace rotortrim
