#include "server/trim/trim_runner.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace rotortrim::trim {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// A smooth, nonlinear stand-in for a rotor model: rotor r's loads from its
// four slots (shaft, theta0, theta1c, theta1s), scaled by `gain` (so that
// two layers can have different models) and by a per-rotor factor (so that
// rotors differ).
Loads6 RotorModel(int r, const double* u, double gain) {
  const double k = gain * (1.0 + 0.25 * r);
  const double shaft = u[kShaft], t0 = u[kTheta0], t1c = u[kTheta1c], t1s = u[kTheta1s];
  Loads6 l{};
  l[kCFX] = k * 0.002 * t1s;
  l[kCFY] = k * 0.06 * (t0 + 0.5 * t0 * t0) * std::cos(shaft);
  l[kCFZ] = -k * 0.06 * t0 * std::sin(shaft);
  l[kCMX] = k * 0.01 * (t1c + 0.1 * t0);
  l[kCMY] = k * 0.002 * t0 * t0;
  l[kCMZ] = k * 0.01 * (t1s + 0.05 * t0 * t0);
  return l;
}

struct Call {
  int layer = 0;
  int iteration = 0;
  PointRequest request;
};

// Evaluates batches with RotorModel (gain per layer) and records every point.
struct Model {
  int rotors = 1;
  std::vector<double> gains = {1.0, 1.0, 1.0};
  bool with_rotor_loads = true;
  std::vector<Call> calls;

  LayerEvaluator Evaluator() {
    return
        [this](int layer, int iteration,
               const std::vector<PointRequest>& batch) -> absl::StatusOr<std::vector<PointLoads>> {
          std::vector<PointLoads> out;
          for (const PointRequest& p : batch) {
            calls.push_back({layer, iteration, p});
            if (p.slots_rad.size() != static_cast<size_t>(rotors * kVarsPerRotor)) {
              return absl::InternalError("wrong slot vector size");
            }
            PointLoads pl;
            for (int r = 0; r < rotors; ++r) {
              const Loads6 l = RotorModel(r, &p.slots_rad[r * kVarsPerRotor], gains[layer]);
              for (int i = 0; i < 6; ++i) pl.total[i] += l[i];
              if (with_rotor_loads) pl.rotors.push_back(l);
            }
            out.push_back(std::move(pl));
          }
          return out;
        };
  }
};

ControlDef Plain(int rotor, ControlVar var, double init, bool frozen,
                 const std::vector<std::string>& names) {
  return ControlDef{absl::StrCat(names[rotor], ".", kControlVarNames[var]),
                    {ControlSlot{rotor, var}},
                    init,
                    frozen};
}

LayerSpec Layer(const std::string& model) {
  LayerSpec l;
  l.model = model;
  l.max_iterations = 30;
  return l;
}

TargetDef Target(LoadIndex load, double value, int rotor = -1) {
  return TargetDef{load, rotor, value, load < 3 ? 1e-9 : 1e-10};
}

TEST(SlotsFromControls, EachControlFillsEverySlotItDrives) {
  TrimSpec spec;
  spec.rotor_names = {"upper", "lower"};
  spec.controls.push_back({"shaft", {{0, kShaft}, {1, kShaft}}, 0.1, false});
  spec.controls.push_back(Plain(1, kTheta1s, 0.2, true, spec.rotor_names));
  const std::vector<double> slots = SlotsFromControls(spec, {0.3, -0.4});
  EXPECT_THAT(slots, ElementsAre(0.3, 0, 0, 0,  // upper: shaft linked, rest not driven
                                 0.3, 0, 0, -0.4));
  EXPECT_THAT(InitialControls(spec), ElementsAre(0.1, 0.2));
  EXPECT_EQ(TargetName(spec, Target(kCMY, 0, 1)), "lower.CMY");
  EXPECT_EQ(TargetName(spec, Target(kCFY, 0)), "CFY");
}

