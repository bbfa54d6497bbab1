#include "core/case.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/names.h"

namespace rotortrim::core {
namespace {

CaseError Error(CaseRule rule, CasePath path, std::string message) {
  return CaseError{rule, path, std::move(message)};
}

CasePath Part(CasePart part, int index = -1) {
  CasePath p;
  p.part = part;
  p.index = index;
  return p;
}

CasePath TrimPartPath(core::TrimPart part) {
  CasePath p = Part(CasePart::kTrim);
  p.trim = TrimPath{part};
  return p;
}

// "17 rotors is more than the limit of 16", or nullopt within it.
std::optional<std::string> OverLimit(long long n, long long max, const char* what) {
  if (n <= max) return std::nullopt;
  return absl::StrCat(n, " ", what, " is more than the limit of ", max);
}

template <typename Given>
const SettingValue* Find(const Given& given, const void* setting) {
  for (const auto& g : given) {
    if (g.setting == setting) return &g.value;
  }
  return nullptr;
}

// A rotor's name ("" when not given: its adapter requires it).
std::string NameOf(const GivenRotor& r) {
  const SettingValue* v = Find(r.settings, &kRotorName);
  return v != nullptr ? v->text : std::string();
}

// A layer setting's value (given, else its default for the model); a
// number's.
double NumberOf(const GivenLayer& l, const LayerSetting& s) {
  const SettingValue* v = Find(l.settings, &s);
  return v != nullptr ? v->number : s.Default(l.model);
}

std::optional<CaseError> CheckTables(const GivenRotor& r, int index) {
  using M = GeometryPath::Member;
  const std::pair<M, size_t> sizes[] = {
      {M::kChord, r.geometry.chord_table_m ? std::max(r.geometry.chord_table_m->r_over_r.size(),
                                                      r.geometry.chord_table_m->value.size())
                                           : 0},
      {M::kTwist, r.geometry.twist_table_deg ? std::max(r.geometry.twist_table_deg->r_over_r.size(),
                                                        r.geometry.twist_table_deg->value.size())
                                             : 0},
      {M::kStations, r.geometry.stations.size()}};
  for (const auto& [member, n] : sizes) {
    const char* what = member == M::kStations ? "airfoil stations" : "table entries";
    if (std::optional<std::string> over =
            OverLimit(static_cast<long long>(n), kMaxTableEntries, what)) {
      CasePath p = Part(CasePart::kRotors, index);
      p.geometry = GeometryPath{member};
      return Error(CaseRule::kTableEntries, p, *over);
    }
  }
  return std::nullopt;
}

std::optional<CaseError> CheckRotors(const GivenCase& c) {
  if (c.rotors.empty()) {
    return Error(CaseRule::kNoRotor, Part(CasePart::kRotors), "at least one rotor needed");
  }
  if (std::optional<std::string> over =
          OverLimit(static_cast<long long>(c.rotors.size()), kMaxRotors, "rotors")) {
    return Error(CaseRule::kTooManyRotors, Part(CasePart::kRotors), *over);
  }
  for (int i = 0; i < static_cast<int>(c.rotors.size()); ++i) {
    if (std::optional<CaseError> e = CheckTables(c.rotors[i], i)) return e;
  }
  if (std::optional<CaseSettingError> e = ValidateFlightSettings(c.flight)) {
    CasePath p = Part(CasePart::kFlight);
    p.setting = e->setting;
    return Error(CaseRule::kFlightSetting, p, e->message);
  }
  std::map<std::string, int> first;
  for (int i = 0; i < static_cast<int>(c.rotors.size()); ++i) {
    const GivenRotor& r = c.rotors[i];
    if (std::optional<CaseSettingError> e = ValidateRotorSettings(r.settings)) {
      CasePath p = Part(CasePart::kRotors, i);
      p.setting = e->setting;
      return Error(CaseRule::kRotorSetting, p, e->message);
    }
    if (std::optional<GeometryError> e = ValidateRotorGeometry(r.geometry)) {
      CasePath p = Part(CasePart::kRotors, i);
      p.geometry = e->path;
      return Error(CaseRule::kRotorGeometry, p, e->message);
    }
    const std::string name = NameOf(r);
    if (auto [it, inserted] = first.emplace(name, i); !inserted) {
      CasePath p = Part(CasePart::kRotors, i);
      p.setting = &kRotorName;
      CaseError e = Error(CaseRule::kDuplicateRotorName, p,
                          absl::StrCat("duplicate rotor name '", name, "'"));
      e.other = it->second;
      return e;
    }
  }
  return std::nullopt;
}

std::optional<CaseError> CheckReference(const GivenCase& c, int* reference_rotor) {
  int index = 0;
  if (c.reference.rotor) {
    index = -1;
    for (int i = 0; i < static_cast<int>(c.rotors.size()); ++i) {
      if (NameOf(c.rotors[i]) == *c.reference.rotor) index = i;
    }
    if (index < 0) {
      CasePath p = Part(CasePart::kReference);
      p.member = CaseMember::kReferenceRotor;
      return Error(CaseRule::kReferenceRotor, p,
                   absl::StrCat("unknown rotor '", *c.reference.rotor, "'"));
    }
  }
  if (c.reference.point_m) {
    const std::vector<double>& point = *c.reference.point_m;
    CasePath p = Part(CasePart::kReference);
    p.member = CaseMember::kReferencePoint;
    if (point.size() != 3) {
      return Error(CaseRule::kReferencePointCount, p,
                   absl::StrCat("needs 3 values (x, y, z), got ", point.size()));
    }
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(point[i])) {
        p.item = i;
        return Error(CaseRule::kReferencePointValue, p,
                     absl::StrCat("must be finite, got ", point[i]));
      }
    }
  }
  if (reference_rotor != nullptr) *reference_rotor = index;
  return std::nullopt;
}

