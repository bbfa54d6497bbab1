// The layer settings catalogue: consistent with itself, and the table of
// docs/case_file.md is the one it generates.
#include "core/layer_settings.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "core/model_catalogue.h"

namespace rotortrim::core {
namespace {

TEST(LayerSettings, KeysAndFieldsAreUniqueAndEachSettingIsFound) {
  std::set<std::string_view> keys, fields;
  for (const LayerSetting* s : kLayerSettings) {
    EXPECT_FALSE(s->field.empty()) << s->key;
    EXPECT_TRUE(fields.insert(s->field).second) << "field " << s->field << " twice";
    EXPECT_NE(s->models, 0u) << s->field;
    if (!s->InCaseFiles()) continue;
    EXPECT_TRUE(keys.insert(s->key).second) << "key " << s->key << " twice";
    EXPECT_EQ(FindLayerSetting(s->key), s);
    // Everything a user can write is documented.
    EXPECT_FALSE(s->doc.empty()) << s->key;
  }
  EXPECT_EQ(FindLayerSetting("no_such_key"), nullptr);
  EXPECT_EQ(FindLayerSetting(""), nullptr);
}

TEST(LayerSettings, EveryDefaultKeepsItsOwnRule) {
  for (const LayerSetting* s : kLayerSettings) {
    SettingValue v;
    switch (s->kind) {
      case SettingKind::kNumber:
      case SettingKind::kInteger:
        for (const ModelInfo& m : kModels) {
          if (!s->Takes(m.model)) continue;
          v.number = s->Default(m.model);
          // 0 is "not given" on the wire: a default of 0 needs no rule.
          if (v.number != 0) {
            EXPECT_EQ(ValueViolation(*s, v), std::nullopt) << s->field;
          }
        }
        break;
      case SettingKind::kChoice:
        ASSERT_FALSE(s->choices.empty()) << s->key;
        EXPECT_FALSE(s->choice_what.empty()) << s->key;
        v.text = std::string(s->DefaultChoice());
        EXPECT_EQ(ValueViolation(*s, v), std::nullopt) << s->key;
        for (std::string_view c : s->choices) {
          // Each choice is explained in the docs.
          EXPECT_NE(s->doc.find("`" + std::string(c) + "`"), std::string_view::npos)
              << s->key << ": " << c;
        }
        break;
      case SettingKind::kBool:
      case SettingKind::kSpecial:
        break;
    }
  }
}

TEST(LayerSettings, RulesNameTheBoundAndTheValue) {
  SettingValue v;
  v.number = 600;
  EXPECT_EQ(ValueViolation(kSpanPanels, v), "must be in [1, 500], got 600");
  v.number = 60;
  EXPECT_EQ(ValueViolation(kDpsi, v), "must be in (0, 45] degrees, got 60");
  v.number = 0;
  EXPECT_EQ(ValueViolation(kStepLimit, v), "must be > 0, got 0");
  v.number = 3;
  EXPECT_EQ(ValueViolation(kAzimuthal, v), "must be >= 4, got 3");
  v.number = 1e300;
  EXPECT_EQ(ValueViolation(kDeadline, v), "must be in (0, 2592000] s, got 1e+300");
  v.number = NAN;
  EXPECT_EQ(ValueViolation(kDeadline, v), "must be finite, got nan");
  v.number = 2.5;
  EXPECT_EQ(ValueViolation(kRadial, v), "expected an integer, got 2.5");
  v.text = "rankine";
  EXPECT_EQ(ValueViolation(kCore, v), "unknown core model 'rankine' (known: vatistas, lamb_oseen)");
  EXPECT_EQ(RuleText(kDpsi), "in (0, 45]");
  EXPECT_EQ(RuleText(kRadial), "integer ≥ 1");
  EXPECT_EQ(RuleText(kPeriodicTolerance), "> 0");
  EXPECT_EQ(RuleText(kCore), "");
}

TEST(LayerSettings, RulesBetweenSettings) {
  auto text = [](const LayerSetting& s, std::string t) {
    SettingValue v;
    v.text = std::move(t);
    return GivenSetting{&s, v};
  };
  auto number = [](const LayerSetting& s, double n) {
    SettingValue v;
    v.number = n;
    return GivenSetting{&s, v};
  };
  std::optional<SettingError> e =
      ValidateLayerSettings(Model::kActuator, 0, {text(kJacobian, "lower-layer")});
  ASSERT_TRUE(e);
  EXPECT_EQ(e->setting, &kJacobian);
  EXPECT_EQ(ValidateLayerSettings(Model::kActuator, 1, {text(kJacobian, "lower-layer")}),
            std::nullopt);
  // The position unknown (-1): the rule that needs it is not checked.
  EXPECT_EQ(ValidateLayerSettings(Model::kActuator, -1, {text(kJacobian, "lower-layer")}),
            std::nullopt);
  e = ValidateLayerSettings(Model::kUnsteady, 1, {text(kFirstJacobian, "fd")});
  ASSERT_TRUE(e);
  EXPECT_EQ(e->setting, &kFirstJacobian);
  EXPECT_EQ(ValidateLayerSettings(Model::kUnsteady, 1,
                                  {text(kJacobian, "broyden"), text(kFirstJacobian, "fd")}),
            std::nullopt);
  e = ValidateLayerSettings(Model::kActuator, 0,
                            {text(kInflow, "bemt"), text(kTipLoss, "prandtl")});
  ASSERT_TRUE(e);
  EXPECT_EQ(e->setting, &kTipLoss);
  e = ValidateLayerSettings(Model::kActuator, 0, {number(kRadial, 200000)});
  ASSERT_TRUE(e);
  EXPECT_EQ(e->setting, &kRadial);
  EXPECT_EQ(e->message, "radial x azimuthal = 14400000 elements is more than 10000000");
  e = ValidateLayerSettings(Model::kActuator, 0, {number(kDpsi, 5)});
  ASSERT_TRUE(e);
  EXPECT_EQ(e->message, "not a setting of the actuator model (a setting of: unsteady)");
}

TEST(ModelCatalogue, NamesAndRevisions) {
  EXPECT_EQ(ModelFromName("unsteady"), Model::kUnsteady);
  EXPECT_EQ(ModelFromName("vortex"), std::nullopt);
  EXPECT_EQ(UnknownModelMessage("vortex"),
            "unknown model 'vortex' (known: actuator, unsteady, external, analytic)");
  EXPECT_EQ(BuiltinModelRevision("actuator"), kActuatorModelRevision);
  EXPECT_EQ(BuiltinModelRevision("external"), 0);
  EXPECT_EQ(BuiltinModelRevision("external:cfd"), 0);
}

TEST(LayerSettings, TheCaseFileDocsHoldTheCataloguesTable) {
  std::ifstream in(std::string(ROTORTRIM_SOURCE_DIR) + "/docs/case_file.md");
  ASSERT_TRUE(in) << "docs/case_file.md";
  std::stringstream text;
  text << in.rdbuf();
  const std::string table = LayerSettingsTable();
  EXPECT_NE(text.str().find(table), std::string::npos)
      << "docs/case_file.md, \"layers\", must hold the catalogue's table "
         "(core/include/core/layer_settings.h) as it is:\n"
      << table;
}

}  // namespace
}  // namespace rotortrim::core
