// The production models and the functions that register them: actuator and
// unsteady, what trim-worker and trim-eval offer.
#pragma once

#include "absl/status/status.h"
#include "worker/models/model.h"

namespace rotortrim::worker {

absl::Status RegisterActuatorModel(ModelRegistry& registry);  // actuator.cc
absl::Status RegisterUnsteadyModel(ModelRegistry& registry);  // unsteady.cc

// Both of the above.
absl::Status RegisterBuiltinModels(ModelRegistry& registry);

}  // namespace rotortrim::worker
