// SCAP's request rules (CheckScap) and its run (RunScap): the stage loop,
// the solver and the plans, reported to a sink.
#include "core/requests/scap_request.h"

#include <cmath>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "core/automaton/grid_world.h"
#include "core/planning/stage_classes.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "support/test_tables.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int64_t kMemory = int64_t{1} << 30;

// The room of tests/planning/scap_test.cc: 3 x 3, five actions, goal
// (2,3), T = 6 (seven steps: stages of 3 are 3, 3, 1).
struct Fixture {
  std::shared_ptr<const Automaton> automaton;
  std::shared_ptr<const CtmTable> table = testing::MakeTestTable(5, 6, 21);
  std::unique_ptr<BdmEstimator> estimator;
  Fixture() {
    GridSpec grid = Eval1(3, GridActions::kFive);
    grid.goals = {{2, 3}};
    grid.horizon = 6;
    absl::StatusOr<Automaton> m = MakeGridWorld(grid);
    absl::StatusOr<BdmEstimator> e =
        BdmEstimator::Create(table, BdmConfig{Partition::kRecursive, 3, 2, 1});
    if (!m.ok() || !e.ok()) std::abort();
    automaton = std::make_shared<const Automaton>(*std::move(m));
    estimator = std::make_unique<BdmEstimator>(*std::move(e));
  }
  absl::StatusOr<ScapStages> Check(const ScapRequest& r,
                                   int64_t memory = kMemory) const {
    return CheckScap(r, *automaton, *estimator, memory);
  }
};

ScapRequest Hard(std::vector<double> limits, int stage_length = 3) {
  ScapRequest r;
  r.stage_length = stage_length;
  r.limits = std::move(limits);
  return r;
}

ScapRequest Soft(std::vector<double> betas, int stage_length = 3) {
  ScapRequest r;
  r.stage_length = stage_length;
  r.hard = false;
  r.betas = std::move(betas);
  return r;
}

// What RunScap reported, in order.
struct Recorder final : ScapSink {
  std::vector<std::pair<int, int64_t>> stages;
  std::vector<std::pair<int32_t, std::optional<ScapPlan>>> plans;
  void StageReady(int stage, int64_t admissible) override {
    stages.emplace_back(stage, admissible);
  }
  void Plan(int32_t start, const ScapPlan* plan) override {
    plans.emplace_back(start,
                       plan != nullptr ? std::optional(*plan) : std::nullopt);
  }
};

TEST(CheckScapTest, DefaultsAndOneEntryForEveryStage) {
  Fixture f;
  ScapRequest r = Hard({30});
  r.stage_length.reset();
  absl::StatusOr<ScapStages> stages = f.Check(r);
  ASSERT_TRUE(stages.ok()) << stages.status();
  // The default stage length is longer than the seven steps: one stage.
  EXPECT_EQ(stages->stage_length, kDefaultStageLength);
  EXPECT_EQ(stages->lengths, std::vector<int>{7});
  EXPECT_EQ(stages->method.margin, kDefaultAdmissibleMargin);
  EXPECT_FALSE(stages->method.search);

  absl::StatusOr<ScapStages> three = f.Check(Hard({30}));
  ASSERT_TRUE(three.ok());
  EXPECT_EQ(three->lengths, (std::vector<int>{3, 3, 1}));
  EXPECT_EQ(three->limits, (std::vector<double>{30, 30, 30}));
  absl::StatusOr<ScapStages> each = f.Check(Hard({1, 2, kInf}));
  ASSERT_TRUE(each.ok());
  EXPECT_EQ(each->limits, (std::vector<double>{1, 2, kInf}));
}

TEST(CheckScapTest, TheMessagesNameTheFieldAndValue) {
  Fixture f;
  EXPECT_EQ(f.Check(Hard({30, 30})).status().message(),
            "hard.limits must have 1 entry (for every stage) or 3 (one per "
            "stage), got 2");
  EXPECT_EQ(f.Check(Hard({1, -2, 3})).status().message(),
            "hard.limits[1] must be >= 0 (or +inf), got -2");
  EXPECT_EQ(f.Check(Hard({std::nan("")})).status().message(),
            "hard.limits[0] must be >= 0 (or +inf), got nan");
  EXPECT_EQ(f.Check(Hard({30}, 0)).status().message(),
            "stage_length must be in 1..16, got 0");
  ScapRequest margin = Hard({30});
  margin.margin = -1;
  EXPECT_EQ(f.Check(margin).status().message(),
            "hard.margin must be >= 0, got -1");
  EXPECT_EQ(f.Check(Soft({kInf})).status().message(),
            "soft.betas[0] must be finite and >= 0, got inf");
  EXPECT_EQ(f.Check(Soft({})).status().message(),
            "soft.betas must have 1 entry (for every stage) or 3 (one per "
            "stage), got 0");
  EXPECT_THAT(f.Check(Soft({0, 1e306, 0})).status().message(),
              HasSubstr("soft.betas[1] = 1e+306 times the largest complexity"));
}

