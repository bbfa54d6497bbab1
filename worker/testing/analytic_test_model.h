// The analytic test model (analytic_model.h) with the knobs of
// Layer.analytic_test (a hold per evaluation, a forced error), registered by
// the test workers only: trim-worker-test and trim-eval-test, which are
// trim-worker and trim-eval with this model added (docs/analytic_model.md).
#pragma once

#include "absl/status/status.h"
#include "worker/models/model.h"

namespace rotortrim::worker {

absl::Status RegisterAnalyticTestModel(ModelRegistry& registry);

}  // namespace rotortrim::worker
