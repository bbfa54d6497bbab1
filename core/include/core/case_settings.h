// The scalar settings of a case's flight condition and of each of its
// rotors, each declared once: its case-file key, its field in the wire
// message (rotortrim.v1.Flight or rotortrim.v1.Rotor), unit, default, rule
// and documentation. The case-file parser and the converter of the wire form
// check them with the same validator (ValidateFlightSettings,
// ValidateRotorSettings), and the tables "flight" and "rotors" of
// docs/case_file.md are generated from here (a test checks them).
//
// Values are in the units of the case file (SI, degrees); the kinds, ranges
// and their messages are those of the layer settings (core/layer_settings.h).
#pragma once

#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/layer_settings.h"

namespace rotortrim::core {

enum class CaseLevel {
  kFlight,  // the `flight` map; rotortrim.v1.Flight
  kRotor,   // an entry of `rotors`; rotortrim.v1.Rotor
};

struct CaseSetting {
  CaseLevel level = CaseLevel::kFlight;
  // Case-file key within its map; a nested map's key after a '.'
  // ("flap.hinge_offset": the key `hinge_offset` of the map `flap`).
  std::string_view key = {};
  std::string_view field = {};  // field of rotortrim.v1.Flight / v1.Rotor
  // kSpecial: structured values (tables, airfoils, the hub position) and the
  // rotor's name, typed and checked by their adapters (the validator checks
  // a name's own rule); the catalogue declares their key and documentation.
  SettingKind kind = SettingKind::kSpecial;
  std::string_view unit = {};  // "m", "m/s", "r/R"; empty: none
  // kNumber / kInteger: lo..hi, each end open or closed (infinite: no bound).
  double lo = -kUnbounded;
  bool lo_open = false;
  double hi = kUnbounded;
  bool hi_open = false;
  std::span<const std::string_view> choices = {};  // kChoice (the first is the default)
  std::string_view choice_what = {};               // "flap model": "unknown flap model 'x'"
  // A case must give it (it has no default).
  bool required = false;
  // Settings of one group name are alternatives: exactly one of them is
  // given (their wire fields are one oneof). Empty: none.
  std::string_view one_of = {};
  // The default (kNumber / kInteger: the value; kChoice: choices[0]) of a
  // setting that is neither required nor one of a group.
  double default_value = 0;
  // The docs' default column where there is no default value to show
  // (kSpecial, a group's members, a setting required only with another).
  std::string_view default_doc = {};
  std::string_view doc = {};  // what it is (the docs' rule column, after the rule)

