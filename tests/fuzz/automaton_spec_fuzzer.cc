// Fuzzes automaton specs through validation and bounded planning.
//
// The bytes decode (compact encoding below) into an AutomatonSpec, most of
// them valid and some off by one in any field; Automaton::Create() must
// accept or refuse with INVALID_ARGUMENT. For an automaton it accepts, it
// solves the dynamic programme and runs one PlanSearch (COPS paper, COPS
// exact or R - beta K) with a small node budget, and checks:
//  * V_{T+1} = 0 and V_t(s) = max_a Q_t(s, a); the best action is optimal;
//  * every sequence handed out has T + 1 actions, replays (Automaton::Run)
//    to its states and reward, has the BDM the estimator gives it, and in
//    the COPS modes uses optimal actions only; ranks count 1, 2, ...;
//  * COPS exact hands out non-decreasing BDM and R - beta K non-increasing
//    objectives; on tiny automata their first sequence is the brute-force
//    optimum (EnumerateSequences).
//
// Encoding: num_states, num_actions, one byte per action name, horizon,
// start state, layer count, then per layer one byte per next state and one
// per reward (FuzzInput::Double), then the DP tolerance, the table, the BDM
// config, the search mode, beta, start override and budget.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/automaton/automaton.h"
#include "core/budget/work_budget.h"
#include "core/complexity/bdm.h"
#include "core/planning/brute_force.h"
#include "core/planning/dynamic_programming.h"
#include "core/planning/plan_search.h"
#include "fuzz/fuzz_input.h"
#include "support/test_tables.h"

