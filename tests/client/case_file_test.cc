#include "client/case_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"

namespace rotortrim::client {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr const char* kFile = "cases/test.yaml";

// Line numbers below refer to this text.
const std::string kBase =
    "name: ct-forward\n"                                                     // 1
    "flight: {advance_ratio: 0.3, density: 1.225, speed_of_sound: 340.3}\n"  // 2
    "reference: {rotor: main, point: [0, 0, 0]}\n"                           // 3
    "rotors:\n"                                                              // 4
    "  - name: main\n"                                                       // 5
    "    blades: 2\n"                                                        // 6
    "    radius: 1.143\n"                                                    // 7
    "    root_cutout: 0.2\n"                                                 // 8
    "    chord: 0.1905\n"                                                    // 9
    "    twist: 0.0\n"                                                       // 10
    "    airfoil: naca0012\n"                                                // 11
    "    tip_mach: 0.439\n"                                                  // 12
    "    rotation: ccw\n"                                                    // 13
    "    hub: [0, 0, 0]\n"                                                   // 14
    "    flap: rigid\n"                                                      // 15
    "controls:\n"                                                            // 16
    "  main.theta0:  {init: 9.0}\n"                                          // 17
    "  main.theta1c: {init: 0.0}\n"                                          // 18
    "  main.theta1s: {init: 0.0}\n"                                          // 19
    "  main.shaft:   {value: 0.0, frozen: true}\n"                           // 20
    "targets: {CFY: 0.0065, CMX: 0.0, CMZ: 0.0}\n"                           // 21
    "tolerance: {force: 1.0e-6, moment: 1.0e-7}\n"                           // 22
    "layers:\n"                                                              // 23
    "  - {model: actuator, inflow: uniform, radial: 40, azimuthal: 72, jacobian_step: 0.1, "
    "max_iterations: 20}\n";  // 24

// kBase with `from` (which must occur exactly once) replaced by `to`.
std::string With(const std::string& from, const std::string& to) {
  const size_t at = kBase.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(kBase.find(from, at + 1), std::string::npos) << from;
  std::string s = kBase;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(ParseCaseText, FullCase) {
  absl::StatusOr<v1::TrimRequest> r = ParseCaseText(kBase, kFile);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->source(), kFile);
  const v1::Case& c = r->case_();
  EXPECT_EQ(c.name(), "ct-forward");
  ASSERT_EQ(c.flight().freestream_case(), v1::Flight::kAdvanceRatio);
  EXPECT_DOUBLE_EQ(c.flight().advance_ratio(), 0.3);
  EXPECT_DOUBLE_EQ(c.flight().density_kg_m3(), 1.225);
  EXPECT_DOUBLE_EQ(c.flight().speed_of_sound_m_s(), 340.3);
  EXPECT_EQ(c.reference().rotor(), "main");
  EXPECT_TRUE(c.reference().has_point());
  EXPECT_THAT(c.reference().point_m(), ::testing::ElementsAre(0.0, 0.0, 0.0));

  ASSERT_EQ(c.rotors_size(), 1);
  const v1::Rotor& rotor = c.rotors(0);
  EXPECT_EQ(rotor.name(), "main");
  EXPECT_EQ(rotor.blades(), 2);
  EXPECT_DOUBLE_EQ(rotor.radius_m(), 1.143);
  EXPECT_DOUBLE_EQ(rotor.root_cutout(), 0.2);
  ASSERT_EQ(rotor.chord_case(), v1::Rotor::kChordM);
  EXPECT_DOUBLE_EQ(rotor.chord_m(), 0.1905);
  ASSERT_EQ(rotor.twist_case(), v1::Rotor::kTwistDeg);
  EXPECT_DOUBLE_EQ(rotor.twist_deg(), 0.0);
  ASSERT_EQ(rotor.airfoil().kind_case(), v1::Airfoil::kBuiltin);
  EXPECT_EQ(rotor.airfoil().builtin(), "naca0012");
  ASSERT_EQ(rotor.speed_case(), v1::Rotor::kTipMach);
  EXPECT_DOUBLE_EQ(rotor.tip_mach(), 0.439);
  EXPECT_EQ(rotor.rotation(), v1::ROTATION_CCW);
  EXPECT_THAT(rotor.hub_m(), ::testing::ElementsAre(0.0, 0.0, 0.0));
  EXPECT_EQ(rotor.flap(), v1::FLAP_MODEL_RIGID);

  // Every rotor x var, in var order shaft, theta0, theta1c, theta1s.
  ASSERT_EQ(r->controls_size(), 4);
  EXPECT_EQ(r->controls(0).name(), "main.shaft");
  EXPECT_DOUBLE_EQ(r->controls(0).init_deg(), 0.0);
  EXPECT_TRUE(r->controls(0).frozen());
  EXPECT_EQ(r->controls(1).name(), "main.theta0");
  EXPECT_DOUBLE_EQ(r->controls(1).init_deg(), 9.0);
  EXPECT_FALSE(r->controls(1).frozen());
  EXPECT_EQ(r->controls(2).name(), "main.theta1c");
  EXPECT_FALSE(r->controls(2).frozen());
  EXPECT_EQ(r->controls(3).name(), "main.theta1s");
  EXPECT_FALSE(r->controls(3).frozen());

  ASSERT_EQ(r->targets_size(), 3);  // file order
  EXPECT_EQ(r->targets(0).load(), "CFY");
  EXPECT_DOUBLE_EQ(r->targets(0).value(), 0.0065);
  EXPECT_EQ(r->targets(1).load(), "CMX");
  EXPECT_EQ(r->targets(2).load(), "CMZ");
  EXPECT_DOUBLE_EQ(r->tolerance().force(), 1e-6);
  EXPECT_DOUBLE_EQ(r->tolerance().moment(), 1e-7);

  ASSERT_EQ(r->layers_size(), 1);
  const v1::Layer& l = r->layers(0);
  EXPECT_EQ(l.model(), "actuator");
  EXPECT_EQ(l.inflow(), v1::INFLOW_MODEL_UNIFORM);
  EXPECT_EQ(l.radial(), 40);
  EXPECT_EQ(l.azimuthal(), 72);
  EXPECT_DOUBLE_EQ(l.jacobian_step_deg(), 0.1);
  EXPECT_EQ(l.max_iterations(), 20);
  EXPECT_EQ(l.step_limit_deg(), 0);  // not given: the default applies
}

TEST(ParseCaseText, DefaultsTablesAndSecondRotor) {
  const std::string text =
      "flight: {speed: 40}\n"
      "rotors:\n"
      "  - name: front\n"
      "    blades: 3\n"
      "    radius: 2\n"
      "    chord: [[0.2, 0.15], [1.0, 0.1]]\n"
      "    twist: [[0, 0], [0.5, -4], [1, -8]]\n"
      "    airfoil: {lift_slope: 6.0}\n"
      "    rpm: 1200\n"
      "    rotation: cw\n"
      "  - name: rear\n"
      "    blades: 3\n"
      "    radius: 2\n"
      "    chord: 0.1\n"
      "    airfoil: NACA0012\n"
      "    tip_mach: 0.5\n"
      "    hub: [0, 0.5, 4.0]\n"
      "controls:\n"
      "  rear.theta0: {init: 5}\n"
      "  front.theta0: {init: -2.5}\n"
      "targets: {CFY: 0.01}\n"
      "layers:\n"
      "  - {model: analytic}\n"
      "  - {model: actuator, step_limit: 2}\n";
  absl::StatusOr<v1::TrimRequest> r = ParseCaseText(text, "/data/cases/tandem.yaml");
  ASSERT_TRUE(r.ok()) << r.status();
  const v1::Case& c = r->case_();
  EXPECT_EQ(c.name(), "tandem");  // default: the file stem
  ASSERT_EQ(c.flight().freestream_case(), v1::Flight::kSpeedMS);
  EXPECT_DOUBLE_EQ(c.flight().speed_m_s(), 40.0);
  EXPECT_DOUBLE_EQ(c.flight().density_kg_m3(), 1.225);
  EXPECT_DOUBLE_EQ(c.flight().speed_of_sound_m_s(), 340.3);
  EXPECT_EQ(c.reference().rotor(), "front");  // default: the first rotor
  EXPECT_FALSE(c.reference().has_point());    // default: its hub
  EXPECT_EQ(c.reference().point_m_size(), 0);

  ASSERT_EQ(c.rotors_size(), 2);
  const v1::Rotor& front = c.rotors(0);
  EXPECT_DOUBLE_EQ(front.root_cutout(), 0.0);
  ASSERT_EQ(front.chord_case(), v1::Rotor::kChordTableM);
  EXPECT_THAT(front.chord_table_m().r_over_r(), ::testing::ElementsAre(0.2, 1.0));
  EXPECT_THAT(front.chord_table_m().value(), ::testing::ElementsAre(0.15, 0.1));
  ASSERT_EQ(front.twist_case(), v1::Rotor::kTwistTableDeg);
  EXPECT_THAT(front.twist_table_deg().value(), ::testing::ElementsAre(0.0, -4.0, -8.0));
  ASSERT_EQ(front.airfoil().kind_case(), v1::Airfoil::kLinear);
  EXPECT_DOUBLE_EQ(front.airfoil().linear().lift_slope_per_rad(), 6.0);
  EXPECT_DOUBLE_EQ(front.airfoil().linear().cd0(), 0.0);
  ASSERT_EQ(front.speed_case(), v1::Rotor::kRpm);
  EXPECT_DOUBLE_EQ(front.rpm(), 1200.0);
  EXPECT_EQ(front.rotation(), v1::ROTATION_CW);
  EXPECT_THAT(front.hub_m(), ::testing::ElementsAre(0.0, 0.0, 0.0));
  const v1::Rotor& rear = c.rotors(1);
  ASSERT_EQ(rear.twist_case(), v1::Rotor::kTwistDeg);
  EXPECT_DOUBLE_EQ(rear.twist_deg(), 0.0);
  EXPECT_EQ(rear.airfoil().builtin(), "naca0012");
  EXPECT_EQ(rear.rotation(), v1::ROTATION_CCW);
  EXPECT_EQ(rear.flap(), v1::FLAP_MODEL_RIGID);
  EXPECT_THAT(rear.hub_m(), ::testing::ElementsAre(0.0, 0.5, 4.0));

  const std::vector<std::string> names = {"front.shaft",   "front.theta0", "front.theta1c",
                                          "front.theta1s", "rear.shaft",   "rear.theta0",
                                          "rear.theta1c",  "rear.theta1s"};
  ASSERT_EQ(r->controls_size(), 8);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(r->controls(i).name(), names[i]);
    const bool free = i == 1 || i == 5;
    EXPECT_EQ(r->controls(i).frozen(), !free) << names[i];
    if (!free) {
      EXPECT_DOUBLE_EQ(r->controls(i).init_deg(), 0.0) << names[i];
    }
  }
  EXPECT_DOUBLE_EQ(r->controls(1).init_deg(), -2.5);
  EXPECT_DOUBLE_EQ(r->controls(5).init_deg(), 5.0);