TEST(RunTrim, LinkedControlMovesBothSlotsEqually) {
  TrimSpec spec;
  spec.rotor_names = {"upper", "lower"};
  // Collective and lateral cyclic linked across the rotors; shafts frozen.
  spec.controls.push_back({"theta0", {{0, kTheta0}, {1, kTheta0}}, 0.05, false});
  spec.controls.push_back({"theta1c", {{0, kTheta1c}, {1, kTheta1c}}, 0.0, false});
  spec.controls.push_back(Plain(0, kShaft, 0.0, true, spec.rotor_names));
  spec.controls.push_back(Plain(1, kShaft, 0.0, true, spec.rotor_names));
  spec.targets = {Target(kCFY, 0.02), Target(kCMX, 0.001)};
  spec.layers = {Layer("analytic")};
  Model model;
  model.rotors = 2;
  absl::StatusOr<TrimSummary> s = RunTrim(spec, model.Evaluator());
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_TRUE(s->converged) << s->message;
  EXPECT_NEAR(s->loads[kCFY], 0.02, 1e-9);
  EXPECT_NEAR(s->loads[kCMX], 0.001, 1e-10);

  // One free variable per link: base + 2 perturbations per Jacobian.
  ASSERT_FALSE(model.calls.empty());
  bool saw_theta0_perturbation = false;
  for (const Call& c : model.calls) {
    const std::vector<double>& slots = c.request.slots_rad;
    ASSERT_EQ(slots.size(), 8u);
    ASSERT_EQ(c.request.controls_rad.size(), 4u);
    EXPECT_EQ(slots[0 * 4 + kTheta0], c.request.controls_rad[0]);
    EXPECT_EQ(slots[1 * 4 + kTheta0], c.request.controls_rad[0]);
    EXPECT_EQ(slots[0 * 4 + kTheta1c], c.request.controls_rad[1]);
    EXPECT_EQ(slots[1 * 4 + kTheta1c], c.request.controls_rad[1]);
    EXPECT_LE(c.request.point, 2);
    if (c.request.point == 1) saw_theta0_perturbation = true;
  }
  EXPECT_TRUE(saw_theta0_perturbation);
  // A perturbation of the link moves both slots by the Jacobian step.
  for (size_t i = 0; i + 1 < model.calls.size(); ++i) {
    const Call& base = model.calls[i];
    const Call& pert = model.calls[i + 1];
    if (base.request.point != 0 || pert.request.point != 1) continue;
    const double h = spec.layers[0].jacobian_step_rad;
    EXPECT_NEAR(pert.request.slots_rad[kTheta0] - base.request.slots_rad[kTheta0], h, 1e-15);
    EXPECT_NEAR(pert.request.slots_rad[4 + kTheta0] - base.request.slots_rad[4 + kTheta0], h,
                1e-15);
    EXPECT_EQ(pert.request.slots_rad[kTheta1c], base.request.slots_rad[kTheta1c]);
  }
  ASSERT_EQ(s->slots_rad.size(), 8u);
  EXPECT_EQ(s->slots_rad[kTheta0], s->slots_rad[4 + kTheta0]);
  EXPECT_EQ(s->slots_rad[kTheta0], s->controls_rad[0]);
  ASSERT_EQ(s->rotor_loads.size(), 2u);
  // The rotors differ, so equal slots give different per-rotor loads.
  EXPECT_GT(std::abs(s->rotor_loads[0][kCFY] - s->rotor_loads[1][kCFY]), 1e-4);
}

TEST(RunTrim, PerRotorTargetIsMetOnThatRotor) {
  TrimSpec spec;
  spec.rotor_names = {"upper", "lower"};
  spec.controls.push_back(Plain(0, kTheta0, 0.05, false, spec.rotor_names));
  spec.controls.push_back(Plain(1, kTheta0, 0.05, false, spec.rotor_names));
  // Total thrust 0.02, of which the lower rotor carries 0.005.
  spec.targets = {Target(kCFY, 0.02), Target(kCFY, 0.005, 1)};
  spec.layers = {Layer("analytic")};
  Model model;
  model.rotors = 2;
  std::vector<IterationEvent> events;
  TrimCallbacks cb;
  cb.on_iteration = [&](const IterationEvent& e) { events.push_back(e); };
  absl::StatusOr<TrimSummary> s = RunTrim(spec, model.Evaluator(), cb);
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_TRUE(s->converged) << s->message;
  ASSERT_EQ(s->rotor_loads.size(), 2u);
  EXPECT_NEAR(s->rotor_loads[1][kCFY], 0.005, 1e-9);
  EXPECT_NEAR(s->rotor_loads[0][kCFY], 0.015, 2e-9);
  EXPECT_NEAR(s->loads[kCFY], 0.02, 1e-9);
  EXPECT_NEAR(s->residuals[1], 0.005 - s->rotor_loads[1][kCFY], 1e-15);
  // The rotors end at different collectives (3:1 thrust split).
  EXPECT_GT(s->controls_rad[0], 2 * s->controls_rad[1]);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().rotor_loads.size(), 2u);
  EXPECT_EQ(events.back().rotor_loads[1][kCFY], s->rotor_loads[1][kCFY]);
}

