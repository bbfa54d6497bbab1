#include "proto/convert/case_convert.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"
#include "core/case_settings.h"
#include "core/layer_settings.h"
#include "core/model_catalogue.h"
#include "core/names.h"
#include "core/rotor_geometry.h"
#include "core/trim_problem.h"
#include "proto/convert/case_fields.h"
#include "proto/convert/layer_fields.h"
#include "server/trim/trim_runner.h"
#include "worker/aero/actuator_model.h"
#include "worker/aero/unsteady_model.h"

namespace rotortrim::convert {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

absl::Status Bad(const std::string& field, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", what));
}

absl::Status CheckFinite(const std::string& field, double v) {
  if (!std::isfinite(v)) return Bad(field, absl::StrCat("must be finite (got ", v, ")"));
  return absl::OkStatus();
}

// An external layer's solver name and settings.
absl::Status CheckExternal(const v1::ExternalSettings& x, const std::string& field) {
  if (x.solver().empty()) return Bad(field + ".solver", "required for the external model");
  if (!IsExternalSolverName(x.solver())) {
    return Bad(
        field + ".solver",
        absl::StrCat("'", x.solver(), "' is not a solver name (letters, digits, '_', '-', '.')"));
  }
  for (const auto& [key, value] : x.settings()) {
    if (key.empty()) return Bad(field + ".settings", "empty key");
  }
  return absl::OkStatus();
}

}  // namespace

namespace {

// Checked by core::ValidateRotorGeometry.
aero::RadialDistribution TableFromProto(const v1::RadialTable& t, double scale) {
  aero::RadialDistribution d;
  for (int i = 0; i < t.r_over_r_size(); ++i) {
    d.r_over_r.push_back(t.r_over_r(i));
    d.value.push_back(t.value(i) * scale);
  }
  return d;
}

// Checked by core::ValidateRotorGeometry.
aero::AirfoilSpec AirfoilFromProto(const v1::Airfoil& af) {
  aero::AirfoilSpec out;
  switch (af.kind_case()) {
    case v1::Airfoil::kC81Path:
      out.kind = aero::AirfoilSpec::Kind::kC81File;
      out.name = af.c81_path();
      break;
    case v1::Airfoil::kLinear:
      out.kind = aero::AirfoilSpec::Kind::kLinear;
      out.lift_slope_per_rad = af.linear().lift_slope_per_rad();
      out.cd0 = af.linear().cd0();
      break;
    default:
      out.kind = aero::AirfoilSpec::Kind::kBuiltin;
      out.name = af.builtin();
  }
  return out;
}

absl::StatusOr<aero::RotorSpec> RotorFromProto(const v1::Rotor& r, const std::string& field,
                                               double speed_of_sound) {
  aero::RotorSpec out;
  if (std::optional<core::CaseSettingError> e =
          core::ValidateRotorSettings(GivenRotorSettings(r))) {
    return Bad(absl::StrCat(field, ".", std::string(e->setting->field)), e->message);
  }
  if (std::optional<core::GeometryError> e = core::ValidateRotorGeometry(GivenRotorGeometryOf(r))) {
    return Bad(absl::StrCat(field, ".", GeometryWireField(r, e->path)), e->message);
  }
  out.name = r.name();
  out.blades = r.blades();
  out.radius_m = r.radius_m();
  out.root_cutout = r.root_cutout();
  if (r.chord_case() == v1::Rotor::kChordM) {
    out.chord_m = aero::RadialDistribution::Constant(r.chord_m());
  } else {
    out.chord_m = TableFromProto(r.chord_table_m(), 1.0);
  }
  if (r.twist_case() == v1::Rotor::kTwistTableDeg) {
    out.twist_table_rad = TableFromProto(r.twist_table_deg(), kDeg);
  } else {
    out.twist_linear_rad = r.twist_deg() * kDeg;  // 0 when not given
  }
  if (r.airfoil_stations_size() == 0) out.airfoil = AirfoilFromProto(r.airfoil());
  for (const v1::AirfoilStation& st : r.airfoil_stations()) {
    // Spanwise stations replace `airfoil` (which may be left unset).
    out.airfoil_stations.push_back(
        aero::AirfoilStation{st.r_over_r(), AirfoilFromProto(st.airfoil())});
  }
  // Checked: exactly one of tip_mach and rpm, each > 0; rotation ccw, cw or
  // unspecified (ccw).
  out.omega_rad_s = RotorOmega(r, speed_of_sound);
  out.rotation = r.rotation() == v1::ROTATION_CW ? aero::Rotation::kCw : aero::Rotation::kCcw;
  for (int i = 0; i < r.hub_m_size(); ++i) out.hub_m[i] = r.hub_m(i);
  // Checked: rigid (or unspecified) without hinge_offset and lock_number, or
  // articulated with its rules.
  out.flap = r.flap() == v1::FLAP_MODEL_ARTICULATED ? aero::FlapModel::kArticulated
                                                    : aero::FlapModel::kRigid;
  out.hinge_offset = r.hinge_offset();
  out.lock_number = r.lock_number();
  return out;
}

}  // namespace