  EXPECT_DOUBLE_EQ(r->tolerance().force(), 1e-6);
  EXPECT_DOUBLE_EQ(r->tolerance().moment(), 1e-7);
  ASSERT_EQ(r->layers_size(), 2);
  EXPECT_EQ(r->layers(0).model(), "analytic");
  EXPECT_EQ(r->layers(0).inflow(), v1::INFLOW_MODEL_UNSPECIFIED);
  EXPECT_EQ(r->layers(0).radial(), 0);
  EXPECT_EQ(r->layers(0).azimuthal(), 0);
  // Newton settings not given stay unset (the catalogue's defaults apply).
  EXPECT_EQ(r->layers(0).jacobian_step_deg(), 0);
  EXPECT_EQ(r->layers(0).max_iterations(), 0);
  EXPECT_EQ(r->layers(0).step_limit_deg(), 0);
  EXPECT_EQ(r->layers(1).model(), "actuator");
  EXPECT_EQ(r->layers(1).inflow(), v1::INFLOW_MODEL_UNIFORM);
  EXPECT_EQ(r->layers(1).radial(), 40);
  EXPECT_EQ(r->layers(1).azimuthal(), 72);
  EXPECT_DOUBLE_EQ(r->layers(1).step_limit_deg(), 2.0);
}

TEST(ParseCaseText, LinkedControlsPerRotorTargetsFlapAirfoilStationsAndLayerOptions) {
  const std::string text =
      "name: coax\n"
      "flight: {advance_ratio: 0.169}\n"
      "reference: {rotor: upper, point: [0, -0.5, 0]}\n"
      "rotors:\n"
      "  - name: upper\n"
      "    blades: 2\n"
      "    radius: 0.945\n"
      "    root_cutout: 0.1\n"
      "    chord: 0.1\n"
      "    airfoil: [[0, naca0012], [0.8, {lift_slope: 6.0, cd0: 0.01}], [0.95, tip.c81]]\n"
      "    tip_mach: 0.347\n"
      "    flap: {model: articulated, hinge_offset: 0.05, lock_number: 8}\n"
      "  - name: lower\n"
      "    blades: 2\n"
      "    radius: 0.945\n"
      "    chord: 0.1\n"
      "    airfoil: naca0012\n"
      "    tip_mach: 0.347\n"
      "    rotation: cw\n"
      "    hub: [0, -0.175, 0]\n"
      "    flap: {model: rigid}\n"
      "controls:\n"
      "  lower.theta1s: {value: 4, frozen: true}\n"
      "  shaft: {init: -60, drives: [lower.shaft, upper.shaft]}\n"
      "  collective: {init: 9, drives: [upper.theta0, lower.theta0]}\n"
      "  upper.theta1c: {init: 1}\n"
      "targets: {CFY: 0.02, upper.CMY: 0, lower.CFY: 0.01}\n"
      "layers:\n"
      "  - {model: actuator, inflow: linear, sectional_loads: true, tip_loss: prandtl}\n"
      "  - {model: actuator, inflow: bemt, interference: none, wake: developing}\n"
      "  - {model: actuator}\n"
      "  - {model: actuator, inflow: pitt-peters}\n";
  absl::StatusOr<v1::TrimRequest> r = ParseCaseText(text, "/data/cases/coax.yaml");
  ASSERT_TRUE(r.ok()) << r.status();
  const v1::Rotor& upper = r->case_().rotors(0);
  EXPECT_EQ(upper.flap(), v1::FLAP_MODEL_ARTICULATED);
  EXPECT_DOUBLE_EQ(upper.hinge_offset(), 0.05);
  EXPECT_DOUBLE_EQ(upper.lock_number(), 8.0);
  EXPECT_EQ(upper.airfoil().kind_case(), v1::Airfoil::KIND_NOT_SET);  // the stations replace it
  ASSERT_EQ(upper.airfoil_stations_size(), 3);
  EXPECT_DOUBLE_EQ(upper.airfoil_stations(0).r_over_r(), 0.0);
  EXPECT_EQ(upper.airfoil_stations(0).airfoil().builtin(), "naca0012");
  EXPECT_DOUBLE_EQ(upper.airfoil_stations(1).r_over_r(), 0.8);
  EXPECT_DOUBLE_EQ(upper.airfoil_stations(1).airfoil().linear().lift_slope_per_rad(), 6.0);
  EXPECT_DOUBLE_EQ(upper.airfoil_stations(1).airfoil().linear().cd0(), 0.01);
  EXPECT_EQ(upper.airfoil_stations(2).airfoil().c81_path(), "/data/cases/tip.c81");
  const v1::Rotor& lower = r->case_().rotors(1);
  EXPECT_EQ(lower.flap(), v1::FLAP_MODEL_RIGID);
  EXPECT_DOUBLE_EQ(lower.lock_number(), 0.0);
  EXPECT_EQ(lower.airfoil_stations_size(), 0);

  // Slot order; each link at its first slot, its drives in the given order.
  struct Want {
    std::string name;
    double init;
    bool frozen;
    std::vector<std::string> drives;
  };
  const std::vector<Want> want = {
      {"shaft", -60, false, {"lower.shaft", "upper.shaft"}},
      {"collective", 9, false, {"upper.theta0", "lower.theta0"}},
      {"upper.theta1c", 1, false, {}},
      {"upper.theta1s", 0, true, {}},
      {"lower.theta1c", 0, true, {}},
      {"lower.theta1s", 4, true, {}},
  };
  ASSERT_EQ(r->controls_size(), static_cast<int>(want.size()));
  for (size_t i = 0; i < want.size(); ++i) {
    const v1::ControlSpec& c = r->controls(static_cast<int>(i));
    EXPECT_EQ(c.name(), want[i].name);
    EXPECT_DOUBLE_EQ(c.init_deg(), want[i].init) << want[i].name;
    EXPECT_EQ(c.frozen(), want[i].frozen) << want[i].name;
    EXPECT_THAT(c.drives(), ::testing::ElementsAreArray(want[i].drives)) << want[i].name;
  }

  ASSERT_EQ(r->targets_size(), 3);
  EXPECT_EQ(r->targets(0).load(), "CFY");
  EXPECT_EQ(r->targets(0).rotor(), "");
  EXPECT_EQ(r->targets(1).load(), "CMY");
  EXPECT_EQ(r->targets(1).rotor(), "upper");
  EXPECT_EQ(r->targets(2).load(), "CFY");
  EXPECT_EQ(r->targets(2).rotor(), "lower");
  EXPECT_DOUBLE_EQ(r->targets(2).value(), 0.01);

  ASSERT_EQ(r->layers_size(), 4);
  EXPECT_EQ(r->layers(0).inflow(), v1::INFLOW_MODEL_LINEAR);
  EXPECT_TRUE(r->layers(0).sectional_loads());
  EXPECT_EQ(r->layers(1).inflow(), v1::INFLOW_MODEL_BEMT);
  EXPECT_EQ(r->layers(3).inflow(), v1::INFLOW_MODEL_PITT_PETERS);
  EXPECT_FALSE(r->layers(1).sectional_loads());
  EXPECT_EQ(r->layers(1).interference(), "none");
  EXPECT_EQ(r->layers(1).wake(), "developing");
  EXPECT_EQ(r->layers(0).interference(), "auto");  // model defaults are written out
  EXPECT_EQ(r->layers(0).wake(), "developed");
  EXPECT_EQ(r->layers(0).tip_loss(), "prandtl");
  EXPECT_EQ(r->layers(1).tip_loss(), "none");
  EXPECT_EQ(r->layers(2).inflow(), v1::INFLOW_MODEL_UNIFORM);
}