TEST(CheckScapTest, TheStageClassesMustFitTheBudgetUnlessSearched) {
  Fixture f;
  // Stages of 3 over 5 actions: Count(5, 3) = 5 classes.
  const int64_t bytes =
      StageClasses::Count(5, 3) * StageClasses::kPeakBytesPerClass;
  EXPECT_TRUE(f.Check(Hard({30}), bytes).ok());
  const absl::Status s = f.Check(Hard({30}), bytes - 1).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(),
              HasSubstr("stage_length 3 with 5 actions has 5 stage classes"));
  EXPECT_THAT(s.message(), HasSubstr("hard.method ADMISSIBLE_METHOD_SEARCH"));
  ScapRequest search = Hard({30});
  search.search = true;
  absl::StatusOr<ScapStages> searched = f.Check(search, bytes - 1);
  ASSERT_TRUE(searched.ok()) << searched.status();
  EXPECT_TRUE(searched->method.search);
}

// A's from the stage classes, as the server's cache builds them.
struct Classes {
  const Fixture& f;
  int calls = 0;
  absl::StatusOr<std::shared_ptr<const AdmissibleSet>> operator()(
      int length, double limit, const AdmissibleMethod& method) {
    ++calls;
    EXPECT_FALSE(method.search);
    absl::StatusOr<StageClasses> classes =
        StageClasses::Create(*f.estimator, 5, length);
    if (!classes.ok()) return classes.status();
    absl::StatusOr<AdmissibleSet> set =
        AdmissibleSet::FromClasses(*classes, limit);
    if (!set.ok()) return set.status();
    return std::make_shared<const AdmissibleSet>(*std::move(set));
  }
};

TEST(RunScapTest, HardReportsEachStageLastFirstThenAPlanPerStart) {
  Fixture f;
  absl::StatusOr<ScapStages> stages = f.Check(Hard({12}));
  ASSERT_TRUE(stages.ok()) << stages.status();
  Classes source{f};
  Recorder sink;
  WorkBudget budget;
  const int32_t starts[] = {0, 4, 8};
  absl::StatusOr<ScapSolution> solution = RunScap(
      *stages, *f.automaton, *f.estimator, f.table, starts,
      [&](int l, double limit, const AdmissibleMethod& m) {
        return source(l, limit, m);
      },
      sink, budget);
  ASSERT_TRUE(solution.ok()) << solution.status();
  EXPECT_EQ(source.calls, 3);
  ASSERT_EQ(sink.stages.size(), 3u);
  EXPECT_EQ(sink.stages[0].first, 2);
  EXPECT_EQ(sink.stages[1].first, 1);
  EXPECT_EQ(sink.stages[2].first, 0);

  // The same sets, solved directly, give the same values and plans.
  std::vector<AdmissibleSet> sets;
  for (int len : stages->lengths) {
    absl::StatusOr<std::shared_ptr<const AdmissibleSet>> set =
        source(len, 12, stages->method);
    ASSERT_TRUE(set.ok());
    sets.push_back(**set);
  }
  EXPECT_EQ(sink.stages[0].second, static_cast<int64_t>(sets[2].size()));
  EXPECT_EQ(sink.stages[2].second, static_cast<int64_t>(sets[0].size()));
  const AdmissibleSet* views[] = {&sets[0], &sets[1], &sets[2]};
  absl::StatusOr<ScapSolution> direct =
      ScapSolver::SolveHard(*f.automaton, 3, views);
  ASSERT_TRUE(direct.ok());
  for (int s = 0; s < f.automaton->num_states(); ++s) {
    EXPECT_EQ(solution->Value(0, s), direct->Value(0, s)) << "state " << s;
  }
  ASSERT_EQ(sink.plans.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(sink.plans[i].first, starts[i]);
    ASSERT_TRUE(sink.plans[i].second.has_value());
    absl::StatusOr<ScapPlan> want =
        direct->Extract(*f.automaton, *f.estimator, starts[i]);
    ASSERT_TRUE(want.ok());
    EXPECT_EQ(sink.plans[i].second->actions, want->actions);
    EXPECT_EQ(sink.plans[i].second->reward, want->reward);
    for (double k : sink.plans[i].second->stage_complexity) EXPECT_LE(k, 12);
  }
}

