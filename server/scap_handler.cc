// Scap: stage-wise complexity-aware dynamic programming (hard and soft).
//
// Every fixed property of the request (enums, sizes, stage classes, limits,
// betas, the response's size) is checked before admission; the admissible
// sets, the stage classes and the solver then run under the request's
// WorkBudget, which stops them at the deadline, on cancellation and at the
// memory budget.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "core/complexity/symbols.h"
#include "core/planning/objective_bounds.h"
#include "core/planning/scap.h"
#include "server/admission.h"
#include "server/automaton_mapping.h"
#include "server/cached_values.h"
#include "server/enum_check.h"
#include "server/estimator_mapping.h"
#include "server/planner_service.h"
#include "server/planning_handlers.h"
#include "server/request_sizes.h"
#include "server/search_mapping.h"

namespace kplan::server {
namespace {

constexpr int kDefaultStageLength = 12;
constexpr double kDefaultMargin = 2.0;

// One value for every stage or one per stage.
absl::StatusOr<std::vector<double>> PerStage(
    const google::protobuf::RepeatedField<double>& values, int stages,
    const char* field, bool allow_infinity) {
  if (values.size() != 1 && values.size() != stages) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s must have 1 entry (for every stage) or %d (one "
                        "per stage), got %d",
                        field, stages, values.size()));
  }
  std::vector<double> out(stages, values[0]);
  if (values.size() == stages) out.assign(values.begin(), values.end());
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

// The request, checked.
struct ValidScap {
  // What building the automaton took, handed to the request's admission.
  std::unique_ptr<ServerMemory::Lease> build_memory;
  ResolvedAutomaton automaton;
  ResolvedEstimator estimator;
  int stage_length = 0;
  std::vector<int> lengths;
  std::vector<int32_t> starts;
  WorkLimits budget;  // max_results does not apply
  bool hard = false;
  std::vector<double> limits;  // hard
  AdmissibleMethod method;     // hard
  std::vector<double> betas;   // soft
};

absl::StatusOr<ValidScap> Validate(ServerState& state,
                                   const v1::ScapRequest& request) {
  ValidScap out;
  if (request.constraint_case() == v1::ScapRequest::CONSTRAINT_NOT_SET) {
    return absl::InvalidArgumentError(
        "constraint must be set: give hard or soft");
  }
  out.hard = request.constraint_case() == v1::ScapRequest::kHard;
  if (out.hard) {
    if (absl::Status s = CheckEnum(request.hard().method(), "hard.method");
        !s.ok()) {
      return s;
    }
  }
  absl::StatusOr<ResolvedAutomaton> automaton =
      ResolveAutomaton(request.automaton(), state.limits, [&](int64_t bytes) {
        return ReserveBuild(state, bytes, out.build_memory);
      });
  if (!automaton.ok()) return automaton.status();
  out.automaton = *std::move(automaton);
  const Automaton& m = *out.automaton.automaton;
  if (request.estimator().kind() == v1::ESTIMATOR_KIND_LZ76) {
    return absl::InvalidArgumentError(
        "estimator.kind: Scap needs BDM, got LZ76");
  }
  absl::StatusOr<ResolvedEstimator> estimator =
      ResolveEstimator(request.estimator(), *state.tables);
  if (!estimator.ok()) return estimator.status();
  out.estimator = *std::move(estimator);
  if (absl::Status s = CheckTableCoversActions(out.estimator, m.num_actions());
      !s.ok()) {
    return s;
  }
  out.stage_length =
      request.has_stage_length() ? request.stage_length() : kDefaultStageLength;
  if (absl::Status s = ScapSolver::CheckShape(m, out.stage_length); !s.ok()) {
    return s;
  }
  out.lengths = StageLengths(m.steps(), out.stage_length);
  const int stages = static_cast<int>(out.lengths.size());
  absl::StatusOr<CheckedBudget> budget =
      ToCoreBudget(request.budget(), state.limits, /*default_results=*/1);
  if (!budget.ok()) return budget.status();
  out.budget = budget->limits;
  if (AutomatonBytes(m) >= out.budget.max_memory_bytes) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "budget.max_memory_bytes = %d (or the server's --max_memory_bytes "
        "when unset) cannot hold this automaton (%d bytes) and its work",
        out.budget.max_memory_bytes, AutomatonBytes(m)));
  }

  absl::StatusOr<std::vector<int32_t>> starts = ResolveStarts(
      out.automaton, request.start_states(), request.start_cells());
  if (!starts.ok()) return starts.status();
  out.starts = *std::move(starts);

  if (out.hard) {
    const v1::ScapHard& hard = request.hard();
    absl::StatusOr<std::vector<double>> limits =
        PerStage(hard.limits(), stages, "hard.limits", true);
    if (!limits.ok()) return limits.status();
    out.limits = *std::move(limits);
    // +inf is allowed: the search then visits all of A^l, within the
    // request's budget.
    if (hard.has_margin() && !(hard.margin() >= 0)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("hard.margin must be >= 0, got %g", hard.margin()));
    }
    out.method.search = hard.method() == v1::ADMISSIBLE_METHOD_SEARCH;
    out.method.margin = hard.has_margin() ? hard.margin() : kDefaultMargin;
    if (!out.method.search) {
      // The classes of every stage length, counted without enumerating.
      for (int len : out.lengths) {
        const int64_t count = StageClasses::Count(m.num_actions(), len);
        const int64_t bytes = count * StageClasses::kPeakBytesPerClass;
        if (count > StageClasses::kDefaultMaxClasses ||
            bytes > out.budget.max_memory_bytes) {
          return absl::InvalidArgumentError(absl::StrFormat(
              "stage_length %d with %d actions has %d stage classes (about "
              "%d bytes to sort), more than this server handles (%d classes, "
              "budget.max_memory_bytes = %d); use a shorter stage_length or "
              "hard.method ADMISSIBLE_METHOD_SEARCH",
              len, m.num_actions(), count, bytes,
              StageClasses::kDefaultMaxClasses, out.budget.max_memory_bytes));
        }
      }
    }
  } else {
    absl::StatusOr<std::vector<double>> betas =
        PerStage(request.soft().betas(), stages, "soft.betas", false);
    if (!betas.ok()) return betas.status();
    out.betas = *std::move(betas);
    for (int k = 0; k < stages; ++k) {
      if (absl::Status s = CheckBeta(
              out.betas[k],
              MaxComplexityBits(*out.estimator.table,
                                out.estimator.bdm->config(), out.lengths[k]),
              m.reward_bound(), absl::StrFormat("soft.betas[%d]", k));
          !s.ok()) {
        return s;
      }
    }
  }

  const bool grid = out.automaton.grid.has_value();
  const int64_t result_bytes =
      512 + GridBytes(out.automaton) + ActionNamesBytes(m) +
      int64_t{stages} * 20 +
      (request.include_values()
           ? int64_t{m.num_states()} * (9 + (grid ? kCellBytes : 0))
           : 0) +
      static_cast<int64_t>(out.starts.size()) *
          (RunBytes(m, grid, request.include_action_names()) +
           int64_t{stages} * 9);
  if (absl::Status s = CheckResponseBytes(
          result_bytes, state.limits, "the ScapResult",
          "start_states, the horizon, or leave include_values and "
          "include_action_names unset");
      !s.ok()) {
    return s;
  }
  return out;
}

