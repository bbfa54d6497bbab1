// Rotor-on-rotor wake interference: geometric detection, footprint geometry,
// effect on a coaxial pair, and no effect on side-by-side rotors.
#include "worker/aero/interference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "tests/aero/test_cases.h"
#include "worker/aero/actuator_model.h"
#include "worker/aero/transforms.h"
#include "worker/aero/vortex_kernel.h"

namespace rotortrim::aero {
namespace {

using testing::Controls;
using testing::Deg;
using testing::TheoryRotor;

CaseSpec Coaxial(double speed, bool lower_first) {
  RotorSpec upper = TheoryRotor();
  upper.name = "upper";
  RotorSpec lower = TheoryRotor();
  lower.name = "lower";
  lower.rotation = Rotation::kCw;
  lower.hub_m = {0.0, -0.8, 0.0};
  CaseSpec c = testing::SingleRotorCase(upper, speed);
  c.rotors =
      lower_first ? std::vector<RotorSpec>{lower, upper} : std::vector<RotorSpec>{upper, lower};
  return c;
}

TEST(WakeDetection, CoaxialStackSideBySideAndOff) {
  const std::vector<RotorControls> u = {Controls(Deg(3), Deg(8)), Controls(Deg(3), Deg(8))};
  absl::StatusOr<WakeGraph> g =
      DetectWakeInterference(Coaxial(0, true), u, InterferenceKind::kAuto);
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->sources[0], std::vector<int>{1});  // the lower rotor (listed first) is in the wake
  EXPECT_TRUE(g->sources[1].empty());
  EXPECT_EQ(g->order, (std::vector<int>{1, 0}));  // the upper rotor is solved first
  g = DetectWakeInterference(Coaxial(0, true), u, InterferenceKind::kNone);
  EXPECT_TRUE(g->sources[0].empty());
  EXPECT_EQ(g->order, (std::vector<int>{0, 1}));
  // Tilt rotor: hubs 2.2 R apart laterally, any shaft angle: no interference.
  CaseSpec tilt = Coaxial(0, false);
  tilt.rotors[0].hub_m = {-5.5, 0.0, 0.0};
  tilt.rotors[1].hub_m = {5.5, 0.0, 0.0};
  for (double shaft : {0.0, Deg(45), Deg(90), Deg(-90)}) {
    g = DetectWakeInterference(tilt, {Controls(shaft, 0.1), Controls(shaft, 0.1)},
                               InterferenceKind::kAuto);
    EXPECT_TRUE(g->sources[0].empty() && g->sources[1].empty()) << shaft;
  }
  // Shaft axes more than 10 deg apart: no interference.
  g = DetectWakeInterference(Coaxial(0, false), {Controls(0, 0.1), Controls(Deg(15), 0.1)},
                             InterferenceKind::kAuto);
  EXPECT_TRUE(g->sources[1].empty());
}

TEST(WakeFootprint, HoverAndSkewedGeometry) {
  WakeSource s;
  s.radius_m = 5.0;
  s.lambda = 0.05;
  s.lambda_induced = 0.05;
  s.tip_speed_m_s = 200.0;
  const Eigen::Vector3d lower_hub(0, -1.0, 0), axis(0, 1, 0);
  WakeFootprint f = ComputeWakeFootprint(s, lower_hub, axis, WakeModel::kFullyDeveloped);
  ASSERT_TRUE(f.present);
  EXPECT_NEAR((f.center - lower_hub).norm(), 0.0, 1e-12);
  EXPECT_NEAR(f.radius_m, 5.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(f.velocity.y(), -2 * 0.05 * 200, 1e-12);
  // Developing wake at d = 1 m: factor 1 + d / sqrt(d^2 + R^2); mass conserved.
  f = ComputeWakeFootprint(s, lower_hub, axis, WakeModel::kDeveloping);
  const double k = 1 + 1.0 / std::sqrt(26.0);
  EXPECT_NEAR(f.velocity.y(), -k * 10.0, 1e-12);
  EXPECT_NEAR(f.radius_m * f.radius_m * k, 25.0, 1e-12);
  // Edgewise flight: the footprint moves aft by d tan(chi), chi = atan(mu / lambda).
  s.mu = 0.1;
  f = ComputeWakeFootprint(s, lower_hub, axis, WakeModel::kFullyDeveloped);
  EXPECT_NEAR(f.center.z(), 1.0 * 0.1 / 0.05, 1e-12);
  EXPECT_NEAR(f.center.y(), -1.0, 1e-12);
  // Upflow: no wake below.
  s.lambda = -0.01;
  EXPECT_FALSE(ComputeWakeFootprint(s, lower_hub, axis, WakeModel::kFullyDeveloped).present);
}

// Coleman's skewed vortex cylinder: the hover closed form on the axis, an
// independent Biot-Savart sum over polygonal rings (vortex_kernel) at two
// skews, and the disk mean (flux formula) against the point values
// integrated over the disk, which shows that the mean does not depend on the
// skew.
TEST(SkewedCylinder, ClosedFormRingSumAndSkewFreeDiskMean) {
  for (double h : {0.05, 0.185, 0.32, 1.0}) {
    EXPECT_NEAR(SkewedCylinderNormalVelocity(h, 0, 0, 0.0), 0.5 * (1.0 - h / std::hypot(h, 1.0)),
                1e-7)
        << h;
  }
  const double h = 0.185;  // the 5.32 spacing, 0.175 m / 0.945 m
  for (double chi_deg : {60.0, 85.0}) {
    const double chi = Deg(chi_deg);
    const Eigen::Vector3d w(0.0, -std::cos(chi), std::sin(chi));  // wake direction, Y up, Z aft
    // Rings of 720 sides, unit circulation per unit length along the wake,
    // spaced 0.005 / 0.05 / 0.5 radii out to 500 radii (midpoint rule),
    // traversed so that they induce -Y inside.
    VortexSegments seg;
    auto ring = [&](double l, double dl) {
      const Eigen::Vector3d c = l * w;
      constexpr int kSides = 720;
      for (int k = 0; k < kSides; ++k) {
        const double a = 2 * std::numbers::pi * k / kSides;
        const double b = 2 * std::numbers::pi * (k + 1) / kSides;
        seg.Add(c + Eigen::Vector3d(std::cos(a), 0, std::sin(a)),
                c + Eigen::Vector3d(std::cos(b), 0, std::sin(b)), dl, 1e-16);
      }
    };
    for (double l = 0.0025; l < 5; l += 0.005) ring(l, 0.005);
    for (double l = 5.025; l < 50; l += 0.05) ring(l, 0.05);
    for (double l = 50.25; l < 500; l += 0.5) ring(l, 0.5);
    seg.Finish();
    const double px[4] = {0.0, 0.0, 0.0, 0.5}, pz[4] = {0.0, -0.6, 0.6, 0.0};
    double tx[4], ty[4], tz[4], ux[4] = {}, uy[4] = {}, uz[4] = {};
    for (int i = 0; i < 4; ++i) {
      tx[i] = px[i];
      ty[i] = h;
      tz[i] = pz[i];
    }
    AddInducedVelocity(seg, VortexCore::kVatistas, tx, ty, tz, 0, 4, ux, uy, uz);
    for (int i = 0; i < 4; ++i) {
      const double v = SkewedCylinderNormalVelocity(h, px[i], pz[i], chi);
      std::printf(
          "skew %.0f deg, point (x %.1f, z %+.1f, h %.3f): quadrature %.6f, ring sum %.6f\n",
          chi_deg, px[i], pz[i], h, v, -uy[i]);
      EXPECT_NEAR(v, -uy[i], 2e-3 * std::abs(uy[i])) << chi_deg << " " << i;
    }
  }
  // Disk mean: the flux formula against the point values over the disk
  // (16 x 32 polar midpoint grid), hover and skewed.
  for (double hh : {0.185, 0.32}) {
    const double mean = CylinderDiskMeanVelocity(hh);
    for (double chi_deg : {0.0, 60.0, 85.0}) {
      double sum = 0, area = 0;
      for (int i = 0; i < 16; ++i) {
        for (int j = 0; j < 32; ++j) {
          const double r = (i + 0.5) / 16, psi = 2 * std::numbers::pi * (j + 0.5) / 32;
          sum += r * SkewedCylinderNormalVelocity(hh, r * std::sin(psi), r * std::cos(psi),
                                                  Deg(chi_deg));
          area += r;
        }
      }
      std::printf("h %.3f skew %.0f deg: disk mean %.5f (flux formula %.5f), on the axis %.5f\n",
                  hh, chi_deg, sum / area, mean, SkewedCylinderNormalVelocity(hh, 0, 0, 0.0));
      EXPECT_NEAR(sum / area, mean, 2e-3 * mean) << hh << " " << chi_deg;
    }
  }
  EXPECT_NEAR(CylinderDiskMeanVelocity(1e-3), 0.5, 5e-3);  // -> 1/2 (uniform at the disk)
  EXPECT_NEAR(CylinderDiskMeanVelocity(20.0), 1.0 / (4 * 20.0 * 20.0), 0.02 / (4 * 400.0));
}

// The fore-aft gradient: zero in hover, growing with skew, the table's
// interpolation against the direct least-squares slope, and the upstream
// footprint of a lower rotor in forward flight (more downwash aft, the
// skew-free mean unchanged).
TEST(SkewedCylinder, ForeAftGradientAndUpstreamFootprint) {
  const double h = 0.185;
  EXPECT_EQ(CylinderForeAftGradient(h, 0.0), 0.0);
  double previous = 0.0;
  for (double chi_deg : {15.0, 45.0, 75.0, 89.0}) {
    const double g = CylinderForeAftGradient(h, Deg(chi_deg));
    double num = 0, den = 0;
    for (double z : {-0.7, -0.35, 0.35, 0.7}) {
      num += z * SkewedCylinderNormalVelocity(h, 0.0, z, Deg(chi_deg));
      den += z * z;
    }
    std::printf("skew %.0f deg: fore-aft gradient %.5f per radius (direct %.5f)\n", chi_deg, g,
                num / den);
    EXPECT_NEAR(g, num / den, 2e-3 * std::abs(num / den)) << chi_deg;
    EXPECT_GT(g, previous) << chi_deg;
    previous = g;
  }

  WakeSource lower;
  lower.hub = Eigen::Vector3d(0, -0.185, 0);
  lower.radius_m = 1.0;
  lower.tip_speed_m_s = 200.0;
  lower.lambda_induced = 0.03;
  lower.lambda = 0.04;
  lower.mu = 0.2;  // skew atan(0.2 / 0.04) = 79 deg, wake towards +Z (aft)
  const Eigen::Vector3d hub = Eigen::Vector3d::Zero(), axis = Eigen::Vector3d::UnitY();
  const WakeFootprint f = ComputeUpstreamFootprint(lower, hub, axis);
  ASSERT_TRUE(f.present);
  const double v_i = 0.03 * 200.0;
  EXPECT_NEAR(f.velocity.y(), -2.0 * CylinderDiskMeanVelocity(0.185) * v_i, 1e-12);
  EXPECT_NEAR(f.gradient_dir.z(), 1.0, 1e-12);
  EXPECT_LT(f.velocity_gradient.y(), 0.0);  // more downwash aft
  EXPECT_NEAR(f.velocity_gradient.y(),
              -2.0 * CylinderForeAftGradient(0.185, std::atan2(0.2, 0.04)) * v_i, 1e-12);
  lower.mu = 0.0;  // hover: uniform
  EXPECT_EQ(ComputeUpstreamFootprint(lower, hub, axis).velocity_gradient.norm(), 0.0);
}

TEST(Interference, CoaxialLowerRotorLosesThrustAndPaysPower) {
  ActuatorOptions on;
  on.inflow = InflowKind::kBemt;
  ActuatorOptions off = on;
  off.interference = InterferenceKind::kNone;
  const std::vector<RotorControls> u = {Controls(0, Deg(8)), Controls(0, Deg(8))};
  const absl::StatusOr<ActuatorResult> a = EvaluateActuator(Coaxial(0, false), u, on);
  const absl::StatusOr<ActuatorResult> b = EvaluateActuator(Coaxial(0, false), u, off);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_TRUE(a->converged && b->converged);
  EXPECT_EQ(a->rotors[1].in_wake_of, std::vector<int>{0});
  // The upper rotor is unaffected (one-way model), bit for bit.
  EXPECT_EQ(a->rotors[0].thrust_coefficient, b->rotors[0].thrust_coefficient);
  // The lower rotor sees the upper wake: less thrust, more inflow.
  EXPECT_LT(a->rotors[1].thrust_coefficient, 0.9 * b->rotors[1].thrust_coefficient);
  EXPECT_GT(a->rotors[1].inflow_ratio, b->rotors[1].inflow_ratio);
  // Order in the case list does not matter.
  const absl::StatusOr<ActuatorResult> c = EvaluateActuator(Coaxial(0, true), u, on);
  EXPECT_EQ(c->rotors[0].thrust_coefficient, a->rotors[1].thrust_coefficient);
  EXPECT_EQ(c->rotors[1].thrust_coefficient, a->rotors[0].thrust_coefficient);
}

// In fast edgewise flight the upper wake is swept aft: the interference on
// the lower rotor is smaller than in hover (relative thrust loss).
TEST(Interference, SkewedWakeInForwardFlight) {
  ActuatorOptions on;
  ActuatorOptions off = on;
  off.interference = InterferenceKind::kNone;
  double loss[2];
  int i = 0;
  for (double v : {0.0, 60.0}) {
    const std::vector<RotorControls> u = {Controls(Deg(4), Deg(8)), Controls(Deg(4), Deg(8))};
    const absl::StatusOr<ActuatorResult> a = EvaluateActuator(Coaxial(v, false), u, on);
    const absl::StatusOr<ActuatorResult> b = EvaluateActuator(Coaxial(v, false), u, off);
    ASSERT_TRUE(a.ok() && b.ok());
    loss[i++] = 1 - a->rotors[1].thrust_coefficient / b->rotors[1].thrust_coefficient;
  }
  EXPECT_GT(loss[0], 0.1);
  EXPECT_LT(loss[1], 0.5 * loss[0]);
}

}  // namespace
}  // namespace rotortrim::aero