TEST(RunTrim, PerRotorTargetWithoutRotorLoadsFailsTheEvaluation) {
  TrimSpec spec;
  spec.rotor_names = {"upper", "lower"};
  spec.controls.push_back(Plain(0, kTheta0, 0.05, false, spec.rotor_names));
  spec.targets = {Target(kCFY, 0.005, 1)};
  spec.layers = {Layer("analytic")};
  Model model;
  model.rotors = 2;
  model.with_rotor_loads = false;
  absl::StatusOr<TrimSummary> s = RunTrim(spec, model.Evaluator());
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_FALSE(s->converged);
  EXPECT_EQ(s->termination, Termination::kEvaluationFailed);
  EXPECT_THAT(s->message, HasSubstr("loads of 0 rotors for 2 rotors (a target names a rotor)"));
}

TEST(RunTrim, FrozenAndUndrivenSlotsStayFixed) {
  TrimSpec spec;
  spec.rotor_names = {"upper", "lower"};
  spec.controls.push_back(Plain(0, kShaft, 0.1, true, spec.rotor_names));
  spec.controls.push_back(Plain(0, kTheta0, 0.05, false, spec.rotor_names));
  spec.controls.push_back(Plain(0, kTheta1c, 0.0, false, spec.rotor_names));
  spec.controls.push_back(Plain(0, kTheta1s, -0.02, true, spec.rotor_names));
  // A frozen link; lower.theta1c and lower.theta1s are driven by nothing.
  spec.controls.push_back({"lower_pitch", {{1, kShaft}, {1, kTheta0}}, 0.07, true});
  spec.targets = {Target(kCFY, 0.015), Target(kCMX, 0.0)};
  spec.layers = {Layer("analytic")};
  Model model;
  model.rotors = 2;
  absl::StatusOr<TrimSummary> s = RunTrim(spec, model.Evaluator());
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_TRUE(s->converged) << s->message;
  ASSERT_GT(model.calls.size(), 3u);
  for (const Call& c : model.calls) {
    const std::vector<double>& u = c.request.slots_rad;
    EXPECT_EQ(u[kShaft], 0.1);
    EXPECT_EQ(u[kTheta1s], -0.02);
    EXPECT_EQ(u[4 + kShaft], 0.07);
    EXPECT_EQ(u[4 + kTheta0], 0.07);
    EXPECT_EQ(u[4 + kTheta1c], 0.0);
    EXPECT_EQ(u[4 + kTheta1s], 0.0);
    EXPECT_EQ(c.request.controls_rad[0], 0.1);
    EXPECT_EQ(c.request.controls_rad[3], -0.02);
    EXPECT_EQ(c.request.controls_rad[4], 0.07);
  }
  EXPECT_THAT(s->slots_rad, ElementsAre(0.1, s->controls_rad[1], s->controls_rad[2], -0.02, 0.07,
                                        0.07, 0.0, 0.0));
  EXPECT_NEAR(s->loads[kCFY], 0.015, 1e-9);
}

// One rotor, theta0 / theta1c / theta1s free, CFY / CMX / CMZ targeted, two
// layers "coarse" and "fine".
TrimSpec ThreeControlSpec() {
  TrimSpec spec;
  spec.rotor_names = {"main"};
  spec.controls.push_back(Plain(0, kTheta0, 0.05, false, spec.rotor_names));
  spec.controls.push_back(Plain(0, kTheta1c, 0.0, false, spec.rotor_names));
  spec.controls.push_back(Plain(0, kTheta1s, 0.0, false, spec.rotor_names));
  spec.targets = {Target(kCFY, 0.01), Target(kCMX, 0.0), Target(kCMZ, 0.0)};
  spec.layers = {Layer("coarse"), Layer("fine")};
  return spec;
}

