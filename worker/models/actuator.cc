// The quasi-steady blade-element actuator model (worker/aero/actuator_model.h)
// as a registered model: its layer settings from the assignment's layer, its
// per-rotor results into the EvaluationResult.
#include <numbers>
#include <string>

#include "absl/strings/str_cat.h"
#include "proto/convert/case_convert.h"
#include "worker/aero/actuator_model.h"
#include "worker/models/builtin_models.h"

namespace rotortrim::worker {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

class ActuatorModel final : public Model {
 public:
  core::Model id() const override { return core::Model::kActuator; }

  absl::Status Evaluate(const ModelInput& in, v1::EvaluationResult* out) const override {
    absl::StatusOr<aero::ActuatorOptions> options =
        convert::ActuatorOptionsFromProto(in.layer, "layer");
    if (!options.ok()) return options.status();
    absl::StatusOr<aero::ActuatorResult> r =
        aero::EvaluateActuator(in.spec, in.controls, *options, in.partition);
    if (!r.ok()) return r.status();
    *out->mutable_loads() = convert::LoadsToProto(r->total.AsArray());
    for (size_t i = 0; i < r->rotors.size(); ++i) {
      const aero::RotorResult& rr = r->rotors[i];
      v1::RotorLoads* rl = out->add_rotor_loads();
      rl->set_rotor(in.spec.rotors[i].name);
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
          which = absl::StrCat(which, which.empty() ? "" : ", ", in.spec.rotors[i].name);
        }
      }
      return absl::InternalError(absl::StrCat("actuator: the inflow / flap iteration of rotor ",
                                              which, " did not converge"));
    }
    return absl::OkStatus();
  }
};

}  // namespace

absl::Status RegisterActuatorModel(ModelRegistry& registry) {
  return registry.Register(std::make_unique<ActuatorModel>());
}

}  // namespace rotortrim::worker
