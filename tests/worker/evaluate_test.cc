#include "worker/evaluate.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "absl/strings/str_cat.h"
#include "proto/convert/case_convert.h"
#include "worker/models/builtin_models.h"
#include "worker/testing/analytic_model.h"
#include "worker/testing/analytic_test_model.h"

namespace rotortrim::worker {
namespace {

using ::testing::HasSubstr;

// What trim-worker-test offers: the built-in models and the analytic one.
const ModelRegistry& TestModels() {
  static const ModelRegistry* const models = [] {
    auto* m = new ModelRegistry;
    EXPECT_TRUE(RegisterBuiltinModels(*m).ok());
    EXPECT_TRUE(RegisterAnalyticTestModel(*m).ok());
    return m;
  }();
  return *models;
}

v1::Rotor MakeRotor(const std::string& name, double hub_y, v1::Rotation rotation) {
  v1::Rotor r;
  r.set_name(name);
  r.set_blades(2);
  r.set_radius_m(1.0);
  r.set_root_cutout(0.2);
  r.set_chord_m(0.08);
  r.mutable_airfoil()->mutable_linear()->set_lift_slope_per_rad(5.73);
  r.mutable_airfoil()->mutable_linear()->set_cd0(0.01);
  r.set_tip_mach(0.5);
  r.set_rotation(rotation);
  r.add_hub_m(0);
  r.add_hub_m(hub_y);
  r.add_hub_m(0);
  r.set_flap(v1::FLAP_MODEL_RIGID);
  return r;
}

// Two rotors (upper ccw, lower cw, 0.2 m below) with different controls.
v1::Assignment MakeAssignment(const std::string& model, double advance_ratio) {
  v1::Assignment a;
  a.set_evaluation_id("job-00001");
  v1::Case* c = a.mutable_case_();
  c->set_name("two");
  c->mutable_flight()->set_advance_ratio(advance_ratio);
  c->mutable_flight()->set_density_kg_m3(1.225);
  c->mutable_flight()->set_speed_of_sound_m_s(340.3);
  *c->add_rotors() = MakeRotor("upper", 0.0, v1::ROTATION_CCW);
  *c->add_rotors() = MakeRotor("lower", -0.2, v1::ROTATION_CW);
  a.mutable_layer()->set_model(model);
  const double deg[2][4] = {{2.0, 8.0, 0.5, -1.0}, {2.0, 6.0, -0.5, 1.5}};
  const char* vars[] = {"shaft", "theta0", "theta1c", "theta1s"};
  for (int r = 0; r < 2; ++r) {
    for (int v = 0; v < 4; ++v) {
      v1::ControlValue* cv = a.add_controls();
      cv->set_name(absl::StrCat(r == 0 ? "upper." : "lower.", vars[v]));
      cv->set_value_deg(deg[r][v]);
    }
  }
  return a;
}

TEST(Evaluate, AnalyticReturnsEachRotorsShare) {
  const v1::Assignment a = MakeAssignment("analytic", 0.2);
  const v1::EvaluationResult r = Evaluate(TestModels(), a, aero::Partition{});
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r.evaluation_id(), "job-00001");
  ASSERT_EQ(r.rotor_loads_size(), 2);
  EXPECT_EQ(r.rotor_loads(0).rotor(), "upper");
  EXPECT_EQ(r.rotor_loads(1).rotor(), "lower");
  const auto total = convert::LoadsFromProto(r.loads());
  const auto up = convert::LoadsFromProto(r.rotor_loads(0).loads());
  const auto lo = convert::LoadsFromProto(r.rotor_loads(1).loads());
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(up[i] + lo[i], total[i], 1e-15) << i;
  // The rotors have different controls, so different shares; the upper one
  // is the analytic model of that rotor alone.
  EXPECT_GT(std::abs(up[1] - lo[1]), 1e-4);
  aero::RotorControls u;
  u.shaft = 2.0 * std::numbers::pi / 180;
  u.theta0 = 8.0 * std::numbers::pi / 180;
  u.theta1c = 0.5 * std::numbers::pi / 180;
  u.theta1s = -1.0 * std::numbers::pi / 180;
  absl::StatusOr<aero::CaseSpec> spec = convert::CaseFromProto(a.case_());
  ASSERT_TRUE(spec.ok());
  spec->rotors.resize(1);
  const auto alone = aero::EvaluateAnalytic(*spec, {u}).AsArray();
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(up[i], alone[i], 1e-15) << i;
}

TEST(Evaluate, ActuatorFillsPerRotorLoadsAndCoefficients) {
  v1::Assignment a = MakeAssignment("actuator", 0.15);
  a.mutable_layer()->set_radial(20);
  a.mutable_layer()->set_azimuthal(36);
  const v1::EvaluationResult r = Evaluate(TestModels(), a, aero::Partition{});
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r.rotor_loads_size(), 2);
  const auto total = convert::LoadsFromProto(r.loads());
  std::array<double, 6> sum{};
  for (const v1::RotorLoads& rl : r.rotor_loads()) {
    const auto l = convert::LoadsFromProto(rl.loads());
    for (int i = 0; i < 6; ++i) sum[i] += l[i];
    EXPECT_GT(rl.ct(), 0.0) << rl.rotor();
    EXPECT_GT(rl.inflow_ratio(), 0.0) << rl.rotor();
    // Both rotors have the reference R and Omega R, so C_T (along the shaft,
    // tilted 2 deg) is the rotor's share of the lift over cos(2 deg), up to
    // the in-plane force's small part along Y.
    EXPECT_NEAR(rl.ct() * std::cos(2.0 * std::numbers::pi / 180), rl.loads().cfy(), 2e-3 * rl.ct())
        << rl.rotor();
  }
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(sum[i], total[i], 1e-12 + 1e-9 * std::abs(total[i]));
  // More collective on the upper rotor: more thrust.
  EXPECT_GT(r.rotor_loads(0).ct(), r.rotor_loads(1).ct());
}

