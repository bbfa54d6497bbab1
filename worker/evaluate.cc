#include "worker/evaluate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "proto/convert/case_convert.h"
#include "worker/aero/analytic_model.h"
#include "worker/aero/unsteady_model.h"

namespace rotortrim::worker {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

}  // namespace

v1::EvaluationResult Evaluate(const v1::Assignment& a, const aero::Partition& partition,
                              const std::function<bool()>& cancelled) {
  const auto t0 = std::chrono::steady_clock::now();
  v1::EvaluationResult out;
  out.set_evaluation_id(a.evaluation_id());
  auto fail = [&](const absl::Status& s) {
    out.set_ok(false);
    out.set_error(std::string(s.message()));
    return out;
  };
  absl::StatusOr<aero::CaseSpec> spec = convert::CaseFromProto(a.case_());
  if (!spec.ok()) return fail(spec.status());
  absl::StatusOr<std::vector<aero::RotorControls>> controls =
      convert::RotorControlsFromProto(*spec, a.controls());
  if (!controls.ok()) return fail(controls.status());

  if (a.layer().model() == "analytic") {
    if (!a.layer().analytic_test().error().empty()) {
      return fail(absl::InternalError(a.layer().analytic_test().error()));
    }
    // The test model's optional hold, in slices so a cancellation stops it.
    const auto until =
        t0 + std::chrono::milliseconds(std::max(0, a.layer().analytic_test().delay_ms()));
    while (std::chrono::steady_clock::now() < until) {
      if (cancelled && cancelled())
        return fail(absl::CancelledError("cancelled by the coordinator"));
      std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(
          std::chrono::milliseconds(5), until - std::chrono::steady_clock::now()));
    }
    const aero::Coefficients c = aero::EvaluateAnalytic(*spec, *controls);
    *out.mutable_loads() = convert::LoadsToProto(c.AsArray());
    // The model is a sum over rotors: each rotor's share is the model of
    // that rotor alone.
    for (size_t i = 0; i < spec->rotors.size(); ++i) {
      aero::CaseSpec alone = *spec;
      alone.rotors = {spec->rotors[i]};
      v1::RotorLoads* rl = out.add_rotor_loads();
      rl->set_rotor(spec->rotors[i].name);
      *rl->mutable_loads() =
          convert::LoadsToProto(aero::EvaluateAnalytic(alone, {(*controls)[i]}).AsArray());
    }
  } else if (a.layer().model() == "actuator") {
    absl::StatusOr<aero::ActuatorOptions> options =
        convert::ActuatorOptionsFromProto(a.layer(), "layer");
    if (!options.ok()) return fail(options.status());
    absl::StatusOr<aero::ActuatorResult> r =
        aero::EvaluateActuator(*spec, *controls, *options, partition);
    if (!r.ok()) return fail(r.status());
    *out.mutable_loads() = convert::LoadsToProto(r->total.AsArray());
    for (size_t i = 0; i < r->rotors.size(); ++i) {
      const aero::RotorResult& rr = r->rotors[i];
      v1::RotorLoads* rl = out.add_rotor_loads();
      rl->set_rotor(spec->rotors[i].name);
      *rl->mutable_loads() = convert::LoadsToProto(rr.loads.AsArray());
      rl->set_inflow_ratio(rr.inflow_ratio);
      rl->set_ct(rr.thrust_coefficient);
      rl->set_cq(rr.torque_coefficient);
      rl->set_cp(rr.power_coefficient);
      rl->set_figure_of_merit(rr.figure_of_merit);
      rl->set_beta0_deg(rr.beta0_rad * kRadToDeg);
      rl->set_beta1c_deg(rr.beta1c_rad * kRadToDeg);
      rl->set_beta1s_deg(rr.beta1s_rad * kRadToDeg);
      rl->set_tip_loss_factor(rr.tip_loss_factor);
      if (options->sectional_loads) {
        v1::SectionalLoads* sl = rl->mutable_sectional();
        for (double x : rr.sectional.r_over_r) sl->add_r_over_r(x);
        for (double psi : rr.sectional.psi_rad) sl->add_psi_deg(psi * kRadToDeg);
        for (double t : rr.sectional.thrust_n_per_m) sl->add_thrust_n_m(t);
        for (double q : rr.sectional.inplane_n_per_m) sl->add_inplane_n_m(q);
      }
    }
    if (!r->converged) {
      std::string which;
      for (size_t i = 0; i < r->rotors.size(); ++i) {
        if (!r->rotors[i].converged) {
          which = absl::StrCat(which, which.empty() ? "" : ", ", spec->rotors[i].name);
        }
      }
      return fail(absl::InternalError(absl::StrCat(
          "actuator: the inflow / flap iteration of rotor ", which, " did not converge")));
    }
  } else if (a.layer().model() == "unsteady") {
    absl::StatusOr<aero::UnsteadyOptions> options =
        convert::UnsteadyOptionsFromProto(a.layer(), "layer");
    if (!options.ok()) return fail(options.status());
    absl::StatusOr<aero::UnsteadyResult> r =
        aero::EvaluateUnsteady(*spec, *controls, *options, partition, cancelled);
    if (!r.ok()) {
      if (absl::IsCancelled(r.status())) {
        return fail(absl::CancelledError("cancelled by the coordinator"));
      }
      return fail(r.status());
    }
    *out.mutable_loads() = convert::LoadsToProto(r->total.AsArray());
    for (size_t i = 0; i < r->rotors.size(); ++i) {
      const aero::UnsteadyRotorResult& rr = r->rotors[i];
      v1::RotorLoads* rl = out.add_rotor_loads();
      rl->set_rotor(spec->rotors[i].name);
      *rl->mutable_loads() = convert::LoadsToProto(rr.loads.AsArray());
      rl->set_ct(rr.thrust_coefficient);
      rl->set_cq(rr.torque_coefficient);
      rl->set_cp(rr.power_coefficient);
      rl->set_beta0_deg(rr.beta0_rad * kRadToDeg);
      rl->set_beta1c_deg(rr.beta1c_rad * kRadToDeg);
      rl->set_beta1s_deg(rr.beta1s_rad * kRadToDeg);
    }
    v1::UnsteadyInfo* info = out.mutable_unsteady();
    info->set_revolutions(r->revolutions);
    info->set_periodic(r->periodic);
    info->set_last_change(r->last_change);
    info->set_steps(r->steps);
    info->set_circulation_unconverged_steps(r->circulation_unconverged_steps);
    info->set_circulation_fallback_steps(r->circulation_fallback_steps);
    info->set_period_revolutions(r->period_revolutions);
    if (a.layer().unsteady().histories()) {
      for (size_t i = 0; i < r->rotors.size(); ++i) {
        const std::vector<aero::UnsteadyBladeHistory>& blades = r->rotors[i].blades;
        for (size_t b = 0; b < blades.size(); ++b) {
          v1::BladeHistory* h = info->add_histories();
          h->set_rotor(spec->rotors[i].name);
          h->set_blade(static_cast<int>(b));
          for (double psi : blades[b].psi_rad) h->add_psi_deg(psi * kRadToDeg);
          for (const aero::Coefficients& c : blades[b].loads) {
            *h->add_loads() = convert::LoadsToProto(c.AsArray());
          }
        }
      }
    }
    if (a.layer().unsteady().wake_geometry()) {
      for (size_t i = 0; i < r->rotors.size(); ++i) {
        const std::vector<aero::UnsteadyBladeWake>& wake = r->rotors[i].wake;
        for (size_t b = 0; b < wake.size(); ++b) {
          v1::BladeWake* w = info->add_wake();
          w->set_rotor(spec->rotors[i].name);
          w->set_blade(static_cast<int>(b));
          w->set_rows(wake[b].rows);
          w->set_nodes(wake[b].nodes);
          w->set_sheet_rows(wake[b].sheet_rows);
          for (double x : wake[b].xyz_m) w->add_xyz_m(x);
        }
      }
    }
  } else {
    return fail(
        absl::InvalidArgumentError("layer.model: unknown model '" + a.layer().model() + "'"));
  }
  const auto arr = convert::LoadsFromProto(out.loads());
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(arr[i])) return fail(absl::InternalError("model returned non-finite loads"));
  }
  out.set_ok(true);
  out.set_compute_seconds(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return out;
}

}  // namespace rotortrim::worker