TEST(RunScapTest, AStartWithoutAFeasiblePlanIsReportedAsSuch) {
  Fixture f;
  absl::StatusOr<ScapStages> stages = f.Check(Hard({12}));
  ASSERT_TRUE(stages.ok());
  Recorder sink;
  WorkBudget budget;
  const int32_t starts[] = {0, 8};
  absl::StatusOr<ScapSolution> solution = RunScap(
      *stages, *f.automaton, *f.estimator, f.table, starts,
      [](int length, double, const AdmissibleMethod&)
          -> absl::StatusOr<std::shared_ptr<const AdmissibleSet>> {
        return std::make_shared<const AdmissibleSet>(
            AdmissibleSet::FromCodes(5, length, {}));
      },
      sink, budget);
  ASSERT_TRUE(solution.ok()) << solution.status();
  EXPECT_TRUE(std::isinf(solution->Value(0, 0)));
  ASSERT_EQ(sink.plans.size(), 2u);
  EXPECT_EQ(sink.plans[0].first, 0);
  EXPECT_FALSE(sink.plans[0].second.has_value());
  EXPECT_EQ(sink.plans[1].first, 8);
  EXPECT_FALSE(sink.plans[1].second.has_value());
}

TEST(RunScapTest, AFailedStageIsNamedButABudgetStopIsNot) {
  Fixture f;
  absl::StatusOr<ScapStages> stages = f.Check(Hard({12}));
  ASSERT_TRUE(stages.ok());
  const int32_t starts[] = {0};
  auto run = [&](absl::Status error) {
    Recorder sink;
    WorkBudget budget;
    absl::Status got =
        RunScap(
            *stages, *f.automaton, *f.estimator, f.table, starts,
            [&](int, double, const AdmissibleMethod&)
                -> absl::StatusOr<std::shared_ptr<const AdmissibleSet>> {
              return error;
            },
            sink, budget)
            .status();
    EXPECT_TRUE(sink.stages.empty());
    EXPECT_TRUE(sink.plans.empty());
    return got;
  };
  EXPECT_EQ(run(absl::ResourceExhaustedError("too many sequences")),
            absl::ResourceExhaustedError("hard.limits[2]: too many sequences"));
  EXPECT_EQ(run(absl::DeadlineExceededError("deadline")),
            absl::DeadlineExceededError("deadline"));
  EXPECT_EQ(run(absl::CancelledError("cancelled")),
            absl::CancelledError("cancelled"));
}

TEST(RunScapTest, SoftSolvesWithoutStagesAndStopsOnTheBudget) {
  Fixture f;
  absl::StatusOr<ScapStages> stages = f.Check(Soft({0.3}));
  ASSERT_TRUE(stages.ok()) << stages.status();
  const int32_t starts[] = {0};
  auto never = [](int, double, const AdmissibleMethod&)
      -> absl::StatusOr<std::shared_ptr<const AdmissibleSet>> {
    ADD_FAILURE() << "the soft version builds no admissible set";
    return absl::InternalError("unreachable");
  };
  Recorder sink;
  WorkBudget budget;
  absl::StatusOr<ScapSolution> solution =
      RunScap(*stages, *f.automaton, *f.estimator, f.table, starts, never, sink,
              budget);
  ASSERT_TRUE(solution.ok()) << solution.status();
  EXPECT_TRUE(sink.stages.empty());
  const double betas[] = {0.3};
  absl::StatusOr<ScapSolution> direct = ScapSolver::SolveSoft(
      *f.automaton, 3, f.table, f.estimator->config(), betas);
  ASSERT_TRUE(direct.ok());
  EXPECT_EQ(solution->Value(0, 0), direct->Value(0, 0));
  ASSERT_EQ(sink.plans.size(), 1u);
  ASSERT_TRUE(sink.plans[0].second.has_value());

  Recorder cancelled_sink;
  WorkBudget cancelled;
  cancelled.Cancel();
  const absl::Status stop =
      RunScap(*stages, *f.automaton, *f.estimator, f.table, starts, never,
              cancelled_sink, cancelled)
          .status();
  EXPECT_EQ(stop.code(), absl::StatusCode::kCancelled) << stop;
  EXPECT_THAT(stop.message(), ::testing::Not(HasSubstr("solving")));
  EXPECT_TRUE(cancelled_sink.plans.empty());
}

}  // namespace
}  // namespace kplan