TEST(ParseCaseText, UnsteadyLayerWithJacobianPolicyAndOwnTolerance) {
  const std::string text = With(
      "layers:\n  - {model: actuator, inflow: uniform, radial: 40, azimuthal: 72, "
      "jacobian_step: 0.1, max_iterations: 20}\n",
      "layers:\n"
      "  - {model: actuator, tolerance: {force: 1.0e-5}}\n"
      "  - {model: unsteady, dpsi: 15, span_panels: 12, wake_revolutions: 2,\n"
      "     max_revolutions: 6, periodic_tolerance: 1.0e-3, core: lamb_oseen,\n"
      "     core_radius: 0.1, histories: true, jacobian: broyden,\n"
      "     jacobian_refresh: false, first_jacobian: fd}\n"
      "  - {model: unsteady, jacobian: lower-layer}\n");
  absl::StatusOr<v1::TrimRequest> r = ParseCaseText(text, kFile);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->layers_size(), 3);
  const v1::Layer& a = r->layers(0);
  EXPECT_EQ(a.model(), "actuator");
  EXPECT_TRUE(a.jacobian().empty());  // fd
  EXPECT_DOUBLE_EQ(a.tolerance().force(), 1e-5);
  EXPECT_EQ(a.tolerance().moment(), 0);  // the request's
  EXPECT_FALSE(a.has_unsteady());
  const v1::Layer& u = r->layers(1);
  EXPECT_EQ(u.model(), "unsteady");
  EXPECT_EQ(u.jacobian(), "broyden");
  EXPECT_TRUE(u.jacobian_no_refresh());
  EXPECT_EQ(u.first_jacobian(), "fd");
  EXPECT_DOUBLE_EQ(u.unsteady().dpsi_deg(), 15);
  EXPECT_EQ(u.unsteady().span_panels(), 12);
  EXPECT_EQ(u.unsteady().wake_revolutions(), 2);
  EXPECT_EQ(u.unsteady().max_revolutions(), 6);
  EXPECT_DOUBLE_EQ(u.unsteady().periodic_tolerance(), 1e-3);
  EXPECT_EQ(u.unsteady().core(), "lamb_oseen");
  EXPECT_DOUBLE_EQ(u.unsteady().core_radius_chords(), 0.1);
  EXPECT_TRUE(u.unsteady().histories());
  EXPECT_EQ(u.radial(), 0);
  const v1::Layer& l = r->layers(2);
  EXPECT_EQ(l.jacobian(), "lower-layer");
  EXPECT_FALSE(l.jacobian_no_refresh());
  EXPECT_EQ(l.unsteady().span_panels(), 20);  // the default, written out
}

TEST(ParseCaseText, ExternalLayerKeepsSolverSettingsAsTextAndADeadline) {
  const std::string text = With(
      "layers:\n  - {model: actuator, inflow: uniform, radial: 40, azimuthal: 72, "
      "jacobian_step: 0.1, max_iterations: 20}\n",
      "layers:\n"
      "  - {model: actuator}\n"
      "  - model: external\n"
      "    solver: hmb3.fine\n"
      "    settings: {grid: L2, cfl: 5.0, restart: true, version: '3.1'}\n"
      "    deadline: 7200\n"
      "    jacobian: broyden\n");
  absl::StatusOr<v1::TrimRequest> r = ParseCaseText(text, kFile);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->layers_size(), 2);
  EXPECT_FALSE(r->layers(0).has_external());
  const v1::Layer& x = r->layers(1);
  EXPECT_EQ(x.model(), "external");
  EXPECT_EQ(x.external().solver(), "hmb3.fine");
  EXPECT_EQ(x.external().settings().size(), 4u);
  EXPECT_EQ(x.external().settings().at("grid"), "L2");
  EXPECT_EQ(x.external().settings().at("cfl"), "5.0");  // the text as written
  EXPECT_EQ(x.external().settings().at("restart"), "true");
  EXPECT_EQ(x.external().settings().at("version"), "3.1");
  EXPECT_DOUBLE_EQ(x.deadline_s(), 7200);
  EXPECT_EQ(x.jacobian(), "broyden");
  EXPECT_EQ(x.radial(), 0);  // no actuator defaults on an external layer
  EXPECT_FALSE(x.has_unsteady());
}

TEST(ParseCaseText, ALinkedControlCountsOnceAgainstTheTargets) {
  // Three targets, and main.theta0 / main.theta1c behind one link: 2 free controls.
  const std::string text = With("  main.theta0:  {init: 9.0}\n  main.theta1c: {init: 0.0}\n",
                                "  pitch: {init: 9.0, drives: [main.theta0, main.theta1c]}\n");
  absl::StatusOr<v1::TrimRequest> r = ParseCaseText(text, kFile);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(),
            "cases/test.yaml:20: targets: 3 targets but only 2 free controls (a linked control "
            "counts once)");
}

TEST(ParseCaseText, C81PathsResolveAgainstTheCaseDirectory) {
  absl::StatusOr<v1::TrimRequest> r = ParseCaseText(
      With("airfoil: naca0012", "airfoil: ../airfoils/sc1095.c81"), "/data/cases/a.yaml");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->case_().rotors(0).airfoil().c81_path(), "/data/airfoils/sc1095.c81");

  r = ParseCaseText(With("airfoil: naca0012", "airfoil: /abs/vr12.C81"), "/data/cases/a.yaml");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->case_().rotors(0).airfoil().c81_path(), "/abs/vr12.C81");

  r = ParseCaseText(With("airfoil: naca0012", "airfoil: tables/vr12"), "/data/cases/a.yaml");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->case_().rotors(0).airfoil().c81_path(), "/data/cases/tables/vr12");

  // A relative display name resolves against the current directory.
  r = ParseCaseText(With("airfoil: naca0012", "airfoil: sc1095.c81"), "rel/a.yaml");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->case_().rotors(0).airfoil().c81_path(),
            (std::filesystem::current_path() / "rel/sc1095.c81").lexically_normal().string());
}

// A map with 50k keys: the duplicate at the end is still found, with the
// line of its first occurrence (detection is a hash lookup per key, not a
// scan of the keys before it; timing is measured by hand, not asserted).
TEST(ParseCaseText, DuplicateKeyFoundInAMapOfFiftyThousandKeys) {
  std::string controls = "  main.shaft:   {value: 0.0, frozen: true}\n";  // line 20
  for (int k = 0; k < 50000; ++k) {
    controls += "  x" + std::to_string(k) + ".theta0: {init: 0}\n";  // lines 21..50020
  }
  controls += "  x7.theta0: {init: 1}\n";  // line 50021; x7 is on line 28
  const std::string text = With("  main.shaft:   {value: 0.0, frozen: true}\n", controls);
  absl::StatusOr<v1::TrimRequest> r = ParseCaseText(text, kFile);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(),
            "cases/test.yaml:50021: controls.x7.theta0: duplicate key (first given on line 28)");
}

