// The case settings catalogue (flight and rotors): consistent with itself,
// its rules worded as the layer settings' are, and the tables of
// docs/case_file.md are the ones it generates (the size limits' too,
// core/case.h).
#include "core/case_settings.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "core/case.h"

namespace rotortrim::core {
namespace {

constexpr CaseLevel kLevels[] = {CaseLevel::kFlight, CaseLevel::kRotor};

GivenCaseSetting Number(const CaseSetting& s, double n) {
  SettingValue v;
  v.number = n;
  return {&s, v};
}
GivenCaseSetting Text(const CaseSetting& s, std::string t) {
  SettingValue v;
  v.text = std::move(t);
  return {&s, v};
}

// A valid rotor's settings, as the case file gives them.
GivenCaseSettings Rotor() {
  return {Text(kRotorName, "main"), Number(kBlades, 2), Number(kRadius, 1.143),
          Number(kRootCutout, 0.2), Number(kTipMach, 0.439)};
}

TEST(CaseSettings, KeysAndFieldsAreUniqueAndEachSettingIsFound) {
  for (CaseLevel level : kLevels) {
    std::set<std::string_view> keys, fields;
    for (const CaseSetting* s : CaseSettings(level)) {
      EXPECT_EQ(s->level, level) << s->key;
      EXPECT_FALSE(s->key.empty());
      EXPECT_FALSE(s->field.empty()) << s->key;
      EXPECT_TRUE(keys.insert(s->key).second) << "key " << s->key << " twice";
      EXPECT_TRUE(fields.insert(s->field).second) << "field " << s->field << " twice";
      EXPECT_EQ(FindCaseSetting(level, s->key), s);
      EXPECT_FALSE(s->doc.empty()) << s->key;
      // A group's members are alternatives without a default.
      if (!s->one_of.empty()) {
        EXPECT_FALSE(s->required) << s->key;
      }
    }
    EXPECT_EQ(FindCaseSetting(level, "no_such_key"), nullptr);
  }
  EXPECT_EQ(FindCaseSetting(CaseLevel::kFlight, "blades"), nullptr);
}

TEST(CaseSettings, EveryDefaultKeepsItsOwnRuleAndEveryChoiceIsDocumented) {
  for (CaseLevel level : kLevels) {
    for (const CaseSetting* s : CaseSettings(level)) {
      SettingValue v;
      if (s->kind == SettingKind::kChoice) {
        ASSERT_FALSE(s->choices.empty()) << s->key;
        EXPECT_FALSE(s->choice_what.empty()) << s->key;
        v.text = std::string(s->DefaultChoice());
        EXPECT_EQ(ValueViolation(*s, v), std::nullopt) << s->key;
        for (std::string_view c : s->choices) {
          EXPECT_NE(s->doc.find("`" + std::string(c) + "`"), std::string_view::npos)
              << s->key << ": " << c;
        }
      } else if (s->HasDefault()) {
        v.number = s->default_value;
        EXPECT_EQ(ValueViolation(*s, v), std::nullopt) << s->key;
      }
    }
  }
}

TEST(CaseSettings, RulesNameTheBoundAndTheValueInTheLayerSettingsWords) {
  SettingValue v;
  v.number = 65;
  EXPECT_EQ(ValueViolation(kBlades, v), "must be in [1, 64], got 65");
  v.number = 2.5;
  EXPECT_EQ(ValueViolation(kBlades, v), "expected an integer, got 2.5");
  v.number = 0.3;
  EXPECT_EQ(ValueViolation(kHingeOffset, v), "must be in [0, 0.3) (e/R), got 0.3");
  v.number = 1;
  EXPECT_EQ(ValueViolation(kRootCutout, v), "must be in [0, 1) (r/R), got 1");
  v.number = 0;
  EXPECT_EQ(ValueViolation(kDensity, v), "must be > 0, got 0");
  v.number = -0.1;
  EXPECT_EQ(ValueViolation(kAdvanceRatio, v), "must be >= 0, got -0.1");
  v.number = NAN;
  EXPECT_EQ(ValueViolation(kRadius, v), "must be finite, got nan");
  v.text = "clockwise";
  EXPECT_EQ(ValueViolation(kRotation, v), "unknown rotation 'clockwise' (known: ccw, cw)");
  EXPECT_EQ(RuleText(kBlades), "integer in [1, 64]");
  EXPECT_EQ(RuleText(kSpeed), "≥ 0");
  EXPECT_EQ(RuleText(kHingeOffset), "in [0, 0.3)");
  EXPECT_EQ(RuleText(kFlap), "");
}

TEST(CaseSettings, FlightRules) {
  EXPECT_EQ(ValidateFlightSettings({Number(kAdvanceRatio, 0)}), std::nullopt);
  EXPECT_EQ(ValidateFlightSettings({Number(kSpeed, 30), Number(kDensity, 1.0)}), std::nullopt);
  std::optional<CaseSettingError> e =
      ValidateFlightSettings({Number(kAdvanceRatio, 0.3), Number(kSpeed, 30)});
  ASSERT_TRUE(e);
  EXPECT_EQ(e->setting, &kSpeed);
  EXPECT_EQ(e->message, "give exactly one of advance_ratio and speed, not both");
  e = ValidateFlightSettings({Number(kDensity, 1.0)});
  ASSERT_TRUE(e);
  EXPECT_EQ(e->setting, &kAdvanceRatio);
  EXPECT_EQ(e->message, "missing: give exactly one of advance_ratio and speed");
  // A value's own rule comes first.
  e = ValidateFlightSettings({Number(kSpeedOfSound, -1)});
  ASSERT_TRUE(e);
  EXPECT_EQ(e->setting, &kSpeedOfSound);
}

TEST(CaseSettings, RotorRules) {
  EXPECT_EQ(ValidateRotorSettings(Rotor()), std::nullopt);
  auto with = [](std::initializer_list<GivenCaseSetting> more) {
    GivenCaseSettings g = Rotor();
    g.insert(g.end(), more);
    return g;
  };
  auto error = [](const GivenCaseSettings& g) {
    std::optional<CaseSettingError> e = ValidateRotorSettings(g);
    return e ? std::string(e->setting->key) + ": " + e->message : std::string("accepted");
  };
  EXPECT_EQ(error(with({Number(kRpm, 2000)})),
            "rpm: give exactly one of tip_mach and rpm, not both");
  EXPECT_EQ(error({Text(kRotorName, "main"), Number(kBlades, 2), Number(kRadius, 1)}),
            "tip_mach: missing: give exactly one of tip_mach and rpm");
  EXPECT_EQ(error({Text(kRotorName, "main"), Number(kRadius, 1), Number(kTipMach, 0.5)}),
            "blades: missing required key");
  EXPECT_EQ(error({Text(kRotorName, "a.b"), Number(kBlades, 2), Number(kRadius, 1),
                   Number(kTipMach, 0.5)}),
            "name: 'a.b' must not contain '.' (controls and targets are named ROTOR.VAR)");
  EXPECT_EQ(error(with({Number(kHingeOffset, 0.1)})),
            "flap.hinge_offset: only for an articulated rotor (flap model articulated)");
  EXPECT_EQ(error(with({Text(kFlap, "rigid"), Number(kLockNumber, 8)})),
            "flap.lock_number: only for an articulated rotor (flap model articulated)");
  EXPECT_EQ(error(with({Text(kFlap, "articulated")})),
            "flap.lock_number: missing: an articulated rotor needs its Lock number (flap: "
            "{model: articulated, lock_number: gamma})");
  EXPECT_EQ(
      error(with({Text(kFlap, "articulated"), Number(kHingeOffset, 0.25), Number(kLockNumber, 8)})),
      "flap.hinge_offset: must not exceed root_cutout (0.2), got 0.25: the lifting span "
      "starts outboard of the hinge");
  EXPECT_EQ(
      error(with({Text(kFlap, "articulated"), Number(kHingeOffset, 0.2), Number(kLockNumber, 8)})),
      "accepted");
}

TEST(CaseSettings, TheCaseFileDocsHoldTheCataloguesTables) {
  std::ifstream in(std::string(ROTORTRIM_SOURCE_DIR) + "/docs/case_file.md");
  ASSERT_TRUE(in) << "docs/case_file.md";
  std::stringstream text;
  text << in.rdbuf();
  for (CaseLevel level : kLevels) {
    const std::string table = CaseSettingsTable(level);
    EXPECT_NE(text.str().find(table), std::string::npos)
        << "docs/case_file.md, \"" << (level == CaseLevel::kFlight ? "flight" : "rotors")
        << "\", must hold the catalogue's table (core/include/core/case_settings.h) as it is:\n"
        << table;
  }
}

TEST(CaseLimits, TheCaseFileDocsHoldTheLimitsTable) {
  std::ifstream in(std::string(ROTORTRIM_SOURCE_DIR) + "/docs/case_file.md");
  ASSERT_TRUE(in) << "docs/case_file.md";
  std::stringstream text;
  text << in.rdbuf();
  const std::string table = CaseLimitsTable();
  EXPECT_NE(text.str().find(table), std::string::npos)
      << "docs/case_file.md, \"Limits\", must hold the table of core/include/core/case.h as it "
         "is:\n"
      << table;
}

}  // namespace
}  // namespace rotortrim::core
