#include "proto/convert/case_convert.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "server/trim/trim_runner.h"

namespace rotortrim::convert {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr double kDeg = std::numbers::pi / 180.0;

v1::Rotor MakeRotor(const std::string& name, double hub_y) {
  v1::Rotor r;
  r.set_name(name);
  r.set_blades(2);
  r.set_radius_m(0.945);
  r.set_chord_m(0.1);
  r.mutable_airfoil()->set_builtin("naca0012");
  r.set_tip_mach(0.347);
  r.set_rotation(name == "lower" ? v1::ROTATION_CW : v1::ROTATION_CCW);
  r.add_hub_m(0);
  r.add_hub_m(hub_y);
  r.add_hub_m(0);
  r.set_flap(v1::FLAP_MODEL_RIGID);
  return r;
}

v1::ControlSpec Control(const std::string& name, double init_deg, bool frozen = false,
                        std::vector<std::string> drives = {}) {
  v1::ControlSpec c;
  c.set_name(name);
  c.set_init_deg(init_deg);
  c.set_frozen(frozen);
  for (const std::string& d : drives) c.add_drives(d);
  return c;
}

v1::Target Target(const std::string& load, double value, const std::string& rotor = "") {
  v1::Target t;
  t.set_load(load);
  t.set_value(value);
  t.set_rotor(rotor);
  return t;
}

// A coaxial: shaft linked across the rotors, every pitch free but the lower
// theta1s (frozen at 4 deg): 7 free controls.
v1::TrimRequest Coaxial() {
  v1::TrimRequest req;
  v1::Case* c = req.mutable_case_();
  c->set_name("coaxial");
  c->mutable_flight()->set_advance_ratio(0.169);
  c->mutable_flight()->set_density_kg_m3(1.225);
  c->mutable_flight()->set_speed_of_sound_m_s(340.3);
  *c->add_rotors() = MakeRotor("upper", 0.0);
  *c->add_rotors() = MakeRotor("lower", -0.175);
  *req.add_controls() = Control("shaft", 5.0, false, {"upper.shaft", "lower.shaft"});
  for (const char* r : {"upper", "lower"}) {
    for (const char* v : {"theta0", "theta1c", "theta1s"}) {
      const std::string name = absl::StrCat(r, ".", v);
      *req.add_controls() = name == "lower.theta1s" ? Control(name, 4.0, true) : Control(name, 8.0);
    }
  }
  for (const char* l : {"CFX", "CFY", "CFZ", "CMX", "CMY", "CMZ"})
    *req.add_targets() = Target(l, 0);
  req.mutable_tolerance()->set_force(1e-6);
  req.mutable_tolerance()->set_moment(1e-7);
  req.add_layers()->set_model("analytic");
  return req;
}

TEST(ValidateRequest, LinkedControlIsOneControlDrivingItsSlots) {
  absl::StatusOr<ValidatedRequest> v = ValidateRequest(Coaxial());
  ASSERT_TRUE(v.ok()) << v.status();
  const trim::TrimSpec& spec = v->trim;
  EXPECT_THAT(spec.rotor_names, ElementsAre("upper", "lower"));
  // Slot order; the link sits at its first slot (upper.shaft).
  std::vector<std::string> names;
  for (const trim::ControlDef& d : spec.controls) names.push_back(d.name);
  EXPECT_THAT(names, ElementsAre("shaft", "upper.theta0", "upper.theta1c", "upper.theta1s",
                                 "lower.theta0", "lower.theta1c", "lower.theta1s"));
  ASSERT_EQ(spec.controls[0].slots.size(), 2u);
  EXPECT_EQ(spec.controls[0].slots[0], (trim::ControlSlot{0, trim::kShaft}));
  EXPECT_EQ(spec.controls[0].slots[1], (trim::ControlSlot{1, trim::kShaft}));
  EXPECT_DOUBLE_EQ(spec.controls[0].initial_rad, 5.0 * kDeg);
  EXPECT_FALSE(spec.controls[0].frozen);
  EXPECT_TRUE(spec.controls[6].frozen);
  EXPECT_DOUBLE_EQ(spec.controls[6].initial_rad, 4.0 * kDeg);
  // Seven variables (the linked shaft counts once), one frozen: six free for six targets.
  EXPECT_EQ(trim::FreeControls(spec).size(), 6u);
  EXPECT_EQ(spec.targets.size(), 6u);
  const std::vector<double> slots = trim::SlotsFromControls(spec, trim::InitialControls(spec));
  EXPECT_DOUBLE_EQ(slots[0], 5.0 * kDeg);
  EXPECT_DOUBLE_EQ(slots[4], 5.0 * kDeg);
  EXPECT_DOUBLE_EQ(slots[7], 4.0 * kDeg);
}

TEST(ValidateRequest, UnlistedSlotsAreFrozenAtZeroAndTheLinkCountsOnce) {
  v1::TrimRequest req = Coaxial();
  req.clear_controls();
  *req.add_controls() = Control("collective", 9.0, false, {"lower.theta0", "upper.theta0"});
  req.clear_targets();
  *req.add_targets() = Target("CFY", 0.01);
  absl::StatusOr<ValidatedRequest> v = ValidateRequest(req);
  ASSERT_TRUE(v.ok()) << v.status();
  const trim::TrimSpec& spec = v->trim;
  ASSERT_EQ(spec.controls.size(), 7u);  // 8 slots, two of them behind one link
  EXPECT_EQ(spec.controls[1].name, "collective");
  // Drives keep their given order.
  EXPECT_EQ(spec.controls[1].slots[0], (trim::ControlSlot{1, trim::kTheta0}));
  EXPECT_EQ(spec.controls[1].slots[1], (trim::ControlSlot{0, trim::kTheta0}));
  EXPECT_THAT(trim::FreeControls(spec), ElementsAre(1));
  for (int i : {0, 2, 3, 4, 5, 6}) {
    EXPECT_TRUE(spec.controls[i].frozen) << spec.controls[i].name;
    EXPECT_EQ(spec.controls[i].initial_rad, 0.0) << spec.controls[i].name;
  }
  // Two targets for the one free control.
  *req.add_targets() = Target("CMX", 0.0);
  EXPECT_EQ(ValidateRequest(req).status().message(),
            "targets: 2 targets but only 1 free control (a linked control counts once)");
}

TEST(ValidateRequest, PerRotorTargets) {
  v1::TrimRequest req = Coaxial();
  req.clear_targets();
  *req.add_targets() = Target("CFY", 0.02);
  *req.add_targets() = Target("CMY", 0.0, "upper");
  *req.add_targets() = Target("CMY", 0.0);
  absl::StatusOr<ValidatedRequest> v = ValidateRequest(req);
  ASSERT_TRUE(v.ok()) << v.status();
  ASSERT_EQ(v->trim.targets.size(), 3u);
  EXPECT_EQ(v->trim.targets[0].rotor, -1);
  EXPECT_EQ(v->trim.targets[1].rotor, 0);
  EXPECT_EQ(v->trim.targets[1].load, trim::kCMY);
  EXPECT_DOUBLE_EQ(v->trim.targets[1].tolerance, 1e-7);
  EXPECT_EQ(v->trim.targets[2].rotor, -1);
  EXPECT_EQ(trim::TargetName(v->trim, v->trim.targets[1]), "upper.CMY");
  *req.add_targets() = Target("CFY", 0.0, "lower");
  v = ValidateRequest(req);
  ASSERT_TRUE(v.ok()) << v.status();
  EXPECT_EQ(v->trim.targets[3].rotor, 1);
}

TEST(ValidateRequest, RejectsBadLinksAndTargetsNamingTheField) {
  struct Case {
    std::function<void(v1::TrimRequest*)> edit;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](v1::TrimRequest* r) { r->mutable_controls(0)->clear_drives(); },
       "controls[0].drives: linked control 'shaft' drives nothing"},
      // Names become store columns, log fields and table cells.
      {[](v1::TrimRequest* r) { r->mutable_controls(0)->set_name(std::string("sh\0ort", 6)); },
       "controls[0].name: linked control 'sh\\x00ort': must be 1 to 64 letters, digits, '_' or "
       "'-'"},
      {[](v1::TrimRequest* r) { r->mutable_case_()->mutable_rotors(0)->set_name("up per"); },
       "case.rotors[0].name: 'up per': must be 1 to 64 letters, digits, '_' or '-'"},
      {[](v1::TrimRequest* r) { r->mutable_controls(0)->set_drives(1, "upper.shaft"); },
       "controls[0].drives[1]: 'upper.shaft' given twice"},
      {[](v1::TrimRequest* r) { r->mutable_controls(0)->set_drives(1, "tail.shaft"); },
       "controls[0].drives[1]: unknown rotor 'tail' in 'tail.shaft'"},
      {[](v1::TrimRequest* r) { r->mutable_controls(0)->set_drives(1, "lower.tilt"); },
       "controls[0].drives[1]: unknown control variable 'tilt' (known: shaft, theta0, theta1c, "
       "theta1s)"},
      {[](v1::TrimRequest* r) { r->mutable_controls(0)->set_drives(1, "lower"); },
       "controls[0].drives[1]: 'lower' is not ROTOR.VAR"},
      {[](v1::TrimRequest* r) { r->mutable_controls(0)->set_drives(1, "upper.theta0"); },
       "controls[0].drives[1]: a driven control cannot be set itself: 'upper.theta0' is also "
       "given as its own control (controls[1])"},
      {[](v1::TrimRequest* r) {
         *r->add_controls() = Control("pitch", 0, false, {"lower.theta1c", "upper.shaft"});
         r->mutable_controls()->DeleteSubrange(5, 1);  // lower.theta1c
       },
       "controls[6].drives[1]: 'upper.shaft' is already driven by the linked control 'shaft' "
       "(controls[0])"},
      {[](v1::TrimRequest* r) { r->mutable_controls(1)->add_drives("lower.theta0"); },
       "controls[1].drives: only a linked control (a name without '.') drives other controls; "
       "'upper.theta0' is ROTOR.VAR"},
      {[](v1::TrimRequest* r) { r->mutable_controls(2)->set_name("upper.theta0"); },
       "controls[2].name: control 'upper.theta0' given twice"},
      {[](v1::TrimRequest* r) { r->mutable_controls(2)->set_name(""); },
       "controls[2].name: must not be empty"},
      {[](v1::TrimRequest* r) { r->mutable_controls(2)->set_name("upper.theta9"); },
       "controls[2].name: unknown control variable 'theta9'"},
      {[](v1::TrimRequest* r) { r->mutable_controls(0)->set_init_deg(-90.5); },
       "controls[0].init_deg: must be within [-90, 90] degrees, got -90.5"},
      {[](v1::TrimRequest* r) { r->mutable_targets(2)->set_rotor("tail"); },
       "targets[2].rotor: unknown rotor 'tail'"},
      {[](v1::TrimRequest* r) {
         r->mutable_targets(1)->set_rotor("upper");
         r->mutable_targets(2)->set_rotor("upper");
         r->mutable_targets(2)->set_load("CFY");
       },
       "targets[2].load: target 'upper.CFY' given twice"},
      {[](v1::TrimRequest* r) { r->mutable_targets(3)->set_load("CMQ"); },
       "targets[3].load: unknown load 'CMQ'"},
      {[](v1::TrimRequest* r) { *r->add_targets() = Target("CFY", 0.0, "lower"); },
       "targets: 7 targets but only 6 free controls"},
      {[](v1::TrimRequest* r) {
         for (v1::ControlSpec& c : *r->mutable_controls()) c.set_frozen(true);
       },
       "controls: no free control"},
  };
  ASSERT_TRUE(ValidateRequest(Coaxial()).ok());
  for (const Case& c : cases) {
    v1::TrimRequest req = Coaxial();
    c.edit(&req);
    const absl::Status s = ValidateRequest(req).status();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << c.message;
    EXPECT_THAT(std::string(s.message()), ::testing::StartsWith(c.message));
  }
}