  bool HasDefault() const {
    return !required && one_of.empty() && kind != SettingKind::kSpecial && default_doc.empty();
  }
  std::string_view DefaultChoice() const { return choices.empty() ? "" : choices[0]; }
};

// --- flight ---------------------------------------------------------------

inline constexpr CaseSetting kAdvanceRatio{.level = CaseLevel::kFlight,
                                           .key = "advance_ratio",
                                           .field = "advance_ratio",
                                           .kind = SettingKind::kNumber,
                                           .lo = 0,
                                           .one_of = "freestream",
                                           .default_doc = "–",
                                           .doc = "V / (Ω R) of the reference rotor"};
inline constexpr CaseSetting kSpeed{.level = CaseLevel::kFlight,
                                    .key = "speed",
                                    .field = "speed_m_s",
                                    .kind = SettingKind::kNumber,
                                    .unit = "m/s",
                                    .lo = 0,
                                    .one_of = "freestream",
                                    .default_doc = "–",
                                    .doc = "freestream speed along +Z"};
inline constexpr CaseSetting kDensity{.level = CaseLevel::kFlight,
                                      .key = "density",
                                      .field = "density_kg_m3",
                                      .kind = SettingKind::kNumber,
                                      .unit = "kg/m³",
                                      .lo = 0,
                                      .lo_open = true,
                                      .default_value = 1.225,
                                      .doc = "air density (default: ISA sea level)"};
inline constexpr CaseSetting kSpeedOfSound{.level = CaseLevel::kFlight,
                                           .key = "speed_of_sound",
                                           .field = "speed_of_sound_m_s",
                                           .kind = SettingKind::kNumber,
                                           .unit = "m/s",
                                           .lo = 0,
                                           .lo_open = true,
                                           .default_value = 340.3,
                                           .doc = "speed of sound (default: ISA sea level)"};

// --- rotor ----------------------------------------------------------------

inline constexpr CaseSetting kRotorName{
    .level = CaseLevel::kRotor,
    .key = "name",
    .field = "name",
    .kind = SettingKind::kSpecial,
    .required = true,
    .doc = "1 to 64 letters, digits, `_` or `-`, unique among the rotors"};
inline constexpr CaseSetting kBlades{.level = CaseLevel::kRotor,
                                     .key = "blades",
                                     .field = "blades",
                                     .kind = SettingKind::kInteger,
                                     .lo = 1,
                                     .hi = 64,
                                     .required = true,
                                     .doc = "number of blades"};
inline constexpr CaseSetting kRadius{.level = CaseLevel::kRotor,
                                     .key = "radius",
                                     .field = "radius_m",
                                     .kind = SettingKind::kNumber,
                                     .unit = "m",
                                     .lo = 0,
                                     .lo_open = true,
                                     .required = true,
                                     .doc = "tip radius R"};
inline constexpr CaseSetting kRootCutout{.level = CaseLevel::kRotor,
                                         .key = "root_cutout",
                                         .field = "root_cutout",
                                         .kind = SettingKind::kNumber,
                                         .unit = "r/R",
                                         .lo = 0,
                                         .hi = 1,
                                         .hi_open = true,
                                         .default_value = 0,
                                         .doc = "where the lifting span starts"};
inline constexpr CaseSetting kChord{.level = CaseLevel::kRotor,
                                    .key = "chord",
                                    .field = "chord_m",
                                    .kind = SettingKind::kSpecial,
                                    .unit = "m",
                                    .required = true,
                                    .doc = "a number > 0 (constant), or a table `[[r/R, m], ...]`"};
inline constexpr CaseSetting kTwist{
    .level = CaseLevel::kRotor,
    .key = "twist",
    .field = "twist_deg",
    .kind = SettingKind::kSpecial,
    .unit = "deg",
    .default_doc = "0",
    .doc = "a number (linear twist, tip minus root), or a table `[[r/R, deg], ...]`"};
inline constexpr CaseSetting kAirfoil{
    .level = CaseLevel::kRotor,
    .key = "airfoil",
    .field = "airfoil",
    .kind = SettingKind::kSpecial,
    .required = true,
    .doc = "an airfoil, or a table of spanwise stations; see below"};
inline constexpr CaseSetting kTipMach{.level = CaseLevel::kRotor,
                                      .key = "tip_mach",
                                      .field = "tip_mach",
                                      .kind = SettingKind::kNumber,
                                      .lo = 0,
                                      .lo_open = true,
                                      .one_of = "speed",
                                      .default_doc = "–",
                                      .doc = "Ω R / speed of sound"};
inline constexpr CaseSetting kRpm{.level = CaseLevel::kRotor,
                                  .key = "rpm",
                                  .field = "rpm",
                                  .kind = SettingKind::kNumber,
                                  .unit = "rev/min",
                                  .lo = 0,
                                  .lo_open = true,
                                  .one_of = "speed",
                                  .default_doc = "–",
                                  .doc = "rotational speed"};
inline constexpr std::string_view kRotationChoices[] = {"ccw", "cw"};
inline constexpr CaseSetting kRotation{.level = CaseLevel::kRotor,
                                       .key = "rotation",
                                       .field = "rotation",
                                       .kind = SettingKind::kChoice,
                                       .choices = kRotationChoices,
                                       .choice_what = "rotation",
                                       .doc = "`ccw` or `cw`, seen from above"};
inline constexpr CaseSetting kHub{.level = CaseLevel::kRotor,
                                  .key = "hub",
                                  .field = "hub_m",
                                  .kind = SettingKind::kSpecial,
                                  .unit = "m",
                                  .default_doc = "`[0, 0, 0]`",
                                  .doc = "`[x, y, z]`, wind frame"};
inline constexpr std::string_view kFlapChoices[] = {"rigid", "articulated"};
inline constexpr CaseSetting kFlap{
    .level = CaseLevel::kRotor,
    .key = "flap",
    .field = "flap",
    .kind = SettingKind::kChoice,
    .choices = kFlapChoices,
    .choice_what = "flap model",
    .doc =
        "`rigid`, or `{model: articulated, hinge_offset: e/R, lock_number: γ}` (`articulated` "
        "needs its Lock number); see below"};
inline constexpr CaseSetting kHingeOffset{
    .level = CaseLevel::kRotor,
    .key = "flap.hinge_offset",
    .field = "hinge_offset",
    .kind = SettingKind::kNumber,
    .unit = "e/R",
    .lo = 0,
    .hi = 0.3,
    .hi_open = true,
    .default_value = 0,
    .doc = "articulated only: the flap hinge at e R, at most `root_cutout`"};
inline constexpr CaseSetting kLockNumber{
    .level = CaseLevel::kRotor,
    .key = "flap.lock_number",
    .field = "lock_number",
    .kind = SettingKind::kNumber,
    .lo = 0,
    .lo_open = true,
    .default_doc = "required (articulated)",
    .doc = "articulated only: the Lock number γ = ρ a c R⁴ / I_β"};

// Every setting of each level, in the order of the docs' tables.
inline constexpr const CaseSetting* kFlightSettings[] = {&kAdvanceRatio, &kSpeed, &kDensity,
                                                         &kSpeedOfSound};
inline constexpr const CaseSetting* kRotorSettings[] = {
    &kRotorName, &kBlades, &kRadius,   &kRootCutout, &kChord, &kTwist,       &kAirfoil,
    &kTipMach,   &kRpm,    &kRotation, &kHub,        &kFlap,  &kHingeOffset, &kLockNumber};

std::span<const CaseSetting* const> CaseSettings(CaseLevel level);

// The setting of `level` with case-file key `key`; nullptr if none.
const CaseSetting* FindCaseSetting(CaseLevel level, std::string_view key);

// A given value of a case setting (kSpecial: empty, but for a rotor's name,
// whose text it holds).
struct GivenCaseSetting {
  const CaseSetting* setting;
  SettingValue value;
};
using GivenCaseSettings = std::vector<GivenCaseSetting>;

// A rule the settings break: the setting it is reported at (given or not)
// and what is wrong ("must be in [1, 64], got 65").
struct CaseSettingError {
  const CaseSetting* setting;
  std::string message;
};

// What is wrong with value `v` of `s` by its own rule (range, integer,
// choice); nullopt when it holds. The words are those of the layer settings.
std::optional<std::string> ValueViolation(const CaseSetting& s, const SettingValue& v);

// Every rule over the given settings of the flight condition: each value's
// own rule, the required ones given, exactly one of each group (advance_ratio
// or speed). The first broken rule, in catalogue order.
std::optional<CaseSettingError> ValidateFlightSettings(const GivenCaseSettings& given);

// Every rule over the given settings of one rotor: each value's own rule
// (and a name's: non-empty, no '.'), the required ones given, exactly one of
// tip_mach and rpm, and the rules between settings (hinge_offset and
// lock_number only for an articulated rotor, which needs its lock_number;
// hinge_offset at most root_cutout). The first broken rule, in catalogue
// order.
std::optional<CaseSettingError> ValidateRotorSettings(const GivenCaseSettings& given);

// The rule as the docs state it: "integer in [1, 64]", "> 0"; empty for
// settings without a numeric rule.
std::string RuleText(const CaseSetting& s);

// The docs' table of the settings of `level` (docs/case_file.md, "flight",
// "rotors"), one row per case-file key, in Markdown.
std::string CaseSettingsTable(CaseLevel level);

}  // namespace rotortrim::core
