// Quasi-steady blade-element actuator model (layer 1): the rotor disk is cut
// into radial x azimuthal elements; each element's blade-element loads are
// time-averaged over the revolution and summed into hub forces and moments
// in the wind frame. The inflow (uniform Glauert, linear Drees, static Pitt-Peters or annulus
// BEMT), the periodic flap response of articulated blades and the wake
// interference between rotors are solved to self-consistency inside each
// evaluation. Models, signs and limits: docs/actuator_model.md.
#pragma once

#include <functional>
#include <vector>

#include "absl/status/statusor.h"
#include "core/layer_settings.h"
#include "core/model_settings.h"
#include "worker/aero/rotor_case.h"

namespace rotortrim::aero {

using core::ActuatorOptions;
using core::InflowKind;
using core::InterferenceKind;
using core::TipLoss;
using core::WakeModel;

// Sectional loads of one rotor on the (r, psi) grid of one blade, N/m.
// Entry [k * r_over_r.size() + j] is radial element j at azimuth station k.
struct SectionalLoads {
  std::vector<double> r_over_r;         // element midpoints (spanwise r / R)
  std::vector<double> psi_rad;          // azimuth stations
  std::vector<double> thrust_n_per_m;   // force along the shaft axis per unit span
  std::vector<double> inplane_n_per_m;  // in-plane force opposing the blade motion per unit span
                                        // (the radial drag along the span is not included)
};

// Which share of the elements this process computes, and how partial sums
// are combined across processes. `sum` must replace data[0..n) with the
// element-wise sum over all participants (an MPI_Allreduce in the worker;
// nothing for a single process). All participants call it the same number of
// times with the same n. Results are bitwise identical for any `size`.
struct Partition {
  int rank = 0;
  int size = 1;
  std::function<void(double* data, int n)> sum;  // empty: single process
};

struct RotorResult {
  Coefficients loads;       // this rotor's contribution, same normalization
  double inflow_ratio = 0;  // disk-area mean lambda (positive down through the disk),
                            // own Omega R; includes wake interference
  // Own R and Omega R: C_T = T / (rho pi R^2 (Omega R)^2) with T the force
  // along the shaft axis; C_Q = Q / (rho pi R^2 (Omega R)^2 R) with Q the
  // shaft torque that drives the rotor (> 0 when it absorbs power);
  // C_P = P / (rho pi R^2 (Omega R)^3) = C_Q. The power splits exactly into
  // the lift part (induced, climb and interference) and the drag part
  // (profile): C_P = power_induced + power_profile.
  double thrust_coefficient = 0;
  double torque_coefficient = 0;
  double power_coefficient = 0;
  double power_induced_coefficient = 0;
  double power_profile_coefficient = 0;
  // Hover only (flight.speed_m_s == 0, C_T > 0, C_P > 0):
  // C_T^{3/2} / (sqrt(2) C_P); 0 otherwise.
  double figure_of_merit = 0;
  // Flapping, beta(psi) = beta0 + beta1c cos psi + beta1s sin psi + higher
  // harmonics, radians, + up; all 0 for a rigid rotor.
  double beta0_rad = 0, beta1c_rad = 0, beta1s_rad = 0;
  std::vector<double> flap_angle_rad;  // beta at the azimuth stations (articulated only)
  double advance_ratio = 0;            // mu = V cos(shaft) / (Omega R), own Omega R
  double tip_loss_factor = 1;          // B of TipLoss::kPrandtl at the returned sweep (else 1)
  // InflowKind::kPittPeters: the induced inflow ratio's moment-driven terms,
  // lambda_i(x, psi) = lambda_Glauert + inflow_moment_mean + x (inflow_1s sin psi +
  // inflow_1c cos psi), psi in the rotor's own sense (0 aft); 0 otherwise.
  double inflow_moment_mean = 0, inflow_1s = 0, inflow_1c = 0;
  int inflow_iterations = 0;  // blade-element sweeps spent on the rotor solve
  // Element evaluations of the returned sweep whose Mach number lay outside
  // a C81 table's Mach range (the table was held at its end column).
  int mach_clamped_count = 0;
  std::vector<int> in_wake_of;   // indices of the rotors whose wake reaches this one
  SectionalLoads sectional;      // filled when options.sectional_loads
  bool converged = true;         // inflow and flapping met their tolerances
  bool inflow_converged = true;  // same as converged (kept for existing callers)
};

struct ActuatorResult {
  Coefficients total;
  std::vector<RotorResult> rotors;  // case order
  bool converged = true;            // every rotor converged (and, kMutual, the outer passes)
  bool inflow_converged = true;     // same as converged (kept for existing callers)
  int interference_passes = 1;      // kMutual: outer passes over the rotors (else 1)
};

// Validates the case (InvalidArgument naming the field) and evaluates.
// `controls` has one entry per rotor, in case order. Reentrant: no mutable
// global state except per-thread scratch arrays that no result depends on,
// so concurrent calls from several threads are safe. With a Partition, `sum`
// is called once per full-grid sweep of each rotor (RotorResult.
// inflow_iterations; the coarse-grid start makes no call), rotors in solve
// order (case order, except that a rotor in another's wake is solved after
// it), with n = azimuthal * (12 + c * components), c = 5 for an articulated
// and 2 for a rigid rotor, components = radial for BEMT and 1 otherwise;
// when options.sectional_loads is set, once more per rotor at the end. A rank
// whose validation fails returns before calling `sum`; validation is a pure
// function of the inputs except for reading C81 files, which must be readable
// on every rank.
absl::StatusOr<ActuatorResult> EvaluateActuator(const CaseSpec& spec,
                                                const std::vector<RotorControls>& controls,
                                                const ActuatorOptions& options,
                                                const Partition& partition = {});

// The validation EvaluateActuator performs (including building the airfoils,
// which reads C81 files), without evaluating. OK or InvalidArgument / NotFound
// with a message naming the field, e.g. "rotors[0].radius_m must be > 0 (got -1)".
absl::Status ValidateActuatorInputs(const CaseSpec& spec,
                                    const std::vector<RotorControls>& controls,
                                    const ActuatorOptions& options,
                                    const Partition& partition = {});

}  // namespace rotortrim::aero