// The layer's interference and wake settings reach the model: the lower
// rotor of the coaxial pair (0.2 R below, in hover) loses thrust in the
// upper rotor's wake, none with `interference: none`; the developing wake
// (1.2 v_u over 0.91 R at this spacing, instead of 2 v_u over 0.71 R) gives
// another loss. The upper rotor does not see the lower one (one-way model).
TEST(Evaluate, ActuatorInterferenceAndWakeSettingsReachTheModel) {
  auto lower_and_upper_ct = [](const std::string& interference, const std::string& wake) {
    v1::Assignment a = MakeAssignment("actuator", 0.0);
    a.mutable_layer()->set_radial(20);
    a.mutable_layer()->set_azimuthal(36);
    a.mutable_layer()->set_interference(interference);
    a.mutable_layer()->set_wake(wake);
    for (v1::ControlValue& c : *a.mutable_controls()) {
      if (c.name().ends_with(".shaft") || c.name().ends_with("theta1c") ||
          c.name().ends_with("theta1s")) {
        c.set_value_deg(0.0);
      }
    }
    const v1::EvaluationResult r = Evaluate(TestModels(), a, aero::Partition{});
    EXPECT_TRUE(r.ok()) << r.error();
    return std::pair{r.rotor_loads(1).ct(), r.rotor_loads(0).ct()};
  };
  const auto [isolated, upper_isolated] = lower_and_upper_ct("none", "");
  const auto [developed, upper_developed] = lower_and_upper_ct("auto", "developed");
  const auto [developing, upper_developing] = lower_and_upper_ct("", "developing");
  EXPECT_LT(developed, 0.9 * isolated);
  EXPECT_LT(developing, 0.9 * isolated);
  EXPECT_GT(std::abs(developing - developed), 0.01 * isolated);
  EXPECT_DOUBLE_EQ(upper_developed, upper_isolated);
  EXPECT_DOUBLE_EQ(upper_developing, upper_isolated);
}

// One rotor of MakeAssignment's case at the given advance ratio.
v1::Assignment SingleRotor(double advance_ratio) {
  v1::Assignment a = MakeAssignment("actuator", advance_ratio);
  a.mutable_case_()->mutable_rotors()->DeleteSubrange(1, 1);
  a.mutable_controls()->DeleteSubrange(4, 4);
  a.mutable_controls(0)->set_value_deg(0.0);  // shaft
  a.mutable_controls(2)->set_value_deg(0.0);  // theta1c
  a.mutable_controls(3)->set_value_deg(0.0);  // theta1s
  a.mutable_layer()->set_radial(16);
  a.mutable_layer()->set_azimuthal(24);
  return a;
}

// `tip_loss: prandtl` reaches the model: B = 1 - sqrt(2 C_T) / N_b is
// reported per rotor and the thrust drops; without it B is 1.
TEST(Evaluate, ActuatorTipLossReachesTheModelAndIsReported) {
  v1::Assignment a = SingleRotor(0.2);
  const v1::EvaluationResult plain = Evaluate(TestModels(), a, aero::Partition{});
  ASSERT_TRUE(plain.ok()) << plain.error();
  a.mutable_layer()->set_tip_loss("prandtl");
  const v1::EvaluationResult tip = Evaluate(TestModels(), a, aero::Partition{});
  ASSERT_TRUE(tip.ok()) << tip.error();
  EXPECT_EQ(plain.rotor_loads(0).tip_loss_factor(), 1.0);
  const double ct = tip.rotor_loads(0).ct();
  const int blades = a.case_().rotors(0).blades();
  EXPECT_NEAR(tip.rotor_loads(0).tip_loss_factor(), 1.0 - std::sqrt(2.0 * ct) / blades, 1e-7);
  EXPECT_LT(ct, 0.97 * plain.rotor_loads(0).ct());
}

