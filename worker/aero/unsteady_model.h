// Time-marching free-vortex-wake lifting-line model (layer 2, "unsteady"):
// every blade is a bound vortex line of span_panels panels whose circulation
// follows the airfoil tables (Gamma = 1/2 U c Cl(alpha_eff, M)); trailed and
// shed filaments are released every time step and convected with the
// freestream plus the velocity induced by all blades and wakes of all rotors
// (free wake). The march runs until the revolution-averaged loads are
// periodic. Model, equations, options and limits: docs/unsteady_model.md.
// Frames and signs: docs/conventions.md. SI units, radians.
#pragma once

#include <functional>
#include <limits>
#include <numbers>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/layer_settings.h"
#include "core/model_settings.h"
#include "worker/aero/actuator_model.h"
#include "worker/aero/rotor_case.h"
#include "worker/aero/vortex_kernel.h"

namespace rotortrim::aero {

using core::SpanSpacing;
using core::UnsteadyOptions;

// Span stations of a blade of N panels from x0 = root_cutout to the tip, in
// r/R: nodes[0..N] (panel edges) and mid[0..N-1] (collocation points, the
// panel midpoints (nodes[k] + nodes[k + 1]) / 2) and width[0..N-1]
// (nodes[k + 1] - nodes[k]; uniform: (1 - x0) / N).
struct SpanStations {
  std::vector<double> nodes, mid, width;
};
SpanStations MakeSpanStations(double x0, int panels, SpanSpacing spacing);

// Loads of one blade at each time step of the last revolution (for plots).
struct UnsteadyBladeHistory {
  std::vector<double> psi_rad;      // the blade's azimuth at the step, in [0, 2 pi)
  std::vector<Coefficients> loads;  // this blade's contribution, case normalization
};

// One blade's wake at the last step: the trailed filaments' node positions,
// wind frame, m, xyz_m[3 * (row * nodes + node) + axis]; row 0 is the
// blade's bound vortex, row a the nodes released a steps ago; node 0 at the
// root, nodes - 1 at the tip. Rows 0..sheet_rows-1 hold every node (the
// near-wake sheet); older rows only the root and tip nodes (the rolled-up
// vortices), their other entries are not positions.
struct UnsteadyBladeWake {
  int rows = 0, nodes = 0, sheet_rows = 0;
  std::vector<double> xyz_m;
};

// Result for one rotor: loads averaged over the last revolution.
struct UnsteadyRotorResult {
  Coefficients loads;  // this rotor's contribution, reference-rotor normalization
  // Own R and Omega R (as RotorResult): C_T along the shaft axis, C_Q the
  // driving torque (> 0 when the rotor absorbs power), C_P = C_Q.
  double thrust_coefficient = 0;
  double torque_coefficient = 0;
  double power_coefficient = 0;
  // Articulated rotors: first harmonics of the flap angle of blade 0 over the
  // last revolution, radians; 0 for rigid rotors.
  double beta0_rad = 0, beta1c_rad = 0, beta1s_rad = 0;
  std::vector<UnsteadyBladeHistory> blades;  // per blade, last revolution
  std::vector<UnsteadyBladeWake> wake;       // per blade, at the last step
};

struct UnsteadyResult {
  Coefficients total;                       // sum of rotors, averaged_revolutions mean
  std::vector<UnsteadyRotorResult> rotors;  // case order
  int revolutions = 0;                      // reference-rotor revolutions marched
  // Periodic with a period of period_revolutions revolutions (1: the last
  // two revolution averages agree within periodic_tolerance; P > 1, at most
  // wake_revolutions: each of the last P revolution averages agrees with the
  // one P revolutions earlier, a limit cycle of the truncated wake; the loads
  // are then averages over the last P revolutions). 0 when not periodic.
  bool periodic = false;
  int period_revolutions = 0;
  // Relative change of the revolution averages over the detected period, or
  // over one revolution when not periodic; +infinity before two revolutions
  // (DetectPeriod; docs/unsteady_model.md, "Periodicity").
  double last_change = 0;
  // Revolutions the loads are the mean of: the period when periodic, else
  // min(average_revolutions, revolutions).
  int averaged_revolutions = 1;
  int steps = 0;  // time steps marched
  int steps_per_revolution = 0;
  double time_step_s = 0;
  int circulation_unconverged_steps = 0;  // steps whose circulation iteration hit the limit
  int circulation_fallback_steps = 0;     // steps solved by the Gauss-Seidel fallback
  int mach_clamped_count = 0;             // section evaluations (last revolution) with Mach clamped
  // Diagnostics, one entry per revolution marched: the revolution-averaged
  // total and the number of steps in it whose circulation iteration hit the limit.
  std::vector<Coefficients> revolution_totals;
  std::vector<int> revolution_unconverged_steps;
};

// Periodicity of a march from its revolution-averaged totals, oldest first
// (docs/unsteady_model.md, "Periodicity"): the smallest period P in
// 1..max_period with 2 P <= totals.size() such that each of the last P
// totals matches the one P revolutions earlier within `tolerance` (the
// largest change of the six coefficients over the force scale |C_F| of the
// last total, at least 1e-6). period 0: none; change: over the period
// found, else over one revolution (infinity with fewer than 2 totals).
struct Periodicity {
  int period = 0;
  double change = std::numeric_limits<double>::infinity();
};
Periodicity DetectPeriod(const std::vector<Coefficients>& totals, int max_period, double tolerance);

// OK or InvalidArgument naming the field, e.g.
// "unsteady.span_panels must be >= 1 (got 0)".
absl::Status ValidateUnsteadyOptions(const UnsteadyOptions& options);

// Validates the case, controls and options, then marches the free wake.
// `controls` has one entry per rotor, in case order. Pure function of its
// inputs, deterministic, reentrant. With a Partition, the induced-velocity
// evaluation at the wake nodes is split across ranks and `sum` is called once
// per time step on every rank with the same n; results are bitwise identical
// for any partition size. `is_cancelled` may be empty and may be set on some
// ranks only (typically rank 0); it is polled every time step and its answer
// agreed through `sum`: every rank returns CancelledError at the same step.
absl::StatusOr<UnsteadyResult> EvaluateUnsteady(const CaseSpec& spec,
                                                const std::vector<RotorControls>& controls,
                                                const UnsteadyOptions& options,
                                                const Partition& partition = {},
                                                const std::function<bool()>& is_cancelled = {});

}  // namespace rotortrim::aero
