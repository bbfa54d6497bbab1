// A cheap, smooth analytic stand-in for an aerodynamic model, offered as
// model "analytic" by the test workers only (trim-worker-test, trim-eval-test;
// analytic_test_model.h), for tests and throughput benchmarks (it has no
// physics). Per rotor, with controls in radians:
//   CFY = 0.06 (theta0 + 0.5 theta0^2) cos(shaft)
//   CFZ = -0.06 theta0 sin(shaft)
//   CFX = 0.002 theta1s
//   CMX = 0.01 (theta1c + 0.1 theta0)
//   CMY = 0.002 theta0^2 (theta0 > 0 ccw, sign flipped for cw)
//   CMZ = 0.01 (theta1s + 0.05 theta0^2)
// summed over rotors. Documented in docs/analytic_model.md.
#pragma once

#include <cmath>
#include <vector>

#include "worker/aero/rotor_case.h"

namespace rotortrim::aero {

inline Coefficients EvaluateAnalytic(const CaseSpec& spec,
                                     const std::vector<RotorControls>& controls) {
  Coefficients c;
  for (size_t i = 0; i < controls.size() && i < spec.rotors.size(); ++i) {
    const RotorControls& u = controls[i];
    const double sense = spec.rotors[i].rotation == Rotation::kCcw ? 1.0 : -1.0;
    c.cfy += 0.06 * (u.theta0 + 0.5 * u.theta0 * u.theta0) * std::cos(u.shaft);
    c.cfz += -0.06 * u.theta0 * std::sin(u.shaft);
    c.cfx += 0.002 * u.theta1s;
    c.cmx += 0.01 * (u.theta1c + 0.1 * u.theta0);
    c.cmy += sense * 0.002 * u.theta0 * u.theta0;
    c.cmz += 0.01 * (u.theta1s + 0.05 * u.theta0 * u.theta0);
  }
  return c;
}

}  // namespace rotortrim::aero
