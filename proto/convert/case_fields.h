// The case settings of the catalogue (core/case_settings.h) on the wire:
// each setting's value read from or written to its field of
// rotortrim.v1.Flight or rotortrim.v1.Rotor. A field of a oneof is given
// when set; any other field is given unless it is at its zero and the
// setting's default is zero or a choice (0 is the enum's UNSPECIFIED): the
// case-file parser writes every default out, so a zero where the default is
// not zero is a value (density 0), checked as one.
#pragma once

#include <string>

#include "core/case_settings.h"
#include "core/rotor_geometry.h"
#include "google/protobuf/message.h"
#include "rotortrim/v1/trim.pb.h"

namespace rotortrim::convert {

// The settings `flight` / `rotor` gives (kSpecial: the rotor's name only).
core::GivenCaseSettings GivenFlightSettings(const v1::Flight& flight);
core::GivenCaseSettings GivenRotorSettings(const v1::Rotor& rotor);

// Writes `value` of setting `s` (not kSpecial) into its field of `message`
// (a v1::Flight for flight settings, a v1::Rotor for rotor settings).
void SetCaseSetting(google::protobuf::Message* message, const core::CaseSetting& s,
                    const core::SettingValue& value);

// Writes `given` into `message`, and the default of every setting of its
// level that has one (core::CaseSetting::HasDefault) and is not given.
void WriteCaseSettings(google::protobuf::Message* message, core::CaseLevel level,
                       const core::GivenCaseSettings& given);

// The rotor's structured values (chord, twist, airfoil or stations, hub), as
// given, for core::ValidateRotorGeometry; and the wire field (after
// "case.rotors[i].") of a place among them: "chord_table_m.r_over_r[2]".
core::GivenRotorGeometry GivenRotorGeometryOf(const v1::Rotor& rotor);
std::string GeometryWireField(const v1::Rotor& rotor, const core::GeometryPath& path);

}  // namespace rotortrim::convert
