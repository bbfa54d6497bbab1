#include "core/case_settings.h"

#include <cmath>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "core/names.h"
#include "setting_rules.h"

namespace rotortrim::core {
namespace {

using rules::Number;

// absl's string functions take absl::string_view (not std's in this build).
absl::string_view A(std::string_view s) { return {s.data(), s.size()}; }

const SettingValue* Find(const GivenCaseSettings& given, const CaseSetting& s) {
  for (const GivenCaseSetting& g : given) {
    if (g.setting == &s) return &g.value;
  }
  return nullptr;
}

// "advance_ratio and speed": the keys of a group (the key's last part).
std::string GroupKeys(CaseLevel level, std::string_view group) {
  std::string out;
  for (const CaseSetting* s : CaseSettings(level)) {
    if (s->one_of != group) continue;
    absl::StrAppend(&out, out.empty() ? "" : " and ", A(s->key));
  }
  return out;
}

// The rules every level shares: each given value's own rule, in catalogue
// order, then the required settings and the groups.
std::optional<CaseSettingError> ValidateLevel(CaseLevel level, const GivenCaseSettings& given) {
  for (const CaseSetting* s : CaseSettings(level)) {
    const SettingValue* v = Find(given, *s);
    if (v == nullptr) continue;
    if (std::optional<std::string> bad = ValueViolation(*s, *v)) return CaseSettingError{s, *bad};
  }
  for (const CaseSetting* s : CaseSettings(level)) {
    if (s->required && s->kind != SettingKind::kSpecial && Find(given, *s) == nullptr) {
      return CaseSettingError{s, "missing required key"};
    }
  }
  for (const CaseSetting* s : CaseSettings(level)) {
    if (s->one_of.empty()) continue;
    // The group's first member: reported there when none is given.
    const CaseSetting* first = nullptr;
    const CaseSetting* given_one = nullptr;
    for (const CaseSetting* t : CaseSettings(level)) {
      if (t->one_of != s->one_of) continue;
      if (first == nullptr) first = t;
      if (Find(given, *t) == nullptr) continue;
      if (given_one != nullptr) {
        return CaseSettingError{
            t, absl::StrCat("give exactly one of ", GroupKeys(level, s->one_of), ", not both")};
      }
      given_one = t;
    }
    if (given_one == nullptr) {
      return CaseSettingError{
          first, absl::StrCat("missing: give exactly one of ", GroupKeys(level, s->one_of))};
    }
  }
  return std::nullopt;
}

}  // namespace

std::span<const CaseSetting* const> CaseSettings(CaseLevel level) {
  if (level == CaseLevel::kFlight) return kFlightSettings;
  return kRotorSettings;
}

const CaseSetting* FindCaseSetting(CaseLevel level, std::string_view key) {
  for (const CaseSetting* s : CaseSettings(level)) {
    if (s->key == key) return s;
  }
  return nullptr;
}

std::optional<std::string> ValueViolation(const CaseSetting& s, const SettingValue& v) {
  return rules::Violation(rules::RuleOf(s), v);
}

std::optional<CaseSettingError> ValidateFlightSettings(const GivenCaseSettings& given) {
  return ValidateLevel(CaseLevel::kFlight, given);
}

std::optional<CaseSettingError> ValidateRotorSettings(const GivenCaseSettings& given) {
  if (const SettingValue* name = Find(given, kRotorName)) {
    if (name->text.empty()) return CaseSettingError{&kRotorName, "must not be empty"};
    if (name->text.find('.') != std::string::npos) {
      return CaseSettingError{&kRotorName,
                              absl::StrCat("'", name->text,
                                           "' must not contain '.' (controls and targets are "
                                           "named ROTOR.VAR)")};
    }
    if (!IsPlainName(name->text)) {
      return CaseSettingError{
          &kRotorName, absl::StrCat("'", absl::CHexEscape(name->text), "': ", kPlainNameRule)};
    }
  }
  if (std::optional<CaseSettingError> e = ValidateLevel(CaseLevel::kRotor, given)) return e;
  const SettingValue* flap = Find(given, kFlap);
  const bool articulated = flap != nullptr && flap->text == "articulated";
  const SettingValue* hinge = Find(given, kHingeOffset);
  const SettingValue* lock = Find(given, kLockNumber);
  if (!articulated) {
    for (const CaseSetting* s : {&kHingeOffset, &kLockNumber}) {
      if (Find(given, *s) != nullptr) {
        return CaseSettingError{s, "only for an articulated rotor (flap model articulated)"};
      }
    }
    return std::nullopt;
  }
  if (hinge != nullptr) {
    const SettingValue* cutout = Find(given, kRootCutout);
    const double root_cutout = cutout != nullptr ? cutout->number : kRootCutout.default_value;
    if (hinge->number > root_cutout) {
      return CaseSettingError{
          &kHingeOffset,
          absl::StrCat("must not exceed root_cutout (", Number(root_cutout), "), got ",
                       Number(hinge->number), ": the lifting span starts outboard of the hinge")};
    }
  }
  if (lock == nullptr) {
    return CaseSettingError{&kLockNumber,
                            "missing: an articulated rotor needs its Lock number (flap: "
                            "{model: articulated, lock_number: gamma})"};
  }
  return std::nullopt;
}

std::string RuleText(const CaseSetting& s) { return rules::Text(rules::RuleOf(s)); }

std::string CaseSettingsTable(CaseLevel level) {
  std::string out = "| key | unit | default | rule |\n|---|---|---|---|\n";
  for (const CaseSetting* s : CaseSettings(level)) {
    std::string def(s->default_doc);
    if (def.empty() && s->required) def = "required";
    if (def.empty()) {
      def = s->kind == SettingKind::kSpecial
                ? "–"
                : rules::DefaultText(s->kind, s->default_value, s->DefaultChoice());
    }
    const std::string rule = rules::RuleAndDoc(rules::RuleOf(*s), s->doc);
    absl::StrAppend(&out, "| `", A(s->key), "` | ", s->unit.empty() ? "–" : A(s->unit), " | ",
                    rules::Cell(def), " | ", rules::Cell(rule), " |\n");
  }
  return out;
}

}  // namespace rotortrim::core
