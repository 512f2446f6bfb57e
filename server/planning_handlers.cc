#include "server/planning_handlers.h"

#include <cmath>
#include <limits>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "core/planning/objective_bounds.h"
#include "core/planning/plan_search.h"
#include "core/requests/bfs_path.h"
#include "core/requests/build_cost.h"
#include "core/requests/start_states.h"
#include "server/admission.h"
#include "server/automaton_mapping.h"
#include "server/cached_values.h"
#include "server/enum_check.h"
#include "server/estimator_mapping.h"
#include "server/planner_service.h"
#include "server/request_sizes.h"
#include "server/search_mapping.h"
#include "server/search_stream.h"

namespace kplan::server {
namespace {

// The request's start_state or start_cell (null when unset).
template <typename Request>
std::optional<int32_t> StartStateField(const Request& request) {
  if (!request.has_start_state()) return std::nullopt;
  return request.start_state();
}
template <typename Request>
const v1::Cell* StartCellField(const Request& request) {
  return request.has_start_cell() ? &request.start_cell() : nullptr;
}

absl::StatusOr<StateId> StartState(const ResolvedAutomaton& automaton,
                                   std::optional<int32_t> state,
                                   const v1::Cell* cell) {
  return ResolveStart(
      *automaton.automaton, automaton.room(), state,
      cell != nullptr ? std::optional(ToCore(*cell)) : std::nullopt,
      "start_state", "start_cell");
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
  if (absl::Status s =
          CheckTableCoversActions(*resolved, automaton.num_actions());
      !s.ok()) {
    return s;
  }
  return resolved;
}

// Only the R - beta K search (Plan) reads V_t beyond t = 0.
bool KeepAllValues(SearchMode mode) { return TraitsOf(mode).needs_all_values; }

// Everything a Cops or Plan request fixes, checked before it is admitted.
struct ValidSearch {
  // What building the automaton took, handed to the search's admission.
  std::unique_ptr<ServerMemory::Lease> build_memory;
  ResolvedAutomaton automaton;
  ResolvedEstimator estimator;
  SearchOptions options;
  absl::Duration interval;
  // The request's budget (its memory covers automaton + DP + search).
  WorkLimits limits;
};

struct SearchFields {
  const v1::Automaton* automaton;
  const v1::Estimator* estimator;
  const v1::SearchBudget* budget;
  std::optional<int32_t> start_state;
  const v1::Cell* start_cell;  // null when unset
  bool has_interval;
  int32_t interval_ms;
  SearchMode mode;
  double beta;
  bool include_action_names;
};

absl::StatusOr<ValidSearch> ValidateSearch(ServerState& state,
                                           grpc::ServerContext* context,
                                           const SearchFields& f) {
  ValidSearch out;
  absl::StatusOr<ResolvedAutomaton> automaton =
      ResolveAutomaton(*f.automaton, state.limits, [&](int64_t bytes) {
        return ReserveBuild(state, bytes, out.build_memory);
      });
  if (!automaton.ok()) return automaton.status();
  out.automaton = *std::move(automaton);
  const Automaton& m = *out.automaton.automaton;
  absl::StatusOr<ResolvedEstimator> estimator =
      SearchEstimator(state, *f.estimator, m);
  if (!estimator.ok()) return estimator.status();
  out.estimator = *std::move(estimator);
  absl::StatusOr<CheckedBudget> budget =
      ToCoreBudget(*f.budget, state.limits, /*default_results=*/30);
  if (!budget.ok()) return budget.status();
  absl::StatusOr<absl::Duration> interval =
      ProgressInterval(f.has_interval, f.interval_ms);
  if (!interval.ok()) return interval.status();
  out.interval = *interval;
  absl::StatusOr<StateId> start_state =
      StartState(out.automaton, f.start_state, f.start_cell);
  if (!start_state.ok()) return start_state.status();
  if (f.mode == SearchMode::kPsi) {
    if (absl::Status s =
            CheckBeta(f.beta,
                      MaxComplexityBits(*out.estimator.table,
                                        out.estimator.bdm->config(), m.steps()),
                      m.reward_bound(), "beta");
        !s.ok()) {
      return s;
    }
  }
  const bool grid = out.automaton.grid.has_value();
  if (absl::Status s = CheckResponseBytes(
          RunBytes(m, grid, f.include_action_names), state.limits,
          "one Solution", "the horizon or leave include_action_names unset");
      !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckResponseBytes(
          SummaryBytes(out.automaton, /*bfs_path=*/false,
                       f.include_action_names),
          state.limits, "the Summary", "the action names or the room");
      !s.ok()) {
    return s;
  }
  // The memory budget covers all the request holds: its automaton, the DP
  // and the search (so that the server's caps add up: concurrency x
  // --max_memory_bytes fits the bound). Each is charged to the one budget
  // (RunSearch); refused here if the first two leave no room.
  const int64_t fixed =
      AutomatonBytes(m) + DpSolution::BytesFor(m.num_states(), m.horizon(),
                                               m.num_actions(),
                                               KeepAllValues(f.mode));
  if (fixed >= budget->limits.max_memory_bytes) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "budget.max_memory_bytes = %d (or the server's --max_memory_bytes "
        "when unset) cannot hold this automaton and its dynamic programming "
        "(%d bytes) and a search; raise it or shrink the automaton",
        budget->limits.max_memory_bytes, fixed));
  }
  out.options.mode = f.mode;
  out.options.start_state = *start_state;
  out.options.bdm = out.estimator.bdm->config();
  out.options.beta = f.beta;
  out.options.max_results = budget->max_results;
  out.limits = budget->limits;
  return out;
}

