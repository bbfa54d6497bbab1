// Unsteady model: identical results for 1, 2 and 3 ranks (threads), prompt
// cancellation agreed across ranks, periodic convergence in forward flight,
// wake nodes moving with their own velocity, option validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <thread>
#include <vector>

#include "tests/aero/shared_allreduce.h"
#include "tests/aero/test_cases.h"
#include "worker/aero/unsteady_model.h"

namespace rotortrim::aero {
namespace {

using testing::Controls;
using testing::Deg;

// Coarse, fast options for tests that are not about accuracy.
UnsteadyOptions Coarse() {
  UnsteadyOptions o;
  o.dpsi = Deg(20);
  o.span_panels = 8;
  o.wake_revolutions = 2;
  o.max_revolutions = 4;
  return o;
}

std::vector<absl::StatusOr<UnsteadyResult>> RunRanks(int size, const CaseSpec& spec,
                                                     const std::vector<RotorControls>& controls,
                                                     const UnsteadyOptions& options,
                                                     std::function<bool()> cancel_rank0 = {}) {
  testing::SharedAllreduce reduce(size);
  std::vector<absl::StatusOr<UnsteadyResult>> out(size, absl::UnknownError("not run"));
  std::vector<std::thread> threads;
  for (int rank = 0; rank < size; ++rank) {
    threads.emplace_back([&, rank] {
      Partition p;
      p.rank = rank;
      p.size = size;
      p.sum = [&reduce, rank](double* data, int n) { reduce.Sum(rank, data, n); };
      const std::function<bool()> none;
      out[rank] = EvaluateUnsteady(spec, controls, options, p, rank == 0 ? cancel_rank0 : none);
    });
  }
  for (std::thread& t : threads) t.join();
  return out;
}

void ExpectBitwiseEqual(const UnsteadyResult& a, const UnsteadyResult& b) {
  const auto x = a.total.AsArray(), y = b.total.AsArray();
  EXPECT_EQ(std::memcmp(x.data(), y.data(), sizeof(double) * 6), 0);
  EXPECT_EQ(a.revolutions, b.revolutions);
  EXPECT_EQ(a.last_change, b.last_change);
  ASSERT_EQ(a.rotors.size(), b.rotors.size());
  for (std::size_t i = 0; i < a.rotors.size(); ++i) {
    EXPECT_EQ(a.rotors[i].thrust_coefficient, b.rotors[i].thrust_coefficient);
    EXPECT_EQ(a.rotors[i].torque_coefficient, b.rotors[i].torque_coefficient);
    ASSERT_EQ(a.rotors[i].blades.size(), b.rotors[i].blades.size());
    for (std::size_t k = 0; k < a.rotors[i].blades.size(); ++k) {
      const auto& ha = a.rotors[i].blades[k].loads;
      const auto& hb = b.rotors[i].blades[k].loads;
      ASSERT_EQ(ha.size(), hb.size());
      for (std::size_t s = 0; s < ha.size(); ++s) EXPECT_EQ(ha[s].cfy, hb[s].cfy);
    }
  }
}

TEST(UnsteadyPartition, OneTwoThreeRanksBitwiseIdentical) {
  // Two rotors (a coaxial pair, one articulated) so that interaction and flap
  // integration are covered too.
  CaseSpec c = testing::Paper521Case(0.15);
  RotorSpec lower = c.rotors[0];
  lower.name = "lower";
  lower.rotation = Rotation::kCw;
  lower.hub_m = {0.0, -0.3, 0.0};
  lower.flap = FlapModel::kArticulated;
  lower.hinge_offset = 0.05;
  lower.lock_number = 6.0;
  c.rotors.push_back(lower);
  std::vector<RotorControls> u = {Controls(Deg(2), Deg(8)), Controls(Deg(2), Deg(8))};
  UnsteadyOptions o = Coarse();
  o.max_revolutions = 3;
  const auto one = RunRanks(1, c, u, o);
  ASSERT_TRUE(one[0].ok()) << one[0].status();
  for (int size : {2, 3}) {
    const auto runs = RunRanks(size, c, u, o);
    for (int r = 0; r < size; ++r) {
      ASSERT_TRUE(runs[r].ok()) << runs[r].status();
      ExpectBitwiseEqual(*one[0], *runs[r]);
    }
  }
  // Sanity of the pair: both rotors lift.
  EXPECT_GT(one[0]->rotors[0].thrust_coefficient, 0.0);
  EXPECT_GT(one[0]->rotors[1].thrust_coefficient, 0.0);
  EXPECT_NE(one[0]->rotors[1].beta0_rad, 0.0);
}

TEST(UnsteadyPartition, CancelledOnEveryRankAtTheSameStep) {
  const CaseSpec c = testing::Paper521Case();
  UnsteadyOptions o = Coarse();
  o.max_revolutions = 100;  // would run long without the cancellation
  std::atomic<int> polls{0};
  std::atomic<bool> flag{false};
  int polls_at_flag = 0;  // polls counted once the flag was set
  // Another thread sets the flag after rank 0 has polled 5 times (it may be
  // scheduled later than that: the check below counts from the flag).
  std::thread setter([&] {
    while (polls.load() < 5) std::this_thread::yield();
    flag.store(true);
    polls_at_flag = polls.load();
  });
  auto cancel = [&] {
    const bool f = flag.load();
    polls.fetch_add(1);
    return f;
  };
  const auto runs = RunRanks(2, c, testing::Paper521Controls(), o, cancel);
  setter.join();
  for (const auto& r : runs) {
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), absl::StatusCode::kCancelled) << r.status();
    EXPECT_EQ(r.status().message(), runs[0].status().message());  // the same step
  }
  // Polled once per step: stopped within a couple of steps of the flag.
  const int steps_polled = polls.load();
  EXPECT_GE(steps_polled, 6);
  EXPECT_LE(steps_polled - polls_at_flag, 2);
}

