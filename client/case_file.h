// Case-file parser: reads a YAML case (format: docs/case_file.md) into the
// wire request rotortrim::v1::TrimRequest.
//
// The request is complete and explicit: defaults are filled in, and every
// rotor x {shaft, theta0, theta1c, theta1s} slot (rotor order, then that
// variable order) has one ControlSpec: its own ROTOR.VAR (frozen at 0 when not
// listed in the file) or, at the first slot it drives, the linked control
// that drives it (name without '.', `drives` the ROTOR.VAR it sets). Angles
// stay in degrees (the proto's *_deg fields).
//
// Errors:
//  - InvalidArgument "FILE:LINE: KEY: message" for anything wrong in the
//    file (malformed YAML, unknown / missing / duplicate key, wrong type,
//    non-finite or out-of-range value, unknown rotor / control / target /
//    airfoil / model, bad linked control, more targets than free controls,
//    ...). LINE is 1-based; for a missing key it is the line of the map that
//    should hold it. KEY is the path of the key, e.g. "rotors[0].blades" or
//    "controls.main.theta0".
//  - NotFound "FILE: cannot read: <strerror>" when the file cannot be read.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "rotortrim/v1/trim.pb.h"

namespace rotortrim::client {

// One key of the case file replaced before parsing (`trimctl sweep --set` /
// `--vary`). `key` is a key path as in the parser's messages:
// "flight.advance_ratio", "rotors[0].tip_mach", "controls.main.shaft.value",
// "targets.CFY", "layers[1].dpsi". Every map and list on the way must exist
// in the file; the last key may be new (in `controls` and `targets` the rest
// of the path is one key, e.g. "targets.upper.CMY"). `value` is YAML text (a
// scalar, or a flow list / map). Errors in a replaced value are reported as
// "ORIGIN: KEY: message" instead of "FILE:LINE: KEY: message".
struct CaseOverride {
  std::string key;
  std::string value;
  std::string origin;  // e.g. "--vary flight.advance_ratio=0.35"
};

// The bytes of the case file at `path`; NotFound "PATH: cannot read: <reason>".
absl::StatusOr<std::string> ReadCaseFile(const std::string& path);

// Reads and parses the case file at `path`. Relative C81 airfoil paths are
// resolved against the directory of `path`; TrimRequest.source = `path`.
absl::StatusOr<rotortrim::v1::TrimRequest> ParseCaseFile(
    const std::string& path, const std::vector<CaseOverride>& overrides = {});

// Parses case text. `display_name` is used as FILE in error messages, as
// TrimRequest.source, for the default case name (its file stem) and, through
// its directory, to resolve relative C81 airfoil paths.
absl::StatusOr<rotortrim::v1::TrimRequest> ParseCaseText(
    const std::string& text, const std::string& display_name,
    const std::vector<CaseOverride>& overrides = {});

// The offset of the first byte of `s` that does not start a valid UTF-8
// sequence (overlong forms and surrogates are invalid), npos if all is valid.
size_t FirstInvalidUtf8(std::string_view s);

}  // namespace rotortrim::client
