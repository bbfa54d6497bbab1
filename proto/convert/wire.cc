#include "proto/convert/wire.h"

#include <numbers>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "core/model_catalogue.h"
#include "core/names.h"
#include "proto/convert/layer_fields.h"

namespace rotortrim::convert {

double DeadlineSeconds(const v1::Layer& layer) {
  if (layer.deadline_s() > 0) return layer.deadline_s();
  return core::kDeadline.Default(
      core::ModelFromName(layer.model()).value_or(core::Model::kAnalytic));
}

absl::Status CheckLayerSettings(const v1::Layer& layer, int index, const std::string& field) {
  const std::optional<core::Model> model = core::ModelFromName(layer.model());
  if (!model) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ".model: ", core::UnknownModelMessage(layer.model())));
  }
  if (std::optional<core::SettingError> e =
          core::ValidateLayerSettings(*model, index, GivenLayerSettings(layer))) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ".", std::string(e->setting->field), ": ", e->message));
  }
  return absl::OkStatus();
}

v1::TrimRequest WithModelDefaults(const v1::TrimRequest& request) {
  v1::TrimRequest out = request;
  for (int i = 0; i < out.layers_size(); ++i) {
    v1::Layer* l = out.mutable_layers(i);
    const std::optional<core::Model> model = core::ModelFromName(l->model());
    if (!model || !CheckLayerSettings(*l, i, "layer").ok()) continue;
    WriteModelDefaults(l);
  }
  return out;
}

bool IsExternalSolverName(const std::string& name) { return core::IsSolverName(name); }

std::string ExternalModelName(const std::string& solver) { return "external:" + solver; }

absl::StatusOr<std::pair<std::string, std::string>> SplitExternalFlag(const std::string& value) {
  const size_t eq = value.find('=');
  if (eq == std::string::npos) return absl::InvalidArgumentError("expected NAME=COMMAND");
  std::pair<std::string, std::string> out{value.substr(0, eq), value.substr(eq + 1)};
  if (!IsExternalSolverName(out.first)) {
    return absl::InvalidArgumentError(
        absl::StrCat("'", out.first, "' is not a solver name (", core::kSolverNameRule, ")"));
  }
  if (absl::StripAsciiWhitespace(out.second).empty()) {
    return absl::InvalidArgumentError("the command is empty");
  }
  return out;
}

v1::Loads LoadsToProto(const std::array<double, 6>& c) {
  v1::Loads l;
  l.set_cfx(c[0]);
  l.set_cfy(c[1]);
  l.set_cfz(c[2]);
  l.set_cmx(c[3]);
  l.set_cmy(c[4]);
  l.set_cmz(c[5]);
  return l;
}

std::array<double, 6> LoadsFromProto(const v1::Loads& l) {
  return {l.cfx(), l.cfy(), l.cfz(), l.cmx(), l.cmy(), l.cmz()};
}

const char* JobStatusName(v1::JobStatus s) {
  switch (s) {
    case v1::JOB_STATUS_QUEUED:
      return "queued";
    case v1::JOB_STATUS_RUNNING:
      return "running";
    case v1::JOB_STATUS_CONVERGED:
      return "converged";
    case v1::JOB_STATUS_FAILED:
      return "failed";
    case v1::JOB_STATUS_CANCELLED:
      return "cancelled";
    default:
      return "unknown";
  }
}

const char* EvaluationStatusName(v1::EvaluationStatus s) {
  switch (s) {
    case v1::EVALUATION_STATUS_QUEUED:
      return "queued";
    case v1::EVALUATION_STATUS_RUNNING:
      return "running";
    case v1::EVALUATION_STATUS_DONE:
      return "done";
    case v1::EVALUATION_STATUS_FAILED:
      return "failed";
    case v1::EVALUATION_STATUS_CANCELLED:
      return "cancelled";
    default:
      return "unknown";
  }
}

double RotorOmega(const v1::Rotor& rotor, double speed_of_sound_m_s) {
  switch (rotor.speed_case()) {
    case v1::Rotor::kTipMach:
      return rotor.tip_mach() * speed_of_sound_m_s / rotor.radius_m();
    case v1::Rotor::kRpm:
      return rotor.rpm() * 2.0 * std::numbers::pi / 60.0;
    default:
      return 0;
  }
}

int ReferenceRotorIndex(const v1::Case& c) {
  if (c.rotors_size() == 0) return -1;
  if (c.reference().rotor().empty()) return 0;
  for (int i = 0; i < c.rotors_size(); ++i) {
    if (c.rotors(i).name() == c.reference().rotor()) return i;
  }
  return -1;
}

}  // namespace rotortrim::convert