TEST(UnsteadyPartition, ForwardFlightBecomesPeriodic) {
  // Attached flow (the 5.21 controls stall inboard panels on the retreating
  // side, a separate test in unsteady_validation_test).
  const CaseSpec c = testing::Paper521Case(0.2);
  UnsteadyOptions o = Coarse();
  o.max_revolutions = 10;
  o.periodic_tolerance = 1e-3;
  o.circulation_tolerance = 1e-4;
  const absl::StatusOr<UnsteadyResult> r =
      EvaluateUnsteady(c, {Controls(Deg(4), Deg(6), 0.0, Deg(-2))}, o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_LE(r->circulation_unconverged_steps, r->steps / 10);
  std::printf("mu 0.2 coarse: C_FY %.6f C_MX %.2e C_MZ %.2e, %d revolutions, change %.2e\n",
              r->total.cfy, r->total.cmx, r->total.cmz, r->revolutions, r->last_change);
  EXPECT_TRUE(r->periodic) << r->last_change;
  EXPECT_LE(r->last_change, 1e-3);
  EXPECT_LT(r->revolutions, 10);
  EXPECT_GT(r->total.cfy, 0.0);
  // Histories over the last revolution: one entry per step and blade.
  ASSERT_EQ(r->rotors[0].blades.size(), 2u);
  EXPECT_EQ(static_cast<int>(r->rotors[0].blades[0].loads.size()), r->steps_per_revolution);
  EXPECT_EQ(r->steps_per_revolution, 18);
}

// Every wake node moves with the velocity at its own position: a second
// rotor 1000 R to starboard (its induced velocity at the first rotor is of
// order 1e-6 of the first rotor's own: the wake moves by about 1e-6 R)
// leaves the first rotor's loads and its rolled-up wake where they are
// alone (bound 1e-4 R; a node moved with another node's velocity is off by
// a large part of R). Forward flight, 6 revolutions of a
// coarse truncated wake, both runs marching the same number of revolutions.
TEST(UnsteadyPartition, WakeNodesMoveWithTheVelocityAtTheirOwnPosition) {
  const CaseSpec alone = testing::Paper521Case(0.2);
  CaseSpec pair = alone;
  RotorSpec far = alone.rotors[0];
  far.name = "far";
  far.hub_m = {1000.0 * far.radius_m, 0.0, 0.0};
  pair.rotors.push_back(far);
  UnsteadyOptions o = Coarse();
  o.wake_revolutions = 3;
  o.max_revolutions = o.min_revolutions = 6;
  o.periodic_tolerance = 1e-12;  // march all 6 revolutions in both runs
  const RotorControls u = Controls(Deg(4), Deg(6), 0.0, Deg(-2));
  const absl::StatusOr<UnsteadyResult> a = EvaluateUnsteady(alone, {u}, o);
  const absl::StatusOr<UnsteadyResult> b = EvaluateUnsteady(pair, {u, u}, o);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_EQ(a->revolutions, b->revolutions);
  const UnsteadyRotorResult& ra = a->rotors[0];
  const UnsteadyRotorResult& rb = b->rotors[0];
  EXPECT_NEAR(rb.thrust_coefficient, ra.thrust_coefficient, 1e-6 * ra.thrust_coefficient);
  EXPECT_NEAR(rb.loads.cmx, ra.loads.cmx, 1e-6 * ra.thrust_coefficient);
  EXPECT_NEAR(rb.loads.cmz, ra.loads.cmz, 1e-6 * ra.thrust_coefficient);
  // The wake: every node, the rolled-up rows' root and tip vortices included.
  ASSERT_EQ(ra.wake.size(), rb.wake.size());
  double worst = 0;
  for (std::size_t k = 0; k < ra.wake.size(); ++k) {
    const UnsteadyBladeWake& wa = ra.wake[k];
    const UnsteadyBladeWake& wb = rb.wake[k];
    ASSERT_EQ(wa.rows, wb.rows);
    ASSERT_GT(wa.rows, wa.sheet_rows);
    for (int row = 0; row < wa.rows; ++row) {
      for (int node = 0; node < wa.nodes; ++node) {
        if (row >= wa.sheet_rows && node != 0 && node != wa.nodes - 1) continue;
        for (int axis = 0; axis < 3; ++axis) {
          const std::size_t i = 3 * (static_cast<std::size_t>(row) * wa.nodes + node) + axis;
          worst = std::max(worst, std::abs(wa.xyz_m[i] - wb.xyz_m[i]));
        }
      }
    }
  }
  std::printf("far rotor: C_T %.8f alone, %.8f with it; wake moved at most %.2e R\n",
              ra.thrust_coefficient, rb.thrust_coefficient, worst / alone.rotors[0].radius_m);
  EXPECT_LT(worst, 1e-4 * alone.rotors[0].radius_m);
}

TEST(UnsteadyPartition, InvalidOptionsNameTheField) {
  UnsteadyOptions o;
  EXPECT_TRUE(ValidateUnsteadyOptions(o).ok());
  EXPECT_EQ(o.span_panels, 20);
  EXPECT_EQ(o.wake_revolutions, 8);
  EXPECT_EQ(o.max_revolutions, 24);
  EXPECT_EQ(o.average_revolutions, 12);
  EXPECT_EQ(o.far_wake_revolutions, 0);  // truncated, root/tip roll-up
  EXPECT_FALSE(o.rollup_at_centroids);
  EXPECT_DOUBLE_EQ(o.core_radius_chords, 0.2);
  EXPECT_DOUBLE_EQ(o.dpsi, Deg(10));
  EXPECT_EQ(o.periodic_tolerance, 1e-4);
  EXPECT_EQ(o.core, VortexCore::kVatistas);
  o.span_panels = 0;
  const absl::Status s = ValidateUnsteadyOptions(o);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "unsteady.span_panels must be >= 1 (got 0)");
  o = UnsteadyOptions{};
  o.average_revolutions = 0;
  EXPECT_EQ(ValidateUnsteadyOptions(o).message(),
            "unsteady.average_revolutions must be in [1, 500] (got 0)");
  o = UnsteadyOptions{};
  o.dpsi = 0;
  EXPECT_NE(ValidateUnsteadyOptions(o).message().find("unsteady.dpsi"), std::string::npos);
  // The entry point validates options and case alike.
  const CaseSpec c = testing::Paper521Case();
  o = UnsteadyOptions{};
  o.wake_revolutions = 0;
  const auto r = EvaluateUnsteady(c, testing::Paper521Controls(), o);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("unsteady.wake_revolutions"), std::string::npos);
  CaseSpec bad = c;
  bad.rotors[0].radius_m = -1;
  const auto r2 = EvaluateUnsteady(bad, testing::Paper521Controls(), UnsteadyOptions{});
  EXPECT_NE(r2.status().message().find("rotors[0].radius_m"), std::string::npos);
}