grpc::Status Failed(const absl::Status& status, const std::string& field) {
  // A stop of the request's own budget is reported as such; other errors
  // name the field whose work failed.
  if (absl::IsDeadlineExceeded(status) || absl::IsCancelled(status)) {
    return ToGrpc(status);
  }
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()),
                      absl::StrCat(field, ": ", status.message()));
}

}  // namespace

grpc::Status HandleScap(ServerState& state, grpc::ServerContext* context,
                        const v1::ScapRequest& request,
                        grpc::ServerWriter<v1::ScapResponse>* writer,
                        RequestLog& log) {
  const absl::Time start_time = absl::Now();
  absl::StatusOr<ValidScap> valid = Validate(state, request);
  if (!valid.ok()) return ToGrpc(valid.status());
  const Automaton& m = *valid->automaton.automaton;
  const int stages = static_cast<int>(valid->lengths.size());
  // The memory budget covers the automaton (charged now) and all the work.
  absl::StatusOr<std::unique_ptr<Admission>> admission =
      Admission::Admit(state, context, valid->budget.max_memory_bytes,
                       valid->budget.max_memory_bytes, valid->budget.max_nodes,
                       /*slot=*/true, std::move(valid->build_memory));
  if (!admission.ok()) return ToGrpc(admission.status());
  ActiveSearch active(state.metrics);
  WorkBudget& budget = (*admission)->budget();
  if (absl::Status s = budget.Charge(AutomatonBytes(m), "the automaton");
      !s.ok()) {
    return ToGrpc(s);
  }

  auto progress = [&](int k, int64_t admissible) {
    v1::ScapResponse event;
    v1::ScapStageProgress* p = event.mutable_progress();
    p->set_stage(k);
    p->set_stages(stages);
    p->set_admissible_sequences(admissible);
    p->set_elapsed_seconds(absl::ToDoubleSeconds(absl::Now() - start_time));
    if (!writer->Write(event)) budget.Cancel();
  };
  v1::ScapResponse final_event;
  v1::ScapResult* result = final_event.mutable_result();
  absl::StatusOr<ScapSolution> solution;
  if (valid->hard) {
    std::vector<std::shared_ptr<const AdmissibleSet>> sets(stages);
    for (int k = stages - 1; k >= 0; --k) {
      absl::StatusOr<std::shared_ptr<const AdmissibleSet>> set =
          CachedAdmissible(state, valid->estimator, m.num_actions(),
                           valid->lengths[k], valid->limits[k], valid->method,
                           budget);
      if (!set.ok()) {
        return Failed(set.status(), absl::StrFormat("hard.limits[%d]", k));
      }
      progress(k, static_cast<int64_t>((*set)->size()));
      sets[k] = *std::move(set);
    }
    std::vector<const AdmissibleSet*> views;
    for (const auto& s : sets) {
      views.push_back(s.get());
      result->add_admissible_sequences(static_cast<int64_t>(s->size()));
    }
    solution = ScapSolver::SolveHard(m, valid->stage_length, views,
                                     /*threads=*/1, &budget);
    log.Add("constraint", "hard");
  } else {
    solution = ScapSolver::SolveSoft(
        m, valid->stage_length, valid->estimator.table,
        valid->estimator.bdm->config(), valid->betas, /*threads=*/1, &budget);
    log.Add("constraint", "soft");
  }
  if (!solution.ok()) return Failed(solution.status(), "solving");
  for (int len : valid->lengths) result->add_stage_lengths(len);
  if (request.include_values()) {
    for (int s = 0; s < m.num_states(); ++s) {
      result->add_values(solution->Value(0, s));
    }
  }
  for (const std::string& name : m.action_names()) {
    result->add_action_names(name);
  }
  for (int32_t start : valid->starts) {
    v1::ScapPlan* plan = result->add_plans();
    plan->set_start_state(start);
    if (valid->automaton.grid.has_value()) {
      *plan->mutable_start_cell() = ToProto(
          GridCell(*valid->automaton.grid, static_cast<StateId>(start)));
    }
    absl::StatusOr<ScapPlan> extracted = solution->Extract(
        m, *valid->estimator.bdm, static_cast<StateId>(start));
    if (!extracted.ok()) {
      if (absl::IsFailedPrecondition(extracted.status())) continue;
      return ToGrpc(extracted.status());
    }
    plan->set_feasible(true);
    for (int a : extracted->actions) {
      plan->add_actions(a);
      if (request.include_action_names()) {
        plan->add_action_names(m.action_names()[a]);
      }
    }
    if (std::optional<std::string> digits =
            FormatDigits(extracted->actions, m.num_actions())) {
      plan->set_digits(*digits);
    }
    for (StateId s : extracted->states) plan->add_states(s);
    if (valid->automaton.grid.has_value()) {
      AppendCells(*valid->automaton.grid, extracted->states,
                  plan->mutable_cells());
    }
    plan->set_reward(extracted->reward);
    for (double c : extracted->stage_complexity) plan->add_stage_complexity(c);
    plan->set_objective(extracted->objective);
  }
  if (valid->automaton.grid.has_value()) {
    *result->mutable_grid() = GridAsBuilt(valid->automaton);
    if (request.include_values()) {
      AppendStateCells(*valid->automaton.grid, result->mutable_state_cells());
    }
  }
  result->set_elapsed_seconds(absl::ToDoubleSeconds(absl::Now() - start_time));
  writer->Write(final_event);
  log.Add("stages", stages);
  log.Add("states", m.num_states());
  return grpc::Status::OK;
}

}  // namespace kplan::server
