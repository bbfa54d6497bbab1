#include "core/trim_problem.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/names.h"

namespace rotortrim::core {
namespace {

// A user's name in a message, printable whatever it holds.
std::string Quoted(std::string_view name) {
  return absl::StrCat("'", absl::CHexEscape(absl::string_view(name.data(), name.size())), "'");
}

TrimError Error(TrimRule rule, TrimPath path, std::string message, int other_control = -1) {
  return TrimError{rule, path, std::move(message), other_control};
}

TrimPath At(TrimPart part, int index = -1, TrimMember member = TrimMember::kNone, int item = -1) {
  return TrimPath{part, index, member, item};
}

std::optional<std::string> AngleViolation(double deg) {
  if (!std::isfinite(deg)) return absl::StrCat("must be finite, got ", deg);
  if (std::abs(deg) > kMaxControlDeg) {
    return absl::StrCat("must be within [-", kMaxControlDeg, ", ", kMaxControlDeg,
                        "] degrees, got ", deg);
  }
  return std::nullopt;
}

std::optional<std::string> ToleranceViolation(double v) {
  if (!std::isfinite(v) || v <= 0) return absl::StrCat("must be > 0, got ", v);
  return std::nullopt;
}

// The controls: their rules, and their resolution into slots.
std::optional<TrimError> ResolveControls(const GivenTrimProblem& g, ResolvedTrimProblem* out) {
  const int slot_count = static_cast<int>(g.rotors.size()) * kVarsPerRotor;
  // Pass 1: names and values, and the slots given on their own.
  std::set<std::string_view> names;
  std::vector<int> listed(static_cast<size_t>(slot_count), -1);  // slot -> given control
  std::vector<int> links;                                        // given indices of linked ones
  for (int i = 0; i < static_cast<int>(g.controls.size()); ++i) {
    const GivenControl& c = g.controls[i];
    if (c.name.empty()) {
      return Error(TrimRule::kControlNameEmpty, At(TrimPart::kControls, i, TrimMember::kName),
                   "must not be empty");
    }
    if (!names.insert(c.name).second) {
      return Error(TrimRule::kControlGivenTwice, At(TrimPart::kControls, i, TrimMember::kName),
                   absl::StrCat("control ", Quoted(c.name), " given twice"));
    }
    const bool linked = c.name.find('.') == std::string::npos;
    if (linked && !IsPlainName(c.name)) {
      return Error(TrimRule::kLinkedControlName, At(TrimPart::kControls, i, TrimMember::kName),
                   absl::StrCat("linked control ", Quoted(c.name), ": ", kPlainNameRule));
    }
    if (!linked) {
      std::string why;
      const std::optional<int> slot = SlotOfControlName(g.rotors, c.name, &why);
      if (!slot) {
        return Error(TrimRule::kControlSlot, At(TrimPart::kControls, i, TrimMember::kName), why);
      }
      listed[*slot] = i;
    }
    if (std::optional<std::string> v = AngleViolation(c.init_deg)) {
      return Error(TrimRule::kControlAngle, At(TrimPart::kControls, i, TrimMember::kInit), *v);
    }
    if (linked && c.drives.empty()) {
      return Error(TrimRule::kLinkedDrivesNothing, At(TrimPart::kControls, i, TrimMember::kDrives),
                   absl::StrCat("linked control ", Quoted(c.name),
                                " drives nothing: give a non-empty list of ROTOR.VAR (a control "
                                "that is not linked is named ROTOR.VAR)"));
    }
    if (!linked && !c.drives.empty()) {
      return Error(
          TrimRule::kOnlyLinkedDrives, At(TrimPart::kControls, i, TrimMember::kDrives),
          absl::StrCat("only a linked control (a name without '.') drives other controls; ",
                       Quoted(c.name), " is ROTOR.VAR"));
    }
    if (linked) links.push_back(i);
  }
  // Pass 2: the slots of the linked controls.
  std::vector<int> driven(static_cast<size_t>(slot_count), -1);  // slot -> linked control
  std::vector<std::vector<int>> link_slots(g.controls.size());
  for (int i : links) {
    const GivenControl& c = g.controls[i];
    for (int k = 0; k < static_cast<int>(c.drives.size()); ++k) {
      const TrimPath at = At(TrimPart::kControls, i, TrimMember::kDrives, k);
      const std::string& name = c.drives[k];
      std::string why;
      const std::optional<int> slot = SlotOfControlName(g.rotors, name, &why);
      if (!slot) return Error(TrimRule::kDrivenSlot, at, why);
      if (driven[*slot] == i) {
        return Error(TrimRule::kDrivenTwice, at, absl::StrCat(Quoted(name), " given twice"));
      }
      if (driven[*slot] >= 0) {
        return Error(TrimRule::kDrivenByTwo, at,
                     absl::StrCat(Quoted(name), " is already driven by the linked control ",
                                  Quoted(g.controls[driven[*slot]].name)),
                     driven[*slot]);
      }
      if (listed[*slot] >= 0) {
        return Error(TrimRule::kDrivenAndListed, at,
                     absl::StrCat("a driven control cannot be set itself: ", Quoted(name),
                                  " is also given as its own control"),
                     listed[*slot]);
      }
      driven[*slot] = i;
      link_slots[i].push_back(*slot);
    }
  }
  // In slot order.
  std::vector<bool> placed(g.controls.size(), false);
  for (int slot = 0; slot < slot_count; ++slot) {
    ResolvedControl r;
    if (const int li = driven[slot]; li >= 0) {
      if (placed[li]) continue;
      placed[li] = true;
      const GivenControl& c = g.controls[li];
      r = ResolvedControl{c.name, link_slots[li], c.init_deg, c.frozen, true};
    } else {
      r.name = SlotName(g.rotors, slot);
      r.slots = {slot};
      if (const int i = listed[slot]; i >= 0) {
        r.init_deg = g.controls[i].init_deg;
        r.frozen = g.controls[i].frozen;
      }
    }
    out->free_controls += r.frozen ? 0 : 1;
    out->controls.push_back(std::move(r));
  }
  if (out->free_controls == 0) {
    return Error(TrimRule::kNoFreeControl, At(TrimPart::kControls),
                 "no free control (every control is frozen): nothing to trim");
  }
  return std::nullopt;
}

std::optional<TrimError> ResolveTargets(const GivenTrimProblem& g, ResolvedTrimProblem* out) {
  if (g.targets.empty()) {
    return Error(TrimRule::kNoTarget, At(TrimPart::kTargets), "at least one target needed");
  }
  std::set<std::string> seen;
  for (int i = 0; i < static_cast<int>(g.targets.size()); ++i) {
    const GivenTarget& t = g.targets[i];
    ResolvedTarget r;
    const auto load = std::find_if(kLoadNames.begin(), kLoadNames.end(),
                                   [&](const char* l) { return t.load == l; });
    if (load == kLoadNames.end()) {
      return Error(TrimRule::kTargetLoad, At(TrimPart::kTargets, i, TrimMember::kLoad),
                   absl::StrCat("unknown load ", Quoted(t.load),
                                " (known: ", absl::StrJoin(kLoadNames, ", "),
                                "; ROTOR.LOAD for one rotor's share)"));
    }
    r.load = static_cast<int>(load - kLoadNames.begin());
    if (!t.rotor.empty()) {
      const auto rotor = std::find(g.rotors.begin(), g.rotors.end(), t.rotor);
      if (rotor == g.rotors.end()) {
        return Error(TrimRule::kTargetRotor, At(TrimPart::kTargets, i, TrimMember::kRotor),
                     absl::StrCat("unknown rotor ", Quoted(t.rotor)));
      }
      r.rotor = static_cast<int>(rotor - g.rotors.begin());
    }
    const std::string name = t.rotor.empty() ? t.load : absl::StrCat(t.rotor, ".", t.load);
    if (!seen.insert(name).second) {
      return Error(TrimRule::kTargetGivenTwice, At(TrimPart::kTargets, i, TrimMember::kName),
                   absl::StrCat("target ", Quoted(name), " given twice"));
    }
    if (!std::isfinite(t.value)) {
      return Error(TrimRule::kTargetValue, At(TrimPart::kTargets, i, TrimMember::kValue),
                   absl::StrCat("must be finite, got ", t.value));
    }
    r.value = t.value;
    out->targets.push_back(r);
  }
  const int n = static_cast<int>(g.targets.size());
  if (n > out->free_controls) {
    const bool any_linked = std::any_of(out->controls.begin(), out->controls.end(),
                                        [](const ResolvedControl& c) { return c.linked; });
    return Error(TrimRule::kMoreTargetsThanFree, At(TrimPart::kTargets),
                 absl::StrCat(n, " targets but only ", out->free_controls,
                              out->free_controls == 1 ? " free control" : " free controls",
                              any_linked ? " (a linked control counts once)" : ""));
  }
  return std::nullopt;
}

// A tolerance's given values: their rule, at `part` / `index`.
std::optional<TrimError> CheckTolerance(const GivenTolerance& t, TrimRule rule, TrimPart part,
                                        int index) {
  if (t.force) {
    if (std::optional<std::string> v = ToleranceViolation(*t.force)) {
      return Error(rule, At(part, index, TrimMember::kForce), *v);
    }
  }
  if (t.moment) {
    if (std::optional<std::string> v = ToleranceViolation(*t.moment)) {
      return Error(rule, At(part, index, TrimMember::kMoment), *v);
    }
  }
  return std::nullopt;
}

std::optional<TrimError> ResolveLayer(const GivenTrimProblem& g, int i, ResolvedTrimProblem* out) {
  const GivenLayerTrim& l = g.layers[i];
  ResolvedLayerTrim r;
  if (std::optional<TrimError> e =
          CheckTolerance(l.tolerance, TrimRule::kLayerTolerance, TrimPart::kLayers, i)) {
    return e;
  }
  if (l.tolerance.force || l.tolerance.moment) {
    for (const ResolvedTarget& t : out->targets) {
      const std::optional<double>& own =
          t.load < kForceLoads ? l.tolerance.force : l.tolerance.moment;
      r.tolerances.push_back(own ? *own : t.tolerance);
    }
  }
  const size_t n_free = static_cast<size_t>(out->free_controls);
  const size_t n_targets = out->targets.size();
  if (!l.start_shift_deg.empty()) {
    const TrimPath at = At(TrimPart::kLayers, i, TrimMember::kStartShift);
    if (i == 0) {
      return Error(TrimRule::kStartShiftOnFirst, at,
                   "the first layer starts from the controls' init values (this is the first "
                   "layer)");
    }
    if (l.start_shift_deg.size() != n_free) {
      return Error(TrimRule::kStartShiftCount, at,
                   absl::StrCat(l.start_shift_deg.size(), " entries, expected ", n_free,
                                " (one per free control)"));
    }
    for (int k = 0; k < static_cast<int>(n_free); ++k) {
      if (!std::isfinite(l.start_shift_deg[k])) {
        return Error(TrimRule::kStartShiftValue,
                     At(TrimPart::kLayers, i, TrimMember::kStartShift, k),
                     absl::StrCat("must be finite, got ", l.start_shift_deg[k]));
      }
    }
  }
  if (!l.initial_jacobian_per_deg.empty()) {
    const TrimPath at = At(TrimPart::kLayers, i, TrimMember::kInitialJacobian);
    if (l.jacobian.empty() || l.jacobian == "fd") {
      return Error(TrimRule::kInitialJacobianFd, at,
                   "only with jacobian broyden or lower-layer (not fd)");
    }
    if (l.initial_jacobian_per_deg.size() != n_targets * n_free) {
      return Error(
          TrimRule::kInitialJacobianCount, at,
          absl::StrCat(l.initial_jacobian_per_deg.size(), " entries, expected ", n_targets * n_free,
                       " (", n_targets, " targets x ", n_free, " free controls, row-major)"));
    }
    for (int k = 0; k < static_cast<int>(l.initial_jacobian_per_deg.size()); ++k) {
      if (!std::isfinite(l.initial_jacobian_per_deg[k])) {
        return Error(TrimRule::kInitialJacobianValue,
                     At(TrimPart::kLayers, i, TrimMember::kInitialJacobian, k),
                     absl::StrCat("must be finite, got ", l.initial_jacobian_per_deg[k]));
      }
    }
  }
  out->layers.push_back(std::move(r));
  return std::nullopt;
}

}  // namespace

std::optional<int> SlotOfControlName(const std::vector<std::string>& rotors, std::string_view name,
                                     std::string* why) {
  const size_t dot = name.find('.');
  if (dot == std::string_view::npos) {
    *why = absl::StrCat(Quoted(name), " is not ROTOR.VAR with VAR in ",
                        absl::StrJoin(kControlVarNames, ", "));
    return std::nullopt;
  }
  const std::string_view rotor = name.substr(0, dot), var = name.substr(dot + 1);
  const auto r = std::find(rotors.begin(), rotors.end(), rotor);
  if (r == rotors.end()) {
    *why = absl::StrCat("unknown rotor ", Quoted(rotor), " in ", Quoted(name));
    return std::nullopt;
  }
  for (int v = 0; v < kVarsPerRotor; ++v) {
    if (var == kControlVarNames[v]) {
      return static_cast<int>(r - rotors.begin()) * kVarsPerRotor + v;
    }
  }
  *why = absl::StrCat("unknown control variable ", Quoted(var),
                      " (known: ", absl::StrJoin(kControlVarNames, ", "), ")");
  return std::nullopt;
}

std::string SlotName(const std::vector<std::string>& rotors, int slot) {
  return absl::StrCat(rotors[slot / kVarsPerRotor], ".", kControlVarNames[slot % kVarsPerRotor]);
}

std::optional<TrimError> ResolveTrimProblem(const GivenTrimProblem& given,
                                            ResolvedTrimProblem* out) {
  *out = ResolvedTrimProblem{};
  if (std::optional<TrimError> e = ResolveControls(given, out)) return e;
  if (std::optional<TrimError> e = ResolveTargets(given, out)) return e;
  if (std::optional<TrimError> e =
          CheckTolerance(given.tolerance, TrimRule::kTolerance, TrimPart::kTolerance, -1)) {
    return e;
  }
  out->force_tolerance = given.tolerance.force.value_or(kDefaultForceTolerance);
  out->moment_tolerance = given.tolerance.moment.value_or(kDefaultMomentTolerance);
  for (ResolvedTarget& t : out->targets) {
    t.tolerance = t.load < kForceLoads ? out->force_tolerance : out->moment_tolerance;
  }
  for (int i = 0; i < static_cast<int>(given.layers.size()); ++i) {
    if (std::optional<TrimError> e = ResolveLayer(given, i, out)) return e;
  }
  return std::nullopt;
}

}  // namespace rotortrim::core