// Span stations: uniform panels are x0 + k dx with midpoints x0 + (k + 1/2) dx;
// cosine panel edges are x0 + (1 - x0) (1 - cos(pi k / N)) / 2 (symmetric about
// the middle of the span, the end panels the smallest), collocation at the
// panel midpoints, widths summing to the span.
TEST(UnsteadyPartition, SpanStationsFollowTheirClosedForms) {
  const double x0 = 1.0 / 6.0;
  const int n = 20;
  const SpanStations u = MakeSpanStations(x0, n, SpanSpacing::kUniform);
  const SpanStations c = MakeSpanStations(x0, n, SpanSpacing::kCosine);
  ASSERT_EQ(u.nodes.size(), 21u);
  ASSERT_EQ(c.nodes.size(), 21u);
  ASSERT_EQ(c.mid.size(), 20u);
  ASSERT_EQ(c.width.size(), 20u);
  const double dx = (1.0 - x0) / n;
  double sum = 0;
  for (int k = 0; k <= n; ++k) {
    EXPECT_EQ(u.nodes[k], x0 + k * dx);
    EXPECT_NEAR(c.nodes[k], x0 + (1.0 - x0) * 0.5 * (1.0 - std::cos(std::numbers::pi * k / n)),
                1e-15);
    // Symmetric about the middle of the span.
    EXPECT_NEAR(c.nodes[k] - x0, 1.0 - c.nodes[n - k], 1e-15);
  }
  EXPECT_EQ(c.nodes.front(), x0);
  EXPECT_EQ(c.nodes.back(), 1.0);
  for (int k = 0; k < n; ++k) {
    EXPECT_EQ(u.mid[k], x0 + (k + 0.5) * dx);
    EXPECT_EQ(u.width[k], dx);
    EXPECT_NEAR(c.mid[k], 0.5 * (c.nodes[k] + c.nodes[k + 1]), 1e-15);
    EXPECT_NEAR(c.width[k], c.nodes[k + 1] - c.nodes[k], 1e-15);
    // Width of a cosine panel: (1 - x0) sin(pi (k + 1/2) / N) sin(pi / (2N)).
    EXPECT_NEAR(c.width[k],
                (1.0 - x0) * std::sin(std::numbers::pi * (k + 0.5) / n) *
                    std::sin(std::numbers::pi / (2.0 * n)),
                1e-15);
    sum += c.width[k];
  }
  EXPECT_NEAR(sum, 1.0 - x0, 1e-14);
  // The tip panel is ~ pi^2 / (4 N) of a uniform one (0.123 at N = 20).
  EXPECT_NEAR(c.width[n - 1] / dx,
              std::sin(std::numbers::pi / (2.0 * n)) * n * std::sin(std::numbers::pi / (2.0 * n)),
              1e-12);
  EXPECT_LT(c.width[n - 1] / dx, 0.13);
}

// The spacing option changes the answer (it is used), the default is uniform.
TEST(UnsteadyPartition, CosineSpacingIsAnOption) {
  EXPECT_EQ(UnsteadyOptions{}.span_spacing, SpanSpacing::kUniform);
  const CaseSpec c = testing::CaradonnaTungCase();
  const std::vector<RotorControls> u = {Controls(0, Deg(8))};
  UnsteadyOptions o = Coarse();
  const absl::StatusOr<UnsteadyResult> uniform = EvaluateUnsteady(c, u, o);
  o.span_spacing = SpanSpacing::kCosine;
  const absl::StatusOr<UnsteadyResult> cosine = EvaluateUnsteady(c, u, o);
  ASSERT_TRUE(uniform.ok()) << uniform.status();
  ASSERT_TRUE(cosine.ok()) << cosine.status();
  EXPECT_GT(cosine->total.cfy, 0.0);
  EXPECT_NE(cosine->total.cfy, uniform->total.cfy);
  // Same rotor, same controls: within 20% of each other at this coarse resolution.
  EXPECT_NEAR(cosine->total.cfy / uniform->total.cfy, 1.0, 0.2);
}

}  // namespace
}  // namespace rotortrim::aero
