#include "server/cached_values.h"

#include <utility>

#include "core/cache/cache_key.h"

namespace kplan::server {
namespace {

// A key of `kind` that starts with the table's name and the BDM
// configuration.
CacheKey EstimatorKey(const char* kind, const ResolvedEstimator& estimator) {
  const BdmConfig& config = estimator.bdm->config();
  CacheKey key(kind);
  key.Add(estimator.table->name())
      .Add(PartitionName(config.partition))
      .Add(config.block)
      .Add(config.min_length)
      .Add(config.shift);
  return key;
}

}  // namespace

absl::StatusOr<std::shared_ptr<const DpSolution>> CachedDp(
    ServerState& state, const ResolvedAutomaton& automaton,
    bool keep_all_values, WorkBudget& budget) {
  return state.dp_cache.GetOrCompute(
      CacheKey("dp")
          .Add(automaton.content_key)
          .Add(keep_all_values ? "all-values" : "v0")
          .str(),
      budget,
      [&](WorkBudget& work)
          -> absl::StatusOr<std::shared_ptr<const DpSolution>> {
        absl::StatusOr<DpSolution> dp = DpSolution::Solve(
            *automaton.automaton, DpOptions{.keep_all_values = keep_all_values},
            &work);
        if (!dp.ok()) return dp.status();
        return std::make_shared<const DpSolution>(*std::move(dp));
      },
      [](const DpSolution& dp) { return dp.bytes(); });
}

absl::StatusOr<std::shared_ptr<const CompletionBound>> CachedBound(
    ServerState& state, const ResolvedEstimator& estimator, uint32_t length,
    WorkBudget& budget) {
  const BdmConfig& config = estimator.bdm->config();
  return state.bound_cache.GetOrCompute(
      EstimatorKey("bound", estimator).Add(length).str(), budget,
      [&](WorkBudget& work)
          -> absl::StatusOr<std::shared_ptr<const CompletionBound>> {
        // Small (one value per length and open-block state) and quick.
        absl::StatusOr<CompletionBound> b =
            CompletionBound::Create(estimator.table, config, length);
        if (!b.ok()) return b.status();
        return std::make_shared<const CompletionBound>(*std::move(b));
      },
      [](const CompletionBound& b) { return b.bytes(); });
}

absl::StatusOr<std::shared_ptr<const StageClasses>> CachedClasses(
    ServerState& state, const ResolvedEstimator& estimator, int actions,
    int length, WorkBudget& budget) {
  return state.classes_cache.GetOrCompute(
      EstimatorKey("classes", estimator).Add(actions).Add(length).str(), budget,
      [&](WorkBudget& work)
          -> absl::StatusOr<std::shared_ptr<const StageClasses>> {
        absl::StatusOr<StageClasses> c =
            StageClasses::Create(*estimator.bdm, actions, length,
                                 StageClasses::kDefaultMaxClasses, &work);
        if (!c.ok()) return c.status();
        return std::make_shared<const StageClasses>(*std::move(c));
      },
      [](const StageClasses& c) { return c.bytes(); });
}

absl::StatusOr<std::shared_ptr<const AdmissibleSet>> CachedAdmissible(
    ServerState& state, const ResolvedEstimator& estimator, int actions,
    int length, double limit, AdmissibleMethod method, WorkBudget& budget) {
  CacheKey key = EstimatorKey("admissible", estimator);
  key.Add(actions).Add(length).Add(limit);
  if (method.search) key.Add("search").Add(method.margin);
  return state.admissible_cache.GetOrCompute(
      key.str(), budget,
      [&](WorkBudget& work)
          -> absl::StatusOr<std::shared_ptr<const AdmissibleSet>> {
        absl::StatusOr<AdmissibleSet> set;
        if (method.search) {
          set = AdmissibleSet::Search(estimator.table, estimator.bdm->config(),
                                      actions, length, limit,
                                      AdmissibleSearch::kMargin, method.margin,
                                      budget.limits().max_nodes, &work);
        } else {
          absl::StatusOr<std::shared_ptr<const StageClasses>> classes =
              CachedClasses(state, estimator, actions, length, work);
          if (!classes.ok()) return classes.status();
          set = AdmissibleSet::FromClasses(
              **classes, limit, AdmissibleSet::kDefaultMaxSequences, &work);
        }
        if (!set.ok()) return set.status();
        return std::make_shared<const AdmissibleSet>(*std::move(set));
      },
      [](const AdmissibleSet& s) { return s.bytes(); });
}

}  // namespace kplan::server