// Numbers are plain decimal scalars: an explicit tag other than the standard
// !!int / !!float, and hexadecimal, octal or binary forms (or leading zeros,
// octal in YAML 1.1) are rejected with FILE:LINE, the key and the rule.
TEST(ParseCaseText, TaggedAndNonDecimalNumbersAreRejected) {
  struct Case {
    std::string from, to, message;
  };
  const std::string f = "cases/test.yaml:";
  const std::vector<Case> cases = {
      {"    blades: 2\n", "    blades: !!str 2\n",
       f + "6: rotors[0].blades: expected an integer, got '2' with tag !!str (a number may "
           "carry no tag other than !!int)"},
      {"    blades: 2\n", "    blades: !custom 2\n",
       f + "6: rotors[0].blades: expected an integer, got '2' with tag !custom (a number may "
           "carry no tag other than !!int)"},
      {"    blades: 2\n", "    blades: !!float 2\n",
       f + "6: rotors[0].blades: expected an integer, got '2' with tag !!float (a number may "
           "carry no tag other than !!int)"},
      {"    blades: 2\n", "    blades: 0x2\n",
       f + "6: rotors[0].blades: expected a decimal integer, got '0x2' (hexadecimal, octal and "
           "binary forms and leading zeros are not accepted)"},
      {"    blades: 2\n", "    blades: 0o2\n",
       f + "6: rotors[0].blades: expected a decimal integer, got '0o2' (hexadecimal, octal and "
           "binary forms and leading zeros are not accepted)"},
      {"    blades: 2\n", "    blades: 02\n",
       f + "6: rotors[0].blades: expected a decimal integer, got '02' (hexadecimal, octal and "
           "binary forms and leading zeros are not accepted)"},
      {"    radius: 1.143\n", "    radius: !!str 2\n",
       f + "7: rotors[0].radius: expected a number, got '2' with tag !!str (a number may carry "
           "no tag other than !!int or !!float)"},
      {"    radius: 1.143\n", "    radius: !custom 2\n",
       f + "7: rotors[0].radius: expected a number, got '2' with tag !custom (a number may "
           "carry no tag other than !!int or !!float)"},
      {"    radius: 1.143\n", "    radius: 0x2\n",
       f + "7: rotors[0].radius: expected a decimal number, got '0x2' (hexadecimal, octal and "
           "binary forms and leading zeros are not accepted)"},
      {"    radius: 1.143\n", "    radius: -0x2\n",
       f + "7: rotors[0].radius: expected a decimal number, got '-0x2' (hexadecimal, octal and "
           "binary forms and leading zeros are not accepted)"},
      {"    radius: 1.143\n", "    radius: 010\n",
       f + "7: rotors[0].radius: expected a decimal number, got '010' (hexadecimal, octal and "
           "binary forms and leading zeros are not accepted)"},
      {"    radius: 1.143\n", "    radius: 0b10\n",
       f + "7: rotors[0].radius: expected a decimal number, got '0b10' (hexadecimal, octal and "
           "binary forms and leading zeros are not accepted)"},
      {"    twist: 0.0\n", "    twist: !!str 0.0\n",
       f + "10: rotors[0].twist: expected a number, got '0.0' with tag !!str (a number may "
           "carry no tag other than !!int or !!float)"},
      {"{init: 9.0}", "{init: !!str 9.0}",
       f + "17: controls.main.theta0.init: expected a number, got '9.0' with tag !!str (a "
           "number may carry no tag other than !!int or !!float)"},
  };
  for (const Case& c : cases) {
    absl::StatusOr<v1::TrimRequest> r = ParseCaseText(With(c.from, c.to), kFile);
    ASSERT_FALSE(r.ok()) << c.to;
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << c.to;
    EXPECT_EQ(r.status().message(), c.message) << "got " << r.status().message();
  }
  // The standard tags and the usual decimal forms are still numbers.
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"    blades: 2\n", "    blades: !!int 2\n"},
           {"    blades: 2\n", "    blades: +2\n"},
           {"    radius: 1.143\n", "    radius: !!float 1.143\n"},
           {"    radius: 1.143\n", "    radius: !!int 1\n"},
           {"    radius: 1.143\n", "    radius: 1143e-3\n"},
           {"    radius: 1.143\n", "    radius: 0.1143E+1\n"},
           {"    radius: 1.143\n", "    radius: +1.143\n"},
           {"    twist: 0.0\n", "    twist: -.5\n"},
           {"    twist: 0.0\n", "    twist: 0\n"},
           {"    twist: 0.0\n", "    twist: -3.\n"}}) {
    absl::StatusOr<v1::TrimRequest> r = ParseCaseText(With(from, to), kFile);
    EXPECT_TRUE(r.ok()) << to << ": " << r.status();
  }
}

// A path that is not UTF-8 cannot be the job's source (a protobuf string):
// refused before anything is sent, naming the path's bytes escaped.
TEST(ParseCaseText, NonUtf8PathIsRefusedNamingItsBytes) {
  absl::StatusOr<v1::TrimRequest> r = ParseCaseText(kBase,
                                                    "cases/bad\xff"
                                                    "name.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(r.status().message(),
            "cases/bad\\xffname.yaml: the case file path is not valid UTF-8 (byte 0xff at "
            "offset 9): trimd records it as the job's source, a UTF-8 string; rename the file");
  // Valid multi-byte UTF-8 is fine.
  r = ParseCaseText(kBase, "cases/h\xc3\xa9lice.yaml");
  EXPECT_TRUE(r.ok()) << r.status();
}

// Control characters are refused with the byte and the line they are on
// (",\0\x03" is a fuzzer's input).
TEST(ParseCaseText, ControlCharactersAreRefusedWithTheirLine) {
  absl::StatusOr<v1::TrimRequest> r = ParseCaseText(std::string(",\0\x03", 3), kFile);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(),
            "cases/test.yaml:1: control character 0x00: not allowed in a YAML file");
  r = ParseCaseText("name: a\nflight: {}\n  x: \x7f\n", kFile);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(),
            "cases/test.yaml:3: control character 0x7F: not allowed in a YAML file");
  // A ',' outside flow collections where YAML allows none (at the start of
  // a line, also after a tag or an anchor, or before the top-level map) is
  // malformed YAML at its line.
  const std::vector<std::pair<std::string, int>> commas = {
      {",", 1},
      {"   , see above)\n", 1},
      {"# note\n\n ,\n", 3},
      {"name: a\n---\n,\n", 3},
      {"--- ,\n", 1},
      {"# c\n    rotation: ccw\n   , see above)\n", 3},
      {"  a: 1\n,\n", 2},
      {"!,# a comment\n", 1},
      {"&anchor ,\n", 1},
      {"--- !!str ,\n", 1},
      {"\"a\" ,\n", 1},
      {"# c\n'a',\n", 2},
  };
  for (const auto& [text, line] : commas) {
    r = ParseCaseText(text, kFile);
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_THAT(
        std::string(r.status().message()),
        testing::StartsWith("cases/test.yaml:" + std::to_string(line) + ": malformed YAML: "))
        << text;
  }
  // Inside a flow collection, or quoted, a leading ',' is YAML's to judge.
  std::string flow = kBase;
  flow.replace(flow.find("tolerance: {force: "), 19, "tolerance: {\n  force: ");
  const size_t moment = flow.find(", moment: ", flow.find("tolerance: {"));
  ASSERT_NE(moment, std::string::npos);
  flow.replace(moment, 2, "\n  , ");
  EXPECT_TRUE(ParseCaseText(flow, kFile).ok()) << flow << ParseCaseText(flow, kFile).status();
  // Tabs and CR LF line ends are text.
  std::string crlf = kBase;
  for (size_t at = 0; (at = crlf.find('\n', at)) != std::string::npos; at += 2) {
    crlf.replace(at, 1, "\r\n");
  }
  EXPECT_TRUE(ParseCaseText(crlf, kFile).ok()) << ParseCaseText(crlf, kFile).status();
}

