// Hover validation against published measurements (docs/validation.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "tests/aero/test_cases.h"
#include "worker/aero/actuator_model.h"

namespace rotortrim::aero {
namespace {

using testing::Controls;
using testing::Deg;

// Caradonna & Tung, NASA TM-81232 (1981): 2 blades, R = 1.143 m, c = 0.1905 m
// (aspect ratio 6), NACA 0012, untwisted, untapered, 1250 rpm, M_tip = 0.439.
// Assumed: lifting span from r/R = 1/6 (one chord; the hub geometry is not
// modelled), sea-level air, no precone (the rig had 0.5 deg). BEMT inflow with
// Prandtl tip and root loss, builtin naca0012 table.
// Measured C_T: 0.00213 (5 deg), 0.00459 (8 deg), 0.00796 (12 deg).
// The BEMT overpredicts (+31% to +44%, as an independent annulus BEMT does;
// docs/validation.md discusses why); the test guards the current state at
// +50% and checks the trend C_T(12) / C_T(5). The unsteady free-wake model
// meets 15% (unsteady_validation_test).
TEST(CaradonnaTung, HoverThrustAgainstTheMeasurements) {
  const CaseSpec c = testing::CaradonnaTungCase();
  ActuatorOptions o;
  o.inflow = InflowKind::kBemt;
  o.radial = 60;
  o.azimuthal = 8;
  const struct { double theta_deg, ct; } data[] = {{5, 0.00213}, {8, 0.00459}, {12, 0.00796}};
  for (const auto& d : data) {
    const absl::StatusOr<ActuatorResult> res =
        EvaluateActuator(c, {Controls(0, Deg(d.theta_deg))}, o);
    ASSERT_TRUE(res.ok()) << res.status();
    ASSERT_TRUE(res->converged);
    const RotorResult& rr = res->rotors[0];
    std::printf(
        "Caradonna-Tung %4.1f deg: C_T %.5f (measured %.5f, %+.1f%%), C_P %.6f, FM %.3f, "
        "Mach clamped %d\n",
        d.theta_deg, rr.thrust_coefficient, d.ct, 100 * (rr.thrust_coefficient / d.ct - 1),
        rr.power_coefficient, rr.figure_of_merit, rr.mach_clamped_count);
    EXPECT_GT(rr.thrust_coefficient / d.ct, 1.0) << d.theta_deg;
    EXPECT_LT(rr.thrust_coefficient / d.ct, 1.5) << d.theta_deg;
    EXPECT_EQ(rr.mach_clamped_count, 0);
    EXPECT_GT(rr.figure_of_merit, 0.3);
    EXPECT_LT(rr.figure_of_merit, 0.8);
    EXPECT_NEAR(rr.power_induced_coefficient + rr.power_profile_coefficient, rr.power_coefficient,
                1e-12);
  }
}

// Harrington rotor 1, NACA TN-2318 (1951): coaxial, 2 x 2 blades, R = 3.81 m,
// solidity 0.027 per rotor, axial spacing 0.16 D, tip speed 137 m/s.
// Assumed: rectangular blades of the mean chord (sigma pi R / N = 0.1616 m),
// untwisted, root cutout 0.15 R, builtin naca0012 (the real blades taper in
// thickness), sea-level air. Torque-balanced (C_Q upper = C_Q lower) at a
// total C_T = (T_u + T_l) / (rho pi R^2 (Omega R)^2).
//
// Compared: the interference factor of the induced power,
//   kappa_int = (C_Pi upper + C_Pi lower) / (2 C_Pi isolated at C_T / 2),
// with C_Pi the lift part of the shaft power, against the value ~1.16 that
// Leishman derives from Harrington's measurements (as quoted in the issue;
// the measured points are not shipped here). Tolerance +-0.05 for the default
// (fully developed) wake model. The developing-wake model is reported only;
// Leishman's simple momentum theory gives 1.281 (docs/validation.md).
struct Trim {
  double theta_u = Deg(8), theta_l = Deg(8);
  ActuatorResult result;
};

CaseSpec HarringtonCoaxial() {
  RotorSpec u;
  u.name = "upper";
  u.blades = 2;
  u.radius_m = 3.81;
  u.root_cutout = 0.15;
  u.chord_m = RadialDistribution::Constant(0.027 * testing::kPi * 3.81 / 2);
  u.airfoil.kind = AirfoilSpec::Kind::kBuiltin;
  u.airfoil.name = "naca0012";
  u.omega_rad_s = 137.0 / 3.81;
  RotorSpec l = u;
  l.name = "lower";
  l.rotation = Rotation::kCw;
  l.hub_m = {0.0, -0.16 * 2 * 3.81, 0.0};
  CaseSpec c = testing::SingleRotorCase(u);
  c.rotors = {u, l};
  return c;
}

ActuatorResult Eval(const CaseSpec& c, const std::vector<RotorControls>& u,
                    const ActuatorOptions& o) {
  absl::StatusOr<ActuatorResult> r = EvaluateActuator(c, u, o);
  EXPECT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->converged);
  return *r;
}

// Collectives for a total C_T with equal torques (2 x 2 Newton, finite differences).
Trim TrimCoaxial(const CaseSpec& c, const ActuatorOptions& o, double ct_total) {
  Trim t;
  for (int it = 0; it < 30; ++it) {
    const auto f = [&](double a, double b) {
      const ActuatorResult r = Eval(c, {Controls(0, a), Controls(0, b)}, o);
      return std::array<double, 2>{
          r.rotors[0].thrust_coefficient + r.rotors[1].thrust_coefficient - ct_total,
          r.rotors[0].torque_coefficient - r.rotors[1].torque_coefficient};
    };
    const double h = 1e-5;
    const std::array<double, 2> f0 = f(t.theta_u, t.theta_l);
    if (std::abs(f0[0]) < 1e-9 && std::abs(f0[1]) < 1e-11) break;
    const std::array<double, 2> fa = f(t.theta_u + h, t.theta_l), fb = f(t.theta_u, t.theta_l + h);
    const double j00 = (fa[0] - f0[0]) / h, j10 = (fa[1] - f0[1]) / h;
    const double j01 = (fb[0] - f0[0]) / h, j11 = (fb[1] - f0[1]) / h;
    const double det = j00 * j11 - j01 * j10;
    t.theta_u -= (j11 * f0[0] - j01 * f0[1]) / det;
    t.theta_l -= (-j10 * f0[0] + j00 * f0[1]) / det;
  }
  t.result = Eval(c, {Controls(0, t.theta_u), Controls(0, t.theta_l)}, o);
  return t;
}

RotorResult TrimIsolated(const CaseSpec& coax, const ActuatorOptions& o, double ct) {
  CaseSpec c = coax;
  c.rotors = {coax.rotors[0]};
  double theta = Deg(8);
  for (int it = 0; it < 30; ++it) {
    const double h = 1e-5;
    const double f0 = Eval(c, {Controls(0, theta)}, o).rotors[0].thrust_coefficient - ct;
    if (std::abs(f0) < 1e-10) break;
    const double f1 = Eval(c, {Controls(0, theta + h)}, o).rotors[0].thrust_coefficient - ct;
    theta -= f0 * h / (f1 - f0);
  }
  return Eval(c, {Controls(0, theta)}, o).rotors[0];
}

TEST(HarringtonCoaxial, InducedPowerInterferenceFactor) {
  const CaseSpec c = HarringtonCoaxial();
  for (WakeModel wake : {WakeModel::kFullyDeveloped, WakeModel::kDeveloping}) {
    ActuatorOptions o;
    o.inflow = InflowKind::kBemt;
    o.wake = wake;
    for (double ct : {0.004, 0.006, 0.008}) {
      const Trim t = TrimCoaxial(c, o, ct);
      const RotorResult& u = t.result.rotors[0];
      const RotorResult& l = t.result.rotors[1];
      const RotorResult iso = TrimIsolated(c, o, ct / 2);
      const double kappa = (u.power_induced_coefficient + l.power_induced_coefficient) /
                           (2 * iso.power_induced_coefficient);
      const double cp = u.power_coefficient + l.power_coefficient;
      std::printf(
          "Harrington %s C_T %.4f: theta_u %.2f theta_l %.2f deg, T_l/T_u %.3f, C_P %.6f "
          "(2 isolated %.6f), kappa_int %.3f\n",
          wake == WakeModel::kFullyDeveloped ? "fully developed" : "developing", ct,
          t.theta_u * 180 / testing::kPi, t.theta_l * 180 / testing::kPi,
          l.thrust_coefficient / u.thrust_coefficient, cp, 2 * iso.power_coefficient, kappa);
      EXPECT_NEAR(u.torque_coefficient, l.torque_coefficient, 1e-9);
      EXPECT_GT(l.thrust_coefficient, 0.0);
      EXPECT_LT(l.thrust_coefficient, u.thrust_coefficient);  // the lower rotor carries less
      if (wake == WakeModel::kFullyDeveloped) {
        EXPECT_NEAR(kappa, 1.16, 0.05) << ct;
      }
      EXPECT_GT(kappa, 1.0);
    }
  }
}

// Harrington rotor 1, C_P against C_T at equal blade pitch on both rotors
// (the rig's collective settings), BEMT, fully developed wake. TN-2318's
// summary states that hovering theory for a single rotor of the coaxial's
// total solidity (here 4 blades, sigma = 0.054, same R and tip speed) agrees
// well with the measured coaxial performance; its measured points are given
// only as figures, which are not available here as numbers, so the model is
// compared with that equivalent single rotor (trimmed to the same total C_T)
// and not with the measured curve. Measured: with the default one-way
// interference the model's coaxial needs about 12% less power than the
// equivalent single rotor (the simple momentum theory's 0.906); with
// `kMutual` (the lower rotor's inflow at the upper disk too) 3-4% less
// (docs/validation.md section 6). Asserted: C_T and C_P rise with the
// collective, the lower rotor carries less thrust, and the power ratio lies
// in [0.80, 1.0] one-way and within 7% of 1 mutual (guards of the present
// state against the report's statement, not a pass against measurements).
TEST(HarringtonCoaxial, PowerAgainstThrustAtEqualCollectives) {
  const CaseSpec c = HarringtonCoaxial();
  CaseSpec single = c;
  single.rotors = {c.rotors[0]};
  single.rotors[0].blades = 4;
  for (InterferenceKind kind : {InterferenceKind::kAuto, InterferenceKind::kMutual}) {
    const bool mutual = kind == InterferenceKind::kMutual;
    ActuatorOptions o;
    o.inflow = InflowKind::kBemt;
    ActuatorOptions pair = o;
    pair.interference = kind;
    double last_ct = 0, last_cp = 0;
    for (double deg : {4.0, 6.0, 8.0, 10.0, 12.0}) {
      const ActuatorResult r = Eval(c, {Controls(0, Deg(deg)), Controls(0, Deg(deg))}, pair);
      const RotorResult& u = r.rotors[0];
      const RotorResult& l = r.rotors[1];
      const double ct = u.thrust_coefficient + l.thrust_coefficient;
      const double cp = u.power_coefficient + l.power_coefficient;
      // Equivalent single rotor at the same total C_T.
      double theta = Deg(deg);
      RotorResult eq;
      for (int it = 0; it < 30; ++it) {
        const double h = 1e-5;
        eq = Eval(single, {Controls(0, theta)}, o).rotors[0];
        const double f0 = eq.thrust_coefficient - ct;
        if (std::abs(f0) < 1e-10) break;
        const double f1 =
            Eval(single, {Controls(0, theta + h)}, o).rotors[0].thrust_coefficient - ct;
        theta -= f0 * h / (f1 - f0);
      }
      const double fm = std::pow(ct, 1.5) / (std::sqrt(2.0) * cp);
      const double ratio = cp / eq.power_coefficient;
      std::printf(
          "Harrington equal collectives (%s) %4.1f deg: C_T %.5f C_P %.6f FM %.3f T_l/T_u %.3f "
          "C_Q,l/C_Q,u %.3f | single rotor sigma 0.054: theta %.2f deg C_P %.6f, ratio %.3f\n",
          mutual ? "mutual" : "one-way", deg, ct, cp, fm,
          l.thrust_coefficient / u.thrust_coefficient, l.torque_coefficient / u.torque_coefficient,
          theta * 180 / testing::kPi, eq.power_coefficient, ratio);
      EXPECT_GT(ct, last_ct);
      EXPECT_GT(cp, last_cp);
      EXPECT_LT(l.thrust_coefficient, u.thrust_coefficient);
      if (mutual) {
        // The report: single-rotor theory at the pair's solidity fits the
        // coaxial measurements. Guard: within 7%.
        EXPECT_GT(ratio, 0.93);
        EXPECT_LT(ratio, 1.07);
      } else {
        // One-way interference: the simple momentum theory's 0.906 (docs).
        EXPECT_GT(ratio, 0.80);
        EXPECT_LT(ratio, 1.0);
      }
      last_ct = ct;
      last_cp = cp;
    }
  }
}

}  // namespace
}  // namespace rotortrim::aero
