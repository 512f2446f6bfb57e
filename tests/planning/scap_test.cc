// SCAP hard and soft, admissible sets and stage classes against brute force.
#include "core/planning/scap.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "core/planning/admissible_set.h"
#include "core/planning/stage_classes.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "planning_test_util.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;
using testing::MakeGrid;
using testing::MakeTestTable;

constexpr double kInf = std::numeric_limits<double>::infinity();

BdmEstimator Estimator(std::shared_ptr<const CtmTable> table, BdmConfig c) {
  absl::StatusOr<BdmEstimator> e = BdmEstimator::Create(std::move(table), c);
  if (!e.ok()) std::abort();
  return *std::move(e);
}

std::vector<Symbol> Decode(SequenceCode code, int l) {
  std::vector<Symbol> s(l);
  for (int i = 0; i < l; ++i)
    s[i] = static_cast<Symbol>(CodeSymbol(code, l, i));
  return s;
}

// Every sequence of A^l as a code, with its BDM.
std::vector<std::pair<SequenceCode, double>> AllSequences(
    const BdmEstimator& est, int m, int l) {
  std::vector<std::pair<SequenceCode, double>> out;
  std::vector<Symbol> s(l, 0);
  while (true) {
    SequenceCode code = 0;
    for (Symbol x : s) code = (code << 4) | x;
    out.emplace_back(code, est.EstimateUnchecked(s));
    int i = l - 1;
    while (i >= 0 && s[i] == m - 1) s[i--] = 0;
    if (i < 0) break;
    ++s[i];
  }
  return out;
}

TEST(StageClassesTest, CoverAllSequencesSortedByComplexity) {
  auto table = MakeTestTable(4, 6, 9);
  const BdmEstimator est =
      Estimator(table, BdmConfig{Partition::kRecursive, 4, 2, 1});
  auto classes = StageClasses::Create(est, 3, 6);
  ASSERT_TRUE(classes.ok()) << classes.status();
  EXPECT_EQ(classes->total_sequences(), 729u);
  EXPECT_EQ(classes->SequencesAtMost(kInf), 729u);
  EXPECT_EQ(classes->size(), 1u + 31 + 90);  // S(6,1) + S(6,2) + S(6,3)
  for (size_t i = 1; i < classes->size(); ++i) {
    EXPECT_LE(classes->complexity(i - 1), classes->complexity(i));
  }
  const auto all = AllSequences(est, 3, 6);
  for (size_t c = 0; c < classes->size(); c += 7) {
    const double limit = classes->complexity(c);
    uint64_t want = 0;
    for (const auto& [code, k] : all) want += k <= limit;
    EXPECT_EQ(classes->SequencesAtMost(limit), want);
    EXPECT_LE(classes->LimitForCount(want), limit);
  }
  // Labelings keep the class's complexity and are distinct.
  std::set<SequenceCode> seen;
  for (size_t c = 0; c < classes->size(); ++c) {
    classes->ForEachLabeling(c, [&](SequenceCode code) {
      EXPECT_TRUE(seen.insert(code).second);
      EXPECT_NEAR(est.EstimateUnchecked(Decode(code, 6)),
                  classes->complexity(c), 1e-12);
    });
  }
  EXPECT_EQ(seen.size(), 729u);
  EXPECT_THAT(StageClasses::Create(est, 5, 6).status().message(),
              HasSubstr("num_actions must be in 1..4"));
}

