#include "client/sweep_state.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace rotortrim::client {
namespace {

using Json = nlohmann::ordered_json;
constexpr const char* kFormat = "rotortrim-sweep/1";

const char* StateName(PointState s) {
  switch (s) {
    case PointState::kPending:
      return "pending";
    case PointState::kSubmitted:
      return "submitted";
    case PointState::kFinished:
      return "finished";
  }
  return "pending";
}

Json Numbers(const std::map<std::string, double>& m) {
  Json j = Json::object();
  for (const auto& [k, v] : m) j[k] = v;
  return j;
}

std::map<std::string, double> ToNumbers(const Json& j) {
  std::map<std::string, double> m;
  for (auto it = j.begin(); it != j.end(); ++it) m[it.key()] = it.value().get<double>();
  return m;
}

Json SpecToJson(const SweepSpec& s) {
  Json j;
  j["case"] = s.case_path;
  j["case_digest"] = s.case_digest;
  Json set = Json::array();
  for (const auto& [k, v] : s.set) set.push_back(Json::array({k, v}));
  j["set"] = set;
  Json axes = Json::array();
  for (const SweepAxis& a : s.axes) axes.push_back(Json{{"key", a.key}, {"values", a.values}});
  j["vary"] = axes;
  j["zip"] = s.zip;
  j["continuation"] = s.continuation;
  j["predictor"] = s.predictor;
  j["warm_layers"] = s.warm_layers;
  return j;
}

SweepSpec SpecFromJson(const Json& j) {
  SweepSpec s;
  s.case_path = j.at("case").get<std::string>();
  s.case_digest = j.at("case_digest").get<std::string>();
  for (const Json& p : j.at("set"))
    s.set.emplace_back(p.at(0).get<std::string>(), p.at(1).get<std::string>());
  for (const Json& a : j.at("vary")) {
    s.axes.push_back(
        SweepAxis{a.at("key").get<std::string>(), a.at("values").get<std::vector<std::string>>()});
  }
  s.zip = j.at("zip").get<bool>();
  s.continuation = j.at("continuation").get<bool>();
  s.predictor = j.at("predictor").get<std::string>();
  s.warm_layers = j.at("warm_layers").get<bool>();
  return s;
}

Json PointToJson(const PointRecord& p) {
  Json j;
  j["state"] = StateName(p.state);
  j["job_id"] = p.job_id;
  j["start"] = Numbers(p.start);
  j["start_from"] = p.start_from;
  Json starts = Json::array();
  for (const LayerStart& l : p.layer_starts) {
    starts.push_back(Json{{"shift_deg", l.shift_deg}, {"jacobian_per_deg", l.jacobian_per_deg}});
  }
  j["layer_starts"] = starts;
  if (p.state == PointState::kFinished) {
    j["status"] = p.status;
    j["message"] = p.message;
    j["controls"] = Numbers(p.controls);
    j["loads"] = Numbers(p.loads);
    j["iterations"] = p.iterations;
    j["evaluations"] = p.evaluations;
    j["cache_hits"] = p.cache_hits;
    j["wall_seconds"] = p.wall_seconds;
    j["last_layer_evaluations"] = p.last_layer_evaluations;
    Json layers = Json::array();
    for (const LayerResult& l : p.layers) {
      layers.push_back(
          Json{{"controls_deg", l.controls_deg}, {"jacobian_per_deg", l.jacobian_per_deg}});
    }
    j["layers"] = layers;
    j["warnings"] = p.warnings;
  }
  return j;
}

PointRecord PointFromJson(const Json& j) {
  PointRecord p;
  const std::string state = j.at("state").get<std::string>();
  if (state == "pending") {
    p.state = PointState::kPending;
  } else if (state == "submitted") {
    p.state = PointState::kSubmitted;
  } else if (state == "finished") {
    p.state = PointState::kFinished;
  } else {
    throw std::runtime_error("unknown point state '" + state + "'");
  }
  p.job_id = j.at("job_id").get<std::string>();
  p.start = ToNumbers(j.at("start"));
  p.start_from = j.at("start_from").get<std::string>();
  for (const Json& l : j.at("layer_starts")) {
    p.layer_starts.push_back(LayerStart{l.at("shift_deg").get<std::vector<double>>(),
                                        l.at("jacobian_per_deg").get<std::vector<double>>()});
  }
  if (p.state == PointState::kFinished) {
    p.status = j.at("status").get<std::string>();
    p.message = j.at("message").get<std::string>();
    p.controls = ToNumbers(j.at("controls"));
    p.loads = ToNumbers(j.at("loads"));
    p.iterations = j.at("iterations").get<int>();
    p.evaluations = j.at("evaluations").get<int>();
    p.cache_hits = j.at("cache_hits").get<int>();
    p.wall_seconds = j.at("wall_seconds").get<double>();
    p.last_layer_evaluations = j.at("last_layer_evaluations").get<int>();
    p.warnings = j.at("warnings").get<std::vector<std::string>>();
    for (const Json& l : j.at("layers")) {
      p.layers.push_back(LayerResult{l.at("controls_deg").get<std::vector<double>>(),
                                     l.at("jacobian_per_deg").get<std::vector<double>>()});
    }
  }
  return p;
}

std::string Describe(const SweepSpec& s, const std::string& what) {
  if (what == "set") {
    std::string out;
    for (const auto& [k, v] : s.set) absl::StrAppend(&out, out.empty() ? "" : " ", k, "=", v);
    return out.empty() ? "(none)" : out;
  }
  std::string out;
  for (const SweepAxis& a : s.axes) {
    absl::StrAppend(&out, out.empty() ? "" : " ", a.key, "=");
    for (size_t i = 0; i < a.values.size(); ++i) absl::StrAppend(&out, i ? "," : "", a.values[i]);
  }
  return out;
}

}  // namespace