TEST(ValidateRequest, ShaftAnglesUpToNinetyDegreesEitherWay) {
  for (double deg : {-90.0, -60.0, 39.8, 90.0}) {
    v1::TrimRequest req = Coaxial();
    req.mutable_controls(0)->set_init_deg(deg);
    absl::StatusOr<ValidatedRequest> v = ValidateRequest(req);
    ASSERT_TRUE(v.ok()) << deg << ": " << v.status();
    EXPECT_DOUBLE_EQ(v->trim.controls[0].initial_rad, deg * kDeg);
  }
}

TEST(CaseFromProto, ArticulatedFlapAndAirfoilStations) {
  v1::Case c = Coaxial().case_();
  v1::Rotor* upper = c.mutable_rotors(0);
  upper->set_root_cutout(0.1);
  upper->set_flap(v1::FLAP_MODEL_ARTICULATED);
  upper->set_hinge_offset(0.05);
  upper->set_lock_number(6.5);
  upper->clear_airfoil();
  v1::AirfoilStation* s0 = upper->add_airfoil_stations();
  s0->set_r_over_r(0.0);
  s0->mutable_airfoil()->set_builtin("naca0012");
  v1::AirfoilStation* s1 = upper->add_airfoil_stations();
  s1->set_r_over_r(0.9);
  s1->mutable_airfoil()->mutable_linear()->set_lift_slope_per_rad(6.0);
  s1->mutable_airfoil()->mutable_linear()->set_cd0(0.012);
  absl::StatusOr<aero::CaseSpec> spec = CaseFromProto(c);
  ASSERT_TRUE(spec.ok()) << spec.status();
  const aero::RotorSpec& r = spec->rotors[0];
  EXPECT_EQ(r.flap, aero::FlapModel::kArticulated);
  EXPECT_DOUBLE_EQ(r.hinge_offset, 0.05);
  EXPECT_DOUBLE_EQ(r.lock_number, 6.5);
  ASSERT_EQ(r.airfoil_stations.size(), 2u);
  EXPECT_DOUBLE_EQ(r.airfoil_stations[0].r_over_r, 0.0);
  EXPECT_EQ(r.airfoil_stations[0].airfoil.kind, aero::AirfoilSpec::Kind::kBuiltin);
  EXPECT_EQ(r.airfoil_stations[0].airfoil.name, "naca0012");
  EXPECT_DOUBLE_EQ(r.airfoil_stations[1].r_over_r, 0.9);
  EXPECT_EQ(r.airfoil_stations[1].airfoil.kind, aero::AirfoilSpec::Kind::kLinear);
  EXPECT_DOUBLE_EQ(r.airfoil_stations[1].airfoil.lift_slope_per_rad, 6.0);
  EXPECT_DOUBLE_EQ(r.airfoil_stations[1].airfoil.cd0, 0.012);
  const aero::RotorSpec& lower = spec->rotors[1];
  EXPECT_EQ(lower.flap, aero::FlapModel::kRigid);
  EXPECT_TRUE(lower.airfoil_stations.empty());
  EXPECT_EQ(lower.airfoil.name, "naca0012");

  struct Case {
    std::function<void(v1::Rotor*)> edit;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](v1::Rotor* r) { r->set_hinge_offset(0.3); },
       "case.rotors[0].hinge_offset: must be in [0, 0.3) (e/R), got 0.3"},
      {[](v1::Rotor* r) { r->set_hinge_offset(-0.01); },
       "case.rotors[0].hinge_offset: must be in [0, 0.3)"},
      {[](v1::Rotor* r) { r->set_hinge_offset(0.15); },
       "case.rotors[0].hinge_offset: must not exceed root_cutout (0.1), got 0.15"},
      {[](v1::Rotor* r) { r->set_lock_number(0); },
       "case.rotors[0].lock_number: missing: an articulated rotor needs its Lock number"},
      {[](v1::Rotor* r) { r->set_lock_number(-1); },
       "case.rotors[0].lock_number: must be > 0, got -1"},
      {[](v1::Rotor* r) { r->set_flap(v1::FLAP_MODEL_RIGID); },
       "case.rotors[0].hinge_offset: only for an articulated rotor"},
      {[](v1::Rotor* r) {
         r->set_flap(v1::FLAP_MODEL_RIGID);
         r->set_hinge_offset(0);
       },
       "case.rotors[0].lock_number: only for an articulated rotor"},
      {[](v1::Rotor* r) { r->set_flap(static_cast<v1::FlapModel>(7)); },
       "case.rotors[0].flap: unknown flap model '7' (known: rigid, articulated)"},
      {[](v1::Rotor* r) { r->mutable_airfoil_stations(1)->set_r_over_r(0.0); },
       "case.rotors[0].airfoil_stations[1].r_over_r: r/R must be strictly increasing, got 0 after "
       "0"},
      {[](v1::Rotor* r) { r->mutable_airfoil_stations(0)->set_r_over_r(-0.5); },
       "case.rotors[0].airfoil_stations[0].r_over_r: r/R must be in [0, 1], got -0.5"},
      {[](v1::Rotor* r) { r->mutable_airfoil_stations(1)->clear_airfoil(); },
       "case.rotors[0].airfoil_stations[1].airfoil: missing"},
      {[](v1::Rotor* r) {
         r->mutable_airfoil_stations(1)->mutable_airfoil()->mutable_linear()->set_cd0(-1);
       },
       "case.rotors[0].airfoil_stations[1].airfoil.linear.cd0: must be >= 0, got -1"},
      {[](v1::Rotor* r) { r->clear_airfoil_stations(); }, "case.rotors[0].airfoil: missing"},
  };
  for (const Case& k : cases) {
    v1::Case bad = c;
    k.edit(bad.mutable_rotors(0));
    const absl::Status st = CaseFromProto(bad).status();
    EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument) << k.message;
    EXPECT_THAT(std::string(st.message()), ::testing::StartsWith(k.message));
  }
}