TEST(ParseCaseText, ExactErrorMessages) {
  struct Case {
    std::string text;
    std::string message;
  };
  const std::vector<Case> cases = {
      {With("    radius: 1.143\n", "    radus: 1.143\n"),
       "cases/test.yaml:7: rotors[0].radus: unknown key"},
      {With("    blades: 2\n", "    blades: two\n"),
       "cases/test.yaml:6: rotors[0].blades: expected an integer, got 'two'"},
      {With("    radius: 1.143\n", ""),
       "cases/test.yaml:5: rotors[0].radius: missing required key"},
      {With("flight: {advance_ratio: 0.3, density: 1.225, speed_of_sound: 340.3}\n", ""),
       "cases/test.yaml:1: flight: missing required key"},
      {With("targets: {CFY: 0.0065, CMX: 0.0, CMZ: 0.0}",
            "targets: {CFY: 0.0065, CMX: 0.0, CMZ: 0.0, CFX: 0}"),
       "cases/test.yaml:21: targets: 4 targets but only 3 free controls"},
      {With("  main.theta1s: {init: 0.0}\n", "  tail.theta1s: {init: 0.0}\n"),
       "cases/test.yaml:19: controls.tail.theta1s: unknown rotor 'tail' in 'tail.theta1s'"},
      {With("    chord: 0.1905\n", "    chord: .nan\n"),
       "cases/test.yaml:9: rotors[0].chord: must be finite, got '.nan'"},
      {With("    tip_mach: 0.439\n", "    tip_mach: 0.439\n    rpm: 2000\n"),
       "cases/test.yaml:13: rotors[0].rpm: give exactly one of tip_mach and rpm, not both"},
  };
  for (const Case& c : cases) {
    absl::StatusOr<v1::TrimRequest> r = ParseCaseText(c.text, kFile);
    ASSERT_FALSE(r.ok()) << c.message;
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << c.message;
    EXPECT_EQ(r.status().message(), c.message) << "got " << r.status().message();
  }
}

