// The models a worker computes, and the registry a worker looks them up in by
// name. Each built-in model is a class in a file of its own (actuator.cc,
// unsteady.cc) with a function that registers it (builtin_models.h); each
// binary builds its registry in main by calling those functions (the test
// workers add the analytic test model, worker/testing/analytic_test_model.h),
// and a worker offers in its hello the names its registry holds. Nothing
// registers itself at static initialisation, which a static library's
// unreferenced objects would not survive.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/model_catalogue.h"
#include "rotortrim/v1/trim.pb.h"
#include "worker/aero/actuator_model.h"  // aero::Partition
#include "worker/aero/rotor_case.h"

namespace rotortrim::worker {

// One evaluation as a model sees it: the assignment's case and controls
// already converted and checked, its layer as sent (the model reads its own
// settings from it), this rank's share of the work, and a poll that says
// whether the coordinator cancelled the evaluation.
struct ModelInput {
  const aero::CaseSpec& spec;
  const std::vector<aero::RotorControls>& controls;
  const v1::Layer& layer;
  const aero::Partition& partition;
  const std::function<bool()>& cancelled;  // may be empty

  bool Cancelled() const { return cancelled && cancelled(); }
};

// The status a model returns when `cancelled` stopped it.
absl::Status CancelledByCoordinator();

class Model {
 public:
  virtual ~Model() = default;
  // The model's entry in the catalogue: its name in layers and hellos, and
  // the revision the worker reports for it.
  virtual core::Model id() const = 0;
  const core::ModelInfo& info() const { return core::Info(id()); }
  std::string_view name() const { return info().name; }
  int revision() const { return info().revision; }

  // Fills `out`'s loads, rotor_loads and model-specific fields; an error
  // status is the evaluation's error message. Every rank calls it with the
  // same input and `partition` says which share it computes; the result must
  // be identical on every rank.
  virtual absl::Status Evaluate(const ModelInput& in, v1::EvaluationResult* out) const = 0;
};

class ModelRegistry {
 public:
  ModelRegistry() = default;
  ModelRegistry(const ModelRegistry&) = delete;
  ModelRegistry& operator=(const ModelRegistry&) = delete;

  // Adds `model` under its catalogue name. Refused (InvalidArgument) for a
  // model that is not a built-in one of the catalogue (external solvers are
  // commands, trim-worker --external) and (AlreadyExists) for a name
  // registered before.
  absl::Status Register(std::unique_ptr<const Model> model);

  // The model a layer names. InvalidArgument "layer.model: unknown model
  // 'NAME' (known: ...)" for a name outside the catalogue, and
  // "layer.model: model 'NAME' is not offered by this program (it offers:
  // ...)" for a catalogued one this registry lacks (external included: the
  // worker runs those as commands before it looks a model up).
  absl::StatusOr<const Model*> Find(std::string_view name) const;

  // The registered names in the catalogue's order (what a worker offers).
  std::vector<std::string> Names() const;

 private:
  std::map<std::string, std::unique_ptr<const Model>, std::less<>> models_;
};

}  // namespace rotortrim::worker
