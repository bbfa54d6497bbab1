// Conversion between the wire contract (rotortrim.v1 protos) and the pure
// domain types of the aerodynamic models and the trim engine, with the
// validation that every entry point (trimd, trim-worker) applies. Degrees on
// the wire become radians here. Errors are InvalidArgument naming the field.
// What needs no domain type (status names, loads, layer defaults, the whole
// case as given: proto/convert/case_given.h) is in the wire library, which
// the store and the case-file parser use without seeing the models or the
// engine; the rules themselves are core's (core/case.h).
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "core/case.h"
#include "core/case_settings.h"
#include "core/layer_settings.h"
#include "proto/convert/wire.h"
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

// Per-rotor controls (radians) from named control values (degrees). Every
// rotor x {shaft, theta0, theta1c, theta1s} not named is 0.
absl::StatusOr<std::vector<aero::RotorControls>> RotorControlsFromProto(
    const aero::CaseSpec& spec, const google::protobuf::RepeatedPtrField<v1::ControlValue>& values);

// Per-rotor controls from a trim slot vector (rotors x 4 entries in
// trim::ControlSlot::SlotIndex order, radians), for evaluating a
// trim::PointRequest in-process.
std::vector<aero::RotorControls> RotorControlsFromSlots(const std::vector<double>& slots_rad,
                                                        int rotors);

// The whole request, validated (core::ValidateCase) and typed: the case's
// physics, its trim problem and each layer's Newton and model settings.
using ValidatedRequest = core::Case;
absl::StatusOr<ValidatedRequest> ValidateRequest(const v1::TrimRequest& request);

}  // namespace rotortrim::convert