std::optional<CaseError> CheckCounts(const GivenCase& c) {
  if (c.layers.empty()) {
    return Error(CaseRule::kNoLayer, Part(CasePart::kLayers), "at least one layer needed");
  }
  if (std::optional<std::string> over =
          OverLimit(static_cast<long long>(c.layers.size()), kMaxLayers, "layers")) {
    return Error(CaseRule::kTooManyLayers, Part(CasePart::kLayers), *over);
  }
  if (std::optional<std::string> over =
          OverLimit(static_cast<long long>(c.trim.controls.size()), kMaxControls, "controls")) {
    return Error(CaseRule::kTooManyControls, TrimPartPath(TrimPart::kControls), *over);
  }
  if (std::optional<std::string> over =
          OverLimit(static_cast<long long>(c.trim.targets.size()), kMaxTargets, "targets")) {
    return Error(CaseRule::kTooManyTargets, TrimPartPath(TrimPart::kTargets), *over);
  }
  return std::nullopt;
}

std::optional<CaseError> CheckExternal(const GivenLayer& l, int index) {
  CasePath p = Part(CasePart::kLayers, index);
  p.member = CaseMember::kSolver;
  if (l.external.solver.empty()) {
    return Error(CaseRule::kSolverMissing, p, "required for the external model");
  }
  if (!IsSolverName(l.external.solver)) {
    return Error(
        CaseRule::kSolverName, p,
        absl::StrCat("'", l.external.solver, "' is not a solver name (", kSolverNameRule, ")"));
  }
  for (int k = 0; k < static_cast<int>(l.external.setting_keys.size()); ++k) {
    if (l.external.setting_keys[k].empty()) {
      p.member = CaseMember::kSolverSettings;
      p.item = k;
      return Error(CaseRule::kSolverSettingKey, p, "empty key");
    }
  }
  return std::nullopt;
}

// The work a layer's settings ask of each evaluation, against its limits.
std::optional<CaseError> CheckElements(const GivenCase& c, const GivenLayer& l, int index) {
  const auto rotors = static_cast<long long>(c.rotors.size());
  if (l.model == Model::kActuator) {
    const long long elements = static_cast<long long>(NumberOf(l, kRadial)) *
                               static_cast<long long>(NumberOf(l, kAzimuthal)) * rotors;
    if (std::optional<std::string> over =
            OverLimit(elements, kMaxGridElements, "grid elements (radial x azimuthal x rotors)")) {
      return Error(CaseRule::kGridElements, Part(CasePart::kLayers, index), *over);
    }
    const SettingValue* sectional = Find(l.settings, &kSectionalLoads);
    if (sectional != nullptr && sectional->boolean) {
      if (std::optional<std::string> over =
              OverLimit(elements, kMaxSectionalElements,
                        "sectional-load elements (radial x azimuthal x rotors)")) {
        CasePath p = Part(CasePart::kLayers, index);
        p.layer_setting = &kSectionalLoads;
        return Error(CaseRule::kSectionalElements, p, *over);
      }
    }
  }
  if (l.model == Model::kUnsteady) {
    long long blades = 0;
    for (const GivenRotor& r : c.rotors) {
      const SettingValue* v = Find(r.settings, &kBlades);  // required: checked
      blades += v != nullptr ? static_cast<long long>(v->number) : 0;
    }
    // Each value within its rule (checked): the product is below 2^63.
    const double steps = std::ceil(360.0 / NumberOf(l, kDpsi));
    const double elements = static_cast<double>(blades) * (NumberOf(l, kSpanPanels) + 1) *
                            NumberOf(l, kWakeRevolutions) * steps;
    if (elements > static_cast<double>(kMaxWakeElements)) {
      return Error(CaseRule::kWakeElements, Part(CasePart::kLayers, index),
                   absl::StrCat(static_cast<long long>(elements),
                                " wake elements (blades x (span panels + 1) x wake revolutions "
                                "x steps per revolution) is more than the limit of ",
                                kMaxWakeElements));
    }
  }
  return std::nullopt;
}