absl::StatusOr<aero::CaseSpec> CaseFromProto(const v1::Case& c) {
  aero::CaseSpec spec;
  spec.name = c.name();
  const v1::Flight& f = c.flight();
  if (std::optional<core::CaseSettingError> e =
          core::ValidateFlightSettings(GivenFlightSettings(f))) {
    return Bad(absl::StrCat("case.flight.", std::string(e->setting->field)), e->message);
  }
  spec.flight.density_kg_m3 = f.density_kg_m3();
  spec.flight.speed_of_sound_m_s = f.speed_of_sound_m_s();
  if (c.rotors_size() == 0) return Bad("case.rotors", "at least one rotor needed");
  std::set<std::string> names;
  for (int i = 0; i < c.rotors_size(); ++i) {
    auto r = RotorFromProto(c.rotors(i), absl::StrCat("case.rotors[", i, "]"),
                            spec.flight.speed_of_sound_m_s);
    if (!r.ok()) return r.status();
    if (!names.insert(r->name).second) {
      return Bad(absl::StrCat("case.rotors[", i, "].name"),
                 absl::StrCat("duplicate rotor name '", r->name, "'"));
    }
    spec.rotors.push_back(std::move(*r));
  }
  const v1::Reference& ref = c.reference();
  spec.reference.rotor_index = ReferenceRotorIndex(c);
  if (spec.reference.rotor_index < 0) {
    return Bad("case.reference.rotor", absl::StrCat("unknown rotor '", ref.rotor(), "'"));
  }
  if (ref.has_point()) {
    if (ref.point_m_size() != 3) {
      return Bad("case.reference.point_m",
                 absl::StrCat("needs 3 values (got ", ref.point_m_size(), ")"));
    }
    for (int i = 0; i < 3; ++i) {
      if (absl::Status s =
              CheckFinite(absl::StrCat("case.reference.point_m[", i, "]"), ref.point_m(i));
          !s.ok())
        return s;
      spec.reference.point_m[i] = ref.point_m(i);
    }
  } else {
    spec.reference.point_m = spec.rotors[spec.reference.rotor_index].hub_m;
  }
  const double tip_speed = spec.rotors[spec.reference.rotor_index].TipSpeed();
  // Checked: exactly one of advance_ratio and speed_m_s, each >= 0.
  spec.flight.speed_m_s = f.freestream_case() == v1::Flight::kAdvanceRatio
                              ? f.advance_ratio() * tip_speed
                              : f.speed_m_s();
  return spec;
}

absl::StatusOr<aero::ActuatorOptions> ActuatorOptionsFromProto(const v1::Layer& layer,
                                                               const std::string& field) {
  if (absl::Status s = CheckLayerSettings(layer, -1, field); !s.ok()) return s;
  aero::ActuatorOptions o;  // the catalogue's defaults
  switch (layer.inflow()) {
    case v1::INFLOW_MODEL_LINEAR:
      o.inflow = aero::InflowKind::kLinear;
      break;
    case v1::INFLOW_MODEL_BEMT:
      o.inflow = aero::InflowKind::kBemt;
      break;
    case v1::INFLOW_MODEL_PITT_PETERS:
      o.inflow = aero::InflowKind::kPittPeters;
      break;
    default:  // checked: unspecified or uniform
      o.inflow = aero::InflowKind::kUniform;
  }
  if (layer.interference() == "none") o.interference = aero::InterferenceKind::kNone;
  if (layer.interference() == "mutual") o.interference = aero::InterferenceKind::kMutual;
  if (layer.wake() == "developing") o.wake = aero::WakeModel::kDeveloping;
  if (layer.tip_loss() == "prandtl") o.tip_loss = aero::TipLoss::kPrandtl;
  o.sectional_loads = layer.sectional_loads();
  if (layer.radial() > 0) o.radial = layer.radial();
  if (layer.azimuthal() > 0) o.azimuthal = layer.azimuthal();
  return o;
}

