// Every rule of the trim problem (core::ResolveTrimProblem: controls,
// targets, tolerances, the layers' own tolerances and warm starts), broken
// once in a case file and once on the wire: the parser names FILE:LINE and
// the case-file key, the converter the wire field, and both give the same
// rule. A rule with no case-file form says why.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/case_file.h"
#include "core/trim_problem.h"
#include "proto/convert/case_convert.h"
#include "rotortrim/v1/trim.pb.h"
#include "tests/client/rule_table.h"

namespace rotortrim {
namespace {

using core::TrimRule;

constexpr const char* kFile = "cases/trim-rules.yaml";

// A valid case, one key per line (line numbers are the vector's index + 1).
const std::vector<std::string> kLines = {
    "name: trim-rules",                                                     // 1
    "flight: {advance_ratio: 0.3, density: 1.225, speed_of_sound: 340.3}",  // 2
    "rotors:",                                                              // 3
    "  - {name: main, blades: 2, radius: 1.143, root_cutout: 0.2, tip_mach: 0.439, chord: "
    "0.1905, airfoil: naca0012}",                  // 4
    "controls:",                                   // 5
    "  main.theta0: {init: 9.0}",                  // 6
    "  main.theta1c: {init: 0.0}",                 // 7
    "  main.theta1s: {init: 0.0}",                 // 8
    "targets:",                                    // 9
    "  CFY: 0.0065",                               // 10
    "  CMX: 0.0",                                  // 11
    "  CMZ: 0.0",                                  // 12
    "tolerance: {force: 1.0e-6, moment: 1.0e-7}",  // 13
    "layers:",                                     // 14
    "  - {model: actuator}",                       // 15
    "  - {model: actuator, jacobian: broyden}",    // 16
};

std::string CaseText(const std::map<int, std::string>& edits) {
  return rule_table::CaseText(kLines, edits);
}

v1::TrimRequest ValidRequest() {
  absl::StatusOr<v1::TrimRequest> r = client::ParseCaseText(CaseText({}), kFile);
  EXPECT_TRUE(r.ok()) << r.status();
  return r.ok() ? *r : v1::TrimRequest{};
}

// The parsed request's controls are in slot order: main.shaft (frozen),
// main.theta0, main.theta1c, main.theta1s; its targets CFY, CMX, CMZ.
void Link(v1::TrimRequest* r, int control, const std::string& name,
          const std::vector<std::string>& drives) {
  v1::ControlSpec* c = r->mutable_controls(control);
  c->set_name(name);
  c->clear_drives();
  for (const std::string& d : drives) c->add_drives(d);
}

struct Row {
  TrimRule rule;
  // The case file: lines replaced, and the error ("LINE: PATH: MESSAGE"
  // after the file name); `typed` when the YAML typing refuses the value
  // first (the rule cannot be reached from a case file), or `no_case_file`
  // saying why the rule has no case-file form.
  std::map<int, std::string> edits;
  std::string parse_error;
  bool typed = false;
  std::string no_case_file;
  std::function<void(v1::TrimRequest*)> wire;
  std::string wire_error;  // "FIELD: MESSAGE"
};

const std::vector<Row>& Rows() {
  static const std::vector<Row> rows = {
      {TrimRule::kControlNameEmpty,
       {{7, "  \"\": {init: 0.0, drives: [main.theta1c]}"}},
       "7: controls.: must not be empty",
       false,
       "",
       [](v1::TrimRequest* r) { r->mutable_controls(2)->set_name(""); },
       "controls[2].name: must not be empty"},
      {TrimRule::kControlGivenTwice,
       {{7, "  main.theta0: {init: 0.0}"}},
       "7: controls.main.theta0: duplicate key (first given on line 6)",
       true,
       "",
       [](v1::TrimRequest* r) { r->mutable_controls(2)->set_name("main.theta0"); },
       "controls[2].name: control 'main.theta0' given twice"},
      {TrimRule::kLinkedControlName,
       {{7, "  \"cyc lic\": {init: 0.0, drives: [main.theta1c]}"}},
       "7: controls.cyc lic: linked control 'cyc lic': must be 1 to 64 letters, digits, '_' or "
       "'-'",
       false,
       "",
       [](v1::TrimRequest* r) { Link(r, 2, "cyc lic", {"main.theta1c"}); },
       "controls[2].name: linked control 'cyc lic': must be 1 to 64 letters, digits, '_' or '-'"},
      {TrimRule::kControlSlot,
       {{7, "  tail.theta1c: {init: 0.0}"}},
       "7: controls.tail.theta1c: unknown rotor 'tail' in 'tail.theta1c'",
       false,
       "",
       [](v1::TrimRequest* r) { r->mutable_controls(2)->set_name("tail.theta1c"); },
       "controls[2].name: unknown rotor 'tail' in 'tail.theta1c'"},
      {TrimRule::kControlAngle,
       {{6, "  main.theta0: {init: 95}"}},
       "6: controls.main.theta0.init: must be within [-90, 90] degrees, got 95",
       false,
       "",
       [](v1::TrimRequest* r) { r->mutable_controls(1)->set_init_deg(95); },
       "controls[1].init_deg: must be within [-90, 90] degrees, got 95"},
      {TrimRule::kControlAngle,
       {{6, "  main.theta0: {value: -91, frozen: true}"}},
       "6: controls.main.theta0.value: must be within [-90, 90] degrees, got -91",
       false,
       "",
       [](v1::TrimRequest* r) { r->mutable_controls(1)->set_init_deg(-91); },
       "controls[1].init_deg: must be within [-90, 90] degrees, got -91"},
      {TrimRule::kControlAngle,
       {{6, "  main.theta0: {init: .nan}"}},
       "6: controls.main.theta0.init: must be finite, got '.nan'",
       true,
       "",
       [](v1::TrimRequest* r) { r->mutable_controls(1)->set_init_deg(NAN); },
       "controls[1].init_deg: must be finite, got nan"},
      {TrimRule::kLinkedDrivesNothing,
       {{7, "  cyc: {init: 0.0, drives: []}"}},
       "7: controls.cyc.drives: linked control 'cyc' drives nothing: give a non-empty list of "
       "ROTOR.VAR (a control that is not linked is named ROTOR.VAR)",
       false,
       "",
       [](v1::TrimRequest* r) { Link(r, 2, "cyc", {}); },
       "controls[2].drives: linked control 'cyc' drives nothing: give a non-empty list of "
       "ROTOR.VAR (a control that is not linked is named ROTOR.VAR)"},
      {TrimRule::kOnlyLinkedDrives,
       {{6, "  main.theta0: {init: 9.0, drives: [main.shaft]}"}},
       "6: controls.main.theta0.drives: only a linked control (a name without '.') drives other "
       "controls; 'main.theta0' is ROTOR.VAR",
       false,
       "",
       [](v1::TrimRequest* r) { r->mutable_controls(1)->add_drives("main.shaft"); },
       "controls[1].drives: only a linked control (a name without '.') drives other controls; "
       "'main.theta0' is ROTOR.VAR"},
      {TrimRule::kDrivenSlot,
       {{7, "  cyc: {init: 0.0, drives: [main.tilt]}"}},
       "7: controls.cyc.drives[0]: unknown control variable 'tilt' (known: shaft, theta0, "
       "theta1c, theta1s)",
       false,
       "",
       [](v1::TrimRequest* r) { Link(r, 2, "cyc", {"main.tilt"}); },
       "controls[2].drives[0]: unknown control variable 'tilt' (known: shaft, theta0, theta1c, "
       "theta1s)"},
      {TrimRule::kDrivenTwice,
       {{7, "  cyc: {init: 0.0, drives: [main.theta1c, main.theta1c]}"}},
       "7: controls.cyc.drives[1]: 'main.theta1c' given twice",
       false,
       "",
       [](v1::TrimRequest* r) {
         Link(r, 2, "cyc", {"main.theta1c", "main.theta1c"});
       },
       "controls[2].drives[1]: 'main.theta1c' given twice"},
      {TrimRule::kDrivenByTwo,
       {{7, "  cyc: {init: 0.0, drives: [main.theta1c]}"},
        {8, "  cyc2: {init: 0.0, drives: [main.theta1c]}"}},
       "8: controls.cyc2.drives[0]: 'main.theta1c' is already driven by the linked control 'cyc' "
       "(line 7)",
       false,
       "",
       [](v1::TrimRequest* r) {
         Link(r, 2, "cyc", {"main.theta1c"});
         Link(r, 3, "cyc2", {"main.theta1c"});
       },
       "controls[3].drives[0]: 'main.theta1c' is already driven by the linked control 'cyc' "
       "(controls[2])"},
      {TrimRule::kDrivenAndListed,
       {{7, "  cyc: {init: 0.0, drives: [main.theta0]}"}},
       "7: controls.cyc.drives[0]: a driven control cannot be set itself: 'main.theta0' is also "
       "given as its own control (line 6)",
       false,
       "",
       [](v1::TrimRequest* r) { Link(r, 2, "cyc", {"main.theta0"}); },
       "controls[2].drives[0]: a driven control cannot be set itself: 'main.theta0' is also given "
       "as its own control (controls[1])"},
      {TrimRule::kNoFreeControl,
       {{6, "  main.theta0: {value: 9.0, frozen: true}"},
        {7, "  main.theta1c: {value: 0.0, frozen: true}"},
        {8, "  main.theta1s: {value: 0.0, frozen: true}"}},
       "5: controls: no free control (every control is frozen): nothing to trim",
       false,
       "",
       [](v1::TrimRequest* r) {
         for (v1::ControlSpec& c : *r->mutable_controls()) c.set_frozen(true);
       },
       "controls: no free control (every control is frozen): nothing to trim"},
      {TrimRule::kNoTarget,
       {{9, "targets: {}"}, {10, ""}, {11, ""}, {12, ""}},
       "9: targets: at least one target needed",
       false,
       "",
       [](v1::TrimRequest* r) { r->clear_targets(); },
       "targets: at least one target needed"},
      {TrimRule::kTargetLoad,
       {{12, "  CMQ: 0.0"}},
       "12: targets.CMQ: unknown load 'CMQ' (known: CFX, CFY, CFZ, CMX, CMY, CMZ; ROTOR.LOAD for "
       "one rotor's share)",
       false,
       "",
       [](v1::TrimRequest* r) { r->mutable_targets(2)->set_load("CMQ"); },
       "targets[2].load: unknown load 'CMQ' (known: CFX, CFY, CFZ, CMX, CMY, CMZ; ROTOR.LOAD for "
       "one rotor's share)"},
      {TrimRule::kTargetRotor,
       {{12, "  tail.CMZ: 0.0"}},
       "12: targets.tail.CMZ: unknown rotor 'tail'",
       false,
       "",
       [](v1::TrimRequest* r) { r->mutable_targets(2)->set_rotor("tail"); },
       "targets[2].rotor: unknown rotor 'tail'"},
      {TrimRule::kTargetGivenTwice,
       {{12, "  CMX: 0.0"}},
       "12: targets.CMX: duplicate key (first given on line 11)",
       true,
       "",
       [](v1::TrimRequest* r) { r->mutable_targets(2)->set_load("CMX"); },
       "targets[2].load: target 'CMX' given twice"},
      {TrimRule::kTargetValue,
       {{12, "  CMZ: .nan"}},
       "12: targets.CMZ: must be finite, got '.nan'",
       true,
       "",
       [](v1::TrimRequest* r) { r->mutable_targets(2)->set_value(NAN); },
       "targets[2].value: must be finite, got nan"},
      {TrimRule::kMoreTargetsThanFree,
       {{8, "  main.theta1s: {value: 0.0, frozen: true}"}},
       "9: targets: 3 targets but only 2 free controls",
       false,
       "",
       [](v1::TrimRequest* r) { r->mutable_controls(3)->set_frozen(true); },
       "targets: 3 targets but only 2 free controls"},
      {TrimRule::kTolerance,
       {{13, "tolerance: {force: -1.0e-6, moment: 1.0e-7}"}},
       "13: tolerance.force: must be > 0, got -1e-06",
       false,
       "",
       [](v1::TrimRequest* r) { r->mutable_tolerance()->set_force(-1e-6); },
       "tolerance.force: must be > 0, got -1e-06"},
      {TrimRule::kTolerance,
       {{13, "tolerance: {force: 1.0e-6, moment: 0}"}},
       "13: tolerance.moment: must be > 0, got 0",
       false,
       "",
       [](v1::TrimRequest* r) { r->mutable_tolerance()->set_moment(0); },
       "tolerance.moment: must be > 0, got 0"},
      {TrimRule::kLayerTolerance,
       {{16, "  - {model: actuator, jacobian: broyden, tolerance: {moment: -1}}"}},
       "16: layers[1].tolerance.moment: must be > 0, got -1",
       false,
       "",
       [](v1::TrimRequest* r) { r->mutable_layers(1)->mutable_tolerance()->set_moment(-1); },
       "layers[1].tolerance.moment: must be > 0, got -1"},
      {TrimRule::kStartShiftOnFirst,
       {},
       "",
       false,
       "start shifts are written by `trimctl sweep` on the wire only",
       [](v1::TrimRequest* r) { r->mutable_layers(0)->add_start_shift_deg(1); },
       "layers[0].start_shift_deg: the first layer starts from the controls' init values (this "
       "is the first layer)"},
      {TrimRule::kStartShiftCount,
       {},
       "",
       false,
       "start shifts are written by `trimctl sweep` on the wire only",
       [](v1::TrimRequest* r) { r->mutable_layers(1)->add_start_shift_deg(1); },
       "layers[1].start_shift_deg: 1 entries, expected 3 (one per free control)"},
      {TrimRule::kStartShiftValue,
       {},
       "",
       false,
       "start shifts are written by `trimctl sweep` on the wire only",
       [](v1::TrimRequest* r) {
         for (double v : {0.0, double(NAN), 0.0}) r->mutable_layers(1)->add_start_shift_deg(v);
       },
       "layers[1].start_shift_deg[1]: must be finite, got nan"},
      {TrimRule::kInitialJacobianFd,
       {},
       "",
       false,
       "first Jacobians are written by `trimctl sweep` on the wire only",
       [](v1::TrimRequest* r) { r->mutable_layers(0)->add_initial_jacobian_per_deg(1); },
       "layers[0].initial_jacobian_per_deg: only with jacobian broyden or lower-layer (not fd)"},
      {TrimRule::kInitialJacobianCount,
       {},
       "",
       false,
       "first Jacobians are written by `trimctl sweep` on the wire only",
       [](v1::TrimRequest* r) { r->mutable_layers(1)->add_initial_jacobian_per_deg(1); },
       "layers[1].initial_jacobian_per_deg: 1 entries, expected 9 (3 targets x 3 free controls, "
       "row-major)"},
      {TrimRule::kInitialJacobianValue,
       {},
       "",
       false,
       "first Jacobians are written by `trimctl sweep` on the wire only",
       [](v1::TrimRequest* r) {
         for (int k = 0; k < 9; ++k) {
           r->mutable_layers(1)->add_initial_jacobian_per_deg(k == 4 ? INFINITY : 0.0);
         }
       },
       "layers[1].initial_jacobian_per_deg[4]: must be finite, got inf"},
  };
  return rows;
}

TEST(TrimRules, EveryRuleNamesFileLineKeyAndTheSameRuleOnTheWire) {
  std::set<TrimRule> on_wire, in_case_files;
  for (const Row& row : Rows()) {
    const int rule = static_cast<int>(row.rule);
    if (row.no_case_file.empty()) {
      absl::StatusOr<v1::TrimRequest> parsed = client::ParseCaseText(CaseText(row.edits), kFile);
      ASSERT_FALSE(parsed.ok()) << "rule " << rule << " accepted in a case file";
      EXPECT_EQ(parsed.status().message(), absl::StrCat(kFile, ":", row.parse_error))
          << "rule " << rule;
      if (!row.typed) in_case_files.insert(row.rule);
    }
    v1::TrimRequest request = ValidRequest();
    row.wire(&request);
    absl::StatusOr<convert::ValidatedRequest> v = convert::ValidateRequest(request);
    ASSERT_FALSE(v.ok()) << "rule " << rule << " accepted on the wire";
    EXPECT_EQ(v.status().message(), row.wire_error) << "rule " << rule;
    on_wire.insert(row.rule);
    if (row.no_case_file.empty() && !row.typed) {
      EXPECT_EQ(rule_table::RuleOf(row.parse_error, 2), rule_table::RuleOf(row.wire_error, 1))
          << "rule " << rule;
    }
  }
  for (int r = 0; r < static_cast<int>(TrimRule::kCount_); ++r) {
    EXPECT_TRUE(on_wire.count(static_cast<TrimRule>(r))) << "rule " << r << " is not broken";
  }
  std::printf("%zu rules broken on the wire, %zu of them in case files by their own rule\n",
              on_wire.size(), in_case_files.size());
}

TEST(TrimRules, LinkedControlsResolveOnceForBothForms) {
  // The parser writes the resolved controls in slot order; the wire form of
  // the same case resolves to the same controls.
  absl::StatusOr<v1::TrimRequest> parsed =
      client::ParseCaseText(CaseText({{6, "  collective: {init: 8.5, drives: [main.theta0]}"},
                                      {7, "  main.shaft: {value: -2.0, frozen: true}"},
                                      {12, ""}}),
                            kFile);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  std::vector<std::string> names;
  for (const v1::ControlSpec& c : parsed->controls()) names.push_back(c.name());
  EXPECT_THAT(names,
              ::testing::ElementsAre("main.shaft", "collective", "main.theta1c", "main.theta1s"));
  EXPECT_TRUE(parsed->controls(0).frozen());
  EXPECT_EQ(parsed->controls(0).init_deg(), -2.0);
  EXPECT_THAT(parsed->controls(1).drives(), ::testing::ElementsAre("main.theta0"));
  EXPECT_TRUE(parsed->controls(2).frozen());  // not given: frozen at 0
  absl::StatusOr<convert::ValidatedRequest> v = convert::ValidateRequest(*parsed);
  ASSERT_TRUE(v.ok()) << v.status();
  ASSERT_EQ(v->trim.controls.size(), 4u);
  EXPECT_EQ(v->trim.controls[1].name, "collective");
  EXPECT_EQ(v->trim.controls[1].slots[0], (trim::ControlSlot{0, trim::kTheta0}));
  EXPECT_NEAR(v->trim.controls[1].initial_rad, 8.5 * M_PI / 180, 1e-15);
  // The case's tolerances reach each target by its kind.
  ASSERT_EQ(v->trim.targets.size(), 2u);
  EXPECT_EQ(v->trim.targets[0].tolerance, 1e-6);  // CFY
  EXPECT_EQ(v->trim.targets[1].tolerance, 1e-7);  // CMX
}

}  // namespace
}  // namespace rotortrim