TEST(Evaluate, ActuatorPowerAndFigureOfMeritInHover) {
  const v1::EvaluationResult r = Evaluate(TestModels(), SingleRotor(0.0), aero::Partition{});
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r.rotor_loads_size(), 1);
  const v1::RotorLoads& rl = r.rotor_loads(0);
  EXPECT_GT(rl.ct(), 0.0);
  EXPECT_GT(rl.cq(), 0.0);             // the rotor absorbs power
  EXPECT_DOUBLE_EQ(rl.cp(), rl.cq());  // C_P = C_Q with Omega R, R normalization
  EXPECT_GT(rl.figure_of_merit(), 0.3);
  EXPECT_LT(rl.figure_of_merit(), 1.0);
  EXPECT_NEAR(rl.figure_of_merit(), std::pow(rl.ct(), 1.5) / (std::sqrt(2.0) * rl.cp()), 1e-12);
  // Rigid blades do not flap.
  EXPECT_EQ(rl.beta0_deg(), 0.0);
  EXPECT_EQ(rl.beta1c_deg(), 0.0);
  EXPECT_EQ(rl.beta1s_deg(), 0.0);
  EXPECT_FALSE(rl.has_sectional());  // not asked for
}

TEST(Evaluate, ActuatorFlappingOfAnArticulatedRotorInDegrees) {
  v1::Assignment a = SingleRotor(0.2);
  v1::Rotor* rotor = a.mutable_case_()->mutable_rotors(0);
  rotor->set_flap(v1::FLAP_MODEL_ARTICULATED);
  rotor->set_hinge_offset(0.05);
  rotor->set_lock_number(6.0);
  const v1::EvaluationResult r = Evaluate(TestModels(), a, aero::Partition{});
  ASSERT_TRUE(r.ok()) << r.error();
  const v1::RotorLoads& rl = r.rotor_loads(0);
  // Coning of a few degrees for a lifting rotor, and a first-harmonic
  // response in forward flight; no figure of merit outside hover.
  EXPECT_GT(rl.beta0_deg(), 0.5);
  EXPECT_LT(rl.beta0_deg(), 10.0);
  EXPECT_GT(std::hypot(rl.beta1c_deg(), rl.beta1s_deg()), 0.1);
  EXPECT_EQ(rl.figure_of_merit(), 0.0);
  EXPECT_GT(rl.ct(), 0.0);
}

TEST(Evaluate, ActuatorSectionalLoadsOnTheGridWhenAsked) {
  v1::Assignment a = SingleRotor(0.0);
  a.mutable_layer()->set_sectional_loads(true);
  const v1::EvaluationResult r = Evaluate(TestModels(), a, aero::Partition{});
  ASSERT_TRUE(r.ok()) << r.error();
  const v1::RotorLoads& rl = r.rotor_loads(0);
  ASSERT_TRUE(rl.has_sectional());
  const v1::SectionalLoads& sl = rl.sectional();
  ASSERT_EQ(sl.r_over_r_size(), 16);
  ASSERT_EQ(sl.psi_deg_size(), 24);
  ASSERT_EQ(sl.thrust_n_m_size(), 16 * 24);
  ASSERT_EQ(sl.inplane_n_m_size(), 16 * 24);
  EXPECT_GT(sl.r_over_r(0), 0.2);  // element midpoints outboard of the root cutout
  EXPECT_LT(sl.r_over_r(15), 1.0);
  EXPECT_NEAR(sl.psi_deg(1) - sl.psi_deg(0), 15.0, 1e-9);  // degrees on the wire
  // Hover: every azimuth carries the same loads, and the blades' sectional
  // thrust integrates to the rotor thrust.
  const double radius = 1.0, dr = radius * (1.0 - 0.2) / 16;
  double per_blade = 0;
  for (int j = 0; j < 16; ++j) {
    EXPECT_NEAR(sl.thrust_n_m(5 * 16 + j), sl.thrust_n_m(j), 1e-9 * std::abs(sl.thrust_n_m(j)));
    per_blade += sl.thrust_n_m(j) * dr;
  }
  const double tip_speed = 0.5 * 340.3;
  const double thrust =
      rl.ct() * 1.225 * std::numbers::pi * radius * radius * tip_speed * tip_speed;
  EXPECT_NEAR(2 * per_blade, thrust, 1e-9 * thrust);
  EXPECT_GT(sl.inplane_n_m(8), 0.0);  // drag opposes the blade motion
}

TEST(Evaluate, BadAssignmentNamesTheField) {
  v1::Assignment a = MakeAssignment("analytic", 0.2);
  a.mutable_controls(3)->set_name("upper.theta9");
  v1::EvaluationResult r = Evaluate(TestModels(), a, aero::Partition{});
  EXPECT_FALSE(r.ok());
  EXPECT_THAT(r.error(), HasSubstr("controls[3].name"));

  a = MakeAssignment("vortex", 0.2);
  r = Evaluate(TestModels(), a, aero::Partition{});
  EXPECT_FALSE(r.ok());
  EXPECT_THAT(r.error(), HasSubstr("layer.model: unknown model 'vortex'"));
}

}  // namespace
}  // namespace rotortrim::worker
