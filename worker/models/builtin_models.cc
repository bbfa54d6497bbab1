#include "worker/models/builtin_models.h"

namespace rotortrim::worker {

absl::Status RegisterBuiltinModels(ModelRegistry& registry) {
  if (absl::Status s = RegisterActuatorModel(registry); !s.ok()) return s;
  return RegisterUnsteadyModel(registry);
}

}  // namespace rotortrim::worker
