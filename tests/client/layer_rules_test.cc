// Every rule of the layer settings catalogue, broken once in a case file and
// once on the wire: the parser names FILE:LINE and the case-file key, the
// converter the wire field, and both give the same rule.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/case_file.h"
#include "core/layer_settings.h"
#include "core/model_catalogue.h"
#include "proto/convert/case_convert.h"
#include "proto/convert/layer_fields.h"

namespace rotortrim {
namespace {

using ::testing::HasSubstr;

constexpr const char* kFile = "cases/rules.yaml";

// A valid case; its single layer, on line 13, is `{model: M, ...}`.
std::string CaseWithLayer(const std::string& layer) {
  return "name: rules\n"                                                        // 1
         "flight: {advance_ratio: 0.3}\n"                                       // 2
         "rotors:\n"                                                            // 3
         "  - {name: main, blades: 2, radius: 1.143, root_cutout: 0.2,\n"       // 4
         "     chord: 0.1905, twist: 0.0, airfoil: naca0012,\n"                 // 5
         "     tip_mach: 0.439, rotation: ccw, hub: [0, 0, 0], flap: rigid}\n"  // 6
         "controls:\n"                                                          // 7
         "  main.theta0:  {init: 9.0}\n"                                        // 8
         "  main.theta1c: {init: 0.0}\n"                                        // 9
         "  main.theta1s: {init: 0.0}\n"                                        // 10
         "targets: {CFY: 0.0065, CMX: 0.0, CMZ: 0.0}\n"                         // 11
         "layers:\n"                                                            // 12
         "  - " +
         layer + "\n";  // 13
}

// The layer of model `m` with one more entry `extra` ("key: value").
std::string Layer(core::Model m, const std::string& extra) {
  std::string out = absl::StrCat("{model: ", std::string(core::ModelName(m)));
  if (m == core::Model::kExternal) out += ", solver: cfd";
  if (!extra.empty()) out += ", " + extra;
  return out + "}";
}

// A model that takes `s`.
core::Model ModelTaking(const core::LayerSetting& s) {
  for (const core::ModelInfo& m : core::kModels) {
    if (s.Takes(m.model)) return m.model;
  }
  return core::Model::kActuator;
}

std::string Text(double v) {
  return v == std::floor(v) && std::fabs(v) < 1e15 ? absl::StrCat(static_cast<long long>(v))
                                                   : absl::StrCat(v);
}

// The wire request of a valid layer of model `m`, from the case file.
v1::TrimRequest ValidRequest(core::Model m) {
  absl::StatusOr<v1::TrimRequest> r = client::ParseCaseText(CaseWithLayer(Layer(m, "")), kFile);
  EXPECT_TRUE(r.ok()) << r.status();
  return r.ok() ? *r : v1::TrimRequest{};
}

std::string ParseError(const std::string& layer) {
  absl::StatusOr<v1::TrimRequest> r = client::ParseCaseText(CaseWithLayer(layer), kFile);
  return r.ok() ? "accepted" : std::string(r.status().message());
}

std::string WireError(v1::TrimRequest request) {
  absl::StatusOr<convert::ValidatedRequest> v = convert::ValidateRequest(request);
  return v.ok() ? "accepted" : std::string(v.status().message());
}

// Values that break `s`'s own rule (none for bool and special settings).
std::vector<core::SettingValue> BadValues(const core::LayerSetting& s) {
  std::vector<core::SettingValue> out;
  core::SettingValue v;
  if (s.kind == core::SettingKind::kNumber || s.kind == core::SettingKind::kInteger) {
    if (std::isfinite(s.lo)) {
      // Below the bound, and not 0 (0 on the wire is "not given").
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

std::string Yaml(const core::LayerSetting& s, const core::SettingValue& v) {
  return absl::StrCat(std::string(s.key), ": ",
                      s.kind == core::SettingKind::kChoice ? v.text : Text(v.number));
}

TEST(LayerRules, EveryValueRuleNamesFileLineKeyAndTheSameRuleOnTheWire) {
  int checked = 0;
  for (const core::LayerSetting* s : core::kLayerSettings) {
    const core::Model m = ModelTaking(*s);
    for (const core::SettingValue& v : BadValues(*s)) {
      const std::optional<std::string> rule = core::ValueViolation(*s, v);
      ASSERT_TRUE(rule) << s->field;
      if (s->InCaseFiles()) {
        EXPECT_EQ(ParseError(Layer(m, Yaml(*s, v))),
                  absl::StrCat(kFile, ":13: layers[0].", std::string(s->key), ": ", *rule));
      }
      v1::TrimRequest request = ValidRequest(m);
      std::string wire_rule = *rule;
      if (s == &core::kInflow) {  // an enum: a number no choice names
        request.mutable_layers(0)->set_inflow(static_cast<v1::InflowModel>(9));
        core::SettingValue nine;
        nine.text = "9";
        wire_rule = core::ValueViolation(*s, nine).value_or("");
      } else {
        convert::SetLayerSetting(request.mutable_layers(0), *s, v);
      }
      EXPECT_EQ(WireError(request),
                absl::StrCat("layers[0].", std::string(s->field), ": ", wire_rule));
      ++checked;
    }
  }
  std::printf("%d broken value rules\n", checked);
  EXPECT_GE(checked, 25);  // every numeric bound and choice of the catalogue
}

TEST(LayerRules, EverySettingOnAModelThatDoesNotTakeItIsRefusedAtItsKey) {
  int checked = 0;
  for (const core::LayerSetting* s : core::kLayerSettings) {
    for (const core::ModelInfo& info : core::kModels) {
      if (s->Takes(info.model)) continue;
      const std::string rule = core::NotForModelMessage(*s, info.model);
      if (s->InCaseFiles()) {
        // A value of the right type, so that only the model is wrong.
        std::string value = "1";
        if (s->kind == core::SettingKind::kChoice) value = std::string(s->DefaultChoice());
        if (s->kind == core::SettingKind::kBool) value = "true";
        if (s == &core::kSolver) value = "cfd";
        if (s == &core::kSolverSettings) value = "{grid: fine}";
        EXPECT_EQ(ParseError(Layer(info.model, absl::StrCat(std::string(s->key), ": ", value))),
                  absl::StrCat(kFile, ":13: layers[0].", std::string(s->key), ": ", rule));
      }
      if (s->kind != core::SettingKind::kSpecial) {
        v1::TrimRequest request = ValidRequest(info.model);
        core::SettingValue v;
        v.number = std::isfinite(s->lo) && s->lo > 0 ? s->lo : 1;
        v.boolean = !(s->kind == core::SettingKind::kBool && s->wire_negated);
        v.text = s->choices.empty() ? "" : std::string(s->choices.back());
        convert::SetLayerSetting(request.mutable_layers(0), *s, v);
        EXPECT_EQ(WireError(request),
                  absl::StrCat("layers[0].", std::string(s->field), ": ", rule));
      }
      ++checked;
    }
  }
  std::printf("%d settings on a model that does not take them\n", checked);
  EXPECT_GE(checked, 40);
}

TEST(LayerRules, RulesBetweenSettingsNameFileLineAndKey) {
  struct Case {
    std::string layer, expected;
  };
  const std::string at = std::string(kFile) + ":13: layers[0].";
  const std::vector<Case> cases = {
      {"{model: actuator, jacobian: lower-layer}",
       at + "jacobian: lower-layer needs a previous layer (this is the first layer)"},
      {"{model: actuator, first_jacobian: fd}",
       at + "first_jacobian: only with jacobian: broyden (the other policies measure no first "
            "Jacobian this way)"},
      {"{model: actuator, inflow: bemt, tip_loss: prandtl}",
       at + "tip_loss: prandtl is for uniform, linear and pitt-peters inflow (bemt already "
            "applies Prandtl's loss in every annulus)"},
      {"{model: actuator, radial: 1000, azimuthal: 20000}",
       at + "azimuthal: radial x azimuthal = 20000000 elements is more than 10000000"},
      {"{model: actuator, radial: 200000}",
       at + "radial: radial x azimuthal = 14400000 elements is more than 10000000"},
  };
  for (const Case& c : cases) EXPECT_EQ(ParseError(c.layer), c.expected) << c.layer;
  // The same rules on the wire.
  v1::TrimRequest r = ValidRequest(core::Model::kActuator);
  r.mutable_layers(0)->set_inflow(v1::INFLOW_MODEL_BEMT);
  r.mutable_layers(0)->set_tip_loss("prandtl");
  EXPECT_THAT(WireError(r), HasSubstr("layers[0].tip_loss: prandtl is for uniform"));
  r = ValidRequest(core::Model::kActuator);
  r.mutable_layers(0)->set_jacobian("lower-layer");
  EXPECT_THAT(WireError(r), HasSubstr("layers[0].jacobian: lower-layer needs a previous layer"));
}

TEST(LayerRules, TheParsedRequestHoldsEveryModelSettingAndOnlyTheGivenNewtonOnes) {
  const v1::TrimRequest r = ValidRequest(core::Model::kUnsteady);
  const v1::Layer& l = r.layers(0);
  EXPECT_EQ(l.unsteady().dpsi_deg(), core::kDpsi.default_value);
  EXPECT_EQ(l.unsteady().span_panels(), core::kSpanPanels.default_value);
  EXPECT_EQ(l.unsteady().core(), "vatistas");
  EXPECT_EQ(l.max_iterations(), 0);  // not given: the catalogue's default applies
  // What trimd stores is what trimctl sent.
  EXPECT_EQ(convert::WithModelDefaults(r).SerializeAsString(), r.SerializeAsString());
}

// An external layer's settings naming a built-in model (trim-eval): texts
// typed and checked by the same catalogue.
TEST(LayerFromTexts, ReadsALayerFromSettingTextsWithTheCataloguesRules) {
  absl::StatusOr<v1::Layer> l =
      convert::LayerFromTexts({{"model", "actuator"}, {"inflow", "linear"}, {"radial", "24"}});
  ASSERT_TRUE(l.ok()) << l.status();
  EXPECT_EQ(l->model(), "actuator");
  EXPECT_EQ(l->inflow(), v1::INFLOW_MODEL_LINEAR);
  EXPECT_EQ(l->radial(), 24);
  EXPECT_EQ(l->azimuthal(), 72);  // the catalogue's default, written out
  l = convert::LayerFromTexts({{"model", "unsteady"}, {"dpsi", "15"}, {"histories", "yes"}});
  ASSERT_TRUE(l.ok()) << l.status();
  EXPECT_DOUBLE_EQ(l->unsteady().dpsi_deg(), 15);
  EXPECT_TRUE(l->unsteady().histories());
  const std::vector<std::pair<std::map<std::string, std::string>, std::string>> bad = {
      {{{"model", "actuator"}, {"radial", "many"}}, "radial: expected an integer, got 'many'"},
      {{{"model", "actuator"}, {"radial", "0x10"}}, "radial: expected an integer, got '0x10'"},
      {{{"model", "actuator"}, {"dpsi", "10"}},
       "dpsi: not a setting of the actuator model (a setting of: unsteady)"},
      {{{"model", "unsteady"}, {"dpsi", "60"}}, "dpsi: must be in (0, 45] degrees, got 60"},
      {{{"model", "unsteady"}, {"dpsi", ".nan"}}, "dpsi: must be finite, got '.nan'"},
      {{{"model", "unsteady"}, {"core", "rankine"}},
       "core: unknown core model 'rankine' (known: vatistas, lamb_oseen)"},
      {{{"model", "actuator"}, {"inflow", "bemt"}, {"tip_loss", "prandtl"}},
       "tip_loss: prandtl is for uniform, linear and pitt-peters inflow (bemt already applies "
       "Prandtl's loss in every annulus)"},
      {{{"model", "actuator"}, {"radials", "4"}}, "radials: unknown key"},
      {{{"model", "vortex"}},
       "model: unknown model 'vortex' (known: actuator, unsteady, external, analytic)"},
      {{{"radial", "4"}}, "model: missing required key"},
  };
  for (const auto& [texts, message] : bad) {
    l = convert::LayerFromTexts(texts);
    ASSERT_FALSE(l.ok()) << message;
    EXPECT_EQ(l.status().message(), message);
  }
}

}  // namespace
}  // namespace rotortrim
