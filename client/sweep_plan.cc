#include "client/sweep_plan.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"

namespace rotortrim::client {
namespace {

std::string Trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return std::string(s);
}

// A plain decimal number (the whole text), else nullopt.
std::optional<double> ToNumber(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// The fewest decimals (up to 12) that print every one of `xs` exactly.
int Decimals(std::initializer_list<double> xs) {
  for (int d = 0; d < 12; ++d) {
    bool exact = true;
    for (double x : xs) {
      const double scaled = x * std::pow(10.0, d);
      if (std::abs(scaled - std::round(scaled)) > 1e-9 * std::max(1.0, std::abs(scaled))) {
        exact = false;
      }
    }
    if (exact) return d;
  }
  return 12;
}

std::string Format(double v, int decimals) {
  std::string s = absl::StrFormat("%.*f", decimals, v);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

absl::Status Bad(const std::string& arg, const std::string& message) {
  return absl::InvalidArgumentError(absl::StrCat("--vary ", arg, ": ", message));
}

}  // namespace

absl::StatusOr<std::pair<std::string, std::string>> ParseSet(const std::string& arg) {
  const size_t eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) {
    return absl::InvalidArgumentError(absl::StrCat("--set ", arg, ": expected KEY=VALUE"));
  }
  std::string key = Trim(std::string_view(arg).substr(0, eq));
  std::string value = Trim(std::string_view(arg).substr(eq + 1));
  if (key.empty() || value.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("--set ", arg, ": expected KEY=VALUE"));
  }
  return std::make_pair(key, value);
}

absl::StatusOr<SweepAxis> ParseVary(const std::string& arg) {
  const size_t eq = arg.find('=');
  if (eq == std::string::npos || eq == 0)
    return Bad(arg, "expected KEY=V1,V2,... or KEY=START:STOP:STEP");
  SweepAxis axis;
  axis.key = Trim(std::string_view(arg).substr(0, eq));
  const std::string rhs = Trim(std::string_view(arg).substr(eq + 1));
  if (axis.key.empty() || rhs.empty()) {
    return Bad(arg, "expected KEY=V1,V2,... or KEY=START:STOP:STEP");
  }
  if (rhs.find(':') != std::string::npos && rhs.find(',') == std::string::npos) {
    std::vector<std::string> parts = absl::StrSplit(rhs, ':');
    if (parts.size() != 3) return Bad(arg, "a range is START:STOP:STEP");
    std::optional<double> v[3];
    for (int i = 0; i < 3; ++i) {
      v[i] = ToNumber(Trim(parts[i]));
      if (!v[i]) {
        return Bad(arg, absl::StrCat("range ",
                                     i == 0   ? "START"
                                     : i == 1 ? "STOP"
                                              : "STEP",
                                     " '", Trim(parts[i]), "' is not a number"));
      }
    }
    const double start = *v[0], stop = *v[1], step = *v[2];
    if (step == 0) return Bad(arg, "STEP must not be 0");
    const double steps = (stop - start) / step;
    if (steps < -1e-9) return Bad(arg, "STEP goes away from STOP");
    const double k = std::round(steps);
    if (std::abs(steps - k) > 1e-9 * std::max(1.0, k)) {
      return Bad(arg, absl::StrCat("STOP is not START + k STEP for a whole k ((STOP - START) / "
                                   "STEP = ",
                                   absl::StrFormat("%g", steps), ")"));
    }
    if (k + 1 > kMaxSweepPoints)
      return Bad(arg, absl::StrCat("more than ", kMaxSweepPoints, " values"));
    const int decimals = Decimals({start, stop, step});
    for (int i = 0; i <= static_cast<int>(k); ++i) {
      axis.values.push_back(Format(start + i * step, decimals));
    }
    return axis;
  }
  // Commas inside [...] or {...} belong to a flow value ("[0, 0, 1]").
  int depth = 0;
  std::string part;
  for (size_t i = 0; i <= rhs.size(); ++i) {
    const char c = i < rhs.size() ? rhs[i] : ',';
    if (c == '[' || c == '{') ++depth;
    if (c == ']' || c == '}') --depth;
    if (c == ',' && depth <= 0) {
      std::string value = Trim(part);
      if (value.empty()) return Bad(arg, "empty value in the list");
      axis.values.push_back(std::move(value));
      part.clear();
    } else {
      part += c;
    }
  }
  return axis;
}