TEST(ActuatorOptionsFromProto, InflowModelsAndSectionalLoads) {
  v1::Layer l;
  l.set_model("actuator");
  absl::StatusOr<aero::ActuatorOptions> o = ActuatorOptionsFromProto(l, "layers[0]");
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->inflow, aero::InflowKind::kUniform);
  EXPECT_FALSE(o->sectional_loads);
  EXPECT_EQ(o->radial, 40);
  EXPECT_EQ(o->azimuthal, 72);
  l.set_inflow(v1::INFLOW_MODEL_LINEAR);
  l.set_sectional_loads(true);
  l.set_radial(12);
  o = ActuatorOptionsFromProto(l, "layers[0]");
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->inflow, aero::InflowKind::kLinear);
  EXPECT_TRUE(o->sectional_loads);
  EXPECT_EQ(o->radial, 12);
  l.set_inflow(v1::INFLOW_MODEL_PITT_PETERS);
  o = ActuatorOptionsFromProto(l, "layers[0]");
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->inflow, aero::InflowKind::kPittPeters);
  l.set_inflow(v1::INFLOW_MODEL_BEMT);
  o = ActuatorOptionsFromProto(l, "layers[0]");
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->inflow, aero::InflowKind::kBemt);
  EXPECT_EQ(o->interference, aero::InterferenceKind::kAuto);
  EXPECT_EQ(o->wake, aero::WakeModel::kFullyDeveloped);
  l.set_interference("none");
  l.set_wake("developing");
  o = ActuatorOptionsFromProto(l, "layers[0]");
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->interference, aero::InterferenceKind::kNone);
  EXPECT_EQ(o->wake, aero::WakeModel::kDeveloping);
  EXPECT_EQ(o->tip_loss, aero::TipLoss::kNone);
  l.set_tip_loss("prandtl");
  EXPECT_EQ(ActuatorOptionsFromProto(l, "layers[1]").status().message(),
            "layers[1].tip_loss: prandtl is for uniform, linear and pitt-peters inflow (bemt "
            "already applies Prandtl's loss in every annulus)");
  l.set_inflow(v1::INFLOW_MODEL_LINEAR);
  o = ActuatorOptionsFromProto(l, "layers[0]");
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->tip_loss, aero::TipLoss::kPrandtl);
  l.set_tip_loss("");
  l.set_inflow(static_cast<v1::InflowModel>(9));
  EXPECT_EQ(
      ActuatorOptionsFromProto(l, "layers[2]").status().message(),
      "layers[2].inflow: unknown inflow model '9' (known: uniform, linear, pitt-peters, bemt)");
}

