#include "worker/allocation_end.h"

#include <stdio.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "absl/strings/strip.h"

namespace rotortrim::worker {

absl::StatusOr<std::optional<int64_t>> ParseSlurmTimeLeft(const std::string& text) {
  const absl::string_view t = absl::StripAsciiWhitespace(text);
  if (t == "UNLIMITED" || t == "NOT_SET") return std::optional<int64_t>();
  const auto bad = [&] {
    return absl::InvalidArgumentError(
        absl::StrCat("squeue time left '", t, "': not [DAYS-][HOURS:]MINUTES:SECONDS"));
  };
  int64_t days = 0;
  absl::string_view clock = t;
  if (const size_t dash = t.find('-'); dash != absl::string_view::npos) {
    if (!absl::SimpleAtoi(t.substr(0, dash), &days) || days < 0 || days > 100000) return bad();
    clock = t.substr(dash + 1);
  }
  const std::vector<absl::string_view> parts = absl::StrSplit(clock, ':');
  if (parts.size() < 2 || parts.size() > 3) return bad();
  int64_t fields[3] = {0, 0, 0};  // hours, minutes, seconds
  const size_t first = 3 - parts.size();
  for (size_t i = 0; i < parts.size(); ++i) {
    int64_t v = 0;
    if (parts[i].empty() || !absl::SimpleAtoi(parts[i], &v) || v < 0 || v > 1'000'000) {
      return bad();
    }
    fields[first + i] = v;
  }
  if (fields[1] > 59 && parts.size() == 3) return bad();
  if (fields[2] > 59) return bad();
  return std::optional<int64_t>(((days * 24 + fields[0]) * 60 + fields[1]) * 60 + fields[2]);
}

absl::StatusOr<std::optional<int64_t>> SlurmAllocationEndUs(const std::string& job_id) {
  for (char c : job_id) {
    if ((c < '0' || c > '9') && c != '_') {
      return absl::InvalidArgumentError(absl::StrCat("SLURM_JOB_ID '", job_id, "': not a job id"));
    }
  }
  const std::string command = absl::StrCat("squeue -h -j ", job_id, " -o %L 2>&1");
  FILE* p = popen(command.c_str(), "r");
  if (p == nullptr) return absl::UnavailableError(absl::StrCat(command, ": cannot start"));
  std::string out;
  char buf[256];
  while (out.size() < 4096 && fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int status = pclose(p);
  if (status != 0) {
    return absl::UnavailableError(absl::StrCat(command, ": exit status ", WEXITSTATUS(status), ": ",
                                               absl::StripAsciiWhitespace(out)));
  }
  absl::StatusOr<std::optional<int64_t>> left = ParseSlurmTimeLeft(out);
  if (!left.ok())
    return absl::UnavailableError(absl::StrCat(command, ": ", left.status().message()));
  if (!left->has_value()) return std::optional<int64_t>();
  const int64_t now_us = std::chrono::duration_cast<std::chrono::microseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count();
  return std::optional<int64_t>(now_us + **left * 1'000'000);
}

}  // namespace rotortrim::worker
