// The pure parts of `trimctl sweep`: --vary parsing, the plan's points and
// chains, the continuation predictor, and the state file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "client/sweep_plan.h"
#include "client/sweep_report.h"
#include "client/sweep_state.h"

namespace rotortrim::client {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(ParseVary, RangesAreInclusiveAndPrintedAsGiven) {
  absl::StatusOr<SweepAxis> a = ParseVary("flight.advance_ratio=0.1:0.3:0.05");
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->key, "flight.advance_ratio");
  EXPECT_THAT(a->values, ElementsAre("0.1", "0.15", "0.2", "0.25", "0.3"));
  EXPECT_THAT(ParseVary("x=4:-2:-2")->values, ElementsAre("4", "2", "0", "-2"));
  EXPECT_THAT(ParseVary("x=1e-3:3e-3:1e-3")->values, ElementsAre("0.001", "0.002", "0.003"));
  EXPECT_THAT(ParseVary("x=5:5:1")->values, ElementsAre("5"));
}

TEST(ParseVary, ListsKeepFlowValuesWhole) {
  EXPECT_THAT(ParseVary("k=0.1, 0.2 ,0.4")->values, ElementsAre("0.1", "0.2", "0.4"));
  EXPECT_THAT(ParseVary("rotors[0].hub=[0, 0, 0],[0, 1, 0]")->values,
              ElementsAre("[0, 0, 0]", "[0, 1, 0]"));
  EXPECT_THAT(ParseVary("layers[0].inflow=uniform,linear")->values,
              ElementsAre("uniform", "linear"));
}

TEST(ParseVary, BadArgumentsAreNamed) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"novalue", "--vary novalue: expected KEY=V1,V2,... or KEY=START:STOP:STEP"},
      {"=1,2", "--vary =1,2: expected KEY=V1,V2,... or KEY=START:STOP:STEP"},
      {"k=", "--vary k=: expected KEY=V1,V2,... or KEY=START:STOP:STEP"},
      {"k=1,,2", "--vary k=1,,2: empty value in the list"},
      {"k=0:1", "--vary k=0:1: a range is START:STOP:STEP"},
      {"k=0:1:0", "--vary k=0:1:0: STEP must not be 0"},
      {"k=0:1:-0.5", "--vary k=0:1:-0.5: STEP goes away from STOP"},
      {"k=0:a:1", "--vary k=0:a:1: range STOP 'a' is not a number"},
      {"k=0.1:0.35:0.07",
       "--vary k=0.1:0.35:0.07: STOP is not START + k STEP for a whole k ((STOP - START) / STEP "
       "= 3.57143)"},
  };
  for (const auto& [arg, message] : cases) {
    absl::StatusOr<SweepAxis> a = ParseVary(arg);
    ASSERT_FALSE(a.ok()) << arg;
    EXPECT_EQ(a.status().message(), message);
  }
  EXPECT_EQ(ParseSet("k").status().message(), "--set k: expected KEY=VALUE");
  EXPECT_EQ(ParseSet("k=").status().message(), "--set k=: expected KEY=VALUE");
  EXPECT_EQ(ParseSet("a.b = {x: 1}").value(),
            std::make_pair(std::string("a.b"), std::string("{x: 1}")));
}

TEST(PlanSweep, GridRunsTheLastAxisFastestInChainsAlongIt) {
  SweepOptions o;
  o.axes = {{"targets.CFY", {"0.005", "0.006"}}, {"flight.advance_ratio", {"0.1", "0.2", "0.3"}}};
  absl::StatusOr<SweepPlan> p = PlanSweep(o);
  ASSERT_TRUE(p.ok()) << p.status();
  ASSERT_EQ(p->points.size(), 6u);
  EXPECT_EQ(p->points[4].values[0].second, "0.006");
  EXPECT_EQ(p->points[4].values[1].second, "0.2");
  EXPECT_DOUBLE_EQ(p->points[4].param, 0.2);  // the chain axis' value
  ASSERT_EQ(p->chains.size(), 2u);
  EXPECT_THAT(p->chains[0], ElementsAre(0, 1, 2));
  EXPECT_THAT(p->chains[1], ElementsAre(3, 4, 5));

  o.continuation = false;
  p = PlanSweep(o);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->chains.size(), 6u);
}

