#include "proto/convert/case_given.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "proto/convert/case_fields.h"
#include "proto/convert/layer_fields.h"

namespace rotortrim::convert {
namespace {

core::GivenTrimProblem GivenTrimProblemOf(const v1::TrimRequest& r) {
  core::GivenTrimProblem g;
  for (const v1::ControlSpec& c : r.controls()) {
    g.controls.push_back(core::GivenControl{
        c.name(), c.init_deg(), c.frozen(), {c.drives().begin(), c.drives().end()}});
  }
  for (const v1::Target& t : r.targets()) {
    g.targets.push_back(core::GivenTarget{t.rotor(), t.load(), t.value()});
  }
  // The case's tolerances are always on the wire (the parser writes its
  // defaults); a layer's are given when not 0.
  g.tolerance = {r.tolerance().force(), r.tolerance().moment()};
  for (const v1::Layer& l : r.layers()) {
    core::GivenLayerTrim lt;
    lt.jacobian = l.jacobian();
    if (l.tolerance().force() != 0) lt.tolerance.force = l.tolerance().force();
    if (l.tolerance().moment() != 0) lt.tolerance.moment = l.tolerance().moment();
    lt.start_shift_deg.assign(l.start_shift_deg().begin(), l.start_shift_deg().end());
    lt.initial_jacobian_per_deg.assign(l.initial_jacobian_per_deg().begin(),
                                       l.initial_jacobian_per_deg().end());
    g.layers.push_back(std::move(lt));
  }
  return g;
}

// The wire field of a trim problem's path: "controls[2].drives[1]".
std::string TrimWireField(const core::TrimPath& p) {
  using M = core::TrimMember;
  std::string f;
  switch (p.part) {
    case core::TrimPart::kControls:
      f = "controls";
      break;
    case core::TrimPart::kTargets:
      f = "targets";
      break;
    case core::TrimPart::kTolerance:
      f = "tolerance";
      break;
    case core::TrimPart::kLayers:
      f = "layers";
      break;
  }
  if (p.index >= 0) absl::StrAppend(&f, "[", p.index, "]");
  const bool layer = p.part == core::TrimPart::kLayers;
  switch (p.member) {
    case M::kNone:
      break;
    case M::kName:
      f += p.part == core::TrimPart::kTargets ? ".load" : ".name";
      break;
    case M::kInit:
      f += ".init_deg";
      break;
    case M::kDrives:
      f += ".drives";
      break;
    case M::kLoad:
      f += ".load";
      break;
    case M::kRotor:
      f += ".rotor";
      break;
    case M::kValue:
      f += ".value";
      break;
    case M::kForce:
      f += layer ? ".tolerance.force" : ".force";
      break;
    case M::kMoment:
      f += layer ? ".tolerance.moment" : ".moment";
      break;
    case M::kStartShift:
      f += ".start_shift_deg";
      break;
    case M::kInitialJacobian:
      f += ".initial_jacobian_per_deg";
      break;
  }
  if (p.item >= 0) absl::StrAppend(&f, "[", p.item, "]");
  return f;
}

// The wire field of a place in the case's physics or layers.
std::string WireField(const v1::Case& c, const core::CasePath& p) {
  switch (p.part) {
    case core::CasePart::kFlight:
      return p.setting != nullptr ? absl::StrCat("case.flight.", std::string(p.setting->field))
                                  : std::string("case.flight");
    case core::CasePart::kRotors: {
      std::string f = "case.rotors";
      if (p.index < 0) return f;
      absl::StrAppend(&f, "[", p.index, "]");
      if (p.setting != nullptr) return absl::StrCat(f, ".", std::string(p.setting->field));
      if (p.geometry && p.index < c.rotors_size()) {
        return absl::StrCat(f, ".", GeometryWireField(c.rotors(p.index), *p.geometry));
      }
      return f;
    }
    case core::CasePart::kReference:
      if (p.member == core::CaseMember::kReferenceRotor) return "case.reference.rotor";
      return p.item >= 0 ? absl::StrCat("case.reference.point_m[", p.item, "]")
                         : std::string("case.reference.point_m");
    case core::CasePart::kLayers: {
      std::string f = "layers";
      if (p.index < 0) return f;
      absl::StrAppend(&f, "[", p.index, "]");
      if (p.layer_setting != nullptr) {
        return absl::StrCat(f, ".", std::string(p.layer_setting->field));
      }
      if (p.member == core::CaseMember::kSolver) return f + ".external.solver";
      if (p.member == core::CaseMember::kSolverSettings) return f + ".external.settings";
      return f;
    }
    case core::CasePart::kTrim:
      return p.trim ? TrimWireField(*p.trim) : std::string();
  }
  return "";
}

absl::Status Status(const v1::Case& c, const core::CaseError& e) {
  std::string message = absl::StrCat(WireField(c, e.path), ": ", e.message);
  if (e.other >= 0) {
    absl::StrAppend(&message, e.rule == core::CaseRule::kDuplicateRotorName
                                  ? absl::StrCat(" (case.rotors[", e.other, "])")
                                  : absl::StrCat(" (controls[", e.other, "])"));
  }
  return absl::InvalidArgumentError(message);
}

}  // namespace

core::GivenCase GivenCasePhysicsOf(const v1::Case& c) {
  core::GivenCase g;
  g.flight = GivenFlightSettings(c.flight());
  for (const v1::Rotor& r : c.rotors()) {
    g.rotors.push_back(core::GivenRotor{GivenRotorSettings(r), GivenRotorGeometryOf(r)});
  }
  const v1::Reference& ref = c.reference();
  if (!ref.rotor().empty()) g.reference.rotor = ref.rotor();
  if (ref.has_point()) g.reference.point_m.emplace(ref.point_m().begin(), ref.point_m().end());
  return g;
}

absl::StatusOr<core::GivenCase> GivenCaseOf(const v1::TrimRequest& request) {
  core::GivenCase g = GivenCasePhysicsOf(request.case_());
  for (int i = 0; i < request.layers_size(); ++i) {
    const v1::Layer& l = request.layers(i);
    const std::optional<core::Model> model = core::ModelFromName(l.model());
    if (!model) {
      return absl::InvalidArgumentError(
          absl::StrCat("layers[", i, "].model: ", core::UnknownModelMessage(l.model())));
    }
    core::GivenLayer layer;
    layer.model = *model;
    layer.settings = GivenLayerSettings(l);
    layer.external.solver = l.external().solver();
    for (const auto& [key, value] : l.external().settings()) {
      layer.external.setting_keys.push_back(key);
    }
    g.layers.push_back(std::move(layer));
  }
  g.trim = GivenTrimProblemOf(request);
  return g;
}

absl::Status CaseErrorStatus(const v1::TrimRequest& request, const core::CaseError& e) {
  return Status(request.case_(), e);
}

absl::Status CaseErrorStatus(const v1::Case& c, const core::CaseError& e) { return Status(c, e); }

}  // namespace rotortrim::convert
