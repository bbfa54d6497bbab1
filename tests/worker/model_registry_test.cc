// The worker's model registry: lookup by name, the messages for names it
// lacks, what the production and test registries hold, refused
// registrations, and Evaluate's dispatch through it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "core/model_catalogue.h"
#include "worker/evaluate.h"
#include "worker/models/builtin_models.h"
#include "worker/models/model.h"
#include "worker/testing/analytic_test_model.h"

namespace rotortrim::worker {
namespace {

using ::testing::ElementsAre;

// What trim-worker and trim-eval register.
std::unique_ptr<ModelRegistry> Production() {
  auto models = std::make_unique<ModelRegistry>();
  EXPECT_TRUE(RegisterBuiltinModels(*models).ok());
  return models;
}

TEST(ModelRegistry, FindsEachBuiltinModelByNameWithItsCatalogueRevision) {
  const auto models = Production();
  absl::StatusOr<const Model*> actuator = models->Find("actuator");
  ASSERT_TRUE(actuator.ok()) << actuator.status();
  EXPECT_EQ((*actuator)->id(), core::Model::kActuator);
  EXPECT_EQ((*actuator)->name(), "actuator");
  EXPECT_EQ((*actuator)->revision(), core::kActuatorModelRevision);
  absl::StatusOr<const Model*> unsteady = models->Find("unsteady");
  ASSERT_TRUE(unsteady.ok()) << unsteady.status();
  EXPECT_EQ((*unsteady)->id(), core::Model::kUnsteady);
  EXPECT_EQ((*unsteady)->name(), "unsteady");
  EXPECT_EQ((*unsteady)->revision(), core::kUnsteadyModelRevision);
}

TEST(ModelRegistry, AnUnknownNameGetsTheCataloguesMessage) {
  const auto models = Production();
  for (const std::string name : {"vortex", "", "Actuator", "external:cfd"}) {
    absl::StatusOr<const Model*> m = models->Find(name);
    ASSERT_FALSE(m.ok()) << name;
    EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_EQ(m.status().message(), "layer.model: " + core::UnknownModelMessage(name));
  }
}

TEST(ModelRegistry, ACataloguedModelItLacksIsNamedWithWhatItOffers) {
  const auto models = Production();
  absl::StatusOr<const Model*> analytic = models->Find("analytic");
  ASSERT_FALSE(analytic.ok());
  EXPECT_EQ(analytic.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(analytic.status().message(),
            "layer.model: model 'analytic' is not offered by this program (it offers: actuator, "
            "unsteady); test models: trim-worker-test, trim-eval-test");
  absl::StatusOr<const Model*> external = models->Find("external");
  ASSERT_FALSE(external.ok());
  EXPECT_EQ(external.status().message(),
            "layer.model: model 'external' is not offered by this program (it offers: actuator, "
            "unsteady)");
}

// The production workers offer exactly the catalogue's built-in models
// that are not test models; the test workers add those.
TEST(ModelRegistry, NamesAreTheCataloguesBuiltinModelsInItsOrder) {
  std::vector<std::string> production, all;
  for (const core::ModelInfo& info : core::kModels) {
    if (!info.builtin) continue;
    all.emplace_back(info.name);
    if (!info.test_only) production.emplace_back(info.name);
  }
  EXPECT_EQ(Production()->Names(), production);
  EXPECT_THAT(Production()->Names(), ElementsAre("actuator", "unsteady"));

  ModelRegistry test;
  // Registration order does not change the order of the names.
  ASSERT_TRUE(RegisterAnalyticTestModel(test).ok());
  ASSERT_TRUE(RegisterBuiltinModels(test).ok());
  EXPECT_EQ(test.Names(), all);
  absl::StatusOr<const Model*> analytic = test.Find("analytic");
  ASSERT_TRUE(analytic.ok()) << analytic.status();
  EXPECT_EQ((*analytic)->revision(), core::kAnalyticModelRevision);
}

TEST(ModelRegistry, ASecondRegistrationOfANameIsRefused) {
  auto models = Production();
  const absl::Status again = RegisterActuatorModel(*models);
  EXPECT_EQ(again.code(), absl::StatusCode::kAlreadyExists);
  EXPECT_EQ(again.message(), "model registry: model 'actuator' is registered already");
  EXPECT_EQ(RegisterBuiltinModels(*models).code(), absl::StatusCode::kAlreadyExists);
  EXPECT_THAT(models->Names(), ElementsAre("actuator", "unsteady"));
}

// A model that answers fixed loads, under a catalogue name of the test's
// choosing.
class FixedModel final : public Model {
 public:
  explicit FixedModel(core::Model id) : id_(id) {}
  core::Model id() const override { return id_; }
  absl::Status Evaluate(const ModelInput& in, v1::EvaluationResult* out) const override {
    out->mutable_loads()->set_cfy(0.125 * static_cast<double>(in.spec.rotors.size()));
    out->add_rotor_loads()->set_rotor(in.spec.rotors[0].name);
    return in.layer.analytic_test().error().empty()
               ? absl::OkStatus()
               : absl::InternalError(in.layer.analytic_test().error());
  }

 private:
  core::Model id_;
};

TEST(ModelRegistry, AnExternalSolverIsNotARegisteredModel) {
  ModelRegistry models;
  const absl::Status s = models.Register(std::make_unique<FixedModel>(core::Model::kExternal));
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(),
            "model registry: model 'external' is not a built-in model (workers run it as a "
            "command: trim-worker --external)");
  EXPECT_TRUE(models.Names().empty());
}

v1::Assignment OneRotor(const std::string& model) {
  v1::Assignment a;
  a.set_evaluation_id("job-00007");
  v1::Case* c = a.mutable_case_();
  c->mutable_flight()->set_advance_ratio(0.1);
  c->mutable_flight()->set_density_kg_m3(1.225);
  c->mutable_flight()->set_speed_of_sound_m_s(340.3);
  v1::Rotor* r = c->add_rotors();
  r->set_name("main");
  r->set_blades(2);
  r->set_radius_m(1.0);
  r->set_root_cutout(0.2);
  r->set_chord_m(0.08);
  r->mutable_airfoil()->mutable_linear()->set_lift_slope_per_rad(5.73);
  r->mutable_airfoil()->mutable_linear()->set_cd0(0.01);
  r->set_tip_mach(0.5);
  r->set_rotation(v1::ROTATION_CCW);
  for (int i = 0; i < 3; ++i) r->add_hub_m(0);
  r->set_flap(v1::FLAP_MODEL_RIGID);
  a.mutable_layer()->set_model(model);
  for (const char* v : {"shaft", "theta0", "theta1c", "theta1s"}) {
    v1::ControlValue* cv = a.add_controls();
    cv->set_name(std::string("main.") + v);
    cv->set_value_deg(0.0);
  }
  return a;
}

// Evaluate runs the model the layer names, whatever the registry holds
// under that name, and keeps the model's error as the result's.
TEST(ModelRegistry, EvaluateRunsTheModelRegisteredUnderTheLayersName) {
  ModelRegistry models;
  ASSERT_TRUE(models.Register(std::make_unique<FixedModel>(core::Model::kAnalytic)).ok());
  v1::EvaluationResult r = Evaluate(models, OneRotor("analytic"), aero::Partition{});
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r.evaluation_id(), "job-00007");
  EXPECT_EQ(r.loads().cfy(), 0.125);
  ASSERT_EQ(r.rotor_loads_size(), 1);
  EXPECT_EQ(r.rotor_loads(0).rotor(), "main");

  v1::Assignment failing = OneRotor("analytic");
  failing.mutable_layer()->mutable_analytic_test()->set_error("no answer");
  r = Evaluate(models, failing, aero::Partition{});
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error(), "no answer");

  r = Evaluate(models, OneRotor("actuator"), aero::Partition{});
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error(),
            "layer.model: model 'actuator' is not offered by this program (it offers: analytic)");
  r = Evaluate(*Production(), OneRotor("analytic"), aero::Partition{});
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error(),
            "layer.model: model 'analytic' is not offered by this program (it offers: actuator, "
            "unsteady); test models: trim-worker-test, trim-eval-test");
}

}  // namespace
}  // namespace rotortrim::worker