absl::StatusOr<SweepPlan> PlanSweep(const SweepOptions& options) {
  const std::vector<SweepAxis>& axes = options.axes;
  if (axes.empty()) return absl::InvalidArgumentError("no --vary: nothing to sweep");
  std::set<std::string> keys;
  double total = 1;
  for (const SweepAxis& a : axes) {
    if (a.key.empty()) return absl::InvalidArgumentError("--vary: empty key");
    if (a.values.empty())
      return absl::InvalidArgumentError(absl::StrCat("--vary ", a.key, ": no values"));
    if (!keys.insert(a.key).second) {
      return absl::InvalidArgumentError(absl::StrCat("--vary ", a.key, ": given twice"));
    }
    if (options.zip && a.values.size() != axes[0].values.size()) {
      return absl::InvalidArgumentError(absl::StrCat("--zip: --vary ", a.key, " has ",
                                                     a.values.size(), " values, --vary ",
                                                     axes[0].key, " has ", axes[0].values.size()));
    }
    total *= options.zip ? 1 : static_cast<double>(a.values.size());
  }
  if (options.zip) total = static_cast<double>(axes[0].values.size());
  if (total > kMaxSweepPoints) {
    return absl::InvalidArgumentError(absl::StrCat("the sweep has ", absl::StrFormat("%.0f", total),
                                                   " points, more than ", kMaxSweepPoints));
  }
  const int n = static_cast<int>(total);
  // The axis the chains run along, and whether its values are numbers.
  const SweepAxis& along = options.zip ? axes.front() : axes.back();
  bool numeric = true;
  for (const std::string& v : along.values) numeric = numeric && ToNumber(v).has_value();

  SweepPlan plan;
  for (int i = 0; i < n; ++i) {
    SweepPoint p;
    p.index = i;
    int position = i;  // index along `along`
    if (options.zip) {
      for (const SweepAxis& a : axes) p.values.emplace_back(a.key, a.values[i]);
    } else {
      int rest = i;
      std::vector<std::pair<std::string, std::string>> reversed;
      for (auto a = axes.rbegin(); a != axes.rend(); ++a) {
        const int size = static_cast<int>(a->values.size());
        reversed.emplace_back(a->key, a->values[rest % size]);
        if (a == axes.rbegin()) position = rest % size;
        rest /= size;
      }
      p.values.assign(reversed.rbegin(), reversed.rend());
    }
    p.param = numeric ? *ToNumber(along.values[position]) : position;
    if (!options.continuation) {
      p.chain = i;
    } else if (options.zip) {
      p.chain = 0;
    } else {
      p.chain = i / static_cast<int>(along.values.size());
    }
    if (p.chain >= static_cast<int>(plan.chains.size())) plan.chains.resize(p.chain + 1);
    plan.chains[p.chain].push_back(i);
    plan.points.push_back(std::move(p));
  }
  return plan;
}

std::map<std::string, double> PredictStart(const std::vector<ChainSample>& converged, double param,
                                           Predictor predictor, double limit_deg) {
  if (converged.empty()) return {};
  const ChainSample& last = converged.back();
  if (predictor == Predictor::kPrevious || converged.size() < 2) return last.controls;
  const ChainSample& before = converged[converged.size() - 2];
  const double dt = last.param - before.param;
  if (dt == 0) return last.controls;
  const double ratio = (param - last.param) / dt;
  std::map<std::string, double> out;
  for (const auto& [name, x] : last.controls) {
    const auto it = before.controls.find(name);
    double v = x;
    if (it != before.controls.end()) v = x + (x - it->second) * ratio;
    out[name] = (std::isfinite(v) && std::abs(v) <= limit_deg) ? v : x;
  }
  return out;
}

}  // namespace rotortrim::client
