// Conversion between the wire contract (rotortrim.v1 protos) and the pure
// domain types of the aerodynamic models and the trim engine, with the
// validation that every entry point (trimd, trim-worker) applies. Degrees on
// the wire become radians here. Errors are InvalidArgument naming the field.
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "core/case_settings.h"
#include "core/layer_settings.h"
#include "rotortrim/v1/trim.pb.h"
#include "server/trim/trim_spec.h"
#include "worker/aero/actuator_model.h"
#include "worker/aero/rotor_case.h"
#include "worker/aero/unsteady_model.h"

namespace rotortrim::convert {

// Case physics: rotors, flight, reference.
absl::StatusOr<aero::CaseSpec> CaseFromProto(const v1::Case& c);

// Layer model options for the actuator model.
absl::StatusOr<aero::ActuatorOptions> ActuatorOptionsFromProto(const v1::Layer& layer,
                                                               const std::string& field);

// Layer model options for the unsteady model (layer.unsteady; 0 / empty
// fields take the documented defaults of aero::UnsteadyOptions).
absl::StatusOr<aero::UnsteadyOptions> UnsteadyOptionsFromProto(const v1::Layer& layer,
                                                               const std::string& field);

// The request with every model setting that was left at 0 / empty (meaning
// "default") written out with its default value, so that equal settings have
// one representation (evaluation content keys hash the settings). Requests
// that fail validation come back unchanged.
v1::TrimRequest WithModelDefaults(const v1::TrimRequest& request);

// Per-rotor controls (radians) from named control values (degrees). Every
// rotor x {shaft, theta0, theta1c, theta1s} not named is 0.
absl::StatusOr<std::vector<aero::RotorControls>> RotorControlsFromProto(
    const aero::CaseSpec& spec, const google::protobuf::RepeatedPtrField<v1::ControlValue>& values);

// Per-rotor controls from a trim slot vector (rotors x 4 entries in
// trim::ControlSlot::SlotIndex order, radians), for evaluating a
// trim::PointRequest in-process.
std::vector<aero::RotorControls> RotorControlsFromSlots(const std::vector<double>& slots_rad,
                                                        int rotors);

// The whole request: validated case, controls, targets, tolerances, layers.
struct ValidatedRequest {
  aero::CaseSpec case_spec;
  trim::TrimSpec trim;
};
absl::StatusOr<ValidatedRequest> ValidateRequest(const v1::TrimRequest& request);

// Per-evaluation deadline (Layer.deadline_s, case key `deadline`; default
// and range: core::kDeadline): the deadline an evaluation of `layer` gets, s.
double DeadlineSeconds(const v1::Layer& layer);

// Size limits, checked before any work (a request past them is refused
// naming the limit: without them one case could take trimd or every worker
// past its memory, and again at every restart).
inline constexpr int kMaxRotors = 16;
inline constexpr int kMaxBlades = static_cast<int>(core::kBlades.hi);  // core::kBlades's rule
inline constexpr int kMaxControls = 4 * kMaxRotors;  // every variable of every rotor
inline constexpr int kMaxTargets = 6 * (kMaxRotors + 1);
inline constexpr int kMaxLayers = 8;
inline constexpr int kMaxTableEntries = 1000;  // radial tables, airfoil stations
// actuator: radial x azimuthal elements of all rotors.
inline constexpr long long kMaxGridElements = core::kMaxLayerGridElements;
// actuator with sectional loads: elements whose loads an evaluation returns.
inline constexpr long long kMaxSectionalElements = 250'000;
// unsteady: wake vortex elements kept (blades x (span panels + 1) x wake
// revolutions x steps per revolution, all rotors).
inline constexpr long long kMaxWakeElements = 250'000;

// External flow solvers (docs/external_solvers.md): a name is 1-64 letters,
// digits, '_', '-' or '.'; a worker that runs solver NAME advertises the model
// "external:NAME", which is also the dispatch model of its evaluations.
bool IsExternalSolverName(const std::string& name);
std::string ExternalModelName(const std::string& solver);
// The NAME and COMMAND of an `--external NAME=COMMAND` value (trim-worker,
// trimd, trimctl); InvalidArgument with what is wrong: "expected
// NAME=COMMAND", "'N' is not a solver name (...)" or "the command is empty".
absl::StatusOr<std::pair<std::string, std::string>> SplitExternalFlag(const std::string& value);

v1::Loads LoadsToProto(const std::array<double, 6>& c);
std::array<double, 6> LoadsFromProto(const v1::Loads& l);

const char* JobStatusName(v1::JobStatus s);                // "queued", "running", ...
const char* EvaluationStatusName(v1::EvaluationStatus s);  // "queued", "running", ...

}  // namespace rotortrim::convert
