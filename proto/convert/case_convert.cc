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
#include "core/case.h"
#include "core/case_settings.h"
#include "core/layer_settings.h"
#include "core/model_catalogue.h"
#include "core/names.h"
#include "core/rotor_geometry.h"
#include "core/trim_problem.h"
#include "proto/convert/case_fields.h"
#include "proto/convert/case_given.h"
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

// A rotor whose rules hold (core::ValidateCasePhysics).
aero::RotorSpec RotorFromProto(const v1::Rotor& r, double speed_of_sound) {
  aero::RotorSpec out;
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

// A case whose physics' rules hold (core::ValidateCasePhysics), with its
// reference rotor.
aero::CaseSpec SpecFromProto(const v1::Case& c, int reference_rotor) {
  aero::CaseSpec spec;
  spec.name = c.name();
  const v1::Flight& f = c.flight();
  spec.flight.density_kg_m3 = f.density_kg_m3();
  spec.flight.speed_of_sound_m_s = f.speed_of_sound_m_s();
  for (const v1::Rotor& r : c.rotors()) {
    spec.rotors.push_back(RotorFromProto(r, spec.flight.speed_of_sound_m_s));
  }
  spec.reference.rotor_index = reference_rotor;
  const v1::Reference& ref = c.reference();
  if (ref.has_point()) {
    for (int i = 0; i < 3; ++i) spec.reference.point_m[i] = ref.point_m(i);
  } else {
    spec.reference.point_m = spec.rotors[reference_rotor].hub_m;
  }
  const double tip_speed = spec.rotors[reference_rotor].TipSpeed();
  // Checked: exactly one of advance_ratio and speed_m_s, each >= 0.
  spec.flight.speed_m_s = f.freestream_case() == v1::Flight::kAdvanceRatio
                              ? f.advance_ratio() * tip_speed
                              : f.speed_m_s();
  return spec;
}

}  // namespace

absl::StatusOr<aero::CaseSpec> CaseFromProto(const v1::Case& c) {
  int reference_rotor = 0;
  if (std::optional<core::CaseError> e =
          core::ValidateCasePhysics(GivenCasePhysicsOf(c), &reference_rotor)) {
    return CaseErrorStatus(c, *e);
  }
  return SpecFromProto(c, reference_rotor);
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
  // The far wake's turns when it is on (0 in the typed options: no far wake).
  o.far_wake_revolutions = !u.far_wake()                  ? 0.0
                           : u.far_wake_revolutions() > 0 ? u.far_wake_revolutions()
                                                          : core::kFarWakeRevolutions.default_value;
  o.rollup_at_centroids = u.centroid_rollup();
  if (u.average_revolutions() > 0) o.average_revolutions = u.average_revolutions();
  if (u.cosine_span_spacing()) o.span_spacing = aero::SpanSpacing::kCosine;
  return o;
}

namespace {

// A layer's model settings, typed (its rules hold: core::ValidateCase).
absl::StatusOr<core::ModelSettings> ModelSettingsFromProto(const v1::Layer& l) {
  switch (core::ModelFromName(l.model()).value_or(core::Model::kAnalytic)) {
    case core::Model::kActuator: {
      absl::StatusOr<aero::ActuatorOptions> o = ActuatorOptionsFromProto(l, "layer");
      if (!o.ok()) return o.status();
      return *o;
    }
    case core::Model::kUnsteady: {
      absl::StatusOr<aero::UnsteadyOptions> o = UnsteadyOptionsFromProto(l, "layer");
      if (!o.ok()) return o.status();
      return *o;
    }
    case core::Model::kExternal:
      return core::ExternalSettings{
          l.external().solver(), {l.external().settings().begin(), l.external().settings().end()}};
    case core::Model::kAnalytic:
      break;
  }
  return core::AnalyticTestSettings{l.analytic_test().delay_ms(), l.analytic_test().error()};
}

}  // namespace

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

absl::StatusOr<ValidatedRequest> ValidateRequest(const v1::TrimRequest& request) {
  absl::StatusOr<core::GivenCase> given = GivenCaseOf(request);
  if (!given.ok()) return given.status();
  core::ValidatedCase valid;
  if (std::optional<core::CaseError> e = core::ValidateCase(*given, &valid)) {
    return CaseErrorStatus(request, *e);
  }
  ValidatedRequest out;
  out.case_spec = SpecFromProto(request.case_(), valid.reference_rotor);
  for (const aero::RotorSpec& r : out.case_spec.rotors) out.trim.rotor_names.push_back(r.name);
  const core::ResolvedTrimProblem& problem = valid.trim;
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
    absl::StatusOr<core::ModelSettings> model = ModelSettingsFromProto(l);
    if (!model.ok()) return model.status();
    out.models.push_back(std::move(*model));
  }
  return out;
}

}  // namespace rotortrim::convert
