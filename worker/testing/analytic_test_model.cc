#include "worker/testing/analytic_test_model.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <thread>

#include "proto/convert/case_convert.h"
#include "worker/testing/analytic_model.h"

namespace rotortrim::worker {
namespace {

class AnalyticTestModel final : public Model {
 public:
  core::Model id() const override { return core::Model::kAnalytic; }

  absl::Status Evaluate(const ModelInput& in, v1::EvaluationResult* out) const override {
    const v1::AnalyticTestSettings& knobs = in.layer.analytic_test();
    if (!knobs.error().empty()) return absl::InternalError(knobs.error());
    // The optional hold, in slices so that a cancellation stops it.
    const auto until =
        std::chrono::steady_clock::now() + std::chrono::milliseconds(std::max(0, knobs.delay_ms()));
    while (std::chrono::steady_clock::now() < until) {
      if (in.Cancelled()) return CancelledByCoordinator();
      std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(
          std::chrono::milliseconds(5), until - std::chrono::steady_clock::now()));
    }
    *out->mutable_loads() =
        convert::LoadsToProto(aero::EvaluateAnalytic(in.spec, in.controls).AsArray());
    // The model is a sum over rotors: each rotor's share is the model of
    // that rotor alone.
    for (size_t i = 0; i < in.spec.rotors.size(); ++i) {
      aero::CaseSpec alone = in.spec;
      alone.rotors = {in.spec.rotors[i]};
      v1::RotorLoads* rl = out->add_rotor_loads();
      rl->set_rotor(in.spec.rotors[i].name);
      *rl->mutable_loads() =
          convert::LoadsToProto(aero::EvaluateAnalytic(alone, {in.controls[i]}).AsArray());
    }
    return absl::OkStatus();
  }
};

}  // namespace

absl::Status RegisterAnalyticTestModel(ModelRegistry& registry) {
  return registry.Register(std::make_unique<AnalyticTestModel>());
}

}  // namespace rotortrim::worker
