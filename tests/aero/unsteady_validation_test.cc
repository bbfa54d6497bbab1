// Unsteady free-wake model: Caradonna & Tung hover rotor (NASA TM-81232, 1981)
// and its convergence with the resolution, the march's periodicity and
// means, and the profile power of a lift-free rotor with radial flow. C&T
// setup as docs/validation.md section 5: 2 blades, R = 1.143 m, c = 0.1905 m,
// NACA 0012 (builtin table), untwisted, M_tip = 0.439, lifting span from
// r/R = 1/6, sea-level air, no precone. Measured C_T at 8 deg collective:
// 0.00459 (printed against the model, not asserted).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tests/aero/test_cases.h"
#include "worker/aero/unsteady_model.h"

namespace rotortrim::aero {
namespace {

using testing::Controls;
using testing::Deg;

// The hover march at the defaults (truncated wake of 8 revolutions, root/tip
// roll-up, 20 panels, dpsi 10 deg, filament core 0.2 c, the panel core at the
// blade's own collocation points) and with the free wake doubled to 16
// revolutions (max_revolutions 32) and the span panels doubled to 40; and the
// time step halved to 5 deg against dpsi 10 deg, both with a 4-revolution
// wake (the dpsi / 2 march at 8 revolutions costs about 33 s, at 4
// revolutions 12 s; its change is -0.05% and -0.02%). Each is the mean
// of its last 12 revolutions (the hover march is not periodic). The
// resolution study of docs/validation.md section 9.1 (`unsteady_bench study
// ct`, `unsteady_bench study ct wake=4`), computed once for the tests below.
struct HoverStudy {
  absl::StatusOr<UnsteadyResult> defaults, wake, span, short_wake, short_wake_dpsi;
};
const HoverStudy& CaradonnaTungStudy() {
  static const HoverStudy* const runs = [] {
    const CaseSpec c = testing::CaradonnaTungCase();
    const std::vector<RotorControls> u = {Controls(0, Deg(8))};
    const UnsteadyOptions o;
    UnsteadyOptions wake = o, span = o, short_wake = o;
    wake.wake_revolutions *= 2;
    wake.max_revolutions += o.wake_revolutions;
    span.span_panels *= 2;
    short_wake.wake_revolutions = 4;
    UnsteadyOptions short_wake_dpsi = short_wake;
    short_wake_dpsi.dpsi /= 2;
    return new HoverStudy{EvaluateUnsteady(c, u, o), EvaluateUnsteady(c, u, wake),
                          EvaluateUnsteady(c, u, span), EvaluateUnsteady(c, u, short_wake),
                          EvaluateUnsteady(c, u, short_wake_dpsi)};
  }();
  return *runs;
}

// The defaults at 8 deg: C_T = 0.004490 (the study's first row,
// docs/validation.md section 9.1), 2.2% below the measured 0.00459.
// The measurement is printed, not asserted: the model is not fitted to it.
// Asserted: the figure the docs give (within 1%), the march's wander over the
// 12 averaged revolutions (standard deviation measured 0.8% of C_T;
// bound 3%), the axisymmetric loads of hover and a converged circulation
// solve.
TEST(UnsteadyValidation, CaradonnaTungHoverThrustAtDefaults) {
  const UnsteadyOptions defaults;
  const absl::StatusOr<UnsteadyResult>& res = CaradonnaTungStudy().defaults;
  ASSERT_TRUE(res.ok()) << res.status();
  const UnsteadyRotorResult& rr = res->rotors[0];
  const double measured = 0.00459;
  const std::vector<Coefficients>& t = res->revolution_totals;
  const int n = res->averaged_revolutions;
  ASSERT_EQ(n, defaults.average_revolutions);
  ASSERT_EQ(static_cast<int>(t.size()), res->revolutions);
  double mean = 0, var = 0;
  for (int j = 0; j < n; ++j) mean += t[t.size() - 1 - j].cfy / n;
  for (int j = 0; j < n; ++j) var += std::pow(t[t.size() - 1 - j].cfy - mean, 2) / (n - 1);
  std::printf(
      "Caradonna-Tung 8 deg, unsteady free wake at the defaults: C_T %.5f (measured %.5f, "
      "%+.1f%%), C_P %.6f, revolutions %d, periodic %d, mean of %d, standard deviation %.2f%%\n",
      rr.thrust_coefficient, measured, 100.0 * (rr.thrust_coefficient / measured - 1.0),
      rr.power_coefficient, res->revolutions, res->periodic ? 1 : 0, n,
      100.0 * std::sqrt(var) / mean);
  EXPECT_EQ(res->revolutions, defaults.max_revolutions);
  EXPECT_NEAR(rr.thrust_coefficient, 0.004490, 0.01 * 0.004490);
  EXPECT_NEAR(res->total.cfy, mean, 1e-12);
  EXPECT_LT(std::sqrt(var), 0.03 * mean);
  EXPECT_GT(rr.power_coefficient, 0.0);
  // Hover, one rotor about its hub: C_FY equals C_T, in-plane forces small.
  EXPECT_NEAR(res->total.cfy, rr.thrust_coefficient, 1e-12);
  EXPECT_NEAR(res->total.cfx, 0.0, 1e-3 * rr.thrust_coefficient);
  EXPECT_NEAR(res->total.cfz, 0.0, 1e-3 * rr.thrust_coefficient);
  EXPECT_LE(res->circulation_unconverged_steps, res->steps / 50);
}

// The hover thrust converges with the wake length, the span panels and the
// time step (the coarse study in CI time; goal 1% per doubling): doubling
// the free wake from 8 to 16 revolutions moves the 12-revolution mean of C_T
// by -0.56%, doubling the span panels to 40 by -0.59%, halving dpsi to 5 deg
// (at a 4-revolution wake) by -0.02% (bounds 1%). A wake that stops
// converging (as the far wake and centroid roll-up do in hover) or a blade
// whose tip relief depends on the panel width (the filament core at its own
// collocation points: -15.6%, docs/validation.md section 9.1) fails here.
TEST(UnsteadyValidation, HoverThrustConvergesWithWakeLengthSpanAndTimeStep) {
  const HoverStudy& h = CaradonnaTungStudy();
  for (const auto* r : {&h.defaults, &h.wake, &h.span, &h.short_wake, &h.short_wake_dpsi})
    ASSERT_TRUE(r->ok()) << r->status();
  const double ct = h.defaults->rotors[0].thrust_coefficient;
  const double wake = h.wake->rotors[0].thrust_coefficient / ct - 1.0;
  const double span = h.span->rotors[0].thrust_coefficient / ct - 1.0;
  const double dpsi =
      h.short_wake_dpsi->rotors[0].thrust_coefficient / h.short_wake->rotors[0].thrust_coefficient -
      1.0;
  std::printf(
      "hover C_T %.5f; wake x2 %+.2f%%, span panels x2 %+.2f%%, dpsi / 2 (4-revolution wake) "
      "%+.2f%%\n",
      ct, 100.0 * wake, 100.0 * span, 100.0 * dpsi);
  EXPECT_EQ(h.wake->averaged_revolutions, 12);
  EXPECT_EQ(h.short_wake_dpsi->averaged_revolutions, 12);
  EXPECT_LT(std::abs(wake), 0.01);
  EXPECT_LT(std::abs(span), 0.01);
  EXPECT_LT(std::abs(dpsi), 0.01);
}

// The rotor of the paper's case 5.21 (2 blades, mu = 0.268, rigid, NACA
// 0012, root cutout 0.2) and controls near its layer-1 trim.
CaseSpec Paper521Rotor() {
  CaseSpec c = testing::CaradonnaTungCase();
  c.rotors[0].root_cutout = 0.2;
  c.flight.speed_m_s = 0.268 * c.rotors[0].TipSpeed();
  return c;
}
RotorControls Paper521LayerOneControls() {
  RotorControls u = Controls(0, Deg(7.4));
  u.theta1c = Deg(0.4);
  u.theta1s = Deg(-4.7);
  return u;
}

// The paper's case 5.21 (2 blades, mu = 0.268, rigid, NACA 0012) near its
// layer-1 trim at the default options becomes periodic (1e-4) in
// 7 revolutions; its loads are then those of the last revolution.
TEST(UnsteadyValidation, Paper521AtDefaultsBecomesPeriodic) {
  const CaseSpec c = Paper521Rotor();
  const RotorControls u = Paper521LayerOneControls();
  const UnsteadyOptions o;
  const absl::StatusOr<UnsteadyResult> res = EvaluateUnsteady(c, {u}, o);
  ASSERT_TRUE(res.ok()) << res.status();
  std::printf(
      "5.21: revolutions %d, periodic %d, last change %.2e, unconverged %d of %d, C_FY %.6f "
      "(mean of %d)\n",
      res->revolutions, res->periodic ? 1 : 0, res->last_change, res->circulation_unconverged_steps,
      res->steps, res->total.cfy, res->averaged_revolutions);
  EXPECT_TRUE(res->periodic);
  EXPECT_EQ(res->period_revolutions, 1);
  EXPECT_EQ(res->averaged_revolutions, 1);
  EXPECT_LE(res->last_change, o.periodic_tolerance);
  EXPECT_LT(res->revolutions, o.max_revolutions);
  EXPECT_EQ(res->revolution_totals.size(), static_cast<std::size_t>(res->revolutions));
  EXPECT_NEAR(res->total.cfy, res->revolution_totals.back().cfy, 1e-15);
  // Inboard panels on the retreating side sit at the table's C_l,max, where
  // Newton cycles between the two slopes of the peak; the Gauss-Seidel
  // fallback solves them: every step converges (was 44 of 180 unconverged
  // before the fallback).
  EXPECT_GT(res->circulation_fallback_steps, 0);
  EXPECT_EQ(res->circulation_unconverged_steps, 0);
}

// The panel core at the blade's own collocation points (docs/unsteady_model.md,
// "Core") stays bounded where a narrow core would make the circulation
// saw-tooth and the march diverge: 5.21 as above (stall on the retreating
// side, reverse flow inboard of 0.27 R) at 40 panels, where the trailers are
// an eighth of a chord apart. Without the stall blend to the filament core
// the loads grow to 1e131 by the third revolution and become NaN. Measured:
// periodic in 13 revolutions (a period-2 cycle, the stall weight's
// switching), every step's circulation converged, C_FY 0.007339 (2.2% below
// the 20-panel value), asserted within 1% as the documented figure
// (docs/validation.md section 9.2; 0.008075 with the filament core at the
// blade).
TEST(UnsteadyValidation, PanelCoreStaysBoundedOnFinePanelsInStallAndReverseFlow) {
  const CaseSpec c = Paper521Rotor();
  const RotorControls u = Paper521LayerOneControls();
  UnsteadyOptions o;
  o.span_panels = 40;
  const absl::StatusOr<UnsteadyResult> fine = EvaluateUnsteady(c, {u}, o);
  ASSERT_TRUE(fine.ok()) << fine.status();
  std::printf(
      "5.21 at 40 panels: revolutions %d, periodic %d (period %d), unconverged %d, C_FY %.6f\n",
      fine->revolutions, fine->periodic ? 1 : 0, fine->period_revolutions,
      fine->circulation_unconverged_steps, fine->total.cfy);
  ASSERT_TRUE(std::isfinite(fine->total.cfy));
  EXPECT_TRUE(fine->periodic) << fine->last_change;
  EXPECT_EQ(fine->circulation_unconverged_steps, 0);
  EXPECT_NEAR(fine->total.cfy, 0.007339, 0.01 * 0.007339);
}

// In attached flow the loads of a periodic march are smooth in the controls:
// one-sided forward differences of +-0.1 deg in theta1c about 0.5 deg agree
// within 2% on C_MX, theta1c's largest derivative (measured 0.2%), and 5% on
// C_MZ (measured 1.2%); C_FY's small cross derivative is printed (0.4%). The
// rotor of 5.21 at mu = 0.2 with the attached controls of
// UnsteadyPartition.ForwardFlightBecomesPeriodic (shaft 4, theta0 6, theta1s
// -2 deg), the defaults. Not smooth to this degree, and not asserted: about
// theta1c = 0 the differences below and above differ by 16% on C_MX, and at
// 5.21's own controls, where inboard retreating-side panels stall and the
// per-step solve falls back to Gauss-Seidel on about a third of the steps,
// by 11% on C_FY (0.5% with the filament core at the blade;
// docs/unsteady_model.md, "Known limits").
TEST(UnsteadyValidation, AttachedForwardFlightLoadsAreSmoothInTheControls) {
  const CaseSpec c = testing::Paper521Case(0.2);
  const UnsteadyOptions o;
  auto at = [&](double theta1c_deg) {
    RotorControls u = Controls(Deg(4), Deg(6), Deg(theta1c_deg), Deg(-2));
    absl::StatusOr<UnsteadyResult> r = EvaluateUnsteady(c, {u}, o);
    EXPECT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->circulation_unconverged_steps, 0);
    EXPECT_TRUE(r->periodic) << r->last_change;
    return r->total;
  };
  const Coefficients lo = at(0.4), mid = at(0.5), hi = at(0.6);
  const double down[3] = {mid.cfy - lo.cfy, mid.cmx - lo.cmx, mid.cmz - lo.cmz};
  const double up[3] = {hi.cfy - mid.cfy, hi.cmx - mid.cmx, hi.cmz - mid.cmz};
  const char* names[3] = {"C_FY", "C_MX", "C_MZ"};
  for (int i = 0; i < 3; ++i) {
    std::printf("d%s/dtheta1c per 0.1 deg: %+.5e (below) %+.5e (above), %+.1f%%\n", names[i],
                down[i], up[i], 100.0 * (up[i] / down[i] - 1.0));
  }
  EXPECT_NEAR(up[1], down[1], 0.02 * std::abs(down[1])) << names[1];
  EXPECT_NEAR(up[2], down[2], 0.05 * std::abs(down[2])) << names[2];
}

// Profile power in edgewise flight with radial flow (the yawed-flow form of
// the drag, docs/unsteady_model.md "Sections"; the same closed form as
// ActuatorPhysics.ProfilePowerIncludesRadialFlow): a rotor without lift
// (theta = 0, untwisted, level shaft, rigid, symmetric linear airfoil, so
// U_P = 0, Gamma = 0, no wake and no induced velocity) whose constant cd0
// drags along the total velocity U = (U_T, U_R) = (x + mu sin psi, mu cos
// psi) Omega R with 1/2 rho |U|^2 c cd0. Its profile power, the work rate of
// the drag on the air, is the shaft power plus the H-force times the speed,
//   C_Po = C_Q + mu C_H = sigma cd0 / 8 * F(mu),  F = 4 <int_0^1 |U|^3 dx>_psi,
// and its torque C_Q = sigma cd0 / 8 * 4 <int_0^1 x U_T |U| dx>_psi (Johnson,
// Helicopter Theory, 1980, ch. 5; Leishman, Principles of Helicopter
// Aerodynamics, 2nd ed., 2006, ch. 5, who fits F = 1 + 4.65 mu^2). The
// integrals are evaluated here independently of the model:
//  - on a fine grid (4000 x 720 midpoint / periodic rectangle rule,
//    converged to 1e-7);
//  - with the model's own quadrature: panel midpoints of span_panels = 20
//    equal panels, the revolution mean over the 36 steps of dpsi = 10 deg
//    (the 4 blades sit on the same azimuths).
// Checks at the default options:
//  - hover: C_Po = C_Q = sigma cd0 / 8 * (1 - dx^2 / 2), the midpoint rule
//    of int x^3 dx with dx = 1/20, to 1e-12 (radial flow changes nothing
//    there);
//  - C_Po / C_Po(hover) and C_Q / C_Q(hover) against the same sums on the
//    model's grid to 1e-10 (the formula, exact to round-off);
//  - the same ratios against the fine-grid integrals within 1e-3: the
//    discretisation error of the model's 20 x 36 quadrature on these
//    integrands (|U| has a cone point at the reverse-flow centre x = mu,
//    psi = 270 deg; the ratio to hover cancels the midpoint rule's dx^2
//    term of the hover integral) is computed below, 4.6e-4 at mu = 0.4 on
//    C_Po and 1.9e-4 on C_Q, so the bound is about twice the largest;
//  - F(mu) against 1 + 4.65 mu^2 within 0.5% at mu <= 0.3 and 2% at 0.4
//    (the fit's own distance from the integral: 0.12%, 0.17%, 0.36%, 1.7%);
//  - C_H > 0 (the drag pushes the rotor aft, +Z), no thrust.
// Without radial flow F would be 1 + 3 mu^2 (1.030 ... 1.490): 1.5% to 16%
// below the integral.
TEST(UnsteadyValidation, ProfilePowerIncludesRadialFlow) {
  RotorSpec rotor = testing::TheoryRotor();
  const double cd0 = 0.01;
  rotor.airfoil.cd0 = cd0;
  const UnsteadyOptions o;  // 10 deg, 20 panels
  const int panels = o.span_panels;
  const int steps = static_cast<int>(std::lround(2.0 * testing::kPi / o.dpsi));
  ASSERT_EQ(steps, 36);
  const double dx = 1.0 / panels;
  const double base = testing::Solidity(rotor) * cd0 / 8.0;
  // 4 <|U|^3> and 4 <x U_T |U|> over n midpoints in x and m azimuths.
  const auto integrals = [](double mu, int n, int m, double* f, double* q) {
    double sf = 0, sq = 0;
    for (int k = 0; k < m; ++k) {
      const double psi = 2.0 * testing::kPi * k / m;
      const double s = std::sin(psi), c = std::cos(psi);
      for (int j = 0; j < n; ++j) {
        const double x = (j + 0.5) / n;
        const double ut = x + mu * s, ur = mu * c;
        const double u = std::hypot(ut, ur);
        sf += u * u * u;
        sq += x * ut * u;
      }
    }
    *f = 4.0 * sf / (static_cast<double>(n) * m);
    *q = 4.0 * sq / (static_cast<double>(n) * m);
  };
  double grid_hover_f = 0, grid_hover_q = 0;
  integrals(0.0, panels, steps, &grid_hover_f, &grid_hover_q);
  double hover_p = 0, hover_q = 0;
  for (double mu : {0.0, 0.1, 0.2, 0.3, 0.4}) {
    const absl::StatusOr<UnsteadyResult> res = EvaluateUnsteady(
        testing::SingleRotorCase(rotor, mu * rotor.TipSpeed()), {Controls(0.0, 0.0)}, o);
    ASSERT_TRUE(res.ok()) << res.status();
    EXPECT_TRUE(res->periodic) << "mu " << mu;
    const UnsteadyRotorResult& rr = res->rotors[0];
    EXPECT_NEAR(rr.thrust_coefficient, 0.0, 1e-15) << "mu " << mu;
    const double cq = rr.torque_coefficient;
    const double cpo = cq + mu * res->total.cfz;
    if (mu == 0.0) {
      EXPECT_NEAR(cpo / (base * (1.0 - dx * dx / 2.0)), 1.0, 1e-12);
      EXPECT_NEAR(cq / cpo, 1.0, 1e-12);
      hover_p = cpo;
      hover_q = cq;
      continue;
    }
    double f = 0, q = 0, grid_f = 0, grid_q = 0;
    integrals(mu, 4000, 720, &f, &q);
    integrals(mu, panels, steps, &grid_f, &grid_q);
    const double model_f = cpo / hover_p, model_q = cq / hover_q;
    EXPECT_NEAR(model_f / (grid_f / grid_hover_f), 1.0, 1e-10) << "mu " << mu;
    EXPECT_NEAR(model_q / (grid_q / grid_hover_q), 1.0, 1e-10) << "mu " << mu;
    EXPECT_NEAR(model_f / f, 1.0, 1e-3) << "mu " << mu;
    EXPECT_NEAR(model_q / q, 1.0, 1e-3) << "mu " << mu;
    EXPECT_NEAR(model_f / (1.0 + 4.65 * mu * mu), 1.0, mu <= 0.3 ? 0.005 : 0.02) << "mu " << mu;
    EXPECT_GT(res->total.cfz, 0.0);
    std::printf(
        "mu %.1f: C_Po / C_Po(0) %.6f (fine integral %.6f, %+.2e; model grid %+.1e; 1 + 4.65 "
        "mu^2 %.5f, 1 + 3 mu^2 %.5f), C_Q / C_Q(0) %.6f (fine integral %.6f, %+.2e), C_H / "
        "C_Po(0) %.5f\n",
        mu, model_f, f, model_f / f - 1.0, model_f / (grid_f / grid_hover_f) - 1.0,
        1.0 + 4.65 * mu * mu, 1.0 + 3.0 * mu * mu, model_q, q, model_q / q - 1.0,
        res->total.cfz / hover_p);
  }
}

}  // namespace
}  // namespace rotortrim::aero