TEST(ParseCaseText, EveryErrorClassNamesFileLineAndKey) {
  struct Case {
    std::string text;
    std::string prefix;  // "FILE:LINE: key"
    std::string detail;  // substring of the rest
  };
  const std::string f = "cases/test.yaml:";
  const std::vector<Case> cases = {
      // Malformed YAML: the parser's mark.
      {With("  main.theta1c: {init: 0.0}\n", "  main.theta1c: {init: 0.0\n"),
       f + "19:", "malformed YAML"},
      {With("    blades: 2\n", "   blades: 2\n"), f + "6:", "malformed YAML"},
      // Unknown keys at each level.
      {With("name: ct-forward\n", "nmae: ct-forward\n"), f + "1: nmae", "unknown key"},
      {With("density: 1.225", "densty: 1.225"), f + "2: flight.densty", "unknown key"},
      {With("main.theta0:  {init: 9.0}", "main.theta0:  {init: 9.0, fixed: 1}"),
       f + "17: controls.main.theta0.fixed", "unknown key"},
      {With("radial: 40", "radials: 40"), f + "24: layers[0].radials", "unknown key"},
      {With("tolerance: {force: 1.0e-6", "tolerance: {forc: 1.0e-6"), f + "22: tolerance.forc",
       "unknown key"},
      {With("reference: {rotor: main,", "reference: {rotr: main,"), f + "3: reference.rotr",
       "unknown key"},
      // Duplicate key.
      {With("    blades: 2\n", "    blades: 2\n    blades: 3\n"), f + "7: rotors[0].blades",
       "duplicate key (first given on line 6)"},
      // Missing required keys: line of the parent map.
      {With("    blades: 2\n", ""), f + "5: rotors[0].blades", "missing required key"},
      {With("    airfoil: naca0012\n", ""), f + "5: rotors[0].airfoil", "missing required key"},
      {With("    chord: 0.1905\n", ""), f + "5: rotors[0].chord", "missing required key"},
      {With("  - {model: actuator, inflow", "  - {inflow"), f + "24: layers[0].model",
       "missing required key"},
      {With("layers:\n  - {model: actuator, inflow: uniform, radial: 40, azimuthal: 72, "
            "jacobian_step: 0.1, max_iterations: 20}\n",
            ""),
       f + "1: layers", "missing required key"},
      {With("controls:\n  main.theta0:  {init: 9.0}\n  main.theta1c: {init: 0.0}\n  "
            "main.theta1s: {init: 0.0}\n  main.shaft:   {value: 0.0, frozen: true}\n",
            ""),
       f + "1: controls", "missing required key"},
      // Wrong types.
      {With("    radius: 1.143\n", "    radius: big\n"), f + "7: rotors[0].radius",
       "expected a number, got 'big'"},
      {With("    radius: 1.143\n", "    radius: \"1.143\"\n"), f + "7: rotors[0].radius",
       "expected a number"},
      {With("    hub: [0, 0, 0]\n", "    hub: [0, 0]\n"), f + "14: rotors[0].hub",
       "expected a list of 3 numbers, got a list of 2"},
      {With("    hub: [0, 0, 0]\n", "    hub: [0, x, 0]\n"), f + "14: rotors[0].hub[1]",
       "expected a number, got 'x'"},
      {With("frozen: true", "frozen: maybe"), f + "20: controls.main.shaft.frozen",
       "expected true or false, got 'maybe'"},
      {With("rotors:\n  - name: main\n", "rotors:\n    name: main\n"), f + "5: rotors",
       "expected a list of rotors, got a map"},
      {With("radial: 40", "radial: 40.5"), f + "24: layers[0].radial",
       "expected an integer, got '40.5'"},
      {With("  - name: main\n", "  - name:\n"), f + "5: rotors[0].name",
       "expected a string, got nothing"},
      // Non-finite values.
      {With("    radius: 1.143\n", "    radius: .inf\n"), f + "7: rotors[0].radius",
       "must be finite"},
      {With("{CFY: 0.0065,", "{CFY: .nan,"), f + "21: targets.CFY", "must be finite"},
      {With("{init: 9.0}", "{init: -.inf}"), f + "17: controls.main.theta0.init", "must be finite"},
      // Ranges.
      {With("    radius: 1.143\n", "    radius: -1\n"), f + "7: rotors[0].radius",
       "must be > 0, got -1"},
      {With("    radius: 1.143\n", "    radius: 0\n"), f + "7: rotors[0].radius", "must be > 0"},
      {With("    blades: 2\n", "    blades: 0\n"), f + "6: rotors[0].blades",
       "must be in [1, 64], got 0"},
      {With("root_cutout: 0.2", "root_cutout: 1.0"), f + "8: rotors[0].root_cutout",
       "must be in [0, 1)"},
      {With("root_cutout: 0.2", "root_cutout: -0.1"), f + "8: rotors[0].root_cutout",
       "must be in [0, 1)"},
      {With("    chord: 0.1905\n", "    chord: 0\n"), f + "9: rotors[0].chord", "must be > 0"},
      {With("    chord: 0.1905\n", "    chord: [[0, 0.1], [1, -0.1]]\n"),
       f + "9: rotors[0].chord[1][1]", "must be > 0"},
      {With("    chord: 0.1905\n", "    chord: [[0.5, 0.1], [0.4, 0.1]]\n"),
       f + "9: rotors[0].chord[1][0]", "strictly increasing"},
      {With("    twist: 0.0\n", "    twist: [[0, 0], [1.5, -8]]\n"),
       f + "10: rotors[0].twist[1][0]", "r/R must be in [0, 1]"},
      {With("tip_mach: 0.439", "tip_mach: 0"), f + "12: rotors[0].tip_mach", "must be > 0"},
      {With("    tip_mach: 0.439\n", "    rpm: -5\n"), f + "12: rotors[0].rpm", "must be > 0"},
      {With("density: 1.225", "density: 0"), f + "2: flight.density", "must be > 0"},
      {With("density: 1.225", "density: -1.2"), f + "2: flight.density", "must be > 0"},
      {With("speed_of_sound: 340.3", "speed_of_sound: 0"), f + "2: flight.speed_of_sound",
       "must be > 0"},
      {With("advance_ratio: 0.3", "advance_ratio: -0.1"), f + "2: flight.advance_ratio",
       "must be >= 0"},
      {With("{init: 9.0}", "{init: 95}"), f + "17: controls.main.theta0.init",
       "must be within [-90, 90] degrees"},
      // Duplicate rotor names.
      {With("    flap: rigid\n",
            "    flap: rigid\n  - {name: main, blades: 2, radius: 1, chord: 0.1, airfoil: "
            "naca0012, tip_mach: 0.5}\n"),
       f + "16: rotors[1].name", "duplicate rotor name 'main' (first on line 5)"},
      {With("  - name: main\n", "  - name: main.rotor\n"), f + "5: rotors[0].name",
       "must not contain '.'"},
      // Unknown rotor in a control or in the reference; unknown variable.
      {With("reference: {rotor: main,", "reference: {rotor: tail,"), f + "3: reference.rotor",
       "unknown rotor 'tail'"},
      {With("  main.theta1c: {init: 0.0}\n", "  main.theta2c: {init: 0.0}\n"),
       f + "18: controls.main.theta2c",
       "unknown control variable 'theta2c' (known: shaft, theta0, theta1c, theta1s)"},
      {With("  main.theta1c: {init: 0.0}\n", "  theta1c: {init: 0.0}\n"),
       f + "18: controls.theta1c", "a control is ROTOR.VAR"},
      // Control entries.
      {With("{value: 0.0, frozen: true}", "{value: 0.0}"), f + "20: controls.main.shaft.frozen",
       "needs 'frozen: true'"},
      {With("{value: 0.0, frozen: true}", "{value: 0.0, frozen: false}"),
       f + "20: controls.main.shaft.frozen", "needs 'frozen: true'"},
      {With("{value: 0.0, frozen: true}", "{init: 0.0, frozen: true}"),
       f + "20: controls.main.shaft.frozen", "a frozen control takes 'value'"},
      {With("{value: 0.0, frozen: true}", "{init: 0.0, value: 0.0}"),
       f + "20: controls.main.shaft.value", "not both"},
      {With("{value: 0.0, frozen: true}", "{frozen: true}"), f + "20: controls.main.shaft.init",
       "missing"},
      {With("{init: 9.0}", "9.0"), f + "17: controls.main.theta0", "expected a map, got '9.0'"},
      // Targets.
      {With("CMX: 0.0,", "CMQ: 0.0,"), f + "21: targets.CMQ",
       "unknown load 'CMQ' (known: CFX, CFY, CFZ, CMX, CMY, CMZ; ROTOR.LOAD for one rotor's "
       "share)"},
      {With("CMX: 0.0,", "cmx: 0.0,"), f + "21: targets.cmx", "unknown load 'cmx'"},
      {With("targets: {CFY: 0.0065, CMX: 0.0, CMZ: 0.0}", "targets: {}"), f + "21: targets",
       "at least one target needed"},
      {With("  main.theta1s: {init: 0.0}\n", ""), f + "20: targets",
       "3 targets but only 2 free controls"},
      // No free controls.
      {With("controls:\n  main.theta0:  {init: 9.0}\n  main.theta1c: {init: 0.0}\n  "
            "main.theta1s: {init: 0.0}\n",
            "controls:\n"),
       f + "16: controls", "no free control"},
      // Airfoils.
      {With("airfoil: naca0012", "airfoil: naca2412"), f + "11: rotors[0].airfoil",
       "unknown builtin airfoil 'naca2412' (known: naca0012"},
      {With("airfoil: naca0012", "airfoil: {lift_slope: 0}"),
       f + "11: rotors[0].airfoil.lift_slope", "must be > 0"},
      {With("airfoil: naca0012", "airfoil: {cd0: 0.01}"), f + "11: rotors[0].airfoil.lift_slope",
       "missing required key"},
      {With("airfoil: naca0012", "airfoil: {lift_slope: 5.7, cd: 0.01}"),
       f + "11: rotors[0].airfoil.cd", "unknown key"},
      // Flight speed: both / neither.
      {With("{advance_ratio: 0.3,", "{advance_ratio: 0.3, speed: 30,"), f + "2: flight.speed",
       "give exactly one of advance_ratio and speed, not both"},
      {With("{advance_ratio: 0.3, ", "{"), f + "2: flight.advance_ratio",
       "missing: give exactly one of advance_ratio and speed"},
      // Rotor speed: neither.
      {With("    tip_mach: 0.439\n", ""), f + "5: rotors[0].tip_mach",
       "missing: give exactly one of tip_mach and rpm"},
      // Enumerations.
      {With("rotation: ccw", "rotation: clockwise"), f + "13: rotors[0].rotation",
       "unknown rotation 'clockwise' (known: ccw, cw)"},
      {With("flap: rigid", "flap: hinged"), f + "15: rotors[0].flap",
       "unknown flap model 'hinged' (known: rigid, articulated)"},
      {With("inflow: uniform", "inflow: vortex"), f + "24: layers[0].inflow",
       "unknown inflow model 'vortex' (known: uniform, linear, pitt-peters, bemt)"},
      // Articulated flapping.
      {With("flap: rigid", "flap: articulated"), f + "15: rotors[0].flap.lock_number",
       "missing: an articulated rotor needs its Lock number"},
      {With("flap: rigid", "flap: {model: articulated, hinge_offset: 0.3, lock_number: 8}"),
       f + "15: rotors[0].flap.hinge_offset", "must be in [0, 0.3) (e/R), got 0.3"},
      {With("flap: rigid", "flap: {model: articulated, hinge_offset: 0.25, lock_number: 8}"),
       f + "15: rotors[0].flap.hinge_offset",
       "must not exceed root_cutout (0.2), got 0.25: the lifting span starts outboard of the "
       "hinge"},
      {With("flap: rigid", "flap: {model: articulated, hinge_offset: -0.01, lock_number: 8}"),
       f + "15: rotors[0].flap.hinge_offset", "must be in [0, 0.3)"},
      {With("flap: rigid", "flap: {model: articulated, hinge_offset: 0.05, lock_number: 0}"),
       f + "15: rotors[0].flap.lock_number", "must be > 0, got 0"},
      {With("flap: rigid", "flap: {model: articulated, hinge_offset: 0.05}"),
       f + "15: rotors[0].flap.lock_number", "missing: an articulated rotor needs its Lock number"},
      {With("flap: rigid", "flap: {hinge_offset: 0.05, lock_number: 8}"),
       f + "15: rotors[0].flap.model", "missing required key"},
      {With("flap: rigid", "flap: {model: rigid, lock_number: 8}"),
       f + "15: rotors[0].flap.lock_number", "only for an articulated rotor"},
      {With("flap: rigid", "flap: {model: teetering}"), f + "15: rotors[0].flap.model",
       "unknown flap model 'teetering' (known: rigid, articulated)"},
      {With("flap: rigid", "flap: {model: articulated, lock_numbr: 8}"),
       f + "15: rotors[0].flap.lock_numbr", "unknown key"},
      // Spanwise airfoil stations.
      {With("airfoil: naca0012", "airfoil: []"), f + "11: rotors[0].airfoil", "got an empty list"},
      {With("airfoil: naca0012", "airfoil: [[0, naca0012], [0.8]]"), f + "11: rotors[0].airfoil[1]",
       "expected a station [r/R, airfoil], got a list of 1"},
      {With("airfoil: naca0012", "airfoil: [naca0012]"), f + "11: rotors[0].airfoil[0]",
       "expected a station [r/R, airfoil], got 'naca0012'"},
      {With("airfoil: naca0012", "airfoil: [[0, naca0012], [0.8, naca0012], [0.8, tip.c81]]"),
       f + "11: rotors[0].airfoil[2][0]", "r/R must be strictly increasing"},
      {With("airfoil: naca0012", "airfoil: [[0, naca0012], [1.2, naca0012]]"),
       f + "11: rotors[0].airfoil[1][0]", "r/R must be in [0, 1], got 1.2"},
      {With("airfoil: naca0012", "airfoil: [[x, naca0012]]"), f + "11: rotors[0].airfoil[0][0]",
       "expected a number, got 'x'"},
      {With("airfoil: naca0012", "airfoil: [[0, naca0012], [0.9, naca9999]]"),
       f + "11: rotors[0].airfoil[1][1]", "unknown builtin airfoil 'naca9999'"},
      {With("airfoil: naca0012", "airfoil: [[0, {lift_slope: -1}]]"),
       f + "11: rotors[0].airfoil[0][1].lift_slope", "must be > 0"},
      // Linked controls.
      {With("  main.theta1c: {init: 0.0}\n", "  cyc: {init: 0.0}\n"), f + "18: controls.cyc",
       "or a linked control (a name without '.') with 'drives: [ROTOR.VAR, ...]'"},
      {With("  main.theta1c: {init: 0.0}\n", "  cyc: {init: 0.0, drives: []}\n"),
       f + "18: controls.cyc.drives", "linked control 'cyc' drives nothing: give a non-empty list"},
      {With("  main.theta1c: {init: 0.0}\n", "  cyc: {init: 0.0, drives: main.theta1c}\n"),
       f + "18: controls.cyc.drives", "expected a list of ROTOR.VAR, got 'main.theta1c'"},
      {With("  main.theta1c: {init: 0.0}\n",
            "  cyc: {init: 0.0, drives: [main.theta1c, main.theta1c]}\n"),
       f + "18: controls.cyc.drives[1]", "'main.theta1c' given twice"},
      {With("  main.theta1c: {init: 0.0}\n", "  cyc: {init: 0.0, drives: [tail.theta1c]}\n"),
       f + "18: controls.cyc.drives[0]", "unknown rotor 'tail'"},
      {With("  main.theta1c: {init: 0.0}\n", "  cyc: {init: 0.0, drives: [main.theta2c]}\n"),
       f + "18: controls.cyc.drives[0]", "unknown control variable 'theta2c'"},
      {With("  main.theta1c: {init: 0.0}\n", "  cyc: {init: 0.0, drives: [theta1c]}\n"),
       f + "18: controls.cyc.drives[0]", "'theta1c' is not ROTOR.VAR"},
      {With("  main.theta1c: {init: 0.0}\n", "  cyc: {init: 0.0, drives: [main.theta0]}\n"),
       f + "18: controls.cyc.drives[0]",
       "a driven control cannot be set itself: 'main.theta0' is also given as its own control "
       "(line 17)"},
      {With("  main.theta1c: {init: 0.0}\n",
            "  cyc: {init: 0.0, drives: [main.theta1c]}\n  main.theta1c: {init: 0.0}\n"),
       f + "18: controls.cyc.drives[0]",
       "a driven control cannot be set itself: 'main.theta1c' is also given as its own control "
       "(line 19)"},
      {With("  main.theta1c: {init: 0.0}\n",
            "  cyc: {init: 0.0, drives: [main.theta1c]}\n  cyc2: {init: 0.0, drives: "
            "[main.theta1c]}\n"),
       f + "19: controls.cyc2.drives[0]",
       "'main.theta1c' is already driven by the linked control 'cyc' (line 18)"},
      {With("{init: 9.0}", "{init: 9.0, drives: [main.shaft]}"),
       f + "17: controls.main.theta0.drives",
       "only a linked control (a name without '.') drives other controls; 'main.theta0' is "
       "ROTOR.VAR"},
      {With("  main.theta1c: {init: 0.0}\n", "  cyc: {init: 95, drives: [main.theta1c]}\n"),
       f + "18: controls.cyc.init", "must be within [-90, 90] degrees"},
      {With("  main.theta1c: {init: 0.0}\n", "  cyc: {value: 1, drives: [main.theta1c]}\n"),
       f + "18: controls.cyc.frozen", "needs 'frozen: true'"},
      {With("  main.theta1c: {init: 0.0}\n", "  cyc: {init: 1, drives: [main.theta1c], link: 1}\n"),
       f + "18: controls.cyc.link", "unknown key"},
      // Per-rotor targets.
      {With("CMX: 0.0,", "tail.CMX: 0.0,"), f + "21: targets.tail.CMX", "unknown rotor 'tail'"},
      {With("CMX: 0.0,", "main.CMQ: 0.0,"), f + "21: targets.main.CMQ", "unknown load 'CMQ'"},
      {With("CMX: 0.0,", "main.CMX: 0.0, main.CMX: 1.0,"), f + "21: targets.main.CMX",
       "duplicate key"},
      // Layers.
      {With("layers:\n  - {model: actuator, inflow: uniform, radial: 40, azimuthal: 72, "
            "jacobian_step: 0.1, max_iterations: 20}\n",
            "layers: []\n"),
       f + "23: layers", "at least one layer needed"},
      {With("{model: actuator,", "{model: bemt,"), f + "24: layers[0].model",
       "unknown model 'bemt' (known: actuator, unsteady, external, analytic)"},
      {With("{model: actuator, inflow: uniform,", "{model: unsteady,"), f + "24: layers[0].radial",
       "not a setting of the unsteady model"},
      {With("{model: actuator, inflow: uniform, radial: 40, azimuthal: 72,",
            "{model: unsteady, dpsi: 0,"),
       f + "24: layers[0].dpsi", "must be in (0, 45] degrees, got 0"},
      {With("{model: actuator, inflow: uniform, radial: 40, azimuthal: 72,",
            "{model: unsteady, span_panels: 0,"),
       f + "24: layers[0].span_panels", "must be in [1, 500], got 0"},
      {With("{model: actuator, inflow: uniform, radial: 40, azimuthal: 72,",
            "{model: unsteady, core: rankine,"),
       f + "24: layers[0].core", "unknown core model 'rankine' (known: vatistas, lamb_oseen)"},
      {With("{model: actuator, inflow: uniform, radial: 40, azimuthal: 72,",
            "{model: unsteady, periodic_tolerance: -1,"),
       f + "24: layers[0].periodic_tolerance", "must be > 0"},
      {With("radial: 40", "radial: 40, dpsi: 10"), f + "24: layers[0].dpsi",
       "not a setting of the actuator model (a setting of: unsteady)"},
      {With("radial: 40", "radial: 40, jacobian: newton"), f + "24: layers[0].jacobian",
       "unknown Jacobian policy 'newton' (known: fd, broyden, lower-layer)"},
      {With("radial: 40", "radial: 40, jacobian: lower-layer"), f + "24: layers[0].jacobian",
       "lower-layer needs a previous layer (this is the first layer)"},
      {With("radial: 40", "radial: 40, tolerance: {force: 0}"), f + "24: layers[0].tolerance.force",
       "must be > 0"},
      {With("radial: 40", "radial: 40, jacobian_refresh: sometimes"),
       f + "24: layers[0].jacobian_refresh", "expected true or false"},
      {With("radial: 40", "radial: 40, jacobian: broyden, first_jacobian: secant"),
       f + "24: layers[0].first_jacobian", "unknown first Jacobian 'secant' (known: simplex, fd)"},
      {With("radial: 40", "radial: 40, first_jacobian: fd"), f + "24: layers[0].first_jacobian",
       "only with jacobian: broyden (the other policies measure no first Jacobian this way)"},
      {With("{model: actuator,", "{model: analytic,"), f + "24: layers[0].inflow",
       "not a setting of the analytic model"},
      {With("radial: 40", "radial: 0"), f + "24: layers[0].radial", "must be >= 1, got 0"},
      {With("radial: 40", "radial: 40, interference: twoway"), f + "24: layers[0].interference",
       "unknown interference 'twoway' (known: auto, none, mutual)"},
      {With("radial: 40", "radial: 40, wake: free"), f + "24: layers[0].wake",
       "unknown wake model 'free' (known: developed, developing)"},
      {With("{model: actuator, inflow: uniform, radial: 40, azimuthal: 72,",
            "{model: unsteady, wake: developing,"),
       f + "24: layers[0].wake", "not a setting of the unsteady model"},
      {With("radial: 40", "radial: 40, tip_loss: goldstein"), f + "24: layers[0].tip_loss",
       "unknown tip loss 'goldstein' (known: none, prandtl)"},
      {With("{model: actuator, inflow: uniform, radial: 40, azimuthal: 72,",
            "{model: unsteady, tip_loss: prandtl,"),
       f + "24: layers[0].tip_loss", "not a setting of the unsteady model"},
      {With("radial: 40", "sectional_loads: yes please"), f + "24: layers[0].sectional_loads",
       "expected true or false, got 'yes please'"},
      {With("{model: actuator, inflow: uniform, radial: 40, azimuthal: 72,",
            "{model: analytic, sectional_loads: true,"),
       f + "24: layers[0].sectional_loads", "not a setting of the analytic model"},
      {With("azimuthal: 72", "azimuthal: 3"), f + "24: layers[0].azimuthal", "must be >= 4, got 3"},
      {With("max_iterations: 20", "max_iterations: 0"), f + "24: layers[0].max_iterations",
       "must be in [1, 1000], got 0"},
      {With("jacobian_step: 0.1", "jacobian_step: 0"), f + "24: layers[0].jacobian_step",
       "must be in (0, 5] degrees"},
      {With("jacobian_step: 0.1", "jacobian_step: -0.1"), f + "24: layers[0].jacobian_step",
       "must be in (0, 5] degrees"},
      {With("max_iterations: 20}", "max_iterations: 20, step_limit: 0}"),
       f + "24: layers[0].step_limit", "must be > 0"},
      // External layers.
      {With("model: actuator, inflow: uniform, radial: 40, azimuthal: 72, ",
            "model: external, settings: {grid: L1}, "),
       f + "24: layers[0].solver", "required for the external model"},
      {With("model: actuator, inflow: uniform, radial: 40, azimuthal: 72, ",
            "model: external, solver: 'my solver', "),
       f + "24: layers[0].solver", "'my solver' is not a solver name"},
      {With("model: actuator, inflow: uniform, radial: 40, azimuthal: 72, ",
            "model: external, solver: cfd, settings: {grid: [1, 2]}, "),
       f + "24: layers[0].settings.grid", "expected a text, number or true/false, got a list"},
      {With("model: actuator, inflow: uniform, radial: 40, azimuthal: 72, ",
            "model: external, solver: cfd, radial: 40, "),
       f + "24: layers[0].radial", "not a setting of the external model"},
      {With("radial: 40", "radial: 40, solver: cfd"), f + "24: layers[0].solver",
       "not a setting of the actuator model (a setting of: external)"},
      {With("radial: 40", "radial: 40, deadline: 0"), f + "24: layers[0].deadline",
       "must be in (0, 2592000] s, got 0"},
      // Tolerances.
      {With("force: 1.0e-6", "force: 0"), f + "22: tolerance.force", "must be > 0"},
      {With("moment: 1.0e-7", "moment: -1e-7"), f + "22: tolerance.moment", "must be > 0"},
      // Documents.
      {"", f + "1:", "empty case file"},
      {"- a\n- b\n", f + "1: (top level)", "expected a map, got a list"},
      {kBase + "---\nname: second\n", f + "26:", "more than one YAML document"},
  };
  for (const Case& c : cases) {
    absl::StatusOr<v1::TrimRequest> r = ParseCaseText(c.text, kFile);
    if (r.ok()) {
      ADD_FAILURE() << "parsed without error; expected " << c.prefix << " " << c.detail;
      continue;
    }
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << r.status();
    const std::string message(r.status().message());
    EXPECT_THAT(message, StartsWith(c.prefix + (c.prefix.back() == ':' ? " " : ": ")))
        << "expected " << c.prefix;
    EXPECT_THAT(message, HasSubstr(c.detail)) << c.prefix;
  }
}