TEST(ValidateRequest, LayerJacobianPolicyAndToleranceReachTheTrimSpec) {
  v1::TrimRequest req = Coaxial();
  req.mutable_layers(0)->set_model("actuator");
  v1::Layer* l2 = req.add_layers();
  l2->set_model("unsteady");
  l2->set_jacobian("lower-layer");
  l2->set_jacobian_no_refresh(true);
  l2->mutable_tolerance()->set_force(1e-5);  // moment: the request's
  absl::StatusOr<ValidatedRequest> v = ValidateRequest(req);
  ASSERT_TRUE(v.ok()) << v.status();
  ASSERT_EQ(v->trim.layers.size(), 2u);
  EXPECT_EQ(v->trim.layers[0].jacobian, trim::LayerJacobian::kFiniteDifference);
  EXPECT_TRUE(v->trim.layers[0].tolerances.empty());
  const trim::LayerSpec& ls = v->trim.layers[1];
  EXPECT_EQ(ls.model, "unsteady");
  EXPECT_EQ(ls.jacobian, trim::LayerJacobian::kLowerLayer);
  EXPECT_FALSE(ls.jacobian_refresh);
  EXPECT_THAT(ls.tolerances, ElementsAre(1e-5, 1e-5, 1e-5, 1e-7, 1e-7, 1e-7));
}