grpc::Status Refused(const absl::Status& status) { return ToGrpc(status); }

// Admits a validated search, builds it from the caches and streams it.
template <typename Response>
grpc::Status RunSearch(ServerState& state, grpc::ServerContext* context,
                       ValidSearch& valid, bool include_action_names,
                       const PlanResult* bfs_path,
                       grpc::ServerWriter<Response>* writer, RequestLog& log,
                       const char* method) {
  const Automaton& m = *valid.automaton.automaton;
  const bool keep_all_values = KeepAllValues(valid.options.mode);
  // One budget for the whole request: the automaton (built) is charged now,
  // the DP while it is solved (a cached one is the cache's), the search as
  // it grows.
  const int64_t memory_bytes = valid.limits.max_memory_bytes;
  absl::StatusOr<std::unique_ptr<Admission>> admission = Admission::Admit(
      state, context, memory_bytes, memory_bytes, valid.limits.max_nodes,
      /*slot=*/true, std::move(valid.build_memory));
  if (!admission.ok()) return Refused(admission.status());
  // Before the search is built, so the gauge drops only once its memory is
  // freed (a reader of the gauge may then trust the process's RSS).
  ActiveSearch active(state.metrics);
  WorkBudget& budget = (*admission)->budget();
  if (absl::Status s = budget.Charge(AutomatonBytes(m), "the automaton");
      !s.ok()) {
    return ToGrpc(s);
  }
  SearchCaches caches;
  caches.chunk_pool = state.chunk_pool;
  absl::StatusOr<std::shared_ptr<const DpSolution>> dp =
      CachedDp(state, valid.automaton, keep_all_values, budget);
  if (!dp.ok()) return ToGrpc(dp.status());
  caches.dp = *dp;
  if (TraitsOf(valid.options.mode).needs_bound) {
    absl::StatusOr<std::shared_ptr<const CompletionBound>> bound = CachedBound(
        state, valid.estimator,
        static_cast<uint32_t>(valid.automaton.automaton->steps()), budget);
    if (!bound.ok()) return ToGrpc(bound.status());
    caches.bound = *bound;
  }
  absl::StatusOr<std::unique_ptr<PlanSearch>> search =
      PlanSearch::Create(valid.automaton.automaton, valid.estimator.table,
                         valid.options, std::move(caches), &budget);
  if (!search.ok()) return ToGrpc(search.status());
  log.Add("table", valid.estimator.table->name());
  log.Add("states", valid.automaton.automaton->num_states());
  log.Add("horizon", valid.automaton.automaton->horizon());
  return StreamSearch(**search, valid.interval, valid.automaton,
                      include_action_names, bfs_path, writer, log,
                      state.metrics, method);
}

}  // namespace