std::string Fnv1aHex(const std::string& bytes) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return absl::StrFormat("%016x", h);
}

std::string SpecDifference(const SweepSpec& a, const SweepSpec& b) {
  if (a.case_path != b.case_path)
    return absl::StrCat("case ", a.case_path, " against ", b.case_path);
  if (a.case_digest != b.case_digest)
    return absl::StrCat("the case file ", a.case_path, " was edited");
  if (a.set != b.set)
    return absl::StrCat("--set ", Describe(a, "set"), " against ", Describe(b, "set"));
  bool axes_equal = a.axes.size() == b.axes.size();
  for (size_t i = 0; axes_equal && i < a.axes.size(); ++i) {
    axes_equal = a.axes[i].key == b.axes[i].key && a.axes[i].values == b.axes[i].values;
  }
  if (!axes_equal)
    return absl::StrCat("--vary ", Describe(a, "vary"), " against ", Describe(b, "vary"));
  if (a.zip != b.zip)
    return absl::StrCat(a.zip ? "--zip" : "a grid", " against ", b.zip ? "--zip" : "a grid");
  if (a.continuation != b.continuation) {
    return absl::StrCat(a.continuation ? "continuation" : "--no-continuation", " against ",
                        b.continuation ? "continuation" : "--no-continuation");
  }
  if (a.predictor != b.predictor) {
    return absl::StrCat("--predictor ", a.predictor, " against ", b.predictor);
  }
  if (a.warm_layers != b.warm_layers) {
    return absl::StrCat(a.warm_layers ? "warm layers" : "--cold-layers", " against ",
                        b.warm_layers ? "warm layers" : "--cold-layers");
  }
  return "";
}

namespace {

// Writes all of `text` to `fd` and syncs it; false with errno set otherwise.
bool WriteAll(int fd, const std::string& text) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return false;
    done += static_cast<size_t>(n);
  }
  return ::fsync(fd) == 0;
}

std::string PointLine(size_t index, const PointRecord& p) {
  Json j = PointToJson(p);
  j["index"] = index;
  return j.dump() + "\n";
}

}  // namespace