namespace kplan::fuzz {
namespace {

constexpr int kMaxStates = 12;
constexpr int kMaxHorizon = 14;
constexpr int64_t kMaxSolvedSize = int64_t{1} << 14;
// Brute force only where it is quick.
constexpr int64_t kMaxBruteForce = 1024;

const std::vector<std::shared_ptr<const CtmTable>>& Tables() {
  static const auto* tables = new std::vector<std::shared_ptr<const CtmTable>>{
      testing::MakeTestTable(2, 8, 31), testing::MakeTestTable(4, 6, 32, 4),
      testing::MakeTestTable(9, 5, 33)};
  return *tables;
}

AutomatonSpec ReadSpec(FuzzInput& in) {
  AutomatonSpec spec;
  spec.num_states = in.RangeOrAny(0, kMaxStates);
  const int num_actions = in.Range(0, 10);
  for (int a = 0; a < num_actions; ++a) {
    // Mostly distinct names; some empty or repeated.
    const uint8_t b = in.Byte();
    // (StrCat, not "a" + to_string: GCC 12 -O3 warns falsely on the latter,
    // -Wrestrict.)
    spec.action_names.push_back(b < 224   ? absl::StrCat("a", a)
                                : b < 240 ? std::string(1, 'x' + b % 3)
                                          : "");
  }
  spec.horizon = in.RangeOrAny(-1, kMaxHorizon);
  spec.start_state = in.RangeOrAny(-1, std::max(spec.num_states, 0));
  const uint8_t layer_code = in.Byte();
  const int64_t steps = int64_t{spec.horizon} + 1;
  const int states = std::clamp(spec.num_states, 1, kMaxStates);
  const int64_t layers = layer_code % 8 == 0 ? std::clamp<int64_t>(steps, 0, 16)
                         : layer_code == 255 ? 2
                                             : 1;
  const int64_t row = int64_t{states} * num_actions;
  for (int64_t t = 0; t < layers; ++t) {
    // One entry too few or too many, rarely.
    const uint8_t size_code = in.Byte();
    const int64_t n = size_code == 255   ? row + 1
                      : size_code == 254 ? std::max<int64_t>(row - 1, 0)
                                         : row;
    std::vector<int64_t> next(n);
    std::vector<double> reward(n);
    for (int64_t i = 0; i < n; ++i) {
      const uint8_t b = in.Byte();
      next[i] = b == 255 ? -1 : b == 254 ? spec.num_states : b % states;
      // Rewards: mostly 0/1/2 (many ties, which the searches must order).
      const uint8_t r = in.Byte();
      reward[i] = r < 192 ? r % 3 : in.Double();
    }
    spec.next.push_back(std::move(next));
    spec.reward.push_back(std::move(reward));
  }
  // A missing reward layer, rarely.
  if (layer_code == 254 && !spec.reward.empty()) spec.reward.pop_back();
  return spec;
}

std::vector<Symbol> AsSymbols(const std::vector<int>& actions) {
  return std::vector<Symbol>(actions.begin(), actions.end());
}

// Rewards whose sums stay exact enough for the numeric checks below; larger
// (finite) rewards are valid too but may overflow a sum to infinity, so
// for them only memory safety and the structural checks apply.
bool ModestRewards(const Automaton& m) {
  for (int t = 0; t <= (m.stationary() ? 0 : m.horizon()); ++t) {
    const double* r = m.RewardRow(t);
    for (int64_t i = 0; i < int64_t{m.num_states()} * m.num_actions(); ++i) {
      if (std::fabs(r[i]) > 1e6) return false;
    }
  }
  return true;
}

void CheckDp(const Automaton& m, const DpSolution& dp) {
  for (int s = 0; s < m.num_states(); ++s) {
    FUZZ_CHECK(dp.Value(m.horizon() + 1, s) == 0);
  }
  for (int t = 0; t <= m.horizon(); ++t) {
    for (int s = 0; s < m.num_states(); ++s) {
      double best = -INFINITY;
      int best_action = 0;
      for (int a = 0; a < m.num_actions(); ++a) {
        const double q = dp.Q(m, t, s, a);
        if (q > best) best = q, best_action = a;
      }
      FUZZ_CHECK(dp.Value(t, s) == best);
      FUZZ_CHECK(dp.IsOptimal(t, s, best_action));
      FUZZ_CHECK((dp.OptimalMask(t, s) >> m.num_actions()) == 0);
    }
  }
}

void Search(FuzzInput& in, const std::shared_ptr<const Automaton>& m,
            const DpSolution& dp, double tolerance, bool numeric) {
  const auto& tables = Tables();
  // The smallest table that fits the actions, or now and then any table
  // (too small ones must be refused).
  const uint8_t table_code = in.Byte();
  std::shared_ptr<const CtmTable> table = tables[table_code % tables.size()];
  if (table_code < 224) {
    for (const auto& t : tables) {
      if (t->alphabet() >= m->num_actions()) {
        table = t;
        break;
      }
    }
  }
  SearchOptions options;
  const uint8_t partition = in.Byte();
  options.bdm.partition = partition % 3 == 0   ? Partition::kIgnore
                          : partition % 3 == 1 ? Partition::kRecursive
                                               : Partition::kCorrelated;
  options.bdm.block = in.Range(0, table->max_length());
  options.bdm.min_length = in.Range(0, options.bdm.block);
  options.bdm.shift = in.Range(0, 4);
  const uint8_t mode = in.Byte() % 3;
  options.mode = mode == 0   ? SearchMode::kCopsPaper
                 : mode == 1 ? SearchMode::kCopsExact
                             : SearchMode::kPsi;
  const double betas[] = {0, 0.25, 1, 4, -1, NAN};
  options.beta = betas[in.Byte() % 6];
  options.start_state = in.Range(-2, m->num_states());
  options.max_results = in.Range(0, 20);
  WorkLimits limits;
  limits.max_nodes = in.Range(1, 1000);
  // A tight memory budget now and then, to reach kMemoryLimit.
  limits.max_memory_bytes = in.Bool() ? 0 : in.Range(0, 1 << 12) * 64;
  WorkBudget budget(limits);
  options.dp.tolerance = tolerance;

  SearchCaches caches;
  caches.dp = std::make_shared<const DpSolution>(dp);
  absl::StatusOr<std::unique_ptr<PlanSearch>> search =
      PlanSearch::Create(m, table, options, caches, &budget);
  if (!search.ok()) {
    FUZZ_CHECK(search.status().code() == absl::StatusCode::kInvalidArgument);
    return;
  }
  absl::StatusOr<BdmEstimator> bdm = BdmEstimator::Create(table, options.bdm);
  FUZZ_CHECK_OK(bdm);
  const StateId start = (*search)->start_state();
  const double beta = options.mode == SearchMode::kPsi ? options.beta : 0;

  std::vector<PlanResult> found;
  std::set<std::vector<int>> seen;
  const StopReason stop = (*search)->Run([&](const PlanResult& r) {
    FUZZ_CHECK(r.rank == static_cast<int64_t>(found.size()) + 1);
    FUZZ_CHECK(static_cast<int>(r.actions.size()) == m->steps());
    FUZZ_CHECK(seen.insert(r.actions).second);
    std::vector<StateId> states;
    absl::StatusOr<double> reward = m->Run(start, r.actions, &states);
    FUZZ_CHECK(reward.ok());
    FUZZ_CHECK(states == r.states);
    FUZZ_CHECK(
        Near(bdm->EstimateUnchecked(AsSymbols(r.actions)), r.complexity));
    if (!numeric) {
      found.push_back(r);
      return true;
    }
    FUZZ_CHECK(Near(*reward, r.reward));
    FUZZ_CHECK(Near(r.objective, r.reward - beta * r.complexity));
    if (options.mode != SearchMode::kPsi) {
      for (int t = 0; t < m->steps(); ++t) {
        FUZZ_CHECK(dp.IsOptimal(t, states[t], r.actions[t]));
      }
    }
    if (!found.empty() && options.mode == SearchMode::kCopsExact) {
      FUZZ_CHECK(r.complexity >= found.back().complexity - 1e-9);
    }
    if (!found.empty() && options.mode == SearchMode::kPsi) {
      FUZZ_CHECK(r.objective <= found.back().objective + 1e-9);
    }
    found.push_back(r);
    return true;
  });
  FUZZ_CHECK(stop != StopReason::kNone);
  if (options.max_results > 0) {
    FUZZ_CHECK(static_cast<int64_t>(found.size()) <= options.max_results);
  }

  // The brute-force optimum of tiny instances.
  if (!numeric || found.empty() || options.mode == SearchMode::kCopsPaper) {
    return;
  }
  double count = std::pow(m->num_actions(), m->steps());
  if (count > kMaxBruteForce) return;
  BruteForceOptions brute;
  if (options.mode == SearchMode::kCopsExact) brute.optimal_only = &dp;
  absl::StatusOr<std::vector<ScoredSequence>> all =
      EnumerateSequences(*m, *bdm, start, brute);
  FUZZ_CHECK(all.ok() && !all->empty());
  if (options.mode == SearchMode::kCopsExact) {
    double least = INFINITY;
    for (const ScoredSequence& s : *all) least = std::min(least, s.complexity);
    FUZZ_CHECK(Near(found.front().complexity, least));
  } else {
    double best = -INFINITY;
    for (const ScoredSequence& s : *all) {
      best = std::max(best, s.reward - beta * s.complexity);
    }
    FUZZ_CHECK(Near(found.front().objective, best, 1e-6));
  }
}

// One input: the entry point below runs it.
void FuzzOne(FuzzInput& in) {
  absl::StatusOr<Automaton> created = Automaton::Create(ReadSpec(in));
  if (!created.ok()) {
    FUZZ_CHECK(created.status().code() == absl::StatusCode::kInvalidArgument);
    return;
  }
  // Valid but large automata (a horizon of millions, say) are skipped: they
  // only run the same loops longer.
  if (int64_t{created->num_states()} * created->num_actions() *
          created->steps() >
      kMaxSolvedSize) {
    return;
  }
  auto m = std::make_shared<const Automaton>(*std::move(created));
  const double tolerances[] = {1e-9, 0, 1e-3, 0.5, 1, -1};
  const double tolerance = tolerances[in.Byte() % 6];
  absl::StatusOr<DpSolution> dp = DpSolution::Solve(*m, {tolerance});
  FUZZ_CHECK(dp.ok() == (tolerance >= 0 && tolerance < 1));
  if (!dp.ok()) return;
  const bool numeric = ModestRewards(*m);
  if (numeric) {
    CheckDp(*m, *dp);
    const OptimalSequenceCount paths =
        CountOptimalSequences(*m, *dp, m->start_state());
    FUZZ_CHECK(paths.count >= 1);
    // log2 agrees with the exact count while it does not saturate.
    FUZZ_CHECK(paths.log2 >= 0);
    FUZZ_CHECK(
        paths.count == UINT64_MAX ||
        std::abs(paths.log2 - std::log2(static_cast<double>(paths.count))) <
            1e-9 * std::max(1.0, paths.log2));
  }
  Search(in, m, *dp, tolerance, numeric);
}

}  // namespace
}  // namespace kplan::fuzz

KPLAN_FUZZ_ENTRY_POINT(FuzzOne)
