#include "worker/models/model.h"

#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace rotortrim::worker {
namespace {
// absl's string functions take absl::string_view (not std's in this build).
absl::string_view A(std::string_view s) { return {s.data(), s.size()}; }
}  // namespace

absl::Status CancelledByCoordinator() {
  return absl::CancelledError("cancelled by the coordinator");
}

absl::Status ModelRegistry::Register(std::unique_ptr<const Model> model) {
  const core::ModelInfo& info = model->info();
  if (!info.builtin) {
    return absl::InvalidArgumentError(absl::StrCat(
        "model registry: model '", A(info.name),
        "' is not a built-in model (workers run it as a command: trim-worker --external)"));
  }
  if (models_.count(info.name)) {
    return absl::AlreadyExistsError(
        absl::StrCat("model registry: model '", A(info.name), "' is registered already"));
  }
  models_.emplace(std::string(info.name), std::move(model));
  return absl::OkStatus();
}

absl::StatusOr<const Model*> ModelRegistry::Find(std::string_view name) const {
  if (auto it = models_.find(name); it != models_.end()) return it->second.get();
  const std::optional<core::Model> known = core::ModelFromName(name);
  if (!known) {
    return absl::InvalidArgumentError(
        absl::StrCat("layer.model: ", core::UnknownModelMessage(name)));
  }
  return absl::InvalidArgumentError(absl::StrCat(
      "layer.model: model '", A(name),
      "' is not offered by this program (it offers: ", absl::StrJoin(Names(), ", "), ")",
      core::Info(*known).test_only ? "; test models: trim-worker-test, trim-eval-test" : ""));
}

std::vector<std::string> ModelRegistry::Names() const {
  std::vector<std::string> out;
  for (const core::ModelInfo& info : core::kModels) {
    if (models_.count(info.name)) out.emplace_back(info.name);
  }
  return out;
}

}  // namespace rotortrim::worker
