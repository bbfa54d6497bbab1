// Every rule between a case's parts and on its sizes (core::ValidateCase:
// rotor, layer, control and target counts, table sizes, rotor names, the
// reference, the work a layer asks of an evaluation, an external layer's
// solver), broken once in a case file and once on the wire: the parser names
// FILE:LINE and the case-file key, the converter the wire field, and both
// give the same rule. A rule the YAML typing refuses first says so.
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
#include "core/case.h"
#include "proto/convert/case_convert.h"
#include "rotortrim/v1/trim.pb.h"
#include "tests/client/rule_table.h"

namespace rotortrim {
namespace {

using core::CaseRule;

constexpr const char* kFile = "cases/whole-case-rules.yaml";

// A valid case (line numbers are index + 1).
const std::vector<std::string> kLines = {
    "name: whole-case-rules",                                               // 1
    "flight: {advance_ratio: 0.3, density: 1.225, speed_of_sound: 340.3}",  // 2
    "rotors:",                                                              // 3
    "  - name: main",                                                       // 4
    "    blades: 2",                                                        // 5
    "    radius: 1.143",                                                    // 6
    "    tip_mach: 0.439",                                                  // 7
    "    chord: 0.1905",                                                    // 8
    "    airfoil: naca0012",                                                // 9
    "reference: {rotor: main, point: [0, 0, 0]}",                           // 10
    "controls: {main.theta0: {init: 9.0}, main.theta1c: {init: 0.0}, main.theta1s: {init: 0.0}}",
    "targets: {CFY: 0.0065, CMX: 0.0, CMZ: 0.0}",                             // 12
    "layers:",                                                                // 13
    "  - {model: actuator, radial: 40, azimuthal: 72}",                       // 14
    "  - {model: unsteady, dpsi: 10, span_panels: 20, wake_revolutions: 3}",  // 15
};

constexpr const char* kSecondRotor =
    "  - {name: tail, blades: 2, radius: 1.143, tip_mach: 0.439, chord: 0.1905, airfoil: "
    "naca0012}";

std::string CaseText(const std::map<int, std::string>& edits) {
  return rule_table::CaseText(kLines, edits);
}

// "[{TEXT}, {TEXT}, ...]": `n` flow maps.
std::string FlowList(int n, const std::function<std::string(int)>& item) {
  std::string out = "[";
  for (int i = 0; i < n; ++i) absl::StrAppend(&out, i > 0 ? ", " : "", item(i));
  return out + "]";
}

// "{K0: V, K1: V, ...}".
std::string FlowMap(int n, const std::function<std::string(int)>& entry) {
  std::string out = "{";
  for (int i = 0; i < n; ++i) absl::StrAppend(&out, i > 0 ? ", " : "", entry(i));
  return out + "}";
}

std::string RotorText(const std::string& name) {
  return absl::StrCat("{name: ", name,
                      ", blades: 2, radius: 1.143, tip_mach: 0.439, chord: 0.1905, airfoil: "
                      "naca0012}");
}

v1::Rotor* AddRotorCopy(v1::TrimRequest* r, const std::string& name) {
  v1::Rotor* rotor = r->mutable_case_()->add_rotors();
  *rotor = r->case_().rotors(0);
  rotor->set_name(name);
  return rotor;
}

v1::Layer* ExternalLayer(v1::TrimRequest* r) {
  v1::Layer* l = r->mutable_layers(1);
  *l = v1::Layer();
  l->set_model("external");
  return l;
}

using Row = rule_table::Row<CaseRule>;

const std::vector<Row>& Rows() {
  static const std::vector<Row> rows = {
      {CaseRule::kNoRotor,
       {{3, "rotors: []"}, {4, ""}, {5, ""}, {6, ""}, {7, ""}, {8, ""}, {9, ""}},
       "3: rotors: at least one rotor needed",
       false,
       [](v1::TrimRequest* r) { r->mutable_case_()->clear_rotors(); },
       "case.rotors: at least one rotor needed"},
      {CaseRule::kTooManyRotors,
       {{3, absl::StrCat("rotors: ",
                         FlowList(17, [](int i) { return RotorText(absl::StrCat("r", i)); }))},
        {4, ""},
        {5, ""},
        {6, ""},
        {7, ""},
        {8, ""},
        {9, ""}},
       "3: rotors: 17 rotors is more than the limit of 16",
       false,
       [](v1::TrimRequest* r) {
         for (int i = 1; i < 17; ++i) AddRotorCopy(r, absl::StrCat("r", i));
       },
       "case.rotors: 17 rotors is more than the limit of 16"},
      {CaseRule::kTableEntries,
       {{8, absl::StrCat(
                "    chord: ",
                FlowList(1001, [](int i) { return absl::StrCat("[", i / 1000.0, ", 0.1]"); }))}},
       "8: rotors[0].chord: 1001 table entries is more than the limit of 1000",
       false,
       [](v1::TrimRequest* r) {
         v1::RadialTable* t = r->mutable_case_()->mutable_rotors(0)->mutable_chord_table_m();
         for (int i = 0; i < 1001; ++i) {
           t->add_r_over_r(i / 1000.0);
           t->add_value(0.1);
         }
       },
       "case.rotors[0].chord_table_m: 1001 table entries is more than the limit of 1000"},
      {CaseRule::kDuplicateRotorName,
       {{9, absl::StrCat("    airfoil: naca0012\n  - ", RotorText("main"))}},
       "10: rotors[1].name: duplicate rotor name 'main' (first on line 4)",
       false,
       [](v1::TrimRequest* r) { AddRotorCopy(r, "main"); },
       "case.rotors[1].name: duplicate rotor name 'main' (case.rotors[0])"},
      {CaseRule::kReferenceRotor,
       {{10, "reference: {rotor: tail}"}},
       "10: reference.rotor: unknown rotor 'tail'",
       false,
       [](v1::TrimRequest* r) { r->mutable_case_()->mutable_reference()->set_rotor("tail"); },
       "case.reference.rotor: unknown rotor 'tail'"},
      {CaseRule::kReferencePointCount,
       {{10, "reference: {point: [0, 0]}"}},
       "10: reference.point: expected a list of 3 numbers, got a list of 2",
       true,
       [](v1::TrimRequest* r) {
         r->mutable_case_()->mutable_reference()->mutable_point_m()->RemoveLast();
       },
       "case.reference.point_m: needs 3 values (x, y, z), got 2"},
      {CaseRule::kReferencePointValue,
       {{10, "reference: {point: [0, .nan, 0]}"}},
       "10: reference.point[1]: must be finite, got '.nan'",
       true,
       [](v1::TrimRequest* r) { r->mutable_case_()->mutable_reference()->set_point_m(1, NAN); },
       "case.reference.point_m[1]: must be finite, got nan"},
      {CaseRule::kNoLayer,
       {{13, "layers: []"}, {14, ""}, {15, ""}},
       "13: layers: at least one layer needed",
       false,
       [](v1::TrimRequest* r) { r->clear_layers(); },
       "layers: at least one layer needed"},
      {CaseRule::kTooManyLayers,
       {{13, absl::StrCat("layers: ", FlowList(9, [](int) { return "{model: actuator}"; }))},
        {14, ""},
        {15, ""}},
       "13: layers: 9 layers is more than the limit of 8",
       false,
       [](v1::TrimRequest* r) {
         for (int i = 2; i < 9; ++i) *r->add_layers() = r->layers(0);
       },
       "layers: 9 layers is more than the limit of 8"},
      {CaseRule::kTooManyControls,
       {{11, absl::StrCat("controls: ", FlowMap(65,
                                                [](int i) {
                                                  return absl::StrCat(
                                                      "c", i, ": {init: 0, drives: [main.theta0]}");
                                                }))}},
       "11: controls: 65 controls is more than the limit of 64",
       false,
       [](v1::TrimRequest* r) {
         while (r->controls_size() < 65) *r->add_controls() = r->controls(0);
       },
       "controls: 65 controls is more than the limit of 64"},
      {CaseRule::kTooManyTargets,
       {{12, absl::StrCat("targets: ",
                          FlowMap(103, [](int i) { return absl::StrCat("t", i, ": 0"); }))}},
       "12: targets: 103 targets is more than the limit of 102",
       false,
       [](v1::TrimRequest* r) {
         while (r->targets_size() < 103) *r->add_targets() = r->targets(0);
       },
       "targets: 103 targets is more than the limit of 102"},
      {CaseRule::kGridElements,
       {{9, absl::StrCat("    airfoil: naca0012\n", kSecondRotor)},
        {14, "  - {model: actuator, radial: 2000, azimuthal: 3000}"}},
       "15: layers[0]: 12000000 grid elements (radial x azimuthal x rotors) is more than the "
       "limit of 10000000",
       false,
       [](v1::TrimRequest* r) {
         AddRotorCopy(r, "tail");
         r->mutable_layers(0)->set_radial(2000);
         r->mutable_layers(0)->set_azimuthal(3000);
       },
       "layers[0]: 12000000 grid elements (radial x azimuthal x rotors) is more than the limit "
       "of 10000000"},
      {CaseRule::kSectionalElements,
       {{14, "  - {model: actuator, radial: 500, azimuthal: 720, sectional_loads: true}"}},
       "14: layers[0].sectional_loads: 360000 sectional-load elements (radial x azimuthal x "
       "rotors) is more than the limit of 250000",
       false,
       [](v1::TrimRequest* r) {
         r->mutable_layers(0)->set_radial(500);
         r->mutable_layers(0)->set_azimuthal(720);
         r->mutable_layers(0)->set_sectional_loads(true);
       },
       "layers[0].sectional_loads: 360000 sectional-load elements (radial x azimuthal x rotors) "
       "is more than the limit of 250000"},
      {CaseRule::kWakeElements,
       {{15, "  - {model: unsteady, dpsi: 1, span_panels: 200, wake_revolutions: 30}"}},
       "15: layers[1]: 4341600 wake elements (blades x (span panels + 1) x wake revolutions x "
       "steps per revolution) is more than the limit of 250000",
       false,
       [](v1::TrimRequest* r) {
         v1::UnsteadySettings* u = r->mutable_layers(1)->mutable_unsteady();
         u->set_dpsi_deg(1);
         u->set_span_panels(200);
         u->set_wake_revolutions(30);
       },
       "layers[1]: 4341600 wake elements (blades x (span panels + 1) x wake revolutions x steps "
       "per revolution) is more than the limit of 250000"},
      {CaseRule::kSolverMissing,
       {{15, "  - {model: external}"}},
       "15: layers[1].solver: required for the external model",
       false,
       [](v1::TrimRequest* r) { ExternalLayer(r); },
       "layers[1].external.solver: required for the external model"},
      {CaseRule::kSolverName,
       {{15, "  - {model: external, solver: 'my solver'}"}},
       "15: layers[1].solver: 'my solver' is not a solver name (1-64 letters, digits, '_', '-', "
       "'.')",
       false,
       [](v1::TrimRequest* r) { ExternalLayer(r)->mutable_external()->set_solver("my solver"); },
       "layers[1].external.solver: 'my solver' is not a solver name (1-64 letters, digits, '_', "
       "'-', '.')"},
      {CaseRule::kSolverSettingKey,
       {{15, "  - {model: external, solver: cfd, settings: {'': 1}}"}},
       "15: layers[1].settings: empty key",
       false,
       [](v1::TrimRequest* r) {
         v1::ExternalSettings* x = ExternalLayer(r)->mutable_external();
         x->set_solver("cfd");
         (*x->mutable_settings())[""] = "1";
       },
       "layers[1].external.settings: empty key"},
  };
  return rows;
}

TEST(WholeCaseRules, EveryRuleNamesFileLineKeyAndTheSameRuleOnTheWire) {
  rule_table::ExpectEachRuleInBothForms(kLines, kFile, Rows());
}

// A case's physics alone (an evaluation's case, checked by the workers) keeps
// the rules of its rotors and reference.
TEST(WholeCaseRules, AnEvaluationsCaseKeepsThePhysicsRules) {
  absl::StatusOr<v1::TrimRequest> valid = client::ParseCaseText(CaseText({}), kFile);
  ASSERT_TRUE(valid.ok()) << valid.status();
  EXPECT_TRUE(convert::CaseFromProto(valid->case_()).ok());
  v1::Case c = valid->case_();
  c.mutable_reference()->set_rotor("tail");
  EXPECT_EQ(convert::CaseFromProto(c).status().message(),
            "case.reference.rotor: unknown rotor 'tail'");
  c = valid->case_();
  *c.add_rotors() = c.rotors(0);
  EXPECT_EQ(convert::CaseFromProto(c).status().message(),
            "case.rotors[1].name: duplicate rotor name 'main' (case.rotors[0])");
}

}  // namespace
}  // namespace rotortrim
