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

double SettlingDistance(const std::vector<double>& values, int window, double floor) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const long n = static_cast<long>(values.size());
  const long w = window;
  if (w < 1 || n < kSettlingMinWindows * w + 1) return kInf;
  // The span: the later half of the history, at least kSettlingMinWindows
  // and at most kSettlingMaxWindows windows, in whole windows.
  const long windows = std::clamp<long>((n - 1) / 2 / w, kSettlingMinWindows, kSettlingMaxWindows);
  const long first = n - 1 - windows * w;
  const double last = values.back();
  double within = 0;
  for (long i = first; i < n; ++i) {
    if (!std::isfinite(values[i])) return kInf;
    if (i >= n - w) within = std::max(within, std::abs(values[i] - last));
  }
  // The window changes e[j] = v(first + j + w) - v(first + j).
  std::vector<double> e(static_cast<size_t>(windows * w - w + 1));
  double largest = 0;
  for (size_t j = 0; j < e.size(); ++j) {
    e[j] = values[first + j + w] - values[first + j];
    largest = std::max(largest, std::abs(e[j]));
  }
  if (largest <= floor) return std::max(within, largest);  // settled to noise
  // Least squares for e[j] = a1 e[j - w] + a2 e[j - 2w] (normal equations).
  double g11 = 0, g12 = 0, g22 = 0, h1 = 0, h2 = 0;
  for (size_t j = 2 * w; j < e.size(); ++j) {
    const double c1 = e[j - w], c2 = e[j - 2 * w];
    g11 += c1 * c1;
    g12 += c1 * c2;
    g22 += c2 * c2;
    h1 += c1 * e[j];
    h2 += c2 * e[j];
  }
  double a1 = 0, a2 = 0;
  const double det = g11 * g22 - g12 * g12;
  if (det > 1e-9 * g11 * g22) {
    a1 = (h1 * g22 - h2 * g12) / det;
    a2 = (h2 * g11 - h1 * g12) / det;
  } else if (g11 > 0) {
    a1 = h1 / g11;  // one mode (the two columns are proportional)
  } else {
    return kInf;
  }
  // Spectral radius of the recurrence: the roots of z^2 - a1 z - a2.
  const double disc = a1 * a1 + 4 * a2;
  const double rho = disc >= 0 ? (std::abs(a1) + std::sqrt(disc)) / 2 : std::sqrt(-a2);
  if (!(rho < 1)) return kInf;
  double misfit = 0;
  for (size_t j = 2 * w; j < e.size(); ++j) {
    misfit = std::max(misfit, std::abs(a1 * e[j - w] + a2 * e[j - 2 * w] - e[j]));
  }
  // The recurrence's remaining sum of the window changes from the last value.
  const double en = e.back(), ep = e[e.size() - 1 - w];
  const double tail = ((a1 + a2) * en + a2 * ep) / (1 - a1 - a2);
  return std::max(within, std::abs(tail) + misfit / (1 - rho));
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