TEST(RunTrim, LayersRunInOrderEachStartingFromThePreviousAnswer) {
  TrimSpec spec = ThreeControlSpec();
  Model model;
  model.gains = {1.0, 1.2};  // the second layer's model gives 20 % more load
  std::vector<int> layers_done;
  TrimCallbacks cb;
  cb.on_layer = [&](int layer, const LayerOutcome& lo) {
    layers_done.push_back(layer);
    EXPECT_EQ(lo.model, layer == 0 ? "coarse" : "fine");
  };
  absl::StatusOr<TrimSummary> s = RunTrim(spec, model.Evaluator(), cb);
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_TRUE(s->converged) << s->message;
  EXPECT_THAT(layers_done, ElementsAre(0, 1));
  ASSERT_EQ(s->layers.size(), 2u);
  EXPECT_TRUE(s->layers[0].newton.converged());
  EXPECT_TRUE(s->layers[1].newton.converged());
  EXPECT_EQ(s->evaluations, s->layers[0].newton.evaluations + s->layers[1].newton.evaluations);

  // Calls are grouped by layer, in order.
  size_t first_fine = model.calls.size();
  for (size_t i = 0; i < model.calls.size(); ++i) {
    if (model.calls[i].layer == 1 && first_fine == model.calls.size()) first_fine = i;
    if (i > 0) {
      EXPECT_GE(model.calls[i].layer, model.calls[i - 1].layer);
    }
  }
  ASSERT_LT(first_fine, model.calls.size());
  EXPECT_EQ(model.calls.front().request.controls_rad[0], 0.05);
  // Layer 2 starts from layer 1's converged controls.
  const Eigen::VectorXd& x1 = s->layers[0].newton.x;
  const PointRequest& start = model.calls[first_fine].request;
  EXPECT_EQ(start.point, 0);
  EXPECT_EQ(start.controls_rad[0], x1[0]);
  EXPECT_EQ(start.controls_rad[1], x1[1]);
  EXPECT_EQ(start.controls_rad[2], x1[2]);
  // ... and moves on to its own answer: a smaller collective for the stronger model.
  EXPECT_LT(s->controls_rad[0], x1[0] - 1e-4);
  EXPECT_NEAR(s->loads[kCFY], 0.01, 1e-9);
}

TEST(RunTrim, AFailedLayerEndsTheTrim) {
  TrimSpec spec;
  spec.rotor_names = {"main"};
  spec.controls.push_back(Plain(0, kTheta1c, 0.0, false, spec.rotor_names));
  spec.targets = {Target(kCFX, 0.01)};  // theta1c cannot change CFX: singular
  spec.layers = {Layer("coarse"), Layer("fine")};
  Model model;
  absl::StatusOr<TrimSummary> s = RunTrim(spec, model.Evaluator());
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_FALSE(s->converged);
  EXPECT_EQ(s->termination, Termination::kSingularJacobian);
  EXPECT_EQ(s->layers.size(), 1u);
  for (const Call& c : model.calls) EXPECT_EQ(c.layer, 0);
  EXPECT_THAT(s->message, HasSubstr("layer 1 (coarse)"));
}

TEST(ValidateTrimSpec, NamesTheBadField) {
  auto base = [] {
    TrimSpec spec;
    spec.rotor_names = {"upper", "lower"};
    spec.controls.push_back({"shaft", {{0, kShaft}, {1, kShaft}}, 0.0, false});
    spec.controls.push_back(Plain(0, kTheta0, 0.1, false, spec.rotor_names));
    spec.targets = {Target(kCFY, 0.01)};
    spec.layers = {Layer("analytic")};
    return spec;
  };
  EXPECT_TRUE(ValidateTrimSpec(base()).ok());
  struct Case {
    TrimSpec spec;
    std::string message;
  };
  std::vector<Case> cases;
  {
    TrimSpec s = base();
    s.controls.push_back(Plain(1, kShaft, 0.0, true, s.rotor_names));
    cases.push_back({s,
                     "controls[2].slots[0]: lower.shaft is already driven by control 'shaft' "
                     "(controls[0])"});
  }
  {
    TrimSpec s = base();
    s.controls[0].slots.push_back({2, kTheta0});
    cases.push_back({s, "controls[0].slots[2]: rotor 2 out of range [0, 2)"});
  }
  {
    TrimSpec s = base();
    s.controls[1].slots.clear();
    cases.push_back({s, "controls[1].slots: control 'upper.theta0' drives no slot"});
  }
  {
    TrimSpec s = base();
    s.targets.push_back(Target(kCMY, 0.0, 2));
    cases.push_back({s, "targets[1].rotor: 2 out of range [-1, 2) (-1: total)"});
  }
  {
    TrimSpec s = base();
    s.controls[0].frozen = s.controls[1].frozen = true;
    cases.push_back({s, "controls: no free control"});
  }
  {
    TrimSpec s = base();
    s.rotor_names.clear();
    cases.push_back({s, "rotor_names: at least one rotor"});
  }
  {
    TrimSpec s = base();
    s.layers.clear();
    cases.push_back({s, "layers: at least one layer needed"});
  }
  {
    TrimSpec s = base();
    s.layers[0].jacobian = LayerJacobian::kLowerLayer;
    cases.push_back(
        {s, "layers[0].jacobian: lower-layer needs a previous layer (this is the first)"});
  }
  {
    TrimSpec s = base();
    s.layers.push_back(Layer("analytic"));
    s.layers[1].tolerances = {1e-6, 1e-6};
    cases.push_back({s, "layers[1].tolerances: 2 entries, expected 1 (one per target)"});
  }
  {
    TrimSpec s = base();
    s.layers[0].tolerances = {0.0};
    cases.push_back({s, "layers[0].tolerances[0] must be finite and > 0 (got 0)"});
  }
  for (const Case& c : cases) {
    const absl::Status st = ValidateTrimSpec(c.spec);
    EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument) << c.message;
    EXPECT_EQ(st.message(), c.message);
    Model model;
    model.rotors = 2;
    EXPECT_EQ(RunTrim(c.spec, model.Evaluator()).status(), st);
    EXPECT_TRUE(model.calls.empty());
  }
}

