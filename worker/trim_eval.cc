// trim-eval: rotortrim's own models behind the external-solver protocol
// (docs/external_solvers.md). It reads request.json, runs the built-in model
// that the request's settings name (their keys are a case file's layer keys,
// e.g. {model: actuator, inflow: linear}, typed and checked by the layer
// settings catalogue) and writes result.json. It is the
// reference implementation of the protocol, the solver of its tests, and a
// template for wrapping a flow solver:
//   trim-worker --coordinator HOST:PORT --external act=trim-eval
//   trim-eval [--request FILE] [--result FILE]   (default: $ROTORTRIM_REQUEST,
//                                                 $ROTORTRIM_RESULT)
// Exit status: 0 with result.json written (loads, or the model's error in
// "error"); 2 if the request cannot be read or its settings are not a layer.
// trim-eval offers the built-in models (worker/trim_eval_main.cc),
// trim-eval-test the analytic test model too
// (worker/testing/trim_eval_test_main.cc).
#include "worker/trim_eval.h"

#include <CLI/CLI.hpp>
#include <iostream>
#include <map>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/model_catalogue.h"
#include "proto/build_info.h"
#include "proto/convert/layer_fields.h"
#include "worker/evaluate.h"
#include "worker/external_protocol.h"

namespace rotortrim::worker {
namespace {

int Fail(const std::string& message) {
  std::cerr << "trim-eval: " << message << "\n";
  return 2;
}

// "actuator, unsteady or analytic".
std::string OrList(const std::vector<std::string>& names) {
  if (names.size() < 2) return absl::StrJoin(names, "");
  return absl::StrCat(absl::StrJoin(names.begin(), names.end() - 1, ", "), " or ", names.back());
}

}  // namespace

int TrimEvalMain(int argc, char** argv, const ModelRegistry& models) {
  CLI::App app{"trim-eval: a built-in rotortrim model as an external solver"};
  app.set_version_flag("--version", std::string("trim-eval ") + rotortrim::BuildId());
  std::string request_path = EnvOr("ROTORTRIM_REQUEST", "request.json");
  std::string result_path = EnvOr("ROTORTRIM_RESULT", "result.json");
  app.add_option("--request", request_path, "ExternalRequest JSON to read")->capture_default_str();
  app.add_option("--result", result_path, "ExternalResult JSON to write")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  absl::StatusOr<rotortrim::v1::ExternalRequest> read =
      rotortrim::worker::ReadExternalRequest(request_path);
  if (!read.ok()) return Fail(std::string(read.status().message()));
  const rotortrim::v1::ExternalRequest& request = *read;
  const std::map<std::string, std::string> keys(request.settings().begin(),
                                                request.settings().end());
  if (!keys.count("model")) {
    return Fail(absl::StrCat(request_path, ": settings.model: missing (the built-in model to run: ",
                             OrList(models.Names()), ")"));
  }
  absl::StatusOr<rotortrim::v1::Layer> layer = rotortrim::convert::LayerFromTexts(keys);
  if (!layer.ok()) {
    return Fail(absl::StrCat(request_path, ": settings.", layer.status().message()));
  }
  if (core::ModelFromName(layer->model()) == core::Model::kExternal) {
    return Fail(request_path + ": settings.model: external is not a built-in model");
  }

  rotortrim::v1::Assignment a;
  a.set_evaluation_id(request.evaluation_id());
  a.set_attempt(request.attempt());
  *a.mutable_case_() = request.case_();
  *a.mutable_layer() = *layer;
  *a.mutable_controls() = request.controls();
  const rotortrim::v1::EvaluationResult r = rotortrim::worker::Evaluate(models, a, {});

  rotortrim::v1::ExternalResult result;
  if (r.ok()) {
    *result.mutable_loads() = r.loads();
    *result.mutable_rotor_loads() = r.rotor_loads();
    if (r.has_unsteady()) *result.mutable_unsteady() = r.unsteady();
  } else {
    result.set_error(r.error());
  }
  if (absl::Status s = rotortrim::worker::WriteExternalResult(result, result_path); !s.ok()) {
    return Fail(std::string(s.message()));
  }
  return 0;
}

}  // namespace rotortrim::worker
