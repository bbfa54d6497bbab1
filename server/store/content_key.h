// Content key of an evaluation: SHA-256 (hex) of a canonical encoding of
// what determines its result: the case physics (flight, reference, rotors;
// not the case name), the layer's model settings (not its Newton settings),
// the revision of a built-in model (core/model_catalogue.h) and the
// control values rounded to 1e-9 deg. Equal keys = same evaluation.
#pragma once

#include <string>
#include <string_view>

#include "rotortrim/v1/trim.pb.h"

namespace rotortrim::store {

std::string ContentKey(const v1::Case& c, const v1::Layer& layer,
                       const google::protobuf::RepeatedPtrField<v1::ControlValue>& controls);
// The key of the same evaluation computed at `model_revision` of its model
// (the three-argument form uses this build's revision).
std::string ContentKey(const v1::Case& c, const v1::Layer& layer,
                       const google::protobuf::RepeatedPtrField<v1::ControlValue>& controls,
                       int model_revision);

// SHA-256 of `data` as 64 lowercase hex digits.
std::string Sha256Hex(std::string_view data);

}  // namespace rotortrim::store