absl::StatusOr<aero::UnsteadyOptions> UnsteadyOptionsFromProto(const v1::Layer& layer,
                                                               const std::string& field) {
  if (absl::Status s = CheckLayerSettings(layer, -1, field); !s.ok()) return s;
  aero::UnsteadyOptions o;  // the catalogue's defaults
  const v1::UnsteadySettings& u = layer.unsteady();
  if (u.dpsi_deg() > 0) o.dpsi = u.dpsi_deg() * kDeg;
  if (u.span_panels() > 0) o.span_panels = u.span_panels();
  if (u.wake_revolutions() > 0) o.wake_revolutions = u.wake_revolutions();
  if (u.max_revolutions() > 0) o.max_revolutions = u.max_revolutions();
  if (u.periodic_tolerance() > 0) o.periodic_tolerance = u.periodic_tolerance();
  if (u.core() == "lamb_oseen") o.core = aero::VortexCore::kLambOseen;
  if (u.core_radius_chords() > 0) o.core_radius_chords = u.core_radius_chords();
  if (u.far_wake_revolutions() > 0) o.far_wake_revolutions = u.far_wake_revolutions();
  if (u.truncated_wake()) o.far_wake_revolutions = 0;
  o.rollup_at_centroids = !u.rollup_at_root_and_tip();
  if (u.average_revolutions() > 0) o.average_revolutions = u.average_revolutions();
  if (u.cosine_span_spacing()) o.span_spacing = aero::SpanSpacing::kCosine;
  return o;
}

std::vector<aero::RotorControls> RotorControlsFromSlots(const std::vector<double>& slots_rad,
                                                        int rotors) {
  std::vector<aero::RotorControls> out(static_cast<size_t>(rotors));
  for (int r = 0; r < rotors && (r + 1) * trim::kVarsPerRotor <= static_cast<int>(slots_rad.size());
       ++r) {
    const double* x = &slots_rad[static_cast<size_t>(r) * trim::kVarsPerRotor];
    out[r] = {x[trim::kShaft], x[trim::kTheta0], x[trim::kTheta1c], x[trim::kTheta1s]};
  }
  return out;
}

absl::StatusOr<std::vector<aero::RotorControls>> RotorControlsFromProto(
    const aero::CaseSpec& spec,
    const google::protobuf::RepeatedPtrField<v1::ControlValue>& values) {
  std::vector<aero::RotorControls> out(spec.rotors.size());
  std::vector<std::string> rotors;
  for (const aero::RotorSpec& r : spec.rotors) rotors.push_back(r.name);
  for (int i = 0; i < values.size(); ++i) {
    const std::string field = absl::StrCat("controls[", i, "]");
    std::string why;
    const std::optional<int> slot = core::SlotOfControlName(rotors, values[i].name(), &why);
    if (!slot) return Bad(field + ".name", why);
    if (absl::Status s = CheckFinite(field + ".value_deg", values[i].value_deg()); !s.ok())
      return s;
    const double v = values[i].value_deg() * kDeg;
    aero::RotorControls& c = out[*slot / core::kVarsPerRotor];
    double* const vars[core::kVarsPerRotor] = {&c.shaft, &c.theta0, &c.theta1c, &c.theta1s};
    *vars[*slot % core::kVarsPerRotor] = v;
  }
  return out;
}

