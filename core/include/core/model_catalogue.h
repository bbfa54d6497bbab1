// The models a layer can name, with the revision of what each built-in one
// computes. Declared here once: the case-file parser, the converter, trimd's
// dispatch and the store read the names and revisions from this catalogue,
// and trimd needs no model numerics to do so.
//
// Revisions: an evaluation's content key holds its model's revision, and
// workers report theirs in their hello; trimd reuses a stored evaluation only
// if it was computed at the coordinator's revision, and sends a model's
// evaluations only to workers at that revision (docs/store.md, "Model
// revisions"). Bump a model's revision in the commit that changes its numbers
// for the same inputs beyond round-off: physics, numerics, defaults of its
// layer keys, the built-in airfoil tables (actuator and unsteady). Refactors
// that keep the results do not bump it.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace rotortrim::core {

enum class Model { kActuator, kUnsteady, kExternal, kAnalytic };

struct ModelInfo {
  Model model;
  std::string_view name;  // as in case files and on the wire
  int revision;           // built-in models; 0 for external (its version is in its settings)
  bool builtin;           // computed inside a worker process (not a command it runs)
  bool test_only;         // offered only by the test workers (trim-worker-test, trim-eval-test)
  std::string_view doc;
};

inline constexpr int kActuatorModelRevision = 3;
inline constexpr int kUnsteadyModelRevision = 5;
inline constexpr int kAnalyticModelRevision = 1;

inline constexpr std::array<ModelInfo, 4> kModels = {{
    {Model::kActuator, "actuator", kActuatorModelRevision, true, false,
     "quasi-steady blade-element actuator disk (docs/actuator_model.md)"},
    {Model::kUnsteady, "unsteady", kUnsteadyModelRevision, true, false,
     "free-vortex-wake lifting line (docs/unsteady_model.md)"},
    {Model::kExternal, "external", 0, false, false,
     "a flow solver the workers run as a command (docs/external_solvers.md)"},
    {Model::kAnalytic, "analytic", kAnalyticModelRevision, true, true,
     "a cheap test model without physics (docs/analytic_model.md)"},
}};

const ModelInfo& Info(Model m);
std::string_view ModelName(Model m);
// The model named `name` in a layer ("actuator", ...); nullopt for any other.
std::optional<Model> ModelFromName(std::string_view name);
// "actuator, unsteady, external, analytic".
std::string KnownModelNames();
// "unknown model 'NAME' (known: actuator, unsteady, external, analytic)".
std::string UnknownModelMessage(std::string_view name);

// The revision of built-in model `model` ("actuator", "unsteady",
// "analytic"); 0 for any other name, external solvers ("external:NAME")
// included.
int BuiltinModelRevision(std::string_view model);

}  // namespace rotortrim::core
