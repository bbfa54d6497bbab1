// The free-vortex-wake lifting-line model (worker/aero/unsteady_model.h) as a
// registered model: its layer settings from the assignment's layer, its
// per-rotor results, blade load histories and wake geometry (when the layer
// asks for them) into the EvaluationResult.
#include <numbers>
#include <vector>

#include "proto/convert/case_convert.h"
#include "worker/aero/unsteady_model.h"
#include "worker/models/builtin_models.h"

namespace rotortrim::worker {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

class UnsteadyModel final : public Model {
 public:
  core::Model id() const override { return core::Model::kUnsteady; }

  absl::Status Evaluate(const ModelInput& in, v1::EvaluationResult* out) const override {
    absl::StatusOr<aero::UnsteadyOptions> options =
        convert::UnsteadyOptionsFromProto(in.layer, "layer");
    if (!options.ok()) return options.status();
    absl::StatusOr<aero::UnsteadyResult> r =
        aero::EvaluateUnsteady(in.spec, in.controls, *options, in.partition, in.cancelled);
    if (!r.ok()) {
      if (absl::IsCancelled(r.status())) return CancelledByCoordinator();
      return r.status();
    }
    *out->mutable_loads() = convert::LoadsToProto(r->total.AsArray());
    for (size_t i = 0; i < r->rotors.size(); ++i) {
      const aero::UnsteadyRotorResult& rr = r->rotors[i];
      v1::RotorLoads* rl = out->add_rotor_loads();
      rl->set_rotor(in.spec.rotors[i].name);
      *rl->mutable_loads() = convert::LoadsToProto(rr.loads.AsArray());
      rl->set_ct(rr.thrust_coefficient);
      rl->set_cq(rr.torque_coefficient);
      rl->set_cp(rr.power_coefficient);
      rl->set_beta0_deg(rr.beta0_rad * kRadToDeg);
      rl->set_beta1c_deg(rr.beta1c_rad * kRadToDeg);
      rl->set_beta1s_deg(rr.beta1s_rad * kRadToDeg);
    }
    v1::UnsteadyInfo* info = out->mutable_unsteady();
    info->set_revolutions(r->revolutions);
    info->set_periodic(r->periodic);
    info->set_last_change(r->last_change);
    info->set_steps(r->steps);
    info->set_circulation_unconverged_steps(r->circulation_unconverged_steps);
    info->set_circulation_fallback_steps(r->circulation_fallback_steps);
    info->set_period_revolutions(r->period_revolutions);
    info->set_averaged_revolutions(r->averaged_revolutions);
    if (in.layer.unsteady().histories()) {
      for (size_t i = 0; i < r->rotors.size(); ++i) {
        const std::vector<aero::UnsteadyBladeHistory>& blades = r->rotors[i].blades;
        for (size_t b = 0; b < blades.size(); ++b) {
          v1::BladeHistory* h = info->add_histories();
          h->set_rotor(in.spec.rotors[i].name);
          h->set_blade(static_cast<int>(b));
          for (double psi : blades[b].psi_rad) h->add_psi_deg(psi * kRadToDeg);
          for (const aero::Coefficients& c : blades[b].loads) {
            *h->add_loads() = convert::LoadsToProto(c.AsArray());
          }
        }
      }
    }
    if (in.layer.unsteady().wake_geometry()) {
      for (size_t i = 0; i < r->rotors.size(); ++i) {
        const std::vector<aero::UnsteadyBladeWake>& wake = r->rotors[i].wake;
        for (size_t b = 0; b < wake.size(); ++b) {
          v1::BladeWake* w = info->add_wake();
          w->set_rotor(in.spec.rotors[i].name);
          w->set_blade(static_cast<int>(b));
          w->set_rows(wake[b].rows);
          w->set_nodes(wake[b].nodes);
          w->set_sheet_rows(wake[b].sheet_rows);
          for (double x : wake[b].xyz_m) w->add_xyz_m(x);
        }
      }
    }
    return absl::OkStatus();
  }
};

}  // namespace

absl::Status RegisterUnsteadyModel(ModelRegistry& registry) {
  return registry.Register(std::make_unique<UnsteadyModel>());
}

}  // namespace rotortrim::worker