TEST(PlanSweep, ZipPairsTheListsInOneChainAlongTheFirstAxis) {
  SweepOptions o;
  o.zip = true;
  o.axes = {{"flight.speed", {"10", "20", "30"}}, {"controls.main.shaft.value", {"1", "2", "4"}}};
  absl::StatusOr<SweepPlan> p = PlanSweep(o);
  ASSERT_TRUE(p.ok()) << p.status();
  ASSERT_EQ(p->points.size(), 3u);
  EXPECT_EQ(p->points[2].values[1].second, "4");
  EXPECT_DOUBLE_EQ(p->points[2].param, 30);
  ASSERT_EQ(p->chains.size(), 1u);

  o.axes[1].values.pop_back();
  EXPECT_EQ(PlanSweep(o).status().message(),
            "--zip: --vary controls.main.shaft.value has 2 values, --vary flight.speed has 3");
}

TEST(PlanSweep, NonNumericChainAxisUsesThePosition) {
  SweepOptions o;
  o.axes = {{"layers[0].inflow", {"uniform", "linear"}}};
  absl::StatusOr<SweepPlan> p = PlanSweep(o);
  ASSERT_TRUE(p.ok());
  EXPECT_DOUBLE_EQ(p->points[1].param, 1);
}

TEST(PlanSweep, RejectsRepeatedKeysNoAxesAndHugeGrids) {
  SweepOptions o;
  EXPECT_EQ(PlanSweep(o).status().message(), "no --vary: nothing to sweep");
  o.axes = {{"k", {"1"}}, {"k", {"2"}}};
  EXPECT_EQ(PlanSweep(o).status().message(), "--vary k: given twice");
  std::vector<std::string> many(1000, "1");
  o.axes = {{"a", many}, {"b", many}};
  EXPECT_THAT(PlanSweep(o).status().message(), HasSubstr("1000000 points, more than 100000"));
}

TEST(PredictStart, PreviousSecantAndTheLimit) {
  EXPECT_TRUE(PredictStart({}, 0.3, Predictor::kSecant, 90).empty());
  const ChainSample a{0.1, {{"theta0", 6.0}, {"theta1s", -1.0}}};
  const ChainSample b{0.2, {{"theta0", 5.0}, {"theta1s", -2.0}}};
  // One sample: its values whatever the predictor.
  EXPECT_DOUBLE_EQ(PredictStart({a}, 0.2, Predictor::kSecant, 90).at("theta0"), 6.0);
  EXPECT_DOUBLE_EQ(PredictStart({a, b}, 0.3, Predictor::kPrevious, 90).at("theta0"), 5.0);
  const auto s = PredictStart({a, b}, 0.35, Predictor::kSecant, 90);
  EXPECT_NEAR(s.at("theta0"), 3.5, 1e-12);  // slope -10 per unit, 0.15 on
  EXPECT_NEAR(s.at("theta1s"), -3.5, 1e-12);
  // An extrapolation beyond the control limit keeps the last value.
  const auto far = PredictStart({a, b}, 20.0, Predictor::kSecant, 90);
  EXPECT_DOUBLE_EQ(far.at("theta0"), 5.0);
  EXPECT_DOUBLE_EQ(far.at("theta1s"), -2.0);
}

class SweepStateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/rotortrim-sweep-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

SweepSpec Spec() {
  SweepSpec s;
  s.case_path = "/cases/ct.yaml";
  s.case_digest = Fnv1aHex("text");
  s.set = {{"layers[0].radial", "24"}};
  s.axes = {{"flight.advance_ratio", {"0.1", "0.2"}}};
  return s;
}