std::optional<CaseError> CheckLayers(const GivenCase& c) {
  for (int i = 0; i < static_cast<int>(c.layers.size()); ++i) {
    const GivenLayer& l = c.layers[i];
    if (std::optional<SettingError> e = ValidateLayerSettings(l.model, i, l.settings)) {
      CasePath p = Part(CasePart::kLayers, i);
      p.layer_setting = e->setting;
      return Error(CaseRule::kLayerSetting, p, e->message);
    }
    if (l.model == Model::kExternal) {
      if (std::optional<CaseError> e = CheckExternal(l, i)) return e;
    }
    if (std::optional<CaseError> e = CheckElements(c, l, i)) return e;
  }
  return std::nullopt;
}

// 250000 as "250 000".
std::string Grouped(long long n) {
  const std::string digits = absl::StrCat(n);
  std::string out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out.push_back(' ');
    out.push_back(digits[i]);
  }
  return out;
}

}  // namespace

std::string CaseLimitsTable() {
  const std::pair<const char*, std::string> rows[] = {
      {"rotors", Grouped(kMaxRotors)},
      {"blades per rotor", Grouped(static_cast<long long>(kBlades.hi))},
      {"controls", absl::StrCat(Grouped(kMaxControls), " (every variable of every rotor)")},
      {"targets", absl::StrCat(Grouped(kMaxTargets), " (every load, total and per rotor)")},
      {"layers", Grouped(kMaxLayers)},
      {"entries of a radial table, airfoil stations", Grouped(kMaxTableEntries)},
      {"actuator: radial × azimuthal × rotors", Grouped(kMaxGridElements)},
      {"actuator with `sectional_loads`: radial × azimuthal × rotors",
       Grouped(kMaxSectionalElements)},
      {"unsteady: blades (all rotors) × (span panels + 1) × wake revolutions × steps per "
       "revolution",
       Grouped(kMaxWakeElements)},
      {"`deadline`", absl::StrCat(Grouped(static_cast<long long>(kDeadline.hi / 86400)), " days")},
  };
  std::string out = "| what | limit |\n|---|---|\n";
  for (const auto& [what, limit] : rows) absl::StrAppend(&out, "| ", what, " | ", limit, " |\n");
  return out;
}

std::optional<CaseError> ValidateCasePhysics(const GivenCase& c, int* reference_rotor) {
  if (std::optional<CaseError> e = CheckRotors(c)) return e;
  return CheckReference(c, reference_rotor);
}

std::optional<CaseError> ValidateCase(const GivenCase& c, ValidatedCase* out) {
  ValidatedCase v;
  if (std::optional<CaseError> e = ValidateCasePhysics(c, &v.reference_rotor)) return e;
  if (std::optional<CaseError> e = CheckCounts(c)) return e;
  if (std::optional<CaseError> e = CheckLayers(c)) return e;
  GivenTrimProblem trim = c.trim;
  trim.rotors.clear();
  for (const GivenRotor& r : c.rotors) trim.rotors.push_back(NameOf(r));
  if (std::optional<TrimError> e = ResolveTrimProblem(trim, &v.trim)) {
    CasePath p = Part(CasePart::kTrim);
    p.trim = e->path;
    CaseError error = Error(CaseRule::kTrimProblem, p, e->message);
    error.other = e->other_control;
    return error;
  }
  if (out != nullptr) *out = std::move(v);
  return std::nullopt;
}

}  // namespace rotortrim::core
