#include "core/layer_settings.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/scalar_text.h"
#include "setting_rules.h"

namespace rotortrim::core {
namespace {

using rules::Cell;
using rules::Number;

// absl's string functions take absl::string_view (not std's in this build).
absl::string_view A(std::string_view s) { return {s.data(), s.size()}; }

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
  return rules::Violation(rules::RuleOf(s), v);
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

std::string RuleText(const LayerSetting& s) { return rules::Text(rules::RuleOf(s)); }

std::string LayerSettingsTable() {
  std::string out = "| key | unit | default | rule |\n|---|---|---|---|\n";
  for (const LayerSetting* s : kLayerSettings) {
    if (!s->InCaseFiles()) continue;
    std::string def = s->kind == SettingKind::kSpecial
                          ? std::string(s->default_doc)
                          : rules::DefaultText(s->kind, s->default_value, s->DefaultChoice());
    if ((s->kind == SettingKind::kNumber || s->kind == SettingKind::kInteger) &&
        s->default_external == s->default_external) {
      absl::StrAppend(&def, "; `external`: ", Number(s->default_external));
    }
    std::string rule;
    if (s->models != kAllModels) absl::StrAppend(&rule, ModelList(s->models), " only; ");
    absl::StrAppend(&rule, rules::RuleAndDoc(rules::RuleOf(*s), s->doc));
    absl::StrAppend(&out, "| `", A(s->key), "` | ", s->unit.empty() ? "–" : A(s->unit), " | ",
                    Cell(def), " | ", Cell(rule), " |\n");
  }
  return out;
}

}  // namespace rotortrim::core