namespace {

absl::Status CheckCount(const std::string& field, long long n, long long max,
                        const std::string& what) {
  if (n > max) {
    return Bad(field, absl::StrCat(n, " ", what, " is more than the limit of ", max));
  }
  return absl::OkStatus();
}

core::SettingValue BladesValue(const v1::Rotor& rotor) {
  core::SettingValue v;
  v.number = rotor.blades();
  return v;
}

// The size limits (case_convert.h), from the request's raw sizes: cheap, and
// before anything is built from them.
absl::Status CheckSizeLimits(const v1::TrimRequest& r) {
  const v1::Case& c = r.case_();
  if (auto s = CheckCount("case.rotors", c.rotors_size(), kMaxRotors, "rotors"); !s.ok()) return s;
  long long blades_total = 0;
  for (int i = 0; i < c.rotors_size(); ++i) {
    const v1::Rotor& rotor = c.rotors(i);
    const std::string f = absl::StrCat("case.rotors[", i, "]");
    // A count outside its rule is refused by the case's own rules (CaseFromProto).
    const bool blades_valid = !core::ValueViolation(core::kBlades, BladesValue(rotor));
    blades_total += blades_valid ? rotor.blades() : 0;
    if (auto s = CheckCount(f + ".airfoil_stations", rotor.airfoil_stations_size(),
                            kMaxTableEntries, "airfoil stations");
        !s.ok()) {
      return s;
    }
    for (const auto& [name, table] : {std::pair{".chord_table_m", &rotor.chord_table_m()},
                                      {".twist_table_deg", &rotor.twist_table_deg()}}) {
      if (auto s = CheckCount(f + name, std::max(table->r_over_r_size(), table->value_size()),
                              kMaxTableEntries, "table entries");
          !s.ok()) {
        return s;
      }
    }
  }
  if (auto s = CheckCount("controls", r.controls_size(), kMaxControls, "controls"); !s.ok()) {
    return s;
  }
  if (auto s = CheckCount("targets", r.targets_size(), kMaxTargets, "targets"); !s.ok()) return s;
  if (auto s = CheckCount("layers", r.layers_size(), kMaxLayers, "layers"); !s.ok()) return s;
  for (int i = 0; i < r.layers_size(); ++i) {
    const v1::Layer& l = r.layers(i);
    const std::string f = absl::StrCat("layers[", i, "]");
    if (l.model() == "actuator" || l.model().empty()) {
      const long long radial = l.radial() > 0 ? l.radial() : aero::ActuatorOptions{}.radial;
      const long long azimuthal =
          l.azimuthal() > 0 ? l.azimuthal() : aero::ActuatorOptions{}.azimuthal;
      const long long elements = radial * azimuthal * c.rotors_size();
      if (auto s = CheckCount(f, elements, kMaxGridElements,
                              "grid elements (radial x azimuthal x rotors)");
          !s.ok()) {
        return s;
      }
      if (l.sectional_loads()) {
        if (auto s = CheckCount(f + ".sectional_loads", elements, kMaxSectionalElements,
                                "sectional-load elements (radial x azimuthal x rotors)");
            !s.ok()) {
          return s;
        }
      }
    } else if (l.model() == "unsteady") {
      const aero::UnsteadyOptions d;
      const v1::UnsteadySettings& u = l.unsteady();
      const double dpsi = u.dpsi_deg() > 0 ? u.dpsi_deg() * kDeg : d.dpsi;
      if (!(dpsi > 0) || !std::isfinite(dpsi)) continue;  // the model's own check names it
      const double steps = std::ceil(2 * std::numbers::pi / dpsi);
      const long long panels = u.span_panels() > 0 ? u.span_panels() : d.span_panels;
      const long long revolutions =
          u.wake_revolutions() > 0 ? u.wake_revolutions() : d.wake_revolutions;
      const double elements =
          static_cast<double>(blades_total) * (panels + 1) * revolutions * steps;
      if (elements > static_cast<double>(kMaxWakeElements)) {
        return Bad(f + ".unsteady",
                   absl::StrCat(static_cast<long long>(elements),
                                " wake elements (blades x (span panels + 1) x wake revolutions "
                                "x steps per revolution) is more than the limit of ",
                                kMaxWakeElements));
      }
    }
  }
  return absl::OkStatus();
}

// The request's trim problem, as given (0 on the wire: a layer tolerance
// not given).
core::GivenTrimProblem GivenTrimProblemOf(const v1::TrimRequest& r,
                                          const std::vector<std::string>& rotors) {
  core::GivenTrimProblem g;
  g.rotors = rotors;
  for (const v1::ControlSpec& c : r.controls()) {
    g.controls.push_back(core::GivenControl{
        c.name(), c.init_deg(), c.frozen(), {c.drives().begin(), c.drives().end()}});
  }
  for (const v1::Target& t : r.targets()) {
    g.targets.push_back(core::GivenTarget{t.rotor(), t.load(), t.value()});
  }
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
std::string WireField(const core::TrimPath& p) {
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

}  // namespace

absl::StatusOr<ValidatedRequest> ValidateRequest(const v1::TrimRequest& request) {
  if (absl::Status s = CheckSizeLimits(request); !s.ok()) return s;
  ValidatedRequest out;
  auto spec = CaseFromProto(request.case_());
  if (!spec.ok()) return spec.status();
  out.case_spec = std::move(*spec);
  const auto& rotors = out.case_spec.rotors;

  out.trim.rotor_names.reserve(rotors.size());
  for (const aero::RotorSpec& r : rotors) out.trim.rotor_names.push_back(r.name);

  if (request.layers_size() == 0) return Bad("layers", "at least one layer needed");
  for (int i = 0; i < request.layers_size(); ++i) {
    const v1::Layer& l = request.layers(i);
    const std::string field = absl::StrCat("layers[", i, "]");
    if (absl::Status s = CheckLayerSettings(l, i, field); !s.ok()) return s;
    if (l.model() == "external") {
      if (absl::Status s = CheckExternal(l.external(), field + ".external"); !s.ok()) return s;
    }
  }
  core::ResolvedTrimProblem problem;
  if (std::optional<core::TrimError> e =
          core::ResolveTrimProblem(GivenTrimProblemOf(request, out.trim.rotor_names), &problem)) {
    return Bad(WireField(e->path), e->other_control < 0 ? e->message
                                                        : absl::StrCat(e->message, " (controls[",
                                                                       e->other_control, "])"));
  }
  for (const core::ResolvedControl& c : problem.controls) {
    trim::ControlDef d;
    d.name = c.name;
    for (int slot : c.slots) {
      d.slots.push_back(trim::ControlSlot{
          slot / trim::kVarsPerRotor, static_cast<trim::ControlVar>(slot % trim::kVarsPerRotor)});
    }
    d.initial_rad = c.init_deg * kDeg;
    d.frozen = c.frozen;
    out.trim.controls.push_back(std::move(d));
  }
  for (const core::ResolvedTarget& t : problem.targets) {
    out.trim.targets.push_back(
        trim::TargetDef{static_cast<trim::LoadIndex>(t.load), t.rotor, t.value, t.tolerance});
  }
  for (int i = 0; i < request.layers_size(); ++i) {
    const v1::Layer& l = request.layers(i);
    trim::LayerSpec ls;
    ls.model = l.model();
    if (l.jacobian() == "broyden") ls.jacobian = trim::LayerJacobian::kBroyden;
    if (l.jacobian() == "lower-layer") ls.jacobian = trim::LayerJacobian::kLowerLayer;
    ls.jacobian_refresh = !l.jacobian_no_refresh();
    ls.path_simplex = l.first_jacobian() != "fd";
    ls.tolerances = problem.layers[i].tolerances;
    if (l.max_iterations() > 0) ls.max_iterations = l.max_iterations();
    if (l.jacobian_step_deg() > 0) ls.jacobian_step_rad = l.jacobian_step_deg() * kDeg;
    if (l.step_limit_deg() > 0) ls.step_limit_rad = l.step_limit_deg() * kDeg;
    for (double v : l.start_shift_deg()) ls.start_shift_rad.push_back(v * kDeg);
    for (double v : l.initial_jacobian_per_deg()) ls.initial_jacobian.push_back(v / kDeg);
    // Workers advertise each external solver they run as "external:NAME".
    if (ls.model == "external") ls.model = ExternalModelName(l.external().solver());
    out.trim.layers.push_back(ls);
  }
  return out;
}

}  // namespace rotortrim::convert