TEST(ValidateRequest, EachLayerCarriesItsModelsTypedSettings) {
  v1::TrimRequest req = Coaxial();
  req.mutable_layers(0)->set_model("actuator");
  req.mutable_layers(0)->set_inflow(v1::INFLOW_MODEL_LINEAR);
  req.mutable_layers(0)->set_radial(30);
  v1::Layer* l2 = req.add_layers();
  l2->set_model("unsteady");
  l2->mutable_unsteady()->set_dpsi_deg(5);
  v1::Layer* l3 = req.add_layers();
  l3->set_model("external");
  l3->mutable_external()->set_solver("hmb3.L2");
  (*l3->mutable_external()->mutable_settings())["grid"] = "L2";
  absl::StatusOr<ValidatedRequest> v = ValidateRequest(req);
  ASSERT_TRUE(v.ok()) << v.status();
  ASSERT_EQ(v->models.size(), 3u);
  const auto* actuator = std::get_if<core::ActuatorOptions>(&v->models[0]);
  ASSERT_NE(actuator, nullptr);
  EXPECT_EQ(actuator->inflow, core::InflowKind::kLinear);
  EXPECT_EQ(actuator->radial, 30);
  EXPECT_EQ(actuator->azimuthal, 72);  // the catalogue's default
  const auto* unsteady = std::get_if<core::UnsteadyOptions>(&v->models[1]);
  ASSERT_NE(unsteady, nullptr);
  EXPECT_DOUBLE_EQ(unsteady->dpsi, 5 * kDeg);  // radians
  EXPECT_EQ(unsteady->span_panels, 20);
  const auto* external = std::get_if<core::ExternalSettings>(&v->models[2]);
  ASSERT_NE(external, nullptr);
  EXPECT_EQ(external->solver, "hmb3.L2");
  EXPECT_THAT(external->settings,
              ElementsAre(std::pair<const std::string, std::string>("grid", "L2")));
}