TEST_F(SweepStateTest, RoundTripsEveryField) {
  SweepState st;
  st.spec = Spec();
  st.points.resize(2);
  PointRecord& p = st.points[0];
  p.state = PointState::kFinished;
  p.job_id = "t1";
  p.start = {{"main.theta0", 6.5}};
  p.start_from = "point 3";
  p.status = "converged";
  p.message = "layer 1: converged";
  p.controls = {{"main.theta0", 6.25}, {"main.theta1s", -1.5}};
  p.loads = {{"CFY", 0.0065}};
  p.iterations = 3;
  p.evaluations = 13;
  p.cache_hits = 4;
  p.wall_seconds = 1.5;
  p.warnings = {"warning: layer 2 (unsteady): 1 of 4 evaluations stopped"};
  st.points[1].state = PointState::kSubmitted;
  st.points[1].job_id = "t2";
  const std::string path = dir_ + "/s.json";
  ASSERT_TRUE(SaveSweepState(path, st).ok());
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  absl::StatusOr<std::optional<SweepState>> back = LoadSweepState(path);
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_TRUE(back->has_value());
  const SweepState& b = **back;
  EXPECT_EQ(SpecDifference(b.spec, st.spec), "");
  ASSERT_EQ(b.points.size(), 2u);
  EXPECT_EQ(b.points[0].state, PointState::kFinished);
  EXPECT_EQ(b.points[0].start, p.start);
  EXPECT_EQ(b.points[0].start_from, "point 3");
  EXPECT_EQ(b.points[0].controls, p.controls);
  EXPECT_EQ(b.points[0].loads, p.loads);
  EXPECT_EQ(b.points[0].evaluations, 13);
  EXPECT_EQ(b.points[0].cache_hits, 4);
  EXPECT_EQ(b.points[0].warnings, p.warnings);
  EXPECT_EQ(b.points[1].state, PointState::kSubmitted);
  EXPECT_EQ(b.points[1].job_id, "t2");

  SweepPlan plan;
  plan.points.resize(2);
  plan.points[0].values = {{"flight.advance_ratio", "0.1"}};
  plan.points[1].values = {{"flight.advance_ratio", "0.2"}};
  const std::string csv = SweepToCsv(plan, b);
  EXPECT_THAT(csv, HasSubstr("point,flight.advance_ratio,status,iterations,evaluations,reused,"
                             "main.theta0_deg,main.theta1s_deg,CFX"));
  EXPECT_THAT(csv, HasSubstr("0,0.1,converged,3,13,4,6.25,-1.5,,0.0065,"));
  EXPECT_THAT(csv, HasSubstr("1,0.2,submitted,"));
  EXPECT_THAT(SweepToTable(plan, b), HasSubstr("1 of 2 points converged (1 finished)"));
  EXPECT_THAT(SweepToTable(plan, b),
              HasSubstr("point 0: warning: layer 2 (unsteady): 1 of 4 evaluations stopped\n"));
  EXPECT_THAT(csv, HasSubstr(",warning: layer 2 (unsteady): 1 of 4 evaluations stopped\n"));
  EXPECT_EQ(SweepToJson(plan, b)[0]["start_from"], "point 3");
}

TEST_F(SweepStateTest, MissingFileIsNoStateAndOthersAreErrors) {
  absl::StatusOr<std::optional<SweepState>> none = LoadSweepState(dir_ + "/absent.json");
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
  std::ofstream(dir_ + "/other.json") << "{\"a\": 1}";
  EXPECT_THAT(LoadSweepState(dir_ + "/other.json").status().message(),
              HasSubstr("other.json: not a sweep state file"));
  std::ofstream(dir_ + "/cut.json") << "{\"format\": \"rotortrim-sweep/1\", \"sweep\": {\n";
  EXPECT_THAT(LoadSweepState(dir_ + "/cut.json").status().message(),
              HasSubstr("cut.json:1: corrupt sweep state file"));
}

