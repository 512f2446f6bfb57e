// Scap: stage-wise complexity-aware dynamic programming (hard and soft).
//
// Maps the request to core's ScapRequest (core/requests/scap_request.h),
// whose rules, like every other fixed property of the request (enums,
// sizes, start states, the response's size), are checked before admission;
// then writes what RunScap reports, under the request's WorkBudget (which
// stops the work at the deadline, on cancellation and at the memory
// budget): a progress event per stage, then the result with a plan per
// start.
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "core/complexity/symbols.h"
#include "core/requests/build_cost.h"
#include "core/requests/scap_request.h"
#include "core/requests/start_states.h"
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

// REQUIRES: the constraint is set.
ScapRequest ToScapRequest(const v1::ScapRequest& proto) {
  ScapRequest out;
  if (proto.has_stage_length()) out.stage_length = proto.stage_length();
  out.hard = proto.constraint_case() == v1::ScapRequest::kHard;
  if (out.hard) {
    const v1::ScapHard& hard = proto.hard();
    out.limits.assign(hard.limits().begin(), hard.limits().end());
    out.search = hard.method() == v1::ADMISSIBLE_METHOD_SEARCH;
    if (hard.has_margin()) out.margin = hard.margin();
  } else {
    out.betas.assign(proto.soft().betas().begin(), proto.soft().betas().end());
  }
  return out;
}

// The request, checked.
struct ValidScap {
  // What building the automaton took, handed to the request's admission.
  std::unique_ptr<ServerMemory::Lease> build_memory;
  ResolvedAutomaton automaton;
  ResolvedEstimator estimator;
  std::vector<int32_t> starts;
  WorkLimits budget;  // max_results does not apply
  ScapStages stages;
};

absl::StatusOr<ValidScap> Validate(ServerState& state,
                                   const v1::ScapRequest& request) {
  ValidScap out;
  if (request.constraint_case() == v1::ScapRequest::CONSTRAINT_NOT_SET) {
    return absl::InvalidArgumentError(
        "constraint must be set: give hard or soft");
  }
  if (request.constraint_case() == v1::ScapRequest::kHard) {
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

  absl::StatusOr<std::vector<int32_t>> starts =
      ResolveStarts(m, out.automaton.room(), request.start_states(),
                    ToCore(request.start_cells()));
  if (!starts.ok()) return starts.status();
  out.starts = *std::move(starts);
  absl::StatusOr<ScapStages> stages =
      CheckScap(ToScapRequest(request), m, *out.estimator.bdm,
                out.budget.max_memory_bytes);
  if (!stages.ok()) return stages.status();
  out.stages = *std::move(stages);
  if (absl::Status s = CheckResponseBytes(
          ScapResultBytes(out.automaton, out.stages.count(),
                          static_cast<int64_t>(out.starts.size()),
                          request.include_values(),
                          request.include_action_names()),
          state.limits, "the ScapResult",
          "start_states, the horizon, or leave include_values and "
          "include_action_names unset");
      !s.ok()) {
    return s;
  }
  return out;
}

// Writes what RunScap reports: each stage's progress event at once (a
// client gone cancels the work), the plans into the result.
class ScapWriter final : public ScapSink {
 public:
  ScapWriter(const ValidScap& valid, bool include_action_names,
             absl::Time start_time,
             grpc::ServerWriter<v1::ScapResponse>* writer, WorkBudget& budget,
             v1::ScapResult* result)
      : valid_(valid),
        include_action_names_(include_action_names),
        start_time_(start_time),
        writer_(writer),
        budget_(budget),
        result_(result) {
    if (valid.stages.hard) {
      result->mutable_admissible_sequences()->Resize(valid.stages.count(), 0);
    }
  }

  void StageReady(int stage, int64_t admissible_sequences) override {
    result_->set_admissible_sequences(stage, admissible_sequences);
    v1::ScapResponse event;
    v1::ScapStageProgress* p = event.mutable_progress();
    p->set_stage(stage);
    p->set_stages(valid_.stages.count());
    p->set_admissible_sequences(admissible_sequences);
    p->set_elapsed_seconds(absl::ToDoubleSeconds(absl::Now() - start_time_));
    if (!writer_->Write(event)) budget_.Cancel();
  }

  void Plan(int32_t start, const ScapPlan* plan) override {
    const Automaton& m = *valid_.automaton.automaton;
    const GridSpec* grid = valid_.automaton.room();
    v1::ScapPlan* out = result_->add_plans();
    out->set_start_state(start);
    if (grid != nullptr) {
      *out->mutable_start_cell() =
          ToProto(GridCell(*grid, static_cast<StateId>(start)));
    }
    if (plan == nullptr) return;
    out->set_feasible(true);
    for (int a : plan->actions) {
      out->add_actions(a);
      if (include_action_names_) out->add_action_names(m.action_names()[a]);
    }
    if (std::optional<std::string> digits =
            FormatDigits(plan->actions, m.num_actions())) {
      out->set_digits(*digits);
    }
    for (StateId s : plan->states) out->add_states(s);
    if (grid != nullptr) {
      AppendCells(*grid, plan->states, out->mutable_cells());
    }
    out->set_reward(plan->reward);
    for (double c : plan->stage_complexity) out->add_stage_complexity(c);
    out->set_objective(plan->objective);
  }

 private:
  const ValidScap& valid_;
  const bool include_action_names_;
  const absl::Time start_time_;
  grpc::ServerWriter<v1::ScapResponse>* writer_;
  WorkBudget& budget_;
  v1::ScapResult* result_;
};

}  // namespace

grpc::Status HandleScap(ServerState& state, grpc::ServerContext* context,
                        const v1::ScapRequest& request,
                        grpc::ServerWriter<v1::ScapResponse>* writer,
                        RequestLog& log) {
  const absl::Time start_time = absl::Now();
  absl::StatusOr<ValidScap> valid = Validate(state, request);
  if (!valid.ok()) return ToGrpc(valid.status());
  const Automaton& m = *valid->automaton.automaton;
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

  log.Add("constraint", valid->stages.hard ? "hard" : "soft");
  v1::ScapResponse final_event;
  v1::ScapResult* result = final_event.mutable_result();
  ScapWriter sink(*valid, request.include_action_names(), start_time, writer,
                  budget, result);
  absl::StatusOr<ScapSolution> solution = RunScap(
      valid->stages, m, *valid->estimator.bdm, valid->estimator.table,
      valid->starts,
      [&](int length, double limit, const AdmissibleMethod& method) {
        return CachedAdmissible(state, valid->estimator, m.num_actions(),
                                length, limit, method, budget);
      },
      sink, budget);
  if (!solution.ok()) return ToGrpc(solution.status());
  for (int len : valid->stages.lengths) result->add_stage_lengths(len);
  if (request.include_values()) {
    for (int s = 0; s < m.num_states(); ++s) {
      result->add_values(solution->Value(0, s));
    }
  }
  for (const std::string& name : m.action_names()) {
    result->add_action_names(name);
  }
  if (valid->automaton.grid.has_value()) {
    *result->mutable_grid() = GridAsBuilt(valid->automaton);
    if (request.include_values()) {
      AppendStateCells(*valid->automaton.grid, result->mutable_state_cells());
    }
  }
  result->set_elapsed_seconds(absl::ToDoubleSeconds(absl::Now() - start_time));
  writer->Write(final_event);
  log.Add("stages", valid->stages.count());
  log.Add("states", m.num_states());
  return grpc::Status::OK;
}

}  // namespace kplan::server
