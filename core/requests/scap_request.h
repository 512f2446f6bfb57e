// ScapRequest: what a SCAP request asks (the stages and the constraint of
// kplan.v1.ScapRequest as plain C++), CheckScap: its rules, checked against
// the automaton and estimator before any work, and RunScap: the work itself
// (each stage's admissible set A_k, last stage first, then the hard or soft
// solver, then the plan from each start), which reports to a ScapSink as it
// goes.
//
// Rules: stage_length defaults to kDefaultStageLength and follows the
// solver's shape rule (ScapSolver::CheckShape); limits and betas have one
// entry for every stage or one per stage; limits are >= 0 or +inf, the
// margin >= 0 (default kDefaultAdmissibleMargin), betas finite, >= 0 and
// within the objective's overflow rule (objective_bounds.h); building A_k
// from the sorted stage classes needs their count within
// StageClasses::kDefaultMaxClasses and their sort within the memory budget.
// Every error is INVALID_ARGUMENT naming the field and value.
//
// Plain values and functions; thread-compatible.
#ifndef KPLAN_CORE_REQUESTS_SCAP_REQUEST_H_
#define KPLAN_CORE_REQUESTS_SCAP_REQUEST_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "absl/functional/function_ref.h"
#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/automaton/automaton.h"
#include "core/budget/work_budget.h"
#include "core/complexity/bdm.h"
#include "core/planning/admissible_set.h"
#include "core/planning/scap.h"

namespace kplan {

inline constexpr int kDefaultStageLength = 12;
inline constexpr double kDefaultAdmissibleMargin = 2.0;

// How an admissible set is built: from the sorted stage classes, or by the
// appendix's search with a margin.
struct AdmissibleMethod {
  bool search = false;
  double margin = 0;
};

struct ScapRequest {
  std::optional<int> stage_length;
  // The hard version (eq. 6, a complexity limit per stage) or the soft one
  // (eq. 5, a price beta per stage).
  bool hard = true;
  std::vector<double> limits;  // hard
  bool search = false;         // hard: A_k by the appendix's search
  std::optional<double> margin;
  std::vector<double> betas;  // soft
};

// A request that passed CheckScap, with its defaults filled in and one
// limit or beta per stage.
struct ScapStages {
  int stage_length = 0;
  std::vector<int> lengths;  // StageLengths(T + 1, stage_length)
  bool hard = true;
  std::vector<double> limits;  // hard
  AdmissibleMethod method;     // hard
  std::vector<double> betas;   // soft
  int count() const { return static_cast<int>(lengths.size()); }
};

// `max_memory_bytes`: the request's memory budget (it bounds the sort of the
// stage classes).
absl::StatusOr<ScapStages> CheckScap(const ScapRequest& request,
                                     const Automaton& automaton,
                                     const BdmEstimator& estimator,
                                     int64_t max_memory_bytes);

// Where RunScap's results go, as they are ready.
class ScapSink {
 public:
  virtual ~ScapSink() = default;
  // Hard version: stage k's A_k is ready and holds `admissible_sequences`
  // sequences; for k = count() - 1 down to 0.
  virtual void StageReady(int stage, int64_t admissible_sequences) = 0;
  // Once per start, in order, after solving: the plan from `start`, or null
  // when no plan is feasible from it (some stage admits no sequence).
  virtual void Plan(int32_t start, const ScapPlan* plan) = 0;
};

// Stage k's A_k for its length, limit and method (the server takes it from
// a cache), under the request's budget.
using AdmissibleSource =
    absl::FunctionRef<absl::StatusOr<std::shared_ptr<const AdmissibleSet>>(
        int length, double limit, const AdmissibleMethod& method)>;

// Runs a checked request under `budget` and returns the solution (V for
// every state). `table` is the estimator's table (the soft solver shares
// it); `starts` are valid states (ResolveStarts). A stop of the budget is
// returned as is (DEADLINE_EXCEEDED, CANCELLED); another failure of stage
// k's set is prefixed "hard.limits[k]: ", of the solver "solving: ".
absl::StatusOr<ScapSolution> RunScap(const ScapStages& stages,
                                     const Automaton& automaton,
                                     const BdmEstimator& estimator,
                                     std::shared_ptr<const CtmTable> table,
                                     absl::Span<const int32_t> starts,
                                     AdmissibleSource admissible,
                                     ScapSink& sink, WorkBudget& budget);

}  // namespace kplan

#endif  // KPLAN_CORE_REQUESTS_SCAP_REQUEST_H_