TEST_F(SweepStateTest, JobIdsAreThoseOfSubmittedAndFinishedPointsOnce) {
  SweepState st;
  st.spec = Spec();
  st.points.resize(4);
  st.points[0].state = PointState::kFinished;
  st.points[0].job_id = "t1";
  st.points[2].state = PointState::kSubmitted;
  st.points[2].job_id = "t2";
  st.points[3].state = PointState::kSubmitted;
  st.points[3].job_id = "t1";
  const std::string path = dir_ + "/s.json";
  ASSERT_TRUE(SaveSweepState(path, st).ok());
  absl::StatusOr<std::vector<std::string>> ids = SweepJobIds(path);
  ASSERT_TRUE(ids.ok()) << ids.status();
  EXPECT_EQ(*ids, (std::vector<std::string>{"t1", "t2"}));
  st.points = {PointRecord{}};  // nothing submitted yet: no jobs
  ASSERT_TRUE(SaveSweepState(path, st).ok());
  ids = SweepJobIds(path);
  ASSERT_TRUE(ids.ok()) << ids.status();
  EXPECT_TRUE(ids->empty());
  // A missing or malformed file is an error naming it.
  EXPECT_EQ(SweepJobIds(dir_ + "/absent.json").status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(SweepJobIds(dir_ + "/absent.json").status().message(),
              HasSubstr("absent.json: no such sweep state file"));
  std::ofstream(dir_ + "/other.json") << "not json\n";
  EXPECT_THAT(SweepJobIds(dir_ + "/other.json").status().message(),
              HasSubstr("other.json:1: corrupt sweep state file"));
  EXPECT_EQ(SweepJobIds(dir_).status().message(), dir_ + ": a directory, not a sweep state file");
}

TEST_F(SweepStateTest, AppendedRecordsWinAndATornLastLineIsIgnored) {
  SweepState st;
  st.spec = Spec();
  st.points.resize(3);
  const std::string path = dir_ + "/s.json";
  ASSERT_TRUE(SaveSweepState(path, st).ok());
  PointRecord submitted;
  submitted.state = PointState::kSubmitted;
  submitted.job_id = "t1";
  ASSERT_TRUE(AppendSweepPoint(path, 1, submitted).ok());
  PointRecord finished = submitted;
  finished.state = PointState::kFinished;
  finished.status = "converged";
  finished.controls = {{"main.theta0", 6.0}};
  ASSERT_TRUE(AppendSweepPoint(path, 1, finished).ok());
  ASSERT_TRUE(AppendSweepPoint(path, 2, submitted).ok());
  // A crash in the middle of the next append.
  std::ofstream(path, std::ios::app) << "{\"index\": 2, \"state\": \"fini";
  absl::StatusOr<std::optional<SweepState>> back = LoadSweepState(path);
  ASSERT_TRUE(back.ok()) << back.status();
  const SweepState& b = **back;
  ASSERT_EQ(b.points.size(), 3u);
  EXPECT_EQ(b.points[0].state, PointState::kPending);
  EXPECT_EQ(b.points[1].state, PointState::kFinished);
  EXPECT_EQ(b.points[1].controls, finished.controls);
  EXPECT_EQ(b.points[2].state, PointState::kSubmitted);
  // Compaction keeps one line per point that is not pending.
  ASSERT_TRUE(SaveSweepState(path, b).ok());
  std::ifstream in(path);
  int lines = 0;
  for (std::string l; std::getline(in, l);) ++lines;
  EXPECT_EQ(lines, 3);  // the header, points 1 and 2
  // A point index outside the sweep is corruption, named with its line.
  ASSERT_TRUE(AppendSweepPoint(path, 7, submitted).ok());
  EXPECT_THAT(LoadSweepState(path).status().message(),
              HasSubstr("s.json:4: corrupt sweep state file: point 7 of 3"));
}

TEST_F(SweepStateTest, OneSweepAtATimeHoldsTheStateFile) {
  const std::string path = dir_ + "/s.json";
  {
    SweepStateLock first;
    ASSERT_TRUE(first.Acquire(path).ok());
    SweepStateLock second;
    const absl::Status s = second.Acquire(path);
    EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
    EXPECT_THAT(s.message(), HasSubstr("s.json is in use by another trimctl sweep"));
  }
  SweepStateLock again;  // released with its holder
  EXPECT_TRUE(again.Acquire(path).ok());
}

TEST(SpecDifference, NamesWhatChanged) {
  SweepSpec a = Spec(), b = Spec();
  EXPECT_EQ(SpecDifference(a, b), "");
  b.case_digest = Fnv1aHex("edited");
  EXPECT_EQ(SpecDifference(a, b), "the case file /cases/ct.yaml was edited");
  b = Spec();
  b.axes[0].values.push_back("0.3");
  EXPECT_EQ(SpecDifference(a, b),
            "--vary flight.advance_ratio=0.1,0.2 against flight.advance_ratio=0.1,0.2,0.3");
  b = Spec();
  b.continuation = false;
  EXPECT_EQ(SpecDifference(a, b), "continuation against --no-continuation");
}

}  // namespace
}  // namespace rotortrim::client
