#include "server/planning_handlers.h"

#include <cmath>
#include <limits>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "core/planning/plan_search.h"
#include "core/planning/scap.h"
#include "server/automaton_mapping.h"
#include "server/estimator_mapping.h"
#include "server/planner_service.h"
#include "server/search_mapping.h"
#include "server/search_stream.h"

namespace kplan::server {
namespace {

grpc::Status Invalid(const std::string& message) {
  return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, message);
}

grpc::Status Busy(const ServerState& state) {
  return grpc::Status(
      grpc::StatusCode::RESOURCE_EXHAUSTED,
      absl::StrFormat("%d searches are running, this server's limit "
                      "(--max_concurrent_searches); retry later",
                      state.slots.capacity()));
}

std::string ConfigKey(const CtmTable& table, const BdmConfig& c) {
  return absl::StrCat(table.name(), "|", PartitionName(c.partition), "|",
                      c.block, "|", c.min_length, "|", c.shift);
}

absl::StatusOr<std::shared_ptr<const DpSolution>> CachedDp(
    ServerState& state, const ResolvedAutomaton& automaton) {
  return state.dp_cache.GetOrCompute(
      automaton.content_key,
      [&]() -> absl::StatusOr<std::shared_ptr<const DpSolution>> {
        absl::StatusOr<DpSolution> dp = DpSolution::Solve(*automaton.automaton);
        if (!dp.ok()) return dp.status();
        return std::make_shared<const DpSolution>(*std::move(dp));
      },
      [](const DpSolution& dp) { return dp.bytes(); });
}

// A start state given by the request, or the automaton's.
absl::StatusOr<int64_t> StartState(const ResolvedAutomaton& automaton, bool has,
                                   int32_t start) {
  if (!has) return automaton.automaton->start_state();
  if (absl::Status s = automaton.automaton->CheckStart(start, "start_state");
      !s.ok()) {
    return s;
  }
  return start;
}

// BDM estimator for searches; the table must cover every action.
absl::StatusOr<ResolvedEstimator> SearchEstimator(const ServerState& state,
                                                  const v1::Estimator& proto,
                                                  const Automaton& automaton) {
  if (proto.kind() == v1::ESTIMATOR_KIND_LZ76) {
    return absl::InvalidArgumentError(
        "estimator.kind: planning searches need BDM (its incremental bounds), "
        "got LZ76");
  }
  absl::StatusOr<ResolvedEstimator> resolved =
      ResolveEstimator(proto, *state.tables);
  if (!resolved.ok()) return resolved.status();
  if (resolved->table->alphabet() < automaton.num_actions()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "estimator.table %s has alphabet %d, fewer symbols than the "
        "automaton's %d actions",
        resolved->table->name(), resolved->table->alphabet(),
        automaton.num_actions()));
  }
  return resolved;
}

// Shared by Cops and Plan: everything up to a ready PlanSearch.
struct PreparedSearch {
  ResolvedAutomaton automaton;
  SearchBudget budget;
  absl::Duration interval;
  std::unique_ptr<PlanSearch> search;
};

absl::StatusOr<PreparedSearch> PrepareSearch(
    ServerState& state, grpc::ServerContext* context,
    const v1::Automaton& automaton_proto, const v1::Estimator& estimator_proto,
    const v1::SearchBudget& budget_proto, bool has_start, int32_t start,
    bool has_interval, int32_t interval_ms, SearchMode mode, double beta,
    RequestLog& log) {
  PreparedSearch out;
  absl::StatusOr<ResolvedAutomaton> automaton =
      ResolveAutomaton(automaton_proto, state.limits);
  if (!automaton.ok()) return automaton.status();
  out.automaton = *std::move(automaton);
  absl::StatusOr<ResolvedEstimator> estimator =
      SearchEstimator(state, estimator_proto, *out.automaton.automaton);
  if (!estimator.ok()) return estimator.status();
  absl::StatusOr<SearchBudget> budget =
      ToCoreBudget(budget_proto, state.limits, /*default_results=*/30);
  if (!budget.ok()) return budget.status();
  absl::StatusOr<absl::Duration> interval =
      ProgressInterval(has_interval, interval_ms);
  if (!interval.ok()) return interval.status();
  absl::StatusOr<int64_t> start_state =
      StartState(out.automaton, has_start, start);
  if (!start_state.ok()) return start_state.status();
  if (mode == SearchMode::kPsi && !(std::isfinite(beta) && beta >= 0)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("beta must be finite and >= 0, got %g", beta));
  }
  out.budget = *budget;
  out.budget.deadline = absl::FromChrono(context->deadline());
  out.interval = *interval;

  SearchOptions options;
  options.mode = mode;
  options.start_state = *start_state;
  options.bdm = estimator->bdm->config();
  options.beta = beta;
  options.budget = out.budget;
  SearchCaches caches;
  caches.chunk_pool = state.chunk_pool;
  absl::StatusOr<std::shared_ptr<const DpSolution>> dp =
      CachedDp(state, out.automaton);
  if (!dp.ok()) return dp.status();
  caches.dp = *dp;
  if (mode != SearchMode::kCopsPaper) {
    const uint32_t steps = out.automaton.automaton->steps();
    absl::StatusOr<std::shared_ptr<const CompletionBound>> bound =
        state.bound_cache.GetOrCompute(
            absl::StrCat(ConfigKey(*estimator->table, options.bdm), "|", steps),
            [&]() -> absl::StatusOr<std::shared_ptr<const CompletionBound>> {
              absl::StatusOr<CompletionBound> b =
                  CompletionBound::Create(estimator->table, options.bdm, steps);
              if (!b.ok()) return b.status();
              return std::make_shared<const CompletionBound>(*std::move(b));
            },
            [](const CompletionBound& b) { return b.bytes(); });
    if (!bound.ok()) return bound.status();
    caches.bound = *bound;
  }
  absl::StatusOr<std::unique_ptr<PlanSearch>> search =
      PlanSearch::Create(out.automaton.automaton, estimator->table,
                         std::move(options), std::move(caches));
  if (!search.ok()) return search.status();
  out.search = *std::move(search);
  log.Add("table", estimator->table->name());
  log.Add("states", out.automaton.automaton->num_states());
  log.Add("horizon", out.automaton.automaton->horizon());
  return out;
}

}  // namespace

