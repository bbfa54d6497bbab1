// Unsteady free-wake model: Caradonna & Tung hover rotor (NASA TM-81232, 1981)
// and periodic convergence. Setup as docs/validation.md section 5: 2 blades,
// R = 1.143 m, c = 0.1905 m, NACA 0012 (builtin table), untwisted, M_tip =
// 0.439, lifting span from r/R = 1/6, sea-level air, no precone.
// Measured C_T at 8 deg collective: 0.00459. Goal: within 15%.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tests/aero/test_cases.h"
#include "worker/aero/unsteady_model.h"

namespace rotortrim::aero {
namespace {

using testing::Controls;
using testing::Deg;

TEST(UnsteadyValidation, CaradonnaTungHoverThrustWithinFifteenPercent) {
  const CaseSpec c = testing::CaradonnaTungCase();
  // Defaults (10 deg step, 20 panels, 3-revolution wake) but 16 revolutions
  // allowed: the hover wake's starting transient is a damped oscillation
  // that the default cap of 8 cuts short (7.4e-3 change in revolution 8);
  // it reaches the 1e-4 periodicity in revolution 16.
  UnsteadyOptions o;
  o.max_revolutions = 16;
  const absl::StatusOr<UnsteadyResult> res = EvaluateUnsteady(c, {Controls(0, Deg(8))}, o);
  ASSERT_TRUE(res.ok()) << res.status();
  const UnsteadyRotorResult& rr = res->rotors[0];
  const double measured = 0.00459;
  std::printf(
      "Caradonna-Tung 8 deg, unsteady free wake: C_T %.5f (measured %.5f, %+.1f%%), C_P %.6f, "
      "revolutions %d, periodic %d, last change %.2e\n",
      rr.thrust_coefficient, measured, 100.0 * (rr.thrust_coefficient / measured - 1.0),
      rr.power_coefficient, res->revolutions, res->periodic ? 1 : 0, res->last_change);
  EXPECT_NEAR(rr.thrust_coefficient, measured, 0.15 * measured);
  EXPECT_GT(rr.power_coefficient, 0.0);
  EXPECT_TRUE(res->periodic) << res->last_change;
  // Hover, one rotor about its hub: C_FY equals C_T, no side forces once
  // periodic (measured ~1e-9).
  EXPECT_NEAR(res->total.cfy, rr.thrust_coefficient, 1e-12);
  EXPECT_NEAR(res->total.cfx, 0.0, 1e-5 * rr.thrust_coefficient);
  EXPECT_NEAR(res->total.cfz, 0.0, 1e-5 * rr.thrust_coefficient);
  EXPECT_LE(res->circulation_unconverged_steps, res->steps / 50);
}

// The paper's case 5.21 (2 blades, mu = 0.268, rigid, NACA 0012) near its
// layer-1 trim: at the default options the march reaches periodicity (1e-4)
// within max_revolutions (docs/unsteady_model.md, "Core").
TEST(UnsteadyValidation, Paper521BecomesPeriodicAtDefaults) {
  CaseSpec c = testing::CaradonnaTungCase();
  c.rotors[0].root_cutout = 0.2;
  c.flight.speed_m_s = 0.268 * c.rotors[0].TipSpeed();
  RotorControls u = Controls(0, Deg(7.4));
  u.theta1c = Deg(0.4);
  u.theta1s = Deg(-4.7);
  const absl::StatusOr<UnsteadyResult> res = EvaluateUnsteady(c, {u}, UnsteadyOptions{});
  ASSERT_TRUE(res.ok()) << res.status();
  std::printf(
      "5.21: revolutions %d, periodic %d, last change %.2e, unconverged %d of %d, C_FY %.6f\n",
      res->revolutions, res->periodic ? 1 : 0, res->last_change, res->circulation_unconverged_steps,
      res->steps, res->total.cfy);
  EXPECT_TRUE(res->periodic);
  EXPECT_EQ(res->revolution_totals.size(), static_cast<std::size_t>(res->revolutions));
  // Inboard panels on the retreating side sit at the table's C_l,max, where
  // Newton cycles between the two slopes of the peak; the Gauss-Seidel
  // fallback solves them: every step converges (was 44 of 180 unconverged
  // before the fallback).
  EXPECT_GT(res->circulation_fallback_steps, 0);
  EXPECT_EQ(res->circulation_unconverged_steps, 0);
}

// With every circulation step converged, the loads are smooth in the
// controls: one-sided forward differences of +-0.1 deg in theta1c around the
// 5.21 layer-2 start point agree within 2% (measured <= 0.6%; with the
// cycling Newton iteration alone they differed by 8% on C_FY, the noise that
// limited the trim's forward-difference Jacobians).
TEST(UnsteadyValidation, Paper521LoadsAreSmoothInTheControls) {
  CaseSpec c = testing::CaradonnaTungCase();
  c.rotors[0].root_cutout = 0.2;
  c.flight.speed_m_s = 0.268 * c.rotors[0].TipSpeed();
  auto at = [&](double theta1c_deg) {
    RotorControls u = Controls(0, Deg(6.985));
    u.theta1c = Deg(theta1c_deg);
    u.theta1s = Deg(-4.688);
    absl::StatusOr<UnsteadyResult> r = EvaluateUnsteady(c, {u}, UnsteadyOptions{});
    EXPECT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->circulation_unconverged_steps, 0);
    EXPECT_EQ(r->revolutions, 5);  // the same stopping revolution for all three
    return r->total;
  };
  const Coefficients lo = at(0.891), mid = at(0.991), hi = at(1.091);
  const double down[3] = {mid.cfy - lo.cfy, mid.cmx - lo.cmx, mid.cmz - lo.cmz};
  const double up[3] = {hi.cfy - mid.cfy, hi.cmx - mid.cmx, hi.cmz - mid.cmz};
  const char* names[3] = {"C_FY", "C_MX", "C_MZ"};
  for (int i = 0; i < 3; ++i) {
    std::printf("d%s/dtheta1c per 0.1 deg: %+.5e (below) %+.5e (above)\n", names[i], down[i],
                up[i]);
    EXPECT_NEAR(up[i], down[i], 0.02 * std::abs(down[i])) << names[i];
  }
}

}  // namespace
}  // namespace rotortrim::aero