absl::StatusOr<std::optional<SweepState>> LoadSweepState(const std::string& path) {
  if (std::error_code ec; std::filesystem::is_directory(path, ec)) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": a directory, not a sweep state file"));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (errno == ENOENT) return std::optional<SweepState>();
    return absl::NotFoundError(absl::StrCat(path, ": cannot read: ", std::strerror(errno)));
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  SweepState s;
  size_t line_no = 0;
  try {
    size_t pos = 0;
    while (pos < text.size()) {
      const size_t end = text.find('\n', pos);
      // A last line without its newline is a write cut short by a crash:
      // the point keeps its previous record.
      if (end == std::string::npos) break;
      const std::string line = text.substr(pos, end - pos);
      pos = end + 1;
      ++line_no;
      const Json j = Json::parse(line);
      if (line_no == 1) {
        if (!j.is_object() || j.value("format", "") != kFormat) {
          return absl::InvalidArgumentError(
              absl::StrCat(path, ": not a sweep state file (no \"format\": \"", kFormat, "\")"));
        }
        s.spec = SpecFromJson(j.at("sweep"));
        s.points.resize(j.at("points").get<size_t>());
        continue;
      }
      const size_t index = j.at("index").get<size_t>();
      if (index >= s.points.size()) {
        throw std::runtime_error(absl::StrCat("point ", index, " of ", s.points.size()));
      }
      s.points[index] = PointFromJson(j);
    }
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ":", line_no, ": corrupt sweep state file: ", e.what()));
  }
  if (line_no == 0) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": not a sweep state file (empty)"));
  }
  return std::optional<SweepState>(std::move(s));
}

absl::StatusOr<std::vector<std::string>> SweepJobIds(const std::string& path) {
  absl::StatusOr<std::optional<SweepState>> loaded = LoadSweepState(path);
  if (!loaded.ok()) return loaded.status();
  if (!loaded->has_value()) {
    return absl::NotFoundError(absl::StrCat(path, ": no such sweep state file"));
  }
  std::vector<std::string> ids;
  std::set<std::string> seen;
  for (const PointRecord& p : (*loaded)->points) {
    if (!p.job_id.empty() && seen.insert(p.job_id).second) ids.push_back(p.job_id);
  }
  return ids;
}

absl::Status SaveSweepState(const std::string& path, const SweepState& state) {
  Json header;
  header["format"] = kFormat;
  header["sweep"] = SpecToJson(state.spec);
  header["points"] = state.points.size();
  std::string text = header.dump() + "\n";
  for (size_t i = 0; i < state.points.size(); ++i) {
    if (state.points[i].state != PointState::kPending) {
      text += PointLine(i, state.points[i]);
    }
  }
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    return absl::UnavailableError(absl::StrCat(tmp, ": cannot write: ", std::strerror(errno)));
  }
  if (!WriteAll(fd, text)) {
    const int err = errno;
    ::close(fd);
    return absl::UnavailableError(absl::StrCat(tmp, ": cannot write: ", std::strerror(err)));
  }
  if (::close(fd) != 0) {
    return absl::UnavailableError(absl::StrCat(tmp, ": cannot write: ", std::strerror(errno)));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    return absl::UnavailableError(absl::StrCat(path, ": cannot replace: ", std::strerror(errno)));
  }
  return absl::OkStatus();
}

absl::Status AppendSweepPoint(const std::string& path, size_t index, const PointRecord& point) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) {
    return absl::UnavailableError(absl::StrCat(path, ": cannot append: ", std::strerror(errno)));
  }
  const bool ok = WriteAll(fd, PointLine(index, point));
  const int err = errno;
  if (::close(fd) != 0 || !ok) {
    return absl::UnavailableError(
        absl::StrCat(path, ": cannot append: ", std::strerror(ok ? errno : err)));
  }
  return absl::OkStatus();
}

absl::Status SweepStateLock::Acquire(const std::string& path) {
  const std::string lock = path + ".lock";
  fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    return absl::UnavailableError(absl::StrCat(lock, ": cannot open: ", std::strerror(errno)));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) {
      return absl::FailedPreconditionError(
          absl::StrCat(path, " is in use by another trimctl sweep (", lock, " is locked)"));
    }
    return absl::UnavailableError(absl::StrCat(lock, ": cannot lock: ", std::strerror(err)));
  }
  return absl::OkStatus();
}

SweepStateLock::~SweepStateLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace rotortrim::client
