// Every rule of the case settings catalogue (flight and rotors), broken once
// in a case file and once on the wire: the parser names FILE:LINE and the
// case-file key, the converter the wire field, and both give the same rule.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/case_file.h"
#include "core/case_settings.h"
#include "proto/convert/case_convert.h"
#include "proto/convert/case_fields.h"
#include "rotortrim/v1/trim.pb.h"

namespace rotortrim {
namespace {

constexpr const char* kFile = "cases/rules.yaml";

// The lines of the flight and rotor maps, by slot (a group's members share
// one, and so do the keys of the `flap` map), with their valid values.
struct Slot {
  std::string name;
  int line;
  std::string text;
};
const std::vector<Slot> kFlightSlots = {{"freestream", 3, "advance_ratio: 0.3"},
                                        {"density", 4, "density: 1.225"},
                                        {"speed_of_sound", 5, "speed_of_sound: 340.3"}};
const std::vector<Slot> kRotorSlots = {
    {"name", 7, "name: main"},        {"blades", 8, "blades: 2"},
    {"radius", 9, "radius: 1.143"},   {"root_cutout", 10, "root_cutout: 0.2"},
    {"speed", 11, "tip_mach: 0.439"}, {"rotation", 12, "rotation: ccw"},
    {"flap", 13, "flap: rigid"},
};

std::string SlotOf(const core::CaseSetting& s) {
  if (!s.one_of.empty()) return std::string(s.one_of);
  return std::string(s.key.substr(0, s.key.find('.')));
}

// A valid case with the slots' lines replaced by `edits` (slot -> line; an
// empty line leaves the key out).
std::string CaseText(const std::map<std::string, std::string>& edits = {}) {
  auto line = [&](const Slot& s, const std::string& indent) {
    const auto e = edits.find(s.name);
    const std::string text = e == edits.end() ? s.text : e->second;
    // A key left out keeps the line count: a comment in its place.
    return absl::StrCat(indent, text.empty() ? "# (left out)" : text, "\n");
  };
  std::string out = "name: rules\nflight:\n";  // 1, 2
  for (const Slot& s : kFlightSlots) out += line(s, "  ");
  out += "rotors:\n";  // 6
  for (const Slot& s : kRotorSlots) out += line(s, s.name == "name" ? "  - " : "    ");
  out +=
      "    chord: 0.1905\n"      // 14
      "    airfoil: naca0012\n"  // 15
      "controls:\n"              // 16
      "  main.theta0:  {init: 9.0}\n"
      "  main.theta1c: {init: 0.0}\n"
      "  main.theta1s: {init: 0.0}\n"
      "targets: {CFY: 0.0065, CMX: 0.0, CMZ: 0.0}\n"
      "layers:\n"
      "  - {model: actuator}\n";
  return out;
}

int LineOf(const core::CaseSetting& s) {
  for (const auto* slots : {&kFlightSlots, &kRotorSlots}) {
    for (const Slot& slot : *slots) {
      if (slot.name == SlotOf(s) &&
          (slots == &kFlightSlots) == (s.level == core::CaseLevel::kFlight)) {
        return slot.line;
      }
    }
  }
  ADD_FAILURE() << "no line for " << s.key;
  return 0;
}

std::string Text(double v) {
  return v == std::floor(v) && std::fabs(v) < 1e15 ? absl::StrCat(static_cast<long long>(v))
                                                   : absl::StrCat(v);
}

// The line that gives setting `s` the value `value` (as written).
std::string LineFor(const core::CaseSetting& s, const std::string& value) {
  const std::string key(s.key);
  if (key.starts_with("flap.")) {
    const std::string sub = key.substr(5);
    return absl::StrCat("flap: {model: articulated, ", sub, ": ", value,
                        sub == "lock_number" ? "" : ", lock_number: 8", "}");
  }
  return absl::StrCat(key, ": ", value);
}

v1::TrimRequest ValidRequest() {
  absl::StatusOr<v1::TrimRequest> r = client::ParseCaseText(CaseText(), kFile);
  EXPECT_TRUE(r.ok()) << r.status();
  return r.ok() ? *r : v1::TrimRequest{};
}

std::string ParseError(const std::map<std::string, std::string>& edits) {
  absl::StatusOr<v1::TrimRequest> r = client::ParseCaseText(CaseText(edits), kFile);
  return r.ok() ? "accepted" : std::string(r.status().message());
}

std::string WireError(const v1::TrimRequest& request) {
  absl::StatusOr<convert::ValidatedRequest> v = convert::ValidateRequest(request);
  return v.ok() ? "accepted" : std::string(v.status().message());
}

// "flight.KEY" / "rotors[0].KEY" (case file), "case.flight.FIELD" /
// "case.rotors[0].FIELD" (wire).
std::string KeyPath(const core::CaseSetting& s) {
  return absl::StrCat(s.level == core::CaseLevel::kFlight ? "flight." : "rotors[0].",
                      std::string(s.key));
}
std::string FieldPath(const core::CaseSetting& s) {
  return absl::StrCat(s.level == core::CaseLevel::kFlight ? "case.flight." : "case.rotors[0].",
                      std::string(s.field));
}

google::protobuf::Message* WireMessage(v1::TrimRequest* r, const core::CaseSetting& s) {
  if (s.level == core::CaseLevel::kFlight) return r->mutable_case_()->mutable_flight();
  return r->mutable_case_()->mutable_rotors(0);
}

// Values that break `s`'s own rule.
std::vector<core::SettingValue> BadValues(const core::CaseSetting& s) {
  std::vector<core::SettingValue> out;
  core::SettingValue v;
  if (s.kind == core::SettingKind::kNumber || s.kind == core::SettingKind::kInteger) {
    if (std::isfinite(s.lo)) {
      // Below the bound, and not 0 (0 may be "not given" on the wire).
      v.number = s.lo - 1 == 0 ? s.lo - 2 : s.lo - 1;
      out.push_back(v);
    }
    if (std::isfinite(s.hi)) {
      v.number = s.hi + 1;
      out.push_back(v);
    }
  } else if (s.kind == core::SettingKind::kChoice) {
    v.text = "bogus";
    out.push_back(v);
  }
  return out;
}

TEST(CaseRules, TheCataloguesFieldsAreFieldsOfTheWireMessages) {
  for (const core::CaseSetting* s : core::kFlightSettings) {
    EXPECT_NE(v1::Flight::descriptor()->FindFieldByName(std::string(s->field)), nullptr)
        << s->field;
  }
  for (const core::CaseSetting* s : core::kRotorSettings) {
    EXPECT_NE(v1::Rotor::descriptor()->FindFieldByName(std::string(s->field)), nullptr) << s->field;
  }
}

TEST(CaseRules, EveryValueRuleNamesFileLineKeyAndTheSameRuleOnTheWire) {
  int checked = 0;
  for (const auto& settings : {std::span<const core::CaseSetting* const>(core::kFlightSettings),
                               std::span<const core::CaseSetting* const>(core::kRotorSettings)}) {
    for (const core::CaseSetting* s : settings) {
      for (const core::SettingValue& v : BadValues(*s)) {
        const std::optional<std::string> rule = core::ValueViolation(*s, v);
        ASSERT_TRUE(rule) << s->key;
        const std::string written = s->kind == core::SettingKind::kChoice ? v.text : Text(v.number);
        EXPECT_EQ(ParseError({{SlotOf(*s), LineFor(*s, written)}}),
                  absl::StrCat(kFile, ":", LineOf(*s), ": ", KeyPath(*s), ": ", *rule));
        v1::TrimRequest request = ValidRequest();
        google::protobuf::Message* m = WireMessage(&request, *s);
        std::string wire_rule = *rule;
        if (s->kind == core::SettingKind::kChoice) {  // an enum: a number no choice names
          const auto* f = m->GetDescriptor()->FindFieldByName(std::string(s->field));
          m->GetReflection()->SetEnumValue(m, f, 9);
          core::SettingValue nine;
          nine.text = "9";
          wire_rule = core::ValueViolation(*s, nine).value_or("");
        } else {
          convert::SetCaseSetting(m, *s, v);
        }
        EXPECT_EQ(WireError(request), absl::StrCat(FieldPath(*s), ": ", wire_rule));
        ++checked;
      }
    }
  }
  std::printf("%d broken value rules\n", checked);
  EXPECT_GE(checked, 14);  // every numeric bound and choice of the catalogue
}

TEST(CaseRules, RulesBetweenSettingsNameFileLineAndKeyAndTheSameRuleOnTheWire) {
  struct Case {
    const core::CaseSetting* setting;
    std::map<std::string, std::string> edits;    // the case file; empty: not in a case file
    int line;                                    // where the parser reports it
    std::function<void(v1::TrimRequest*)> wire;  // null: a wire message cannot break it
    std::string rule;
  };
  auto rotor = [](v1::TrimRequest* r) { return r->mutable_case_()->mutable_rotors(0); };
  const std::string only_articulated = "only for an articulated rotor (flap model articulated)";
  const std::vector<Case> cases = {
      {&core::kSpeed,
       {{"freestream", "advance_ratio: 0.3"}, {"density", "speed: 30"}},
       4,
       nullptr,  // a oneof: one of them at most
       "give exactly one of advance_ratio and speed, not both"},
      {&core::kAdvanceRatio,
       {{"freestream", ""}},
       4,  // the flight map, which starts at its first key
       [](v1::TrimRequest* r) { r->mutable_case_()->mutable_flight()->clear_freestream(); },
       "missing: give exactly one of advance_ratio and speed"},
      {&core::kRpm,
       {{"rotation", "rpm: 2000"}},
       12,
       nullptr,
       "give exactly one of tip_mach and rpm, not both"},
      {&core::kTipMach,
       {{"speed", ""}},
       7,
       [&](v1::TrimRequest* r) { rotor(r)->clear_speed(); },
       "missing: give exactly one of tip_mach and rpm"},
      {&core::kBlades,
       {{"blades", ""}},
       7,
       nullptr,  // a wire rotor always has a blade count (0 breaks its range)
       "missing required key"},
      {&core::kRadius, {{"radius", ""}}, 7, nullptr, "missing required key"},
      {&core::kRotorName,
       {{"name", "name: main.x"}},
       7,
       [&](v1::TrimRequest* r) { rotor(r)->set_name("main.x"); },
       "'main.x' must not contain '.' (controls and targets are named ROTOR.VAR)"},
      {&core::kRotorName,
       {},
       0,
       [&](v1::TrimRequest* r) { rotor(r)->set_name(""); },
       "must not be empty"},
      {&core::kHingeOffset,
       {{"flap", "flap: {model: rigid, hinge_offset: 0.1}"}},
       13,
       [&](v1::TrimRequest* r) { rotor(r)->set_hinge_offset(0.1); },
       only_articulated},
      {&core::kLockNumber,
       {{"flap", "flap: {model: rigid, lock_number: 8}"}},
       13,
       [&](v1::TrimRequest* r) { rotor(r)->set_lock_number(8); },
       only_articulated},
      {&core::kLockNumber,
       {{"flap", "flap: articulated"}},
       13,
       [&](v1::TrimRequest* r) { rotor(r)->set_flap(v1::FLAP_MODEL_ARTICULATED); },
       "missing: an articulated rotor needs its Lock number (flap: {model: articulated, "
       "lock_number: gamma})"},
      {&core::kHingeOffset,
       {{"flap", "flap: {model: articulated, hinge_offset: 0.25, lock_number: 8}"}},
       13,
       [&](v1::TrimRequest* r) {
         rotor(r)->set_flap(v1::FLAP_MODEL_ARTICULATED);
         rotor(r)->set_hinge_offset(0.25);
         rotor(r)->set_lock_number(8);
       },
       "must not exceed root_cutout (0.2), got 0.25: the lifting span starts outboard of the "
       "hinge"},
  };
  for (const Case& c : cases) {
    if (!c.edits.empty()) {
      EXPECT_EQ(ParseError(c.edits),
                absl::StrCat(kFile, ":", c.line, ": ", KeyPath(*c.setting), ": ", c.rule));
    }
    if (c.wire) {
      v1::TrimRequest request = ValidRequest();
      c.wire(&request);
      EXPECT_EQ(WireError(request), absl::StrCat(FieldPath(*c.setting), ": ", c.rule));
    }
  }
}

// On the wire a zero is "not given" only where the default is zero (or the
// enum's UNSPECIFIED): elsewhere it is a value, checked as one.
TEST(CaseRules, AZeroOnTheWireIsAValueUnlessTheDefaultIsZero) {
  v1::TrimRequest r = ValidRequest();
  r.mutable_case_()->mutable_flight()->set_density_kg_m3(0);
  EXPECT_EQ(WireError(r), "case.flight.density_kg_m3: must be > 0, got 0");
  r = ValidRequest();
  r.mutable_case_()->mutable_rotors(0)->set_blades(0);
  EXPECT_EQ(WireError(r), "case.rotors[0].blades: must be in [1, 64], got 0");
  r = ValidRequest();
  r.mutable_case_()->mutable_rotors(0)->set_radius_m(0);
  EXPECT_EQ(WireError(r), "case.rotors[0].radius_m: must be > 0, got 0");
  // A rigid rotor's hinge_offset and lock_number at 0, rotation and flap
  // unspecified, root_cutout 0: not given, the defaults apply.
  r = ValidRequest();
  v1::Rotor* rotor = r.mutable_case_()->mutable_rotors(0);
  rotor->set_hinge_offset(0);
  rotor->set_lock_number(0);
  rotor->set_rotation(v1::ROTATION_UNSPECIFIED);
  rotor->set_flap(v1::FLAP_MODEL_UNSPECIFIED);
  rotor->set_root_cutout(0);
  EXPECT_EQ(WireError(r), "accepted");
  // A oneof member is given when set, also at 0 (hover).
  r = ValidRequest();
  r.mutable_case_()->mutable_flight()->set_advance_ratio(0);
  EXPECT_EQ(WireError(r), "accepted");
}

TEST(CaseRules, TheParsedRequestHoldsEveryDefault) {
  v1::TrimRequest r = ValidRequest();
  EXPECT_EQ(r.case_().flight().density_kg_m3(), core::kDensity.default_value);
  EXPECT_EQ(r.case_().flight().speed_of_sound_m_s(), core::kSpeedOfSound.default_value);
  absl::StatusOr<v1::TrimRequest> p =
      client::ParseCaseText(CaseText({{"density", ""}, {"rotation", ""}}), kFile);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->case_().flight().density_kg_m3(), 1.225);
  EXPECT_EQ(p->case_().rotors(0).rotation(), v1::ROTATION_CCW);
  EXPECT_EQ(p->case_().rotors(0).flap(), v1::FLAP_MODEL_RIGID);
  // Defaults written out are the values the case file would have given.
  EXPECT_EQ(p->SerializeAsString(), r.SerializeAsString());
}

}  // namespace
}  // namespace rotortrim
