#include "worker/evaluate.h"

#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "proto/convert/case_convert.h"

namespace rotortrim::worker {

v1::EvaluationResult Evaluate(const ModelRegistry& models, const v1::Assignment& a,
                              const aero::Partition& partition,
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
  absl::StatusOr<const Model*> model = models.Find(a.layer().model());
  if (!model.ok()) return fail(model.status());

  const ModelInput in{*spec, *controls, a.layer(), partition, cancelled};
  if (absl::Status s = (*model)->Evaluate(in, &out); !s.ok()) return fail(s);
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