TEST(AdmissibleSetTest, ClassesAndSearchesAgreeWithBruteForce) {
  auto table = MakeTestTable(4, 6, 4);
  const BdmConfig config{Partition::kRecursive, 4, 2, 1};
  const BdmEstimator est = Estimator(table, config);
  const int m = 4, l = 6;
  auto classes = StageClasses::Create(est, m, l);
  ASSERT_TRUE(classes.ok());
  const auto all = AllSequences(est, m, l);
  for (uint64_t target : {4u, 60u, 700u}) {
    const double limit = classes->LimitForCount(target);
    std::vector<SequenceCode> want;
    for (const auto& [code, k] : all) {
      if (k <= limit) want.push_back(code);
    }
    auto a = AdmissibleSet::FromClasses(*classes, limit);
    ASSERT_TRUE(a.ok()) << a.status();
    EXPECT_EQ(a->codes(), want);
    auto b = AdmissibleSet::Search(table, config, m, l, limit,
                                   AdmissibleSearch::kBound);
    ASSERT_TRUE(b.ok()) << b.status();
    EXPECT_TRUE(b->certified());
    EXPECT_EQ(b->codes(), want);
    auto c = AdmissibleSet::Search(table, config, m, l, limit,
                                   AdmissibleSearch::kMargin, 1000);
    ASSERT_TRUE(c.ok());
    EXPECT_FALSE(c->certified());
    EXPECT_EQ(c->codes(), want);
    auto d = AdmissibleSet::Search(table, config, m, l, limit,
                                   AdmissibleSearch::kMargin, 0);
    ASSERT_TRUE(d.ok());
    for (SequenceCode code : d->codes()) {
      EXPECT_TRUE(std::binary_search(want.begin(), want.end(), code));
    }
    for (size_t i = 1; i < a->codes().size(); ++i) {
      const int p = a->lcp()[i];
      for (int j = 0; j < p; ++j) {
        EXPECT_EQ(CodeSymbol(a->codes()[i], l, j),
                  CodeSymbol(a->codes()[i - 1], l, j));
      }
      if (p < l) {
        EXPECT_NE(CodeSymbol(a->codes()[i], l, p),
                  CodeSymbol(a->codes()[i - 1], l, p));
      }
    }
  }
  auto everything = AdmissibleSet::FromClasses(*classes, kInf);
  ASSERT_TRUE(everything.ok());
  EXPECT_TRUE(everything->all());
  EXPECT_EQ(everything->size(), 4096u);
  EXPECT_EQ(
      AdmissibleSet::FromClasses(*classes, classes->LimitForCount(700), 100)
          .status()
          .code(),
      absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(AdmissibleSet::Search(table, config, m, l, 1,
                                    AdmissibleSearch::kMargin, -1)
                  .status()
                  .message(),
              HasSubstr("margin must be >= 0, got -1"));
}

// A 3x3 five-action room with 7 steps cut into stages 3, 3, 1.
struct Fixture {
  GridSpec grid;
  std::shared_ptr<const Automaton> automaton;
  std::shared_ptr<const CtmTable> table;
  BdmConfig config{Partition::kRecursive, 3, 2, 1};
  Fixture() {
    grid = Eval1(3, GridActions::kFive);
    grid.goals = {{2, 3}};
    grid.horizon = 6;
    automaton = MakeGrid(grid);
    table = MakeTestTable(5, 6, 21);
  }
};

// Brute force: for every start, the best value of reward - sum beta_k K_k
// over sequences whose every stage has K_k <= limits (hard).
std::vector<double> BruteForceScap(const Automaton& m, const BdmEstimator& est,
                                   const std::vector<int>& lengths,
                                   double limit, double beta) {
  const int steps = m.steps();
  const int a = m.num_actions();
  std::vector<double> best(m.num_states(), -kInf);
  std::vector<int> seq(steps, 0);
  while (true) {
    double penalty = 0;
    bool ok = true;
    int t = 0;
    for (int len : lengths) {
      std::vector<Symbol> s(seq.begin() + t, seq.begin() + t + len);
      const double k = est.EstimateUnchecked(s);
      ok = ok && k <= limit;
      penalty += beta * k;
      t += len;
    }
    if (ok) {
      for (int s0 = 0; s0 < m.num_states(); ++s0) {
        const double r = *m.Run(s0, seq);
        best[s0] = std::max(best[s0], r - penalty);
      }
    }
    int i = steps - 1;
    while (i >= 0 && seq[i] == a - 1) seq[i--] = 0;
    if (i < 0) break;
    ++seq[i];
  }
  return best;
}

TEST(ScapTest, HardMatchesBruteForce) {
  Fixture f;
  const BdmEstimator est = Estimator(f.table, f.config);
  const std::vector<int> lengths = StageLengths(f.automaton->steps(), 3);
  ASSERT_EQ(lengths, (std::vector<int>{3, 3, 1}));
  auto c3 = StageClasses::Create(est, 5, 3);
  auto c1 = StageClasses::Create(est, 5, 1);
  ASSERT_TRUE(c3.ok() && c1.ok());
  for (uint64_t count : {5u, 30u, 80u, 125u}) {
    const double limit = count == 125u ? kInf : c3->LimitForCount(count);
    auto a3 = AdmissibleSet::FromClasses(*c3, limit);
    auto a1 = AdmissibleSet::FromClasses(*c1, limit);
    ASSERT_TRUE(a3.ok() && a1.ok());
    EXPECT_EQ(a3->all(), count == 125u);
    const AdmissibleSet* sets[] = {&*a3, &*a1};
    auto sol = ScapSolver::SolveHard(*f.automaton, 3, sets);
    ASSERT_TRUE(sol.ok()) << sol.status();
    const std::vector<double> want =
        BruteForceScap(*f.automaton, est, lengths, limit, 0.0);
    for (int s = 0; s < f.automaton->num_states(); ++s) {
      EXPECT_EQ(sol->Value(0, s), want[s]) << "state " << s << " L " << limit;
      auto plan = sol->Extract(*f.automaton, est, s);
      ASSERT_TRUE(plan.ok()) << plan.status();
      EXPECT_EQ(plan->reward, want[s]);
      EXPECT_EQ(plan->actions.size(), 7u);
      EXPECT_EQ(plan->states.size(), 8u);
      for (double k : plan->stage_complexity) EXPECT_LE(k, limit);
    }
  }
}

TEST(ScapTest, SoftMatchesBruteForce) {
  Fixture f;
  const BdmEstimator est = Estimator(f.table, f.config);
  const std::vector<int> lengths = StageLengths(f.automaton->steps(), 3);
  for (double beta : {0.0, 0.05, 0.3, 2.0}) {
    const double betas[] = {beta};
    auto sol = ScapSolver::SolveSoft(*f.automaton, 3, f.table, f.config, betas);
    ASSERT_TRUE(sol.ok()) << sol.status();
    const std::vector<double> want =
        BruteForceScap(*f.automaton, est, lengths, kInf, beta);
    for (int s = 0; s < f.automaton->num_states(); ++s) {
      EXPECT_NEAR(sol->Value(0, s), want[s], 1e-9) << "beta " << beta;
      auto plan = sol->Extract(*f.automaton, est, s);
      ASSERT_TRUE(plan.ok());
      EXPECT_NEAR(plan->objective, want[s], 1e-9);
    }
  }
  // Per-stage betas.
  const double per_stage[] = {0.5, 0.0, 1.0};
  auto sol =
      ScapSolver::SolveSoft(*f.automaton, 3, f.table, f.config, per_stage);
  ASSERT_TRUE(sol.ok()) << sol.status();
  const double bad[] = {-1};
  EXPECT_THAT(ScapSolver::SolveSoft(*f.automaton, 3, f.table, f.config, bad)
                  .status()
                  .message(),
              HasSubstr("betas[0] must be finite and >= 0, got -1"));
  const double two_betas[] = {1, 2};
  EXPECT_THAT(
      ScapSolver::SolveSoft(*f.automaton, 3, f.table, f.config, two_betas)
          .status()
          .message(),
      HasSubstr("betas must have 1 or 3 (one per stage) entries, got 2"));
}

// Evaluation 2 (corner) with four actions and the published table: at the
// smallest limit A_k is the four constant sequences (the paper's L = 26
// case), and V_0 matches brute force over the 4^10 constant-stage plans.
TEST(ScapTest, Eval2CornerConstantStagesWithPublishedTable) {
  if (testing::SharedDir().empty()) {
    GTEST_SKIP() << "shared data directory not found (set KPLAN_SHARED_DIR)";
  }
  auto table = testing::SharedB4Table();
  ASSERT_NE(table, nullptr);
  const BdmEstimator est = Estimator(table, BdmConfig{});
  auto classes = StageClasses::Create(est, 4, 12);
  ASSERT_TRUE(classes.ok()) << classes.status();
  EXPECT_EQ(classes->code(0), 0u);  // "000000000000" is the simplest
  EXPECT_EQ(classes->labelings(0), 4u);
  const double limit = classes->LimitForCount(4);
  auto set = AdmissibleSet::FromClasses(*classes, limit);
  ASSERT_TRUE(set.ok());
  ASSERT_EQ(set->size(), 4u);
  const GridSpec spec = Eval2Corner(GridActions::kFour);
  auto m = MakeGrid(spec);
  const AdmissibleSet* sets[] = {&*set};
  auto sol = ScapSolver::SolveHard(*m, 12, sets);
  ASSERT_TRUE(sol.ok()) << sol.status();
  const StateId start = m->start_state();
  double best = -kInf;
  std::vector<int> actions(120);
  for (int plan = 0; plan < (1 << 20); ++plan) {
    for (int k = 0; k < 10; ++k) {
      std::fill_n(actions.begin() + 12 * k, 12, (plan >> (2 * k)) & 3);
    }
    best = std::max(best, *m->Run(start, actions));
  }
  EXPECT_EQ(sol->Value(0, start), best);
  auto plan = sol->Extract(*m, est, start);
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan->reward, best);
  for (int k = 0; k < 10; ++k) {
    for (int d = 1; d < 12; ++d) {
      EXPECT_EQ(plan->actions[12 * k + d], plan->actions[12 * k]);
    }
  }
}

TEST(ScapTest, EmptyStageAndValidation) {
  Fixture f;
  const BdmEstimator est = Estimator(f.table, f.config);
  const AdmissibleSet empty = AdmissibleSet::FromCodes(5, 3, {});
  auto c1 = StageClasses::Create(est, 5, 1);
  auto a1 = AdmissibleSet::FromClasses(*c1, kInf);
  const AdmissibleSet* sets[] = {&empty, &*a1};
  auto sol = ScapSolver::SolveHard(*f.automaton, 3, sets);
  ASSERT_TRUE(sol.ok());
  EXPECT_TRUE(std::isinf(sol->Value(0, 0)));
  EXPECT_EQ(sol->Extract(*f.automaton, est, 0).status().code(),
            absl::StatusCode::kFailedPrecondition);
  const AdmissibleSet* only3[] = {&empty};
  EXPECT_THAT(ScapSolver::SolveHard(*f.automaton, 3, only3).status().message(),
              HasSubstr("admissible set for stage 2 must have length 1"));
  EXPECT_THAT(ScapSolver::SolveHard(*f.automaton, 0, sets).status().message(),
              HasSubstr("stage_length must be in 1..16, got 0"));
}

}  // namespace
}  // namespace kplan
