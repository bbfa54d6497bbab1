// A rotor's structured values, as given in a case file or on the wire: the
// chord and twist (a constant or a radial table), the airfoil (or spanwise
// airfoil stations) and the hub position. One validator
// (ValidateRotorGeometry) holds their rules for both forms; the parser
// reports an error at FILE:LINE and the case-file key, the converter at the
// wire field (GeometryPath says where). The rotor's scalar settings are in
// core/case_settings.h.
//
// Values are in the units of the interface: m, degrees, per radian.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rotortrim::core {

// The airfoil tables built into the models, by name (docs/case_file.md,
// "Airfoils").
inline constexpr std::string_view kBuiltinAirfoils[] = {"naca0012"};

struct GivenRadialTable {
  std::vector<double> r_over_r;
  std::vector<double> value;
};

struct GivenAirfoil {
  enum class Kind { kNone, kBuiltin, kC81, kLinear };
  Kind kind = Kind::kNone;
  std::string name;               // kBuiltin: the table's name; kC81: the file's path
  double lift_slope_per_rad = 0;  // kLinear
  double cd0 = 0;                 // kLinear
};

struct GivenAirfoilStation {
  double r_over_r = 0;
  GivenAirfoil airfoil;
};

struct GivenRotorGeometry {
  // Exactly one of the chord's forms (m); at most one of the twist's (deg;
  // neither: no twist).
  std::optional<double> chord_m;
  std::optional<GivenRadialTable> chord_table_m;
  std::optional<double> twist_deg;
  std::optional<GivenRadialTable> twist_table_deg;
  GivenAirfoil airfoil;                       // the blade's, without stations
  std::vector<GivenAirfoilStation> stations;  // replace `airfoil` when given
  std::vector<double> hub_m;                  // empty (the origin) or x, y, z
};

// Every rule of the validator; each error names one (tests break each once).
enum class GeometryRule {
  kChordMissing,
  kChordValue,  // > 0
  kTableEmpty,
  kTableLengths,  // as many values as r/R (the wire's two lists)
  kTableRadius,   // r/R in [0, 1]
  kTableIncreasing,
  kTableChord,  // each chord > 0
  kTableTwist,  // each twist finite
  kTwistValue,  // finite
  kAirfoilMissing,
  kAirfoilBuiltin,  // a builtin airfoil is one of kBuiltinAirfoils
  kLiftSlope,       // > 0
  kCd0,             // >= 0
  kStationRadius,
  kStationIncreasing,
  kHubCount,  // 3 values
  kHubValue,  // finite
  kCount_,
};

// Where a rule is broken.
struct GeometryPath {
  enum class Member { kChord, kTwist, kAirfoil, kStations, kHub };
  enum class Field { kNone, kRadius, kValue, kLiftSlope, kCd0 };
  Member member = Member::kChord;
  int row = -1;  // a table's row, a station, a hub coordinate; -1: the member
  // kRadius / kValue: a table row's r/R or value, a station's r/R;
  // kLiftSlope / kCd0: a linear airfoil's (the station's, with a row).
  Field field = Field::kNone;
};

struct GeometryError {
  GeometryRule rule;
  GeometryPath path;
  std::string message;  // what is wrong, without where ("must be > 0, got -1")
};

// The first broken rule (chord, twist, airfoil or stations, hub), or nullopt.
std::optional<GeometryError> ValidateRotorGeometry(const GivenRotorGeometry& g);

}  // namespace rotortrim::core
