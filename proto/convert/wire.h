// What the wire contract (rotortrim.v1 protos) needs besides the protos
// themselves, without the domain types of the models or the trim engine:
// status names, load vectors, external solver names, and a layer's catalogue
// rules and defaults on the wire (a request's size limits: core/case.h). Used by
// the store, the case-file parser and trimctl; proto/convert/case_convert.h
// converts to the domain types.
#pragma once

#include <array>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/case_settings.h"
#include "core/layer_settings.h"
#include "rotortrim/v1/trim.pb.h"

namespace rotortrim::convert {

// The request with every model setting that was left at 0 / empty (meaning
// "default") written out with its default value, so that equal settings have
// one representation (evaluation content keys hash the settings). Requests
// that fail validation come back unchanged.
v1::TrimRequest WithModelDefaults(const v1::TrimRequest& request);

// Every catalogue rule over the layer's settings (core::ValidateLayerSettings;
// index -1: its position is not known, the rules between layers are not
// checked); InvalidArgument naming `field`.SETTING_FIELD.
absl::Status CheckLayerSettings(const v1::Layer& layer, int index, const std::string& field);

// Per-evaluation deadline (Layer.deadline_s, case key `deadline`; default
// and range: core::kDeadline): the deadline an evaluation of `layer` gets, s.
double DeadlineSeconds(const v1::Layer& layer);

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

// A rotor's speed of rotation, rad/s, as the models take it: from tip_mach
// and the flight's speed of sound, or from rpm (0 when neither is given).
double RotorOmega(const v1::Rotor& rotor, double speed_of_sound_m_s);

// The index of the case's reference rotor (reference.rotor by name, else the
// first); -1 when the name is not a rotor of the case or there is none.
int ReferenceRotorIndex(const v1::Case& c);

}  // namespace rotortrim::convert