TEST(ValidateRequest, AnExternalLayerDispatchesToItsSolversModelName) {
  v1::TrimRequest req = Coaxial();
  req.mutable_layers(0)->set_model("actuator");
  v1::Layer* l2 = req.add_layers();
  l2->set_model("external");
  l2->mutable_external()->set_solver("hmb3.L2");
  (*l2->mutable_external()->mutable_settings())["grid"] = "L2";
  l2->set_jacobian("broyden");
  absl::StatusOr<ValidatedRequest> v = ValidateRequest(req);
  ASSERT_TRUE(v.ok()) << v.status();
  ASSERT_EQ(v->trim.layers.size(), 2u);
  EXPECT_EQ(v->trim.layers[0].model, "actuator");
  EXPECT_EQ(v->trim.layers[1].model, "external:hmb3.L2");
  EXPECT_EQ(v->trim.layers[1].jacobian, trim::LayerJacobian::kBroyden);
  EXPECT_TRUE(v->trim.layers[1].path_simplex);  // the default first Jacobian
  l2->set_first_jacobian("fd");
  v = ValidateRequest(req);
  ASSERT_TRUE(v.ok()) << v.status();
  EXPECT_FALSE(v->trim.layers[1].path_simplex);
  EXPECT_TRUE(IsExternalSolverName("a-b_c.9"));
  EXPECT_FALSE(IsExternalSolverName(""));
  EXPECT_FALSE(IsExternalSolverName("a b"));
  EXPECT_FALSE(IsExternalSolverName(std::string(65, 'a')));
}

TEST(ValidateRequest, RejectsBadLayerSettingsNamingTheField) {
  struct Case {
    std::function<void(v1::Layer*)> edit;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](v1::Layer* l) { l->set_jacobian("secant"); },
       "layers[0].jacobian: unknown Jacobian policy 'secant' (known: fd, broyden, lower-layer)"},
      {[](v1::Layer* l) { l->set_jacobian("lower-layer"); },
       "layers[0].jacobian: lower-layer needs a previous layer (this is the first layer)"},
      {[](v1::Layer* l) {
         l->set_jacobian("broyden");
         l->set_first_jacobian("secant");
       },
       "layers[0].first_jacobian: unknown first Jacobian 'secant' (known: simplex, fd)"},
      {[](v1::Layer* l) { l->set_first_jacobian("fd"); },
       "layers[0].first_jacobian: only with jacobian: broyden (the other policies measure no first "
       "Jacobian this way)"},
      {[](v1::Layer* l) { l->mutable_tolerance()->set_moment(-1); },
       "layers[0].tolerance.moment: must be > 0, got -1"},
      {[](v1::Layer* l) {
         l->set_model("unsteady");
         l->mutable_unsteady()->set_span_panels(-2);
       },
       "layers[0].unsteady.span_panels: must be in [1, 500], got -2"},
      {[](v1::Layer* l) {
         l->set_model("unsteady");
         l->mutable_unsteady()->set_dpsi_deg(60);
       },
       "layers[0].unsteady.dpsi_deg: must be in (0, 45] degrees, got 60"},
      {[](v1::Layer* l) {
         l->set_model("unsteady");
         l->mutable_unsteady()->set_core("rankine");
       },
       "layers[0].unsteady.core: unknown core model 'rankine' (known: vatistas, lamb_oseen)"},
      {[](v1::Layer* l) {
         l->set_model("unsteady");
         l->mutable_unsteady()->set_max_revolutions(-1);
       },
       "layers[0].unsteady.max_revolutions: must be in [1, 500] revolutions, got -1"},
      {[](v1::Layer* l) { l->mutable_unsteady()->set_span_panels(4); },
       "layers[0].unsteady.span_panels: not a setting of the analytic model (a setting of: "
       "unsteady)"},
      {[](v1::Layer* l) { l->set_model("external"); },
       "layers[0].external.solver: required for the external model"},
      {[](v1::Layer* l) {
         l->set_model("external");
         l->mutable_external()->set_solver("cfd/fine");
       },
       "layers[0].external.solver: 'cfd/fine' is not a solver name (1-64 letters, digits, '_', "
       "'-', "
       "'.')"},
      {[](v1::Layer* l) {
         l->set_model("external");
         l->mutable_external()->set_solver("cfd");
         (*l->mutable_external()->mutable_settings())[""] = "x";
       },
       "layers[0].external.settings: empty key"},
      {[](v1::Layer* l) {
         l->set_model("external");
         l->mutable_external()->set_solver("cfd");
         l->mutable_unsteady()->set_dpsi_deg(5);
       },
       "layers[0].unsteady.dpsi_deg: not a setting of the external model (a setting of: unsteady)"},
      {[](v1::Layer* l) { l->mutable_external()->set_solver("cfd"); },
       "layers[0].external.solver: not a setting of the analytic model (a setting of: external)"},
      {[](v1::Layer* l) { l->set_deadline_s(-1); },
       "layers[0].deadline_s: must be in (0, 2592000] s, got -1"},
      {[](v1::Layer* l) { l->set_deadline_s(1e300); },
       "layers[0].deadline_s: must be in (0, 2592000] s, got 1e+300"},
      {[](v1::Layer* l) { l->set_model("vortex"); },
       "layers[0].model: unknown model 'vortex' (known: actuator, unsteady, external, analytic)"},
      {[](v1::Layer* l) { l->set_wake("developing"); },
       "layers[0].wake: not a setting of the analytic model (a setting of: actuator)"},
      {[](v1::Layer* l) {
         l->set_model("actuator");
         l->set_interference("sometimes");
       },
       "layers[0].interference: unknown interference 'sometimes' (known: auto, none, mutual)"},
      {[](v1::Layer* l) {
         l->set_model("actuator");
         l->set_wake("free");
       },
       "layers[0].wake: unknown wake model 'free' (known: developed, developing)"},
      {[](v1::Layer* l) {
         l->set_model("actuator");
         l->set_tip_loss("goldstein");
       },
       "layers[0].tip_loss: unknown tip loss 'goldstein' (known: none, prandtl)"},
      {[](v1::Layer* l) {
         l->set_model("unsteady");
         l->set_tip_loss("prandtl");
       },
       "layers[0].tip_loss: not a setting of the unsteady model (a setting of: actuator)"},
      {[](v1::Layer* l) { l->mutable_analytic_test()->set_delay_ms(-5); },
       "layers[0].analytic_test.delay_ms: must be in [0, 3600000] ms, got -5"},
      {[](v1::Layer* l) {
         l->set_model("actuator");
         l->mutable_analytic_test()->set_error("boom");
       },
       "layers[0].analytic_test.error: not a setting of the actuator model (a setting of: "
       "analytic)"},
  };
  for (const Case& c : cases) {
    v1::TrimRequest req = Coaxial();
    c.edit(req.mutable_layers(0));
    absl::StatusOr<ValidatedRequest> v = ValidateRequest(req);
    ASSERT_FALSE(v.ok()) << c.message;
    EXPECT_EQ(v.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_EQ(v.status().message(), c.message);
  }
}