// --- Overrides (trimctl sweep --set / --vary) ---

CaseOverride Set(const std::string& key, const std::string& value) {
  return CaseOverride{key, value, "--set " + key + "=" + value};
}

TEST(ParseCaseTextOverrides, ReplaceKeysInFlowAndBlockMapsListsAndDottedKeys) {
  absl::StatusOr<v1::TrimRequest> r =
      ParseCaseText(kBase, kFile,
                    {Set("flight.advance_ratio", "0.35"),    // inside a flow map
                     Set("rotors[0].tip_mach", "0.5"),       // through a list
                     Set("rotors[0].hub", "[0, 1.5, 0]"),    // a flow list as the value
                     Set("controls.main.shaft.value", "4"),  // a key with a dot
                     Set("controls.main.theta0", "{init: 7}"), Set("targets.CFY", "0.007"),
                     Set("flight.density", "1.0"),  // a new key
                     Set("layers[0].radial", "24")});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_DOUBLE_EQ(r->case_().flight().advance_ratio(), 0.35);
  EXPECT_DOUBLE_EQ(r->case_().flight().density_kg_m3(), 1.0);
  EXPECT_DOUBLE_EQ(r->case_().rotors(0).tip_mach(), 0.5);
  EXPECT_DOUBLE_EQ(r->case_().rotors(0).hub_m(1), 1.5);
  EXPECT_DOUBLE_EQ(r->targets(0).value(), 0.007);
  EXPECT_EQ(r->layers(0).radial(), 24);
  for (const auto& c : r->controls()) {
    if (c.name() == "main.shaft") {
      EXPECT_TRUE(c.frozen());
      EXPECT_DOUBLE_EQ(c.init_deg(), 4.0);
    }
    if (c.name() == "main.theta0") {
      EXPECT_DOUBLE_EQ(c.init_deg(), 7.0);
    }
  }
  // The file's text is untouched by an override of another key.
  absl::StatusOr<v1::TrimRequest> plain = ParseCaseText(kBase, kFile);
  ASSERT_TRUE(plain.ok());
  EXPECT_DOUBLE_EQ(plain->case_().flight().advance_ratio(), 0.3);
}