grpc::Status HandleSolveOptimal(ServerState& state,
                                grpc::ServerContext* context,
                                const v1::SolveOptimalRequest& request,
                                v1::SolveOptimalResponse* response,
                                RequestLog& log) {
  std::unique_ptr<ServerMemory::Lease> build_memory;
  absl::StatusOr<ResolvedAutomaton> automaton = ResolveAutomaton(
      request.automaton(), state.limits,
      [&](int64_t bytes) { return ReserveBuild(state, bytes, build_memory); });
  if (!automaton.ok()) return ToGrpc(automaton.status());
  absl::StatusOr<StateId> start =
      StartState(*automaton, StartStateField(request), StartCellField(request));
  if (!start.ok()) return ToGrpc(start.status());
  const Automaton& m = *automaton->automaton;
  if (absl::Status s = CheckResponseBytes(
          SolveOptimalResponseBytes(*automaton, request.include_values(),
                                    request.include_optimal_actions()),
          state.limits, "the response",
          "the automaton or leave include_values and include_optimal_actions "
          "unset");
      !s.ok()) {
    return ToGrpc(s);
  }
  // No search slot, but its memory is reserved like any request's and held
  // to the per-request cap (a stationary automaton's horizon is bounded by
  // the DP's memory, not by --max_automaton_size).
  // V_0 and the masks are all it reads.
  const int64_t dp_bytes =
      DpSolution::BytesFor(m.num_states(), m.horizon(), m.num_actions(),
                           /*keep_all_values=*/false);
  if (AutomatonBytes(m) + dp_bytes > state.limits.max_memory_bytes) {
    return ToGrpc(absl::InvalidArgumentError(absl::StrFormat(
        "the automaton and its dynamic programming would take %d bytes, more "
        "than this server's --max_memory_bytes = %d; shrink the automaton or "
        "its horizon",
        AutomatonBytes(m) + dp_bytes, state.limits.max_memory_bytes)));
  }
  absl::StatusOr<std::unique_ptr<Admission>> admission = Admission::Admit(
      state, context, AutomatonBytes(m) + dp_bytes, dp_bytes,
      /*max_nodes=*/0, /*slot=*/false, std::move(build_memory));
  if (!admission.ok()) return ToGrpc(admission.status());
  absl::StatusOr<std::shared_ptr<const DpSolution>> dp = CachedDp(
      state, *automaton, /*keep_all_values=*/false, (*admission)->budget());
  if (!dp.ok()) return ToGrpc(dp.status());
  const StateId s0 = *start;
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
    *response->mutable_grid() = GridAsBuilt(*automaton);
    *response->mutable_start_cell() = ToProto(GridCell(*automaton->grid, s0));
    if (request.include_values()) {
      AppendStateCells(*automaton->grid, response->mutable_state_cells());
    }
  }
  log.Add("states", m.num_states());
  log.Add("horizon", m.horizon());
  return grpc::Status::OK;
}

grpc::Status HandleCops(ServerState& state, grpc::ServerContext* context,
                        const v1::CopsRequest& request,
                        grpc::ServerWriter<v1::CopsResponse>* writer,
                        RequestLog& log) {
  if (absl::Status s = CheckEnum(request.mode(), "mode"); !s.ok()) {
    return ToGrpc(s);
  }
  const SearchMode mode = request.mode() == v1::COPS_MODE_EXACT
                              ? SearchMode::kCopsExact
                              : SearchMode::kCopsPaper;
  log.Add("mode", std::string(SearchModeName(mode)));
  absl::StatusOr<ValidSearch> valid = ValidateSearch(
      state, context,
      SearchFields{&request.automaton(), &request.estimator(),
                   &request.budget(), StartStateField(request),
                   StartCellField(request), request.has_progress_interval_ms(),
                   request.progress_interval_ms(), mode, 0.0,
                   request.include_action_names()});
  if (!valid.ok()) return ToGrpc(valid.status());
  std::optional<PlanResult> bfs_path;
  if (request.include_bfs_path()) {
    absl::StatusOr<PlanResult> path =
        BfsPath(*valid->automaton.automaton, valid->automaton.room(),
                valid->options.start_state, *valid->estimator.estimator);
    if (!path.ok()) return ToGrpc(path.status());
    if (absl::Status s =
            CheckResponseBytes(SummaryBytes(valid->automaton, /*bfs_path=*/true,
                                            request.include_action_names()),
                               state.limits, "the Summary with bfs_path",
                               "the map or leave include_bfs_path unset");
        !s.ok()) {
      return ToGrpc(s);
    }
    bfs_path = *std::move(path);
  }
  return RunSearch(state, context, *valid, request.include_action_names(),
                   bfs_path.has_value() ? &*bfs_path : nullptr, writer, log,
                   "Cops");
}

grpc::Status HandlePlan(ServerState& state, grpc::ServerContext* context,
                        const v1::PlanRequest& request,
                        grpc::ServerWriter<v1::PlanResponse>* writer,
                        RequestLog& log) {
  absl::StatusOr<ValidSearch> valid = ValidateSearch(
      state, context,
      SearchFields{&request.automaton(), &request.estimator(),
                   &request.budget(), StartStateField(request),
                   StartCellField(request), request.has_progress_interval_ms(),
                   request.progress_interval_ms(), SearchMode::kPsi,
                   request.beta(), request.include_action_names()});
  if (!valid.ok()) return ToGrpc(valid.status());
  log.Add("beta", absl::StrCat(request.beta()));
  return RunSearch(state, context, *valid, request.include_action_names(),
                   /*bfs_path=*/nullptr, writer, log, "Plan");
}

}  // namespace kplan::server