TEST(ValidateRequest, WarmStartFieldsConvertToRadiansAndAreChecked) {
  v1::TrimRequest req = Coaxial();  // 6 free controls, 6 targets
  v1::Layer* l2 = req.add_layers();
  l2->set_model("analytic");
  l2->set_jacobian("broyden");
  for (int k = 0; k < 6; ++k) l2->add_start_shift_deg(k == 1 ? 0.5 : 0.0);
  for (int k = 0; k < 36; ++k) l2->add_initial_jacobian_per_deg(k == 0 ? 2e-3 : 0.0);
  absl::StatusOr<ValidatedRequest> v = ValidateRequest(req);
  ASSERT_TRUE(v.ok()) << v.status();
  const trim::LayerSpec& ls = v->trim.layers[1];
  ASSERT_EQ(ls.start_shift_rad.size(), 6u);
  EXPECT_DOUBLE_EQ(ls.start_shift_rad[1], 0.5 * kDeg);
  ASSERT_EQ(ls.initial_jacobian.size(), 36u);
  EXPECT_DOUBLE_EQ(ls.initial_jacobian[0], 2e-3 / kDeg);  // per rad

  struct Case {
    std::function<void(v1::TrimRequest*)> edit;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](v1::TrimRequest* r) { r->mutable_layers(0)->add_start_shift_deg(1); },
       "layers[0].start_shift_deg: the first layer starts from the controls' init values (this "
       "is the first layer)"},
      {[](v1::TrimRequest* r) { r->mutable_layers(1)->add_start_shift_deg(1); },
       "layers[1].start_shift_deg: 7 entries, expected 6 (one per free control)"},
      {[](v1::TrimRequest* r) { r->mutable_layers(1)->set_start_shift_deg(2, NAN); },
       "layers[1].start_shift_deg[2]: must be finite, got nan"},
      {[](v1::TrimRequest* r) { r->mutable_layers(1)->set_jacobian("fd"); },
       "layers[1].initial_jacobian_per_deg: only with jacobian broyden or lower-layer (not fd)"},
      {[](v1::TrimRequest* r) { r->mutable_layers(1)->add_initial_jacobian_per_deg(0); },
       "layers[1].initial_jacobian_per_deg: 37 entries, expected 36 (6 targets x 6 free "
       "controls, row-major)"},
      {[](v1::TrimRequest* r) { r->mutable_layers(1)->set_initial_jacobian_per_deg(5, INFINITY); },
       "layers[1].initial_jacobian_per_deg[5]: must be finite, got inf"},
  };
  for (const Case& c : cases) {
    v1::TrimRequest bad = req;
    c.edit(&bad);
    absl::StatusOr<ValidatedRequest> b = ValidateRequest(bad);
    ASSERT_FALSE(b.ok()) << c.message;
    EXPECT_EQ(b.status().message(), c.message);
  }
}