int LayerCalls(const Model& m, int layer) {
  int n = 0;
  for (const Call& c : m.calls) n += c.layer == layer ? 1 : 0;
  return n;
}

// ThreeControlSpec with layer 2's policy `policy`, on a model whose second
// layer gives 20 % more load.
absl::StatusOr<TrimSummary> RunTwoLayers(LayerJacobian policy, Model* model,
                                         TrimSpec* spec_out = nullptr) {
  TrimSpec spec = ThreeControlSpec();
  spec.layers[1].jacobian = policy;
  model->gains = {1.0, 1.2};
  if (spec_out != nullptr) *spec_out = spec;
  return RunTrim(spec, model->Evaluator());
}

TEST(RunTrim, LowerLayerJacobianStartsTheSecondLayerWithoutPerturbations) {
  Model model;
  absl::StatusOr<TrimSummary> s = RunTwoLayers(LayerJacobian::kLowerLayer, &model);
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_TRUE(s->converged) << s->message;
  EXPECT_NEAR(s->loads[kCFY], 0.01, 1e-9);
  ASSERT_EQ(s->layers.size(), 2u);
  EXPECT_EQ(s->layers[1].jacobian, LayerJacobian::kLowerLayer);
  const NewtonSummary& l2 = s->layers[1].newton;
  EXPECT_EQ(l2.history[0].jacobian_source, JacobianSource::kInitial);
  // Every second-layer point is a base point: no perturbation was needed.
  for (const Call& c : model.calls) {
    if (c.layer == 1) {
      EXPECT_EQ(c.request.point, 0);
    }
  }
  EXPECT_EQ(l2.jacobian_evaluations, 0);
  EXPECT_EQ(LayerCalls(model, 1), l2.evaluations);

  // Against finite differences in the second layer.
  Model fd;
  absl::StatusOr<TrimSummary> f = RunTwoLayers(LayerJacobian::kFiniteDifference, &fd);
  ASSERT_TRUE(f.ok() && f->converged);
  EXPECT_LT(l2.evaluations, f->layers[1].newton.evaluations);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s->controls_rad[i], f->controls_rad[i], 1e-6);
}

TEST(RunTrim, BroydenLayerMeasuresItsJacobianOnce) {
  Model model;
  absl::StatusOr<TrimSummary> s = RunTwoLayers(LayerJacobian::kBroyden, &model);
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_TRUE(s->converged) << s->message;
  const NewtonSummary& l2 = s->layers[1].newton;
  EXPECT_EQ(l2.jacobian_evaluations, 3);
  // After a lower layer, on the staircase to the step layer 1's Jacobian
  // predicts; without path_simplex by forward differences around the start.
  EXPECT_EQ(l2.history[0].jacobian_source, JacobianSource::kPathSimplex);
  TrimSpec spec;
  Model fd_model;
  ASSERT_TRUE(RunTwoLayers(LayerJacobian::kBroyden, &fd_model, &spec).ok());
  spec.layers[1].path_simplex = false;
  Model again;
  again.gains = {1.0, 1.2};  // as RunTwoLayers sets them
  absl::StatusOr<TrimSummary> fd = RunTrim(spec, again.Evaluator());
  ASSERT_TRUE(fd.ok() && fd->converged);
  EXPECT_EQ(fd->layers[1].newton.jacobian_evaluations, 3);
  EXPECT_EQ(fd->layers[1].newton.history[0].jacobian_source, JacobianSource::kFiniteDifference);
}