grpc::Status HandleSolveOptimal(ServerState& state,
                                const v1::SolveOptimalRequest& request,
                                v1::SolveOptimalResponse* response,
                                RequestLog& log) {
  absl::StatusOr<ResolvedAutomaton> automaton =
      ResolveAutomaton(request.automaton(), state.limits);
  if (!automaton.ok()) return ToGrpc(automaton.status());
  absl::StatusOr<int64_t> start =
      StartState(*automaton, request.has_start_state(), request.start_state());
  if (!start.ok()) return ToGrpc(start.status());
  absl::StatusOr<std::shared_ptr<const DpSolution>> dp =
      CachedDp(state, *automaton);
  if (!dp.ok()) return ToGrpc(dp.status());
  const Automaton& m = *automaton->automaton;
  const StateId s0 = static_cast<StateId>(*start);
  response->set_value((*dp)->Value(0, s0));
  response->set_start_state(static_cast<int32_t>(s0));
  const OptimalSequenceCount paths = CountOptimalSequences(m, **dp, s0);
  response->set_optimal_sequences(paths.count);
  response->set_optimal_sequences_log2(paths.log2);
  response->set_tolerance((*dp)->tolerance());
  if (request.include_values()) {
    for (int s = 0; s < m.num_states(); ++s) {
      response->add_values((*dp)->Value(0, s));
    }
  }
  if (request.include_optimal_actions()) {
    for (int t = 0; t <= m.horizon(); ++t) {
      for (int s = 0; s < m.num_states(); ++s) {
        response->add_optimal_actions((*dp)->OptimalMask(t, s));
      }
    }
  }
  if (automaton->grid.has_value()) {
    *response->mutable_grid() = ToProto(*automaton->grid);
  }
  log.Add("states", m.num_states());
  log.Add("horizon", m.horizon());
  return grpc::Status::OK;
}

grpc::Status HandleCops(ServerState& state, grpc::ServerContext* context,
                        const v1::CopsRequest& request,
                        grpc::ServerWriter<v1::CopsResponse>* writer,
                        RequestLog& log) {
  SearchSlots::Lease lease(&state.slots);
  if (!lease.ok()) return Busy(state);
  // Before the search is built, so the gauge drops only once its memory is
  // freed (a reader of the gauge may then trust the process's RSS).
  ActiveSearch active(state.metrics);
  SearchMode mode;
  switch (request.mode()) {
    case v1::COPS_MODE_UNSPECIFIED:
    case v1::COPS_MODE_PAPER:
      mode = SearchMode::kCopsPaper;
      break;
    case v1::COPS_MODE_EXACT:
      mode = SearchMode::kCopsExact;
      break;
    default:
      return Invalid(absl::StrFormat("mode: unknown value %d", request.mode()));
  }
  log.Add("mode", std::string(SearchModeName(mode)));
  absl::StatusOr<PreparedSearch> prepared =
      PrepareSearch(state, context, request.automaton(), request.estimator(),
                    request.budget(), request.has_start_state(),
                    request.start_state(), request.has_progress_interval_ms(),
                    request.progress_interval_ms(), mode, 0.0, log);
  if (!prepared.ok()) return ToGrpc(prepared.status());
  return StreamSearch(context, *prepared->search, prepared->budget,
                      prepared->interval, prepared->automaton, writer, log,
                      state.metrics, "Cops");
}

grpc::Status HandlePlan(ServerState& state, grpc::ServerContext* context,
                        const v1::PlanRequest& request,
                        grpc::ServerWriter<v1::PlanResponse>* writer,
                        RequestLog& log) {
  SearchSlots::Lease lease(&state.slots);
  if (!lease.ok()) return Busy(state);
  // Before the search is built, so the gauge drops only once its memory is
  // freed (a reader of the gauge may then trust the process's RSS).
  ActiveSearch active(state.metrics);
  absl::StatusOr<PreparedSearch> prepared = PrepareSearch(
      state, context, request.automaton(), request.estimator(),
      request.budget(), request.has_start_state(), request.start_state(),
      request.has_progress_interval_ms(), request.progress_interval_ms(),
      SearchMode::kPsi, request.beta(), log);
  if (!prepared.ok()) return ToGrpc(prepared.status());
  log.Add("beta", absl::StrCat(request.beta()));
  return StreamSearch(context, *prepared->search, prepared->budget,
                      prepared->interval, prepared->automaton, writer, log,
                      state.metrics, "Plan");
}

}  // namespace kplan::server