namespace rotortrim::aero {
namespace {

// The periodicity test of the march (docs/unsteady_model.md, "Periodicity")
// on made-up revolution totals: a limit cycle of 3 revolutions is found as
// period 3 (not 1, whose change is the cycle's amplitude), a steady sequence
// as period 1 before any longer period, a cycle needs two full periods, and
// a period longer than max_period (the wake length) is not looked for.
TEST(UnsteadyValidation, LimitCyclesAreDetectedByTheirPeriod) {
  auto totals = [](const std::vector<double>& cfy) {
    std::vector<Coefficients> t;
    for (double v : cfy) t.push_back(Coefficients{0, v, 0, 0, 0, 0});
    return t;
  };
  const double tol = 1e-4;
  // Period 3: 2.717e-3, 2.752e-3, 2.730e-3 repeating (changes of ~1% per revolution).
  const std::vector<Coefficients> cycle =
      totals({3e-3, 2.717e-3, 2.752e-3, 2.730e-3, 2.717e-3, 2.752e-3, 2.730e-3});
  Periodicity p = DetectPeriod(cycle, 3, tol);
  EXPECT_EQ(p.period, 3);
  EXPECT_EQ(p.change, 0.0);
  // The same cycle with the wake shorter than the period: not periodic, the
  // change over one revolution reported.
  p = DetectPeriod(cycle, 2, tol);
  EXPECT_EQ(p.period, 0);
  EXPECT_NEAR(p.change, (2.730e-3 - 2.752e-3) / -2.730e-3, 1e-12);
  // Two periods are needed: 5 revolutions of a period-3 cycle are not enough.
  p = DetectPeriod(totals({2.717e-3, 2.752e-3, 2.730e-3, 2.717e-3, 2.752e-3}), 3, tol);
  EXPECT_EQ(p.period, 0);
  // Steady within the tolerance: period 1, even where a longer period also fits.
  p = DetectPeriod(totals({5e-3, 4.8e-3, 4.8e-3 * (1 + 0.5e-4), 4.8e-3}), 2, tol);
  EXPECT_EQ(p.period, 1);
  EXPECT_NEAR(p.change, 0.5e-4, 1e-12);
  // One revolution: nothing to compare.
  p = DetectPeriod(totals({5e-3}), 3, tol);
  EXPECT_EQ(p.period, 0);
  EXPECT_TRUE(std::isinf(p.change));
}

}  // namespace
}  // namespace rotortrim::aero