TEST(RunTrim, AWarmStartShiftsTheLayerStartAndGivesItsFirstJacobian) {
  // A cold two-layer trim, then the same warmed with the cold one's layer
  // shift and last layer-2 Jacobian: layer 2 starts at its answer and
  // measures nothing.
  TrimSpec spec;
  Model cold;
  absl::StatusOr<TrimSummary> c = RunTwoLayers(LayerJacobian::kBroyden, &cold, &spec);
  ASSERT_TRUE(c.ok() && c->converged);
  const Eigen::VectorXd shift = c->layers[1].newton.x - c->layers[0].newton.x;
  const Eigen::MatrixXd& j2 = c->layers[1].newton.jacobian;
  spec.layers[1].start_shift_rad.assign(shift.data(), shift.data() + shift.size());
  for (int r = 0; r < j2.rows(); ++r) {
    for (int k = 0; k < j2.cols(); ++k) spec.layers[1].initial_jacobian.push_back(j2(r, k));
  }
  Model warm;
  warm.gains = {1.0, 1.2};
  absl::StatusOr<TrimSummary> w = RunTrim(spec, warm.Evaluator());
  ASSERT_TRUE(w.ok()) << w.status();
  ASSERT_TRUE(w->converged) << w->message;
  const NewtonSummary& l2 = w->layers[1].newton;
  // The first layer-2 point is layer 1's answer plus the shift.
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(l2.history[0].x[k], w->layers[0].newton.x[k] + shift[k], 1e-15);
  }
  EXPECT_EQ(l2.jacobian_evaluations, 0);
  EXPECT_EQ(l2.history[0].jacobian_source, JacobianSource::kNone);  // converged at its start
  EXPECT_EQ(l2.evaluations, 1);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(w->controls_rad[k], c->controls_rad[k], 1e-6);
}

TEST(ValidateTrimSpec, WarmStartFieldsAreChecked) {
  struct Case {
    std::function<void(TrimSpec&)> edit;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](TrimSpec& s) {
         s.layers[0].start_shift_rad = {0, 0, 0};
       },
       "layers[0].start_shift: the first layer starts from the controls' initial values"},
      {[](TrimSpec& s) {
         s.layers[1].start_shift_rad = {0, 0};
       },
       "layers[1].start_shift: 2 entries, expected 3 (one per free control)"},
      {[](TrimSpec& s) {
         s.layers[1].start_shift_rad = {0, NAN, 0};
       },
       "layers[1].start_shift[1] must be finite"},
      {[](TrimSpec& s) { s.layers[1].initial_jacobian.assign(9, 1.0); },
       "layers[1].initial_jacobian: only with the broyden or lower-layer policy (not fd)"},
      {[](TrimSpec& s) {
         s.layers[1].jacobian = LayerJacobian::kBroyden;
         s.layers[1].initial_jacobian.assign(6, 1.0);
       },
       "layers[1].initial_jacobian: 6 entries, expected 9 (3 targets x 3 free controls)"},
      {[](TrimSpec& s) {
         s.layers[1].jacobian = LayerJacobian::kLowerLayer;
         s.layers[1].initial_jacobian.assign(9, INFINITY);
       },
       "layers[1].initial_jacobian[0] must be finite"},
  };
  for (const Case& c : cases) {
    TrimSpec s = ThreeControlSpec();
    c.edit(s);
    EXPECT_EQ(ValidateTrimSpec(s).message(), c.message);
  }
}

TEST(RunTrim, EachLayerUsesItsOwnTolerances) {
  TrimSpec spec = ThreeControlSpec();
  spec.layers[0].tolerances = {1e-4, 1e-4, 1e-4};  // coarse: loose
  Model model;
  model.gains = {1.0, 1.2};
  absl::StatusOr<TrimSummary> s = RunTrim(spec, model.Evaluator());
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_TRUE(s->converged);
  const NewtonSummary& l1 = s->layers[0].newton;
  EXPECT_LE(std::abs(l1.residual[0]), 1e-4);
  EXPECT_NEAR(s->loads[kCFY], 0.01, 1e-9);  // the second layer: the targets' own 1e-9
}

}  // namespace
}  // namespace rotortrim::trim
