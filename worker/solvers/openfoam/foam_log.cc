#include "worker/solvers/openfoam/foam_log.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace rotortrim::openfoam {
namespace {

bool StartsWith(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }

std::string_view Trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

}  // namespace

void SolverLogParser::Feed(const std::string& chunk) {
  partial_.append(chunk);
  const std::string_view text(partial_);
  size_t start = 0;
  for (size_t nl; (nl = text.find('\n', start)) != std::string_view::npos; start = nl + 1) {
    Line(std::string(Trim(text.substr(start, nl - start))));
  }
  partial_ = std::string(text.substr(start));
}

SolverLog ParseSolverLog(const std::string& text) {
  SolverLogParser p;
  p.Feed(text);
  p.Feed("\n");
  return p.log();
}

double LargestResidual(const SolverLog& log) {
  if (log.last_residual.empty()) return std::numeric_limits<double>::infinity();
  double worst = 0;
  for (const auto& [field, r] : log.last_residual) {
    if (!std::isfinite(r)) return std::numeric_limits<double>::infinity();
    worst = std::max(worst, r);
  }
  return worst;
}

void SolverLogParser::Line(const std::string& line) {
  SolverLog& log = log_;
  {
    if (StartsWith(line, "Time = ")) {
      ++log.iterations;
      log.time = line.substr(7);
    } else if (StartsWith(line, "ExecutionTime = ")) {
      ++log.completed;
      log.completed_time = log.time;
    } else if (line.find("FOAM FATAL") != std::string::npos) {
      log.fatal = true;
    } else if (StartsWith(line, "Effective lift")) {
      const auto eq = line.find('=');
      if (eq != std::string::npos) log.lift.push_back(std::strtod(line.c_str() + eq + 1, nullptr));
    } else if (const auto f = line.find("Solving for "); f != std::string::npos) {
      const auto comma = line.find(',', f);
      const auto r = line.find("Initial residual = ", f);
      if (comma == std::string::npos || r == std::string::npos) return;
      const std::string_view name = std::string_view(line).substr(f + 12, comma - f - 12);
      const bool component = name == "Ux" || name == "Uy" || name == "Uz";
      const std::string field(component ? std::string_view("U") : name);
      const double value = std::strtod(line.c_str() + r + 19, nullptr);
      auto [it, inserted] = log.last_residual.try_emplace(field, value);
      // U is the largest of its components in the iteration.
      if (!inserted)
        it->second = field == "U" && line.find("Solving for Ux") == std::string::npos
                         ? std::max(it->second, value)
                         : value;
    }
  }
}

double SettlingDistance(const std::vector<double>& lift, int window, double floor) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const long n = static_cast<long>(lift.size());
  if (window < 1 || n < 2L * window + 1) return kInf;
  const double last = lift.back();
  if (!std::isfinite(last)) return kInf;
  double within = 0;
  for (long i = n - 2L * window - 1; i < n; ++i) {
    if (!std::isfinite(lift[i])) return kInf;
    if (i >= n - window) within = std::max(within, std::abs(lift[i] - last));
  }
  const double d1 = std::abs(last - lift[n - 1 - window]);
  const double d2 = std::abs(lift[n - 1 - window] - lift[n - 1 - 2L * window]);
  double remaining = d1;
  if (d1 > floor) {
    const double r = d2 > 0 ? d1 / d2 : kInf;
    remaining = r < 1 ? d1 * r / (1 - r) : kInf;
  }
  return std::max(within, remaining);
}

std::string Tail(const std::string& text, int lines) {
  size_t pos = text.size();
  if (pos > 0 && text[pos - 1] == '\n') --pos;
  for (int n = 0; n < lines && pos > 0; ++n) {
    const size_t nl = text.rfind('\n', pos - 1);
    if (nl == std::string::npos) return text;
    pos = nl;
  }
  return text.substr(pos == 0 ? 0 : pos + 1);
}

}  // namespace rotortrim::openfoam
