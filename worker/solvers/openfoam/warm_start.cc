#include "worker/solvers/openfoam/warm_start.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "absl/strings/str_cat.h"

namespace rotortrim::openfoam {
namespace {

namespace fs = std::filesystem;
constexpr const char* kFields[] = {"U", "p", "k", "omega", "nut"};
constexpr char kKeyFile[] = "mesh.key";

bool SafeId(const std::string& id) {
  if (id.empty() || id.size() > 200 || id[0] == '.') return false;
  for (char c : id) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) {
      return false;
    }
  }
  return true;
}

}  // namespace

std::string WarmDir(const std::string& flag) {
  if (!flag.empty()) return flag;
  if (const char* e = std::getenv("ROTORTRIM_OPENFOAM_WARM_DIR"); e && *e) return e;
  const char* tmp = std::getenv("TMPDIR");
  return absl::StrCat(tmp && *tmp ? tmp : "/tmp", "/trim-openfoam");
}

absl::Status SaveFields(const std::string& warm_dir, const std::string& id,
                        const std::string& time_dir, const std::string& mesh_key) {
  if (!SafeId(id))
    return absl::InvalidArgumentError(absl::StrCat("evaluation id \"", id, "\": not a file name"));
  std::error_code ec;
  fs::create_directories(warm_dir, ec);
  if (ec) return absl::UnavailableError(absl::StrCat(warm_dir, ": ", ec.message()));
  const fs::path tmp = fs::path(warm_dir) / absl::StrCat(".", id, ".", getpid());
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  if (ec) return absl::UnavailableError(absl::StrCat(tmp.string(), ": ", ec.message()));
  for (const char* f : kFields) {
    const fs::path from = fs::path(time_dir) / f;
    if (!fs::exists(from, ec)) continue;  // k, omega, nut: laminar runs have none
    fs::copy_file(from, tmp / f, ec);
    if (ec) return absl::UnavailableError(absl::StrCat(from.string(), ": ", ec.message()));
  }
  {
    std::ofstream key(tmp / kKeyFile, std::ios::binary);
    key << mesh_key;
    if (!key)
      return absl::UnavailableError(absl::StrCat((tmp / kKeyFile).string(), ": cannot write"));
  }
  const fs::path dest = fs::path(warm_dir) / id;
  fs::remove_all(dest, ec);
  fs::rename(tmp, dest, ec);
  if (ec) return absl::UnavailableError(absl::StrCat(dest.string(), ": ", ec.message()));
  return absl::OkStatus();
}

absl::Status RestoreFields(const std::string& warm_dir, const std::string& id,
                           const std::string& mesh_key, const std::string& zero_dir, bool* restored,
                           std::string* why) {
  *restored = false;
  if (!SafeId(id)) {
    *why = absl::StrCat("nearest id \"", id, "\" is not a file name");
    return absl::OkStatus();
  }
  const fs::path src = fs::path(warm_dir) / id;
  std::ifstream key(src / kKeyFile, std::ios::binary);
  if (!key) {
    *why = absl::StrCat("no saved fields in ", src.string());
    return absl::OkStatus();
  }
  std::stringstream ss;
  ss << key.rdbuf();
  if (ss.str() != mesh_key) {
    *why = absl::StrCat(src.string(), " was computed on another mesh");
    return absl::OkStatus();
  }
  std::error_code ec;
  for (const char* f : kFields) {
    if (!fs::exists(src / f, ec) || !fs::exists(fs::path(zero_dir) / f, ec)) continue;
    fs::copy_file(src / f, fs::path(zero_dir) / f, fs::copy_options::overwrite_existing, ec);
    if (ec) return absl::UnavailableError(absl::StrCat((src / f).string(), ": ", ec.message()));
  }
  // A use: the least recently used saved solutions are pruned first.
  fs::last_write_time(src / kKeyFile, fs::file_time_type::clock::now(), ec);
  *restored = true;
  return absl::OkStatus();
}

PruneSummary PruneSaved(const std::string& warm_dir, int64_t max_bytes, const std::string& keep_id,
                        std::chrono::seconds recent) {
  struct Saved {
    fs::path path;
    fs::file_time_type used;
    int64_t bytes = 0;
  };
  PruneSummary summary;
  std::vector<Saved> saved;
  const auto now = fs::file_time_type::clock::now();
  std::error_code ec;
  fs::directory_iterator it(warm_dir, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    std::error_code entry_ec;
    if (!name.empty() && name[0] == '.') {
      // An unfinished save (".ID.PID") of an adapter that died.
      const auto t = fs::last_write_time(it->path(), entry_ec);
      if (!entry_ec && now - t > std::chrono::hours(24)) fs::remove_all(it->path(), entry_ec);
      continue;
    }
    const fs::path key = it->path() / kKeyFile;
    const auto used = fs::last_write_time(key, entry_ec);
    if (entry_ec) continue;  // not a saved solution
    Saved s{it->path(), used, 0};
    for (const auto& f : fs::directory_iterator(it->path(), entry_ec)) {
      std::error_code size_ec;
      const auto n = fs::file_size(f.path(), size_ec);
      if (!size_ec) s.bytes += static_cast<int64_t>(n);
    }
    summary.kept_bytes += s.bytes;
    saved.push_back(std::move(s));
  }
  std::sort(saved.begin(), saved.end(),
            [](const Saved& a, const Saved& b) { return a.used < b.used; });
  for (const Saved& s : saved) {
    if (summary.kept_bytes <= max_bytes) break;
    if (s.path.filename() == keep_id || now - s.used < recent) continue;
    std::error_code rm_ec;
    fs::remove_all(s.path, rm_ec);
    if (rm_ec) continue;
    ++summary.removed;
    summary.freed_bytes += s.bytes;
    summary.kept_bytes -= s.bytes;
  }
  return summary;
}

}  // namespace rotortrim::openfoam
