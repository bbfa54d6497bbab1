// A whole case on the wire (rotortrim.v1.TrimRequest, rotortrim.v1.Case) as
// the given form core::ValidateCase checks (core/case.h), and the wire field
// of a place in it, for errors that name the field.
#pragma once

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/case.h"
#include "rotortrim/v1/trim.pb.h"

namespace rotortrim::convert {

// The request's case, layers and trim problem as given; InvalidArgument
// "layers[i].model: ..." when a layer names no known model (the wire form's
// own check: the model says which settings a layer has).
absl::StatusOr<core::GivenCase> GivenCaseOf(const v1::TrimRequest& request);

// The case's physics alone (flight, rotors, reference), for
// core::ValidateCasePhysics.
core::GivenCase GivenCasePhysicsOf(const v1::Case& c);

// `e` as InvalidArgument "FIELD: message", FIELD the wire field of its place
// in `request` ("case.rotors[1].blades", "layers[0].unsteady.dpsi_deg",
// "controls[2].drives[1]"), with the other entry of a rule between two
// appended ("(controls[0])", "(case.rotors[0])").
absl::Status CaseErrorStatus(const v1::TrimRequest& request, const core::CaseError& e);
// The same for a case alone (its physics' errors).
absl::Status CaseErrorStatus(const v1::Case& c, const core::CaseError& e);

}  // namespace rotortrim::convert
