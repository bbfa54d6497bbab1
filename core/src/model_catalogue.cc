#include "core/model_catalogue.h"

#include "absl/strings/str_cat.h"

namespace rotortrim::core {
namespace {
// absl's string functions take absl::string_view (not std's in this build).
absl::string_view A(std::string_view s) { return {s.data(), s.size()}; }
}  // namespace

const ModelInfo& Info(Model m) {
  for (const ModelInfo& info : kModels) {
    if (info.model == m) return info;
  }
  return kModels[0];  // unreachable: every Model is in kModels
}

std::string_view ModelName(Model m) { return Info(m).name; }

std::optional<Model> ModelFromName(std::string_view name) {
  for (const ModelInfo& info : kModels) {
    if (info.name == name) return info.model;
  }
  return std::nullopt;
}

std::string KnownModelNames() {
  std::string out;
  for (const ModelInfo& info : kModels)
    absl::StrAppend(&out, out.empty() ? "" : ", ", A(info.name));
  return out;
}

std::string UnknownModelMessage(std::string_view name) {
  return absl::StrCat("unknown model '", A(name), "' (known: ", KnownModelNames(), ")");
}

int BuiltinModelRevision(std::string_view model) {
  const std::optional<Model> m = ModelFromName(model);
  return m && Info(*m).builtin ? Info(*m).revision : 0;
}

}  // namespace rotortrim::core
