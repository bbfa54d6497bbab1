// The rule of one scalar setting (its kind, range and choices) as messages
// and as the docs state it, shared by the layer and case catalogues so that
// both word a rule the same way.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "core/layer_settings.h"

namespace rotortrim::core::rules {

struct ValueRule {
  SettingKind kind = SettingKind::kSpecial;
  std::string_view unit = {};
  double lo = -kUnbounded;
  bool lo_open = false;
  double hi = kUnbounded;
  bool hi_open = false;
  std::span<const std::string_view> choices = {};
  std::string_view choice_what = {};
};

// The rule part of a layer or case setting.
template <class Setting>
ValueRule RuleOf(const Setting& s) {
  return {s.kind, s.unit, s.lo, s.lo_open, s.hi, s.hi_open, s.choices, s.choice_what};
}

// Whole numbers in full (2592000, not 2.592e+06), others as %g.
std::string Number(double v);

// What is wrong with `v` by the rule (range, integer, choice); nullopt when
// it holds.
std::optional<std::string> Violation(const ValueRule& r, const SettingValue& v);

// "in (0, 45]", "integer ≥ 1", "> 0"; empty for kinds without a numeric rule.
std::string Text(const ValueRule& r);

// `text` as a Markdown table cell (a '|' would end the cell).
std::string Cell(std::string_view text);

// A docs table's default cell for a setting of `kind` whose default is
// `value` (numbers, booleans) or `choice` (choices); empty for kSpecial,
// whose default the catalogue words itself.
std::string DefaultText(SettingKind kind, double value, std::string_view choice);

// A docs table's rule cell: "`true` or `false`: DOC", "RANGE: DOC" or DOC.
std::string RuleAndDoc(const ValueRule& r, std::string_view doc);

}  // namespace rotortrim::core::rules
