#include "core/layer_settings.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/scalar_text.h"

namespace rotortrim::core {
namespace {

// absl's string functions take absl::string_view (not std's in this build).
absl::string_view A(std::string_view s) { return {s.data(), s.size()}; }

// Whole numbers in full (2592000, not 2.592e+06), others as %g.
std::string Number(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e15) {
    return absl::StrFormat("%.0f", v);
  }
  return absl::StrFormat("%g", v);
}

// "[1, 500]", "(0, 45]"; ASCII (messages) or with ≥ (docs).
std::string Interval(const LayerSetting& s) {
  return absl::StrCat(s.lo_open ? "(" : "[", Number(s.lo), ", ", Number(s.hi),
                      s.hi_open ? ")" : "]");
}

// The bound a value breaks, as a message's "must be ..." (ASCII).
std::string MustBe(const LayerSetting& s) {
  const bool has_lo = std::isfinite(s.lo), has_hi = std::isfinite(s.hi);
  // Units in words where the docs abbreviate them.
  const std::string unit = s.unit == "deg"   ? " degrees"
                           : s.unit == "rev" ? " revolutions"
                           : s.unit.empty()  ? ""
                                             : absl::StrCat(" ", A(s.unit));
  if (has_lo && has_hi) return absl::StrCat("must be in ", Interval(s), unit);
  if (has_lo) return absl::StrCat("must be ", s.lo_open ? "> " : ">= ", Number(s.lo));
  if (has_hi) return absl::StrCat("must be ", s.hi_open ? "< " : "<= ", Number(s.hi));
  return "must be finite";
}

std::string ChoiceList(const LayerSetting& s) {
  std::string out;
  for (std::string_view c : s.choices) absl::StrAppend(&out, out.empty() ? "" : ", ", A(c));
  return out;
}

bool InRange(const LayerSetting& s, double v) {
  if (std::isfinite(s.lo) && (s.lo_open ? !(v > s.lo) : !(v >= s.lo))) return false;
  if (std::isfinite(s.hi) && (s.hi_open ? !(v < s.hi) : !(v <= s.hi))) return false;
  return true;
}

// "`actuator`", "`actuator` / `unsteady`".
std::string ModelList(ModelSet models) {
  std::vector<std::string> names;
  for (const ModelInfo& m : kModels) {
    if (models & Only(m.model)) names.push_back(absl::StrCat("`", A(m.name), "`"));
  }
  return absl::StrJoin(names, " / ");
}

std::string PlainModelList(ModelSet models) {
  std::vector<std::string> names;
  for (const ModelInfo& m : kModels) {
    if (models & Only(m.model)) names.emplace_back(m.name);
  }
  return absl::StrJoin(names, ", ");
}

const SettingValue* Find(const GivenSettings& given, const LayerSetting& s) {
  for (const GivenSetting& g : given) {
    if (g.setting == &s) return &g.value;
  }
  return nullptr;
}

// `text` as a Markdown table cell (a '|' would end the cell).
std::string Cell(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

const LayerSetting* FindLayerSetting(std::string_view key) {
  if (key.empty()) return nullptr;
  for (const LayerSetting* s : kLayerSettings) {
    if (s->key == key) return s;
  }
  return nullptr;
}

std::optional<std::string> SettingFromText(const LayerSetting& s, std::string_view text,
                                           SettingValue* out) {
  const std::string quoted = absl::StrCat("'", A(text), "'");
  switch (s.kind) {
    case SettingKind::kNumber:
      if (!(IsDecimal(text, false) || IsInfOrNan(text)) || !DecodeNumber(text, &out->number)) {
        return absl::StrCat("expected a number, got ", quoted);
      }
      if (!std::isfinite(out->number)) return absl::StrCat("must be finite, got ", quoted);
      return std::nullopt;
    case SettingKind::kInteger: {
      int v = 0;
      if (!IsDecimal(text, true) || !DecodeInteger(text, &v)) {
        return absl::StrCat("expected an integer, got ", quoted);
      }
      out->number = v;
      return std::nullopt;
    }
    case SettingKind::kBool:
      if (!DecodeBool(text, &out->boolean)) {
        return absl::StrCat("expected true or false, got ", quoted);
      }
      return std::nullopt;
    case SettingKind::kChoice:
      out->text = std::string(text);
      return std::nullopt;
    case SettingKind::kSpecial:
      break;
  }
  return "not a setting given as text";
}

std::string NotForModelMessage(const LayerSetting& s, Model model) {
  return absl::StrCat("not a setting of the ", A(ModelName(model)),
                      " model (a setting of: ", PlainModelList(s.models), ")");
}

std::optional<std::string> ValueViolation(const LayerSetting& s, const SettingValue& v) {
  switch (s.kind) {
    case SettingKind::kNumber:
    case SettingKind::kInteger:
      if (!std::isfinite(v.number)) return absl::StrCat("must be finite, got ", Number(v.number));
      if (s.kind == SettingKind::kInteger && v.number != std::floor(v.number)) {
        return absl::StrCat("expected an integer, got ", Number(v.number));
      }
      if (!InRange(s, v.number)) return absl::StrCat(MustBe(s), ", got ", Number(v.number));
      return std::nullopt;
    case SettingKind::kChoice:
      for (std::string_view c : s.choices) {
        if (c == v.text) return std::nullopt;
      }
      return absl::StrCat("unknown ", A(s.choice_what), " '", v.text, "' (known: ", ChoiceList(s),
                          ")");
    case SettingKind::kBool:
    case SettingKind::kSpecial:
      return std::nullopt;
  }
  return std::nullopt;
}

std::optional<SettingError> ValidateLayerSettings(Model model, int index,
                                                  const GivenSettings& given) {
  for (const LayerSetting* s : kLayerSettings) {
    const SettingValue* v = Find(given, *s);
    if (v == nullptr) continue;
    if (!s->Takes(model)) {
      return SettingError{s, NotForModelMessage(*s, model)};
    }
    if (std::optional<std::string> bad = ValueViolation(*s, *v)) return SettingError{s, *bad};
  }
  auto text = [&](const LayerSetting& s) -> std::string_view {
    const SettingValue* v = Find(given, s);
    return v ? std::string_view(v->text) : s.DefaultChoice();
  };
  auto number = [&](const LayerSetting& s) {
    const SettingValue* v = Find(given, s);
    return v ? v->number : s.Default(model);
  };
  if (text(kJacobian) == "lower-layer" && index == 0) {
    return SettingError{&kJacobian, "lower-layer needs a previous layer (this is the first layer)"};
  }
  if (Find(given, kFirstJacobian) != nullptr && text(kJacobian) != "broyden") {
    return SettingError{&kFirstJacobian,
                        "only with jacobian: broyden (the other policies measure no first "
                        "Jacobian this way)"};
  }
  if (model == Model::kActuator) {
    if (text(kTipLoss) == "prandtl" && text(kInflow) == "bemt") {
      return SettingError{&kTipLoss,
                          "prandtl is for uniform, linear and pitt-peters inflow (bemt already "
                          "applies Prandtl's loss in every annulus)"};
    }
    const double elements = number(kRadial) * number(kAzimuthal);
    if (elements > static_cast<double>(kMaxLayerGridElements)) {
      return SettingError{Find(given, kAzimuthal) ? &kAzimuthal : &kRadial,
                          absl::StrCat("radial x azimuthal = ", Number(elements),
                                       " elements is more than ", kMaxLayerGridElements)};
    }
  }
  return std::nullopt;
}

std::string RuleText(const LayerSetting& s) {
  if (s.kind != SettingKind::kNumber && s.kind != SettingKind::kInteger) return "";
  const bool has_lo = std::isfinite(s.lo), has_hi = std::isfinite(s.hi);
  std::string prefix = s.kind == SettingKind::kInteger ? "integer " : "";
  if (has_lo && has_hi) return absl::StrCat(prefix, "in ", Interval(s));
  if (has_lo) return absl::StrCat(prefix, s.lo_open ? "> " : "≥ ", Number(s.lo));
  if (has_hi) return absl::StrCat(prefix, s.hi_open ? "< " : "≤ ", Number(s.hi));
  return prefix;
}

std::string LayerSettingsTable() {
  std::string out = "| key | unit | default | rule |\n|---|---|---|---|\n";
  for (const LayerSetting* s : kLayerSettings) {
    if (!s->InCaseFiles()) continue;
    std::string def;
    switch (s->kind) {
      case SettingKind::kNumber:
      case SettingKind::kInteger:
        def = Number(s->default_value);
        if (s->default_external == s->default_external) {
          absl::StrAppend(&def, "; `external`: ", Number(s->default_external));
        }
        break;
      case SettingKind::kBool:
        def = s->default_value != 0 ? "`true`" : "`false`";
        break;
      case SettingKind::kChoice:
        def = absl::StrCat("`", A(s->DefaultChoice()), "`");
        break;
      case SettingKind::kSpecial:
        def = std::string(s->default_doc);
        break;
    }
    std::string rule;
    if (s->models != kAllModels) absl::StrAppend(&rule, ModelList(s->models), " only; ");
    const std::string range = RuleText(*s);
    if (s->kind == SettingKind::kBool) {
      absl::StrAppend(&rule, "`true` or `false`: ");
    } else if (!range.empty()) {
      absl::StrAppend(&rule, range, ": ");
    }
    absl::StrAppend(&rule, A(s->doc));
    absl::StrAppend(&out, "| `", A(s->key), "` | ", s->unit.empty() ? "–" : A(s->unit), " | ",
                    Cell(def), " | ", Cell(rule), " |\n");
  }
  return out;
}

}  // namespace rotortrim::core
