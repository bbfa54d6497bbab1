#include "setting_rules.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace rotortrim::core::rules {
namespace {

// absl's string functions take absl::string_view (not std's in this build).
absl::string_view A(std::string_view s) { return {s.data(), s.size()}; }

// "[1, 500]", "(0, 45]".
std::string Interval(const ValueRule& r) {
  return absl::StrCat(r.lo_open ? "(" : "[", Number(r.lo), ", ", Number(r.hi),
                      r.hi_open ? ")" : "]");
}

// The bound a value breaks, as a message's "must be ..." (ASCII).
std::string MustBe(const ValueRule& r) {
  const bool has_lo = std::isfinite(r.lo), has_hi = std::isfinite(r.hi);
  // Units in words where the docs abbreviate them; ratios ("e/R") in
  // parentheses.
  const std::string unit = r.unit == "deg"   ? " degrees"
                           : r.unit == "rev" ? " revolutions"
                           : r.unit.empty()  ? ""
                           : r.unit.size() == 3 && r.unit.substr(1) == "/R"
                               ? absl::StrCat(" (", A(r.unit), ")")
                               : absl::StrCat(" ", A(r.unit));
  if (has_lo && has_hi) return absl::StrCat("must be in ", Interval(r), unit);
  if (has_lo) return absl::StrCat("must be ", r.lo_open ? "> " : ">= ", Number(r.lo));
  if (has_hi) return absl::StrCat("must be ", r.hi_open ? "< " : "<= ", Number(r.hi));
  return "must be finite";
}

std::string ChoiceList(const ValueRule& r) {
  std::string out;
  for (std::string_view c : r.choices) absl::StrAppend(&out, out.empty() ? "" : ", ", A(c));
  return out;
}

bool InRange(const ValueRule& r, double v) {
  if (std::isfinite(r.lo) && (r.lo_open ? !(v > r.lo) : !(v >= r.lo))) return false;
  if (std::isfinite(r.hi) && (r.hi_open ? !(v < r.hi) : !(v <= r.hi))) return false;
  return true;
}

}  // namespace

std::string Number(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e15) {
    return absl::StrFormat("%.0f", v);
  }
  return absl::StrFormat("%g", v);
}

std::optional<std::string> Violation(const ValueRule& r, const SettingValue& v) {
  switch (r.kind) {
    case SettingKind::kNumber:
    case SettingKind::kInteger:
      if (!std::isfinite(v.number)) return absl::StrCat("must be finite, got ", Number(v.number));
      if (r.kind == SettingKind::kInteger && v.number != std::floor(v.number)) {
        return absl::StrCat("expected an integer, got ", Number(v.number));
      }
      if (!InRange(r, v.number)) return absl::StrCat(MustBe(r), ", got ", Number(v.number));
      return std::nullopt;
    case SettingKind::kChoice:
      for (std::string_view c : r.choices) {
        if (c == v.text) return std::nullopt;
      }
      return absl::StrCat("unknown ", A(r.choice_what), " '", v.text, "' (known: ", ChoiceList(r),
                          ")");
    case SettingKind::kBool:
    case SettingKind::kSpecial:
      return std::nullopt;
  }
  return std::nullopt;
}

std::string Text(const ValueRule& r) {
  if (r.kind != SettingKind::kNumber && r.kind != SettingKind::kInteger) return "";
  const bool has_lo = std::isfinite(r.lo), has_hi = std::isfinite(r.hi);
  std::string prefix = r.kind == SettingKind::kInteger ? "integer " : "";
  if (has_lo && has_hi) return absl::StrCat(prefix, "in ", Interval(r));
  if (has_lo) return absl::StrCat(prefix, r.lo_open ? "> " : "≥ ", Number(r.lo));
  if (has_hi) return absl::StrCat(prefix, r.hi_open ? "< " : "≤ ", Number(r.hi));
  return prefix;
}

std::string Cell(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string DefaultText(SettingKind kind, double value, std::string_view choice) {
  switch (kind) {
    case SettingKind::kNumber:
    case SettingKind::kInteger:
      return Number(value);
    case SettingKind::kBool:
      return value != 0 ? "`true`" : "`false`";
    case SettingKind::kChoice:
      return absl::StrCat("`", A(choice), "`");
    case SettingKind::kSpecial:
      break;
  }
  return "";
}

std::string RuleAndDoc(const ValueRule& r, std::string_view doc) {
  if (r.kind == SettingKind::kBool) return absl::StrCat("`true` or `false`: ", A(doc));
  const std::string range = Text(r);
  return range.empty() ? std::string(doc) : absl::StrCat(range, ": ", A(doc));
}

}  // namespace rotortrim::core::rules
