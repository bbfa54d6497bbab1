// Every rule of a rotor's structured values (core::ValidateRotorGeometry:
// chord and twist, constant or tabulated; the airfoil or spanwise stations;
// the hub), broken once in a case file and once on the wire: the parser
// names FILE:LINE and the case-file key, the converter the wire field, and
// both give the same rule. A rule the YAML typing refuses first, or that has
// no case-file form, says so.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/case_file.h"
#include "core/rotor_geometry.h"
#include "proto/convert/case_convert.h"
#include "rotortrim/v1/trim.pb.h"
#include "tests/client/rule_table.h"

namespace rotortrim {
namespace {

using core::GeometryRule;

constexpr const char* kFile = "cases/geometry-rules.yaml";

// A valid case, one rotor key per line (line numbers are index + 1).
const std::vector<std::string> kLines = {
    "name: geometry-rules",                                                 // 1
    "flight: {advance_ratio: 0.3, density: 1.225, speed_of_sound: 340.3}",  // 2
    "rotors:",                                                              // 3
    "  - name: main",                                                       // 4
    "    blades: 2",                                                        // 5
    "    radius: 1.143",                                                    // 6
    "    root_cutout: 0.2",                                                 // 7
    "    tip_mach: 0.439",                                                  // 8
    "    chord: 0.1905",                                                    // 9
    "    twist: -8",                                                        // 10
    "    airfoil: naca0012",                                                // 11
    "    hub: [0, 0, 0]",                                                   // 12
    "controls: {main.theta0: {init: 9.0}, main.theta1c: {init: 0.0}, main.theta1s: {init: 0.0}}",
    "targets: {CFY: 0.0065, CMX: 0.0, CMZ: 0.0}",  // 14
    "layers: [{model: actuator}]",                 // 15
};

v1::Rotor* Rotor(v1::TrimRequest* r) { return r->mutable_case_()->mutable_rotors(0); }

void SetTable(v1::RadialTable* t, const std::vector<double>& r, const std::vector<double>& v) {
  for (double x : r) t->add_r_over_r(x);
  for (double x : v) t->add_value(x);
}

void AddStation(v1::Rotor* rotor, double r) {
  v1::AirfoilStation* st = rotor->add_airfoil_stations();
  st->set_r_over_r(r);
  st->mutable_airfoil()->set_builtin("naca0012");
}

using Row = rule_table::Row<GeometryRule>;

const std::vector<Row>& Rows() {
  static const std::vector<Row> rows = {
      {GeometryRule::kChordMissing,
       {{9, ""}},
       "4: rotors[0].chord: missing required key",
       true,
       [](v1::TrimRequest* r) { Rotor(r)->clear_chord(); },
       "case.rotors[0].chord: missing: give a chord (m) or a table [[r/R, chord], ...]"},
      {GeometryRule::kChordValue,
       {{9, "    chord: -0.1"}},
       "9: rotors[0].chord: must be > 0, got -0.1",
       false,
       [](v1::TrimRequest* r) { Rotor(r)->set_chord_m(-0.1); },
       "case.rotors[0].chord_m: must be > 0, got -0.1"},
      {GeometryRule::kTableEmpty,
       {{9, "    chord: []"}},
       "9: rotors[0].chord: the table is empty",
       false,
       [](v1::TrimRequest* r) { Rotor(r)->mutable_chord_table_m(); },
       "case.rotors[0].chord_table_m: the table is empty"},
      {GeometryRule::kTableLengths,
       {},
       "",
       false,
       [](v1::TrimRequest* r) {
         SetTable(Rotor(r)->mutable_chord_table_m(), {0, 1}, {0.2});
       },
       "case.rotors[0].chord_table_m: 2 r/R but 1 values"},
      {GeometryRule::kTableRadius,
       {{9, "    chord: [[0, 0.2], [1.5, 0.1]]"}},
       "9: rotors[0].chord[1][0]: r/R must be in [0, 1], got 1.5",
       false,
       [](v1::TrimRequest* r) {
         SetTable(Rotor(r)->mutable_chord_table_m(), {0, 1.5}, {0.2, 0.1});
       },
       "case.rotors[0].chord_table_m.r_over_r[1]: r/R must be in [0, 1], got 1.5"},
      {GeometryRule::kTableIncreasing,
       {{9, "    chord: [[0.5, 0.2], [0.5, 0.1]]"}},
       "9: rotors[0].chord[1][0]: r/R must be strictly increasing, got 0.5 after 0.5",
       false,
       [](v1::TrimRequest* r) {
         SetTable(Rotor(r)->mutable_chord_table_m(), {0.5, 0.5}, {0.2, 0.1});
       },
       "case.rotors[0].chord_table_m.r_over_r[1]: r/R must be strictly increasing, got 0.5 after "
       "0.5"},
      {GeometryRule::kTableChord,
       {{9, "    chord: [[0, 0.2], [1, 0]]"}},
       "9: rotors[0].chord[1][1]: must be > 0, got 0",
       false,
       [](v1::TrimRequest* r) {
         SetTable(Rotor(r)->mutable_chord_table_m(), {0, 1}, {0.2, 0});
       },
       "case.rotors[0].chord_table_m.value[1]: must be > 0, got 0"},
      {GeometryRule::kTableTwist,
       {{10, "    twist: [[0, 0], [1, .nan]]"}},
       "10: rotors[0].twist[1][1]: must be finite, got '.nan'",
       true,
       [](v1::TrimRequest* r) {
         SetTable(Rotor(r)->mutable_twist_table_deg(), {0, 1}, {0, NAN});
       },
       "case.rotors[0].twist_table_deg.value[1]: must be finite, got nan"},
      {GeometryRule::kTwistValue,
       {{10, "    twist: .inf"}},
       "10: rotors[0].twist: must be finite, got '.inf'",
       true,
       [](v1::TrimRequest* r) { Rotor(r)->set_twist_deg(INFINITY); },
       "case.rotors[0].twist_deg: must be finite, got inf"},
      {GeometryRule::kAirfoilMissing,
       {{11, ""}},
       "4: rotors[0].airfoil: missing required key",
       true,
       [](v1::TrimRequest* r) { Rotor(r)->clear_airfoil(); },
       "case.rotors[0].airfoil: missing: give a builtin airfoil's name, a C81 file or "
       "{lift_slope, cd0}"},
      {GeometryRule::kAirfoilBuiltin,
       {{11, "    airfoil: NACA2412"}},
       "11: rotors[0].airfoil: unknown builtin airfoil 'NACA2412' (known: naca0012; or a C81 "
       "file: a path with a '/' or a .c81 extension)",
       false,
       [](v1::TrimRequest* r) { Rotor(r)->mutable_airfoil()->set_builtin("NACA2412"); },
       "case.rotors[0].airfoil: unknown builtin airfoil 'NACA2412' (known: naca0012; or a C81 "
       "file: a path with a '/' or a .c81 extension)"},
      {GeometryRule::kLiftSlope,
       {{11, "    airfoil: {lift_slope: -5.7}"}},
       "11: rotors[0].airfoil.lift_slope: must be > 0, got -5.7",
       false,
       [](v1::TrimRequest* r) {
         Rotor(r)->mutable_airfoil()->mutable_linear()->set_lift_slope_per_rad(-5.7);
       },
       "case.rotors[0].airfoil.linear.lift_slope_per_rad: must be > 0, got -5.7"},
      {GeometryRule::kCd0,
       {{11, "    airfoil: {lift_slope: 5.7, cd0: -0.01}"}},
       "11: rotors[0].airfoil.cd0: must be >= 0, got -0.01",
       false,
       [](v1::TrimRequest* r) {
         v1::LinearAirfoil* l = Rotor(r)->mutable_airfoil()->mutable_linear();
         l->set_lift_slope_per_rad(5.7);
         l->set_cd0(-0.01);
       },
       "case.rotors[0].airfoil.linear.cd0: must be >= 0, got -0.01"},
      {GeometryRule::kStationRadius,
       {{11, "    airfoil: [[0, naca0012], [1.2, naca0012]]"}},
       "11: rotors[0].airfoil[1][0]: r/R must be in [0, 1], got 1.2",
       false,
       [](v1::TrimRequest* r) {
         AddStation(Rotor(r), 0);
         AddStation(Rotor(r), 1.2);
       },
       "case.rotors[0].airfoil_stations[1].r_over_r: r/R must be in [0, 1], got 1.2"},
      {GeometryRule::kStationIncreasing,
       {{11, "    airfoil: [[0.5, naca0012], [0.5, naca0012]]"}},
       "11: rotors[0].airfoil[1][0]: r/R must be strictly increasing, got 0.5 after 0.5",
       false,
       [](v1::TrimRequest* r) {
         AddStation(Rotor(r), 0.5);
         AddStation(Rotor(r), 0.5);
       },
       "case.rotors[0].airfoil_stations[1].r_over_r: r/R must be strictly increasing, got 0.5 "
       "after 0.5"},
      {GeometryRule::kLiftSlope,
       {{11, "    airfoil: [[0, naca0012], [0.9, {lift_slope: 0}]]"}},
       "11: rotors[0].airfoil[1][1].lift_slope: must be > 0, got 0",
       false,
       [](v1::TrimRequest* r) {
         AddStation(Rotor(r), 0);
         AddStation(Rotor(r), 0.9);
         Rotor(r)->mutable_airfoil_stations(1)->mutable_airfoil()->mutable_linear();
       },
       "case.rotors[0].airfoil_stations[1].airfoil.linear.lift_slope_per_rad: must be > 0, got 0"},
      {GeometryRule::kHubCount,
       {{12, "    hub: [0, 0]"}},
       "12: rotors[0].hub: expected a list of 3 numbers, got a list of 2",
       true,
       [](v1::TrimRequest* r) { Rotor(r)->mutable_hub_m()->RemoveLast(); },
       "case.rotors[0].hub_m: needs 3 values (x, y, z), got 2"},
      {GeometryRule::kHubValue,
       {{12, "    hub: [0, .nan, 0]"}},
       "12: rotors[0].hub[1]: must be finite, got '.nan'",
       true,
       [](v1::TrimRequest* r) { Rotor(r)->set_hub_m(1, NAN); },
       "case.rotors[0].hub_m[1]: must be finite, got nan"},
  };
  return rows;
}

TEST(GeometryRules, EveryRuleNamesFileLineKeyAndTheSameRuleOnTheWire) {
  rule_table::ExpectEachRuleInBothForms(kLines, kFile, Rows());
}

}  // namespace
}  // namespace rotortrim