TEST(UnsteadyOptionsFromProto, ZeroMeansTheDocumentedDefault) {
  v1::Layer l;
  l.set_model("unsteady");
  absl::StatusOr<aero::UnsteadyOptions> o = UnsteadyOptionsFromProto(l, "layers[1]");
  ASSERT_TRUE(o.ok()) << o.status();
  const aero::UnsteadyOptions d;
  EXPECT_DOUBLE_EQ(o->dpsi, 10 * kDeg);
  EXPECT_EQ(o->span_panels, 20);
  EXPECT_EQ(o->wake_revolutions, 8);
  EXPECT_EQ(o->max_revolutions, 24);
  EXPECT_EQ(o->average_revolutions, 12);
  EXPECT_DOUBLE_EQ(o->periodic_tolerance, 1e-4);
  EXPECT_EQ(o->core, aero::VortexCore::kVatistas);
  EXPECT_DOUBLE_EQ(o->core_radius_chords, d.core_radius_chords);
  EXPECT_EQ(o->span_spacing, aero::SpanSpacing::kUniform);
  // The truncated wake with root/tip roll-up by default.
  EXPECT_DOUBLE_EQ(o->far_wake_revolutions, 0);
  EXPECT_FALSE(o->rollup_at_centroids);
  // The far wake on: its default turns, or the given ones.
  l.mutable_unsteady()->set_far_wake(true);
  o = UnsteadyOptionsFromProto(l, "layers[1]");
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_DOUBLE_EQ(o->far_wake_revolutions, 20);
  l.mutable_unsteady()->set_dpsi_deg(5);
  l.mutable_unsteady()->set_core("lamb_oseen");
  l.mutable_unsteady()->set_cosine_span_spacing(true);
  l.mutable_unsteady()->set_far_wake_revolutions(5);
  l.mutable_unsteady()->set_average_revolutions(3);
  o = UnsteadyOptionsFromProto(l, "layers[1]");
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_DOUBLE_EQ(o->dpsi, 5 * kDeg);
  EXPECT_EQ(o->core, aero::VortexCore::kLambOseen);
  EXPECT_EQ(o->span_spacing, aero::SpanSpacing::kCosine);
  EXPECT_DOUBLE_EQ(o->far_wake_revolutions, 5);
  EXPECT_EQ(o->average_revolutions, 3);
  // Centroid roll-up; the far wake off again ends the wake whatever its turns.
  l.mutable_unsteady()->set_centroid_rollup(true);
  l.mutable_unsteady()->set_far_wake(false);
  o = UnsteadyOptionsFromProto(l, "layers[1]");
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_DOUBLE_EQ(o->far_wake_revolutions, 0);
  EXPECT_TRUE(o->rollup_at_centroids);
}

TEST(WithModelDefaults, WritesOutDefaultsSoEqualSettingsLookEqual) {
  v1::TrimRequest req = Coaxial();
  req.mutable_layers(0)->set_model("actuator");
  req.add_layers()->set_model("unsteady");
  const v1::TrimRequest out = WithModelDefaults(req);
  EXPECT_EQ(out.layers(0).inflow(), v1::INFLOW_MODEL_UNIFORM);
  EXPECT_EQ(out.layers(0).radial(), 40);
  EXPECT_EQ(out.layers(0).azimuthal(), 72);
  EXPECT_EQ(out.layers(0).interference(), "auto");
  EXPECT_EQ(out.layers(0).wake(), "developed");
  EXPECT_EQ(out.layers(0).tip_loss(), "none");
  const v1::UnsteadySettings& u = out.layers(1).unsteady();
  EXPECT_DOUBLE_EQ(u.dpsi_deg(), 10);
  EXPECT_EQ(u.span_panels(), 20);
  EXPECT_EQ(u.wake_revolutions(), 8);
  EXPECT_EQ(u.max_revolutions(), 24);
  EXPECT_EQ(u.average_revolutions(), 12);
  EXPECT_DOUBLE_EQ(u.far_wake_revolutions(), 20);
  EXPECT_FALSE(u.far_wake());
  EXPECT_FALSE(u.centroid_rollup());
  EXPECT_DOUBLE_EQ(u.periodic_tolerance(), 1e-4);
  EXPECT_EQ(u.core(), "vatistas");
  // Spelling the defaults out gives the same request.
  v1::TrimRequest spelled = req;
  *spelled.mutable_layers(1)->mutable_unsteady() = u;
  EXPECT_EQ(WithModelDefaults(spelled).SerializeAsString(), out.SerializeAsString());
}

}  // namespace
}  // namespace rotortrim::convert

namespace rotortrim::convert {
namespace {

TEST(RotorControlsFromSlots, EachRotorTakesItsFourSlots) {
  const std::vector<double> slots = {0.1, 0.2, 0.3, 0.4, -0.1, -0.2, -0.3, -0.4};
  const std::vector<aero::RotorControls> c = RotorControlsFromSlots(slots, 2);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].shaft, 0.1);
  EXPECT_EQ(c[0].theta0, 0.2);
  EXPECT_EQ(c[0].theta1c, 0.3);
  EXPECT_EQ(c[0].theta1s, 0.4);
  EXPECT_EQ(c[1].shaft, -0.1);
  EXPECT_EQ(c[1].theta1s, -0.4);
}

}  // namespace
}  // namespace rotortrim::convert
