// The shipped two-layer cases of the paper's 5.21 (cases/paper-5.21-two-layer.yaml),
// of its tilt rotor 5.31, its coaxial 5.32 and of the Caradonna & Tung hover rotor, trimmed end
// to end in process:
// the case-file parser, the request validation, trim::RunTrim and the worker's evaluation adapter
// (worker::Evaluate, the code a trim-worker rank runs), two points of a batch at a time. Checks the
// issue's claim that layer 2 converges in at most 2 Newton iterations after layer 1, and guards the
// layer-2 evaluation counts and controls recorded in docs/validation.md section 9.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <future>
#include <numbers>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/case_file.h"
#include "proto/convert/case_convert.h"
#include "server/trim/trim_runner.h"
#include "worker/evaluate.h"
#include "worker/models/builtin_models.h"

namespace rotortrim {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

struct Trimmed {
  trim::TrimSummary summary;
  std::vector<int> free;
};

// Trims the shipped case `file` (under cases/) with layer 2's Jacobian policy
// `jacobian` ("" as in the file).
Trimmed TrimShipped(const std::string& jacobian,
                    const std::string& file = "paper-5.21-two-layer.yaml") {
  absl::StatusOr<v1::TrimRequest> parsed =
      client::ParseCaseFile(std::string(ROTORTRIM_SOURCE_DIR) + "/cases/" + file);
  EXPECT_TRUE(parsed.ok()) << parsed.status();
  v1::TrimRequest request = *parsed;
  if (!jacobian.empty()) request.mutable_layers(1)->set_jacobian(jacobian == "fd" ? "" : jacobian);
  request = convert::WithModelDefaults(request);
  absl::StatusOr<convert::ValidatedRequest> valid = convert::ValidateRequest(request);
  EXPECT_TRUE(valid.ok()) << valid.status();

  worker::ModelRegistry models;  // trim-worker's
  EXPECT_TRUE(worker::RegisterBuiltinModels(models).ok());
  auto evaluate_point = [&](int layer, const trim::PointRequest& p) -> v1::EvaluationResult {
    v1::Assignment a;
    a.set_evaluation_id("test");
    *a.mutable_case_() = request.case_();
    *a.mutable_layer() = request.layers(layer);
    const char* vars[] = {"shaft", "theta0", "theta1c", "theta1s"};
    for (int r = 0; r < request.case_().rotors_size(); ++r) {
      for (int v = 0; v < trim::kVarsPerRotor; ++v) {
        v1::ControlValue* cv = a.add_controls();
        cv->set_name(absl::StrCat(request.case_().rotors(r).name(), ".", vars[v]));
        cv->set_value_deg(p.slots_rad[r * trim::kVarsPerRotor + v] * kRadToDeg);
      }
    }
    return worker::Evaluate(models, a, aero::Partition{});
  };
  trim::LayerEvaluator evaluate = [&](int layer, int, const std::vector<trim::PointRequest>& batch)
      -> absl::StatusOr<std::vector<trim::PointLoads>> {
    std::vector<v1::EvaluationResult> results(batch.size());
    for (size_t start = 0; start < batch.size(); start += 2) {
      std::vector<std::future<void>> running;
      for (size_t j = start; j < std::min(batch.size(), start + 2); ++j) {
        running.push_back(std::async(std::launch::async,
                                     [&, j] { results[j] = evaluate_point(layer, batch[j]); }));
      }
      for (auto& f : running) f.get();
    }
    std::vector<trim::PointLoads> out;
    for (const v1::EvaluationResult& r : results) {
      if (!r.ok()) return absl::InternalError(r.error());
      trim::PointLoads pl;
      pl.total = convert::LoadsFromProto(r.loads());
      out.push_back(pl);
    }
    return out;
  };
  absl::StatusOr<trim::TrimSummary> s = trim::RunTrim(valid->trim, evaluate);
  EXPECT_TRUE(s.ok()) << s.status();
  return {*s, trim::FreeControls(valid->trim)};
}

TEST(PaperTwoLayerCase, LayerTwoConvergesInTwoNewtonIterations) {
  const Trimmed fd = TrimShipped("fd");
  ASSERT_EQ(fd.summary.layers.size(), 2u);
  const trim::NewtonSummary& l1 = fd.summary.layers[0].newton;
  const trim::NewtonSummary& l2 = fd.summary.layers[1].newton;
  ASSERT_TRUE(fd.summary.converged) << fd.summary.message;
  std::printf("5.21 two-layer, fd: layer 2 %d iterations, %d evaluations; controls (deg)",
              l2.iterations, l2.evaluations);
  for (Eigen::Index i = 0; i < l2.x.size(); ++i) {
    std::printf(" %.3f (%+.3f)", l2.x[i] * kRadToDeg, (l2.x[i] - l1.x[i]) * kRadToDeg);
  }
  std::printf("\n");
  // The paper: 1-2 Newton iterations after layer 1. Measured: 2 (9 evaluations).
  EXPECT_LE(l2.iterations, 2);
  EXPECT_LE(l2.evaluations, 9);
  // Unsteady revision 5 (truncated 8-revolution wake, root/tip roll-up, the
  // panel core at the blade's own collocation points): theta0 9.034, theta1c
  // 1.058, theta1s -5.862 deg; the evaluations are deterministic, so the
  // answer is reproducible to far better than 0.01 deg.
  EXPECT_NEAR(l2.x[0] * kRadToDeg, 9.034, 0.01);
  EXPECT_NEAR(l2.x[1] * kRadToDeg, 1.058, 0.01);
  EXPECT_NEAR(l2.x[2] * kRadToDeg, -5.862, 0.01);
  // Layer 1 (static Pitt-Peters inflow with Prandtl's tip loss, lift and
  // momentum; radial-flow drag): 8.925, 1.228, -5.849 deg.
  EXPECT_NEAR(l1.x[0] * kRadToDeg, 8.925, 0.01);
  EXPECT_NEAR(l1.x[1] * kRadToDeg, 1.228, 0.01);
  EXPECT_NEAR(l1.x[2] * kRadToDeg, -5.849, 0.01);
}

// Trims the shipped 5.21 case with layer-2 policy `jacobian` and prints
// layer 2's counts.
Trimmed TrimAndReport(const std::string& jacobian) {
  Trimmed t = TrimShipped(jacobian);
  if (t.summary.layers.size() == 2) {
    const trim::NewtonSummary& l2 = t.summary.layers[1].newton;
    std::printf("5.21 two-layer, %s: layer 2 %d iterations, %d evaluations (%d FD)\n",
                jacobian.c_str(), l2.iterations, l2.evaluations, l2.jacobian_evaluations);
  }
  return t;
}

// broyden on 5.21 (N = 3): its first Jacobian lies on the staircase to the
// step layer 1's Jacobian predicts. The goal is N + 2 evaluations,
// one step landing inside the tolerances: measured 5 at unsteady revision 5
// (docs/validation.md 9.2 and 9.3).
TEST(PaperTwoLayerCase, BroydenSpendsNPlusTwoLayerTwoEvaluations) {
  const Trimmed b = TrimAndReport("broyden");
  ASSERT_TRUE(b.summary.converged) << b.summary.message;
  const trim::NewtonSummary& l2 = b.summary.layers[1].newton;
  EXPECT_EQ(l2.evaluations, 5);
  EXPECT_EQ(l2.iterations, 1);
  EXPECT_EQ(l2.jacobian_evaluations, 3);
  ASSERT_FALSE(l2.history.empty());
  EXPECT_EQ(l2.history[0].jacobian_source, trim::JacobianSource::kPathSimplex);
  EXPECT_NEAR(l2.x[0] * kRadToDeg, 9.037, 0.01);
  EXPECT_NEAR(l2.x[2] * kRadToDeg, -5.867, 0.01);
}

// Trims the shipped case `file` as it is (layer 2 broyden) and checks the
// count: N + `extra` layer-2 evaluations, N of them on the staircase, `extra`
// - 1 Newton steps (the goal is extra = 2, one step); and layer 2's answer,
// `expected_deg` per free control (to 0.01 deg).
void ExpectBroydenCount(const std::string& file, int extra,
                        const std::vector<double>& expected_deg) {
  const Trimmed t = TrimShipped("", file);
  ASSERT_TRUE(t.summary.converged) << t.summary.message;
  const trim::NewtonSummary& l2 = t.summary.layers[1].newton;
  const int n = static_cast<int>(expected_deg.size());
  EXPECT_EQ(t.summary.layers[1].jacobian, trim::LayerJacobian::kBroyden);
  EXPECT_EQ(l2.evaluations, n + extra);
  EXPECT_EQ(l2.iterations, extra - 1);
  EXPECT_EQ(l2.jacobian_evaluations, n);
  ASSERT_FALSE(l2.history.empty());
  EXPECT_EQ(l2.history[0].jacobian_source, trim::JacobianSource::kPathSimplex);
  ASSERT_EQ(l2.x.size(), n);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(l2.x[i] * kRadToDeg, expected_deg[i], 0.01) << i;
}

// The same goal on the tilt rotor (cases/paper-5.31-two-layer.yaml: shaft,
// theta0 and theta1c linked across the two rotors, N = 3; layer 2 with a
// 4-revolution wake), whose staircase takes the controls largest predicted
// move first: measured one step, 5 = N + 2 evaluations (docs/validation.md
// 9.3).
TEST(TiltRotorTwoLayerCase, BroydenSpendsNPlusTwoLayerTwoEvaluations) {
  ExpectBroydenCount("paper-5.31-two-layer.yaml", 2, {33.183, 12.794, 1.814});
}

// The same goal on the coaxial rotor (cases/paper-5.32-two-layer.yaml: one
// shaft angle for both rotors, each rotor's collective and cyclic, the lower
// theta1s frozen; N = 6; layer 2 with a 4-revolution wake): the first step
// does not land inside the tolerances, so a second, Broyden-updated step is
// needed: 9 = N + 3 evaluations (docs/validation.md 9.3; the goal N + 2 is
// not met on this case).
// Controls: shaft, upper theta0 / theta1c / theta1s, lower theta0 / theta1c.
TEST(CoaxialTwoLayerCase, BroydenSpendsNPlusThreeLayerTwoEvaluations) {
  ExpectBroydenCount("paper-5.32-two-layer.yaml", 3, {5.586, 13.388, 4.199, -4.342, 14.043, 4.720});
}

// The previous layer's Jacobian, Broyden-updated (the paper's plain mixed
// Jacobian does not converge): measured 3 layer-2 evaluations, none of them
// forward differences, one at a time (2 steps).
TEST(PaperTwoLayerCase, LowerLayerJacobianSpendsNPlusTwoLayerTwoEvaluations) {
  const Trimmed t = TrimAndReport("lower-layer");
  ASSERT_TRUE(t.summary.converged) << t.summary.message;
  const trim::NewtonSummary& l2 = t.summary.layers[1].newton;
  EXPECT_LE(l2.evaluations, 5);
  EXPECT_EQ(l2.jacobian_evaluations, 0);
  EXPECT_NEAR(l2.x[0] * kRadToDeg, 9.038, 0.01);
  EXPECT_NEAR(l2.x[2] * kRadToDeg, -5.868, 0.01);
}

// Hover, trimmed to the measured C_T of 0.00459 at 8 deg: the collective each
// layer needs is its error as pitch. Measured: layer 1 (BEMT, which
// overpredicts thrust by ~30%) 6.59 deg, layer 2 (free wake at its
// defaults, 12-revolution means) 8.11 deg.
TEST(CaradonnaTungTwoLayerCase, FreeWakeNeedsTheMeasuredCollective) {
  const Trimmed t = TrimShipped("", "caradonna-tung-hover-two-layer.yaml");
  ASSERT_TRUE(t.summary.converged) << t.summary.message;
  const double l1 = t.summary.layers[0].newton.x[0] * kRadToDeg;
  const double l2 = t.summary.layers[1].newton.x[0] * kRadToDeg;
  std::printf("C&T hover at the measured C_T: layer 1 %.3f deg, layer 2 %.3f deg (test: 8 deg)\n",
              l1, l2);
  EXPECT_LT(l1, 7.0);
  EXPECT_NEAR(l2, 8.0, 0.5);
}

}  // namespace
}  // namespace rotortrim