TEST(ParseCaseTextOverrides, ErrorsNameTheOverrideOrTheFileLine) {
  struct Case {
    CaseOverride o;
    std::string message;
  };
  const std::vector<Case> cases = {
      {Set("flight.advance_ratio", "-0.1"),
       "--set flight.advance_ratio=-0.1: flight.advance_ratio: must be >= 0, got -0.1"},
      {Set("flight.advanc_ratio", "0.1"),
       "--set flight.advanc_ratio=0.1: flight.advanc_ratio: unknown key"},
      {Set("rotor.radius", "1"), "--set rotor.radius=1: no key 'rotor' in the case file"},
      {Set("rotors[1].radius", "1"),
       "--set rotors[1].radius=1: rotors has 1 entries in the case file, no [1]"},
      {Set("rotors.radius", "1"), "--set rotors.radius=1: rotors is not a map in the case file"},
      {Set("rotors[0].flap.model", "rigid"),
       "--set rotors[0].flap.model=rigid: rotors[0].flap is not a map in the case file"},
      {Set("rotors[x].radius", "1"),
       "--set rotors[x].radius=1: key 'rotors[x].radius': expected [INDEX] after 'rotors'"},
      {Set("rotors[0].hub", "[0, 1"),
       "--set rotors[0].hub=[0, 1: malformed value '[0, 1': did not find expected ',' or ']' "
       "(while parsing a flow sequence on line 1)"},
      {Set("flight.speed", "10"),
       "--set flight.speed=10: flight.speed: give exactly one of advance_ratio and speed, not "
       "both"},
      {Set("rotors[0].flap", "{model: articulated}"),
       "--set rotors[0].flap={model: articulated}: rotors[0].flap.lock_number: missing: an "
       "articulated rotor needs its Lock number (flap: {model: articulated, lock_number: gamma})"},
      {Set("controls.main.shaft.value", "95"),
       "--set controls.main.shaft.value=95: controls.main.shaft.value: must be within [-90, 90] "
       "degrees, got 95"},
  };
  for (const Case& c : cases) {
    absl::StatusOr<v1::TrimRequest> r = ParseCaseText(kBase, kFile, {c.o});
    ASSERT_FALSE(r.ok()) << c.message;
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << c.message;
    EXPECT_EQ(r.status().message(), c.message) << "got " << r.status().message();
  }
  // An error elsewhere in the file keeps its FILE:LINE.
  absl::StatusOr<v1::TrimRequest> r = ParseCaseText(With("    blades: 2\n", "    blades: two\n"),
                                                    kFile, {Set("flight.advance_ratio", "0.2")});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(),
            "cases/test.yaml:6: rotors[0].blades: expected an integer, got 'two'");
}

TEST(ParseCaseFile, ReadsAFile) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("case_file_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "forward.yaml").string();
  {
    std::ofstream out(path);
    out << With("airfoil: naca0012", "airfoil: sc1095.c81");
  }
  absl::StatusOr<v1::TrimRequest> r = ParseCaseFile(path);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->source(), path);
  EXPECT_EQ(r->case_().rotors(0).airfoil().c81_path(), (dir / "sc1095.c81").string());
  {
    std::ofstream out(path);
    out << With("    blades: 2\n", "    blades: two\n");
  }
  r = ParseCaseFile(path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), path + ":6: rotors[0].blades: expected an integer, got 'two'");
  std::filesystem::remove_all(dir);
}

TEST(ParseCaseFile, UnreadableFileIsNotFound) {
  absl::StatusOr<v1::TrimRequest> r = ParseCaseFile("/nonexistent/dir/case.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(r.status().message(),
            "/nonexistent/dir/case.yaml: cannot read: No such file or directory");

  r = ParseCaseFile(std::filesystem::temp_directory_path().string());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(r.status().message(), HasSubstr("cannot read: Is a directory"));
}

TEST(ParseCaseFile, ShippedCases) {
  const std::string dir = std::string(ROTORTRIM_SOURCE_DIR) + "/cases/";
  absl::StatusOr<v1::TrimRequest> fwd = ParseCaseFile(dir + "ct-forward.yaml");
  ASSERT_TRUE(fwd.ok()) << fwd.status();
  EXPECT_EQ(fwd->case_().name(), "ct-forward");
  EXPECT_EQ(fwd->case_().rotors(0).airfoil().builtin(), "naca0012");
  EXPECT_EQ(fwd->targets_size(), 3);
  EXPECT_EQ(fwd->controls_size(), 4);

  absl::StatusOr<v1::TrimRequest> hover = ParseCaseFile(dir + "hover-linear.yaml");
  ASSERT_TRUE(hover.ok()) << hover.status();
  EXPECT_DOUBLE_EQ(hover->case_().flight().advance_ratio(), 0.0);
  EXPECT_EQ(hover->case_().rotors(0).airfoil().kind_case(), v1::Airfoil::kLinear);
  EXPECT_DOUBLE_EQ(hover->case_().rotors(0).root_cutout(), 0.0);
  ASSERT_EQ(hover->targets_size(), 1);
  EXPECT_EQ(hover->targets(0).load(), "CFY");
  int free = 0;
  for (const v1::ControlSpec& c : hover->controls()) {
    if (!c.frozen()) {
      ++free;
      EXPECT_EQ(c.name(), "main.theta0");
    } else {
      EXPECT_DOUBLE_EQ(c.init_deg(), 0.0);
    }
  }
  EXPECT_EQ(free, 1);
}

}  // namespace
}  // namespace rotortrim::client
