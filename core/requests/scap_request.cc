#include "core/requests/scap_request.h"

#include <cmath>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/planning/objective_bounds.h"
#include "core/planning/stage_classes.h"

namespace kplan {
namespace {

// One value for every stage or one per stage.
absl::StatusOr<std::vector<double>> PerStage(const std::vector<double>& values,
                                             int stages, const char* field,
                                             bool allow_infinity) {
  if (values.size() != 1 && values.size() != static_cast<size_t>(stages)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s must have 1 entry (for every stage) or %d (one "
                        "per stage), got %d",
                        field, stages, values.size()));
  }
  std::vector<double> out(stages, values[0]);
  if (values.size() == static_cast<size_t>(stages)) out = values;
  for (int k = 0; k < stages; ++k) {
    const double v = out[k];
    if (std::isnan(v) || v < 0 || (!allow_infinity && std::isinf(v))) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s[%d] must be %s, got %g", field, k,
          allow_infinity ? ">= 0 (or +inf)" : "finite and >= 0", v));
    }
  }
  return out;
}

// The classes of every stage length, counted without enumerating.
absl::Status CheckClassesFit(const ScapStages& stages, int num_actions,
                             int64_t max_memory_bytes) {
  for (int len : stages.lengths) {
    const int64_t count = StageClasses::Count(num_actions, len);
    const int64_t bytes = count * StageClasses::kPeakBytesPerClass;
    if (count > StageClasses::kDefaultMaxClasses || bytes > max_memory_bytes) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "stage_length %d with %d actions has %d stage classes (about %d "
          "bytes to sort), more than this server handles (%d classes, "
          "budget.max_memory_bytes = %d); use a shorter stage_length or "
          "hard.method ADMISSIBLE_METHOD_SEARCH",
          len, num_actions, count, bytes, StageClasses::kDefaultMaxClasses,
          max_memory_bytes));
    }
  }
  return absl::OkStatus();
}

// A failure of the work that names what failed, unless the request's own
// budget stopped it.
absl::Status Failed(const absl::Status& status, absl::string_view what) {
  if (absl::IsDeadlineExceeded(status) || absl::IsCancelled(status)) {
    return status;
  }
  return absl::Status(status.code(),
                      absl::StrCat(what, ": ", status.message()));
}

}  // namespace

absl::StatusOr<ScapStages> CheckScap(const ScapRequest& request,
                                     const Automaton& automaton,
                                     const BdmEstimator& estimator,
                                     int64_t max_memory_bytes) {
  ScapStages out;
  out.stage_length = request.stage_length.value_or(kDefaultStageLength);
  if (absl::Status s = ScapSolver::CheckShape(automaton, out.stage_length);
      !s.ok()) {
    return s;
  }
  out.lengths = StageLengths(automaton.steps(), out.stage_length);
  out.hard = request.hard;
  const int stages = out.count();
  if (request.hard) {
    absl::StatusOr<std::vector<double>> limits =
        PerStage(request.limits, stages, "hard.limits", true);
    if (!limits.ok()) return limits.status();
    out.limits = *std::move(limits);
    // +inf is allowed: the search then visits all of A^l, within the
    // request's budget.
    if (request.margin.has_value() && !(*request.margin >= 0)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("hard.margin must be >= 0, got %g", *request.margin));
    }
    out.method.search = request.search;
    out.method.margin = request.margin.value_or(kDefaultAdmissibleMargin);
    if (!out.method.search) {
      if (absl::Status s =
              CheckClassesFit(out, automaton.num_actions(), max_memory_bytes);
          !s.ok()) {
        return s;
      }
    }
    return out;
  }
  absl::StatusOr<std::vector<double>> betas =
      PerStage(request.betas, stages, "soft.betas", false);
  if (!betas.ok()) return betas.status();
  out.betas = *std::move(betas);
  for (int k = 0; k < stages; ++k) {
    if (absl::Status s = CheckBeta(
            out.betas[k],
            MaxComplexityBits(estimator.table(), estimator.config(),
                              out.lengths[k]),
            automaton.reward_bound(), absl::StrFormat("soft.betas[%d]", k));
        !s.ok()) {
      return s;
    }
  }
  return out;
}

absl::StatusOr<ScapSolution> RunScap(const ScapStages& stages,
                                     const Automaton& automaton,
                                     const BdmEstimator& estimator,
                                     std::shared_ptr<const CtmTable> table,
                                     absl::Span<const int32_t> starts,
                                     AdmissibleSource admissible,
                                     ScapSink& sink, WorkBudget& budget) {
  absl::StatusOr<ScapSolution> solution;
  if (stages.hard) {
    // Held until solved: a cached set may be evicted meanwhile.
    std::vector<std::shared_ptr<const AdmissibleSet>> sets(stages.count());
    for (int k = stages.count() - 1; k >= 0; --k) {
      absl::StatusOr<std::shared_ptr<const AdmissibleSet>> set =
          admissible(stages.lengths[k], stages.limits[k], stages.method);
      if (!set.ok()) {
        return Failed(set.status(), absl::StrFormat("hard.limits[%d]", k));
      }
      sink.StageReady(k, static_cast<int64_t>((*set)->size()));
      sets[k] = *std::move(set);
    }
    std::vector<const AdmissibleSet*> views;
    views.reserve(sets.size());
    for (const auto& set : sets) views.push_back(set.get());
    solution =
        ScapSolver::SolveHard(automaton, stages.stage_length, views, &budget);
  } else {
    solution =
        ScapSolver::SolveSoft(automaton, stages.stage_length, std::move(table),
                              estimator.config(), stages.betas, &budget);
  }
  if (!solution.ok()) return Failed(solution.status(), "solving");
  for (int32_t start : starts) {
    absl::StatusOr<ScapPlan> plan =
        solution->Extract(automaton, estimator, static_cast<StateId>(start));
    if (!plan.ok()) {
      if (!absl::IsFailedPrecondition(plan.status())) return plan.status();
      sink.Plan(start, nullptr);
      continue;
    }
    sink.Plan(start, &*plan);
  }
  return solution;
}

}  // namespace kplan
