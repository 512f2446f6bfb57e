#include "server/planner_service.h"

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "core/budget/work_budget.h"
#include "core/complexity/symbols.h"
#include "core/planning/plan_search.h"
#include "core/requests/bfs_path.h"
#include "core/requests/build_cost.h"
#include "core/requests/scap_request.h"
#include "core/requests/search_request.h"
#include "core/requests/start_states.h"
#include "server/mapping.h"

namespace kplan::server {

// Everything a Cops or Plan request fixes, checked before it is admitted.
struct ValidSearch {
  // What building the automaton took, handed to the search's admission.
  std::unique_ptr<Capacity::Lease> build_memory;
  ResolvedAutomaton automaton;
  BuiltEstimator estimator;
  CheckedSearch search;
  bool include_action_names = false;
  // Cops with include_bfs_path: goes into the Summary.
  std::optional<PlanResult> bfs_path;
};

namespace {

// Writes what DriveSearch hands over as events of a Cops or Plan stream,
// and counts the nodes expanded in kplan_nodes_expanded_total{method} at
// every progress tick, so a scrape shows a running search advance (or
// stall on a slow reader).
template <typename Response>
class SearchWriter final : public SearchSink {
 public:
  SearchWriter(const ValidSearch& valid, grpc::ServerWriter<Response>* writer,
               Metrics* metrics, const char* method)
      : valid_(valid), writer_(writer), metrics_(metrics), method_(method) {}

  bool Solution(const PlanResult& result) override {
    Response event;
    FillSolution(result, valid_.automaton, valid_.include_action_names,
                 event.mutable_solution());
    return Write(event);
  }
  bool Progress(const SearchStats& stats) override {
    CountNodes(stats.nodes_expanded);
    Response event;
    FillProgress(stats, event.mutable_progress());
    return Write(event);
  }
  void CountNodes(int64_t nodes) {
    metrics_->AddNodes(method_, static_cast<double>(nodes - nodes_counted_));
    nodes_counted_ = nodes;
  }
  // The last event: stop_reason says why the search stopped. Not written
  // once the client is gone.
  void Summary(const PlanSearch& search, const SearchStats& stats) {
    if (gone_) return;
    Response event;
    v1::Summary* summary = event.mutable_summary();
    summary->set_stop_reason(ToProto(search.stop_reason()));
    FillProgress(stats, summary->mutable_progress());
    summary->set_optimal_reward(search.dp().Value(0, search.start_state()));
    summary->set_start_state(static_cast<int32_t>(search.start_state()));
    summary->set_bytes_per_node(static_cast<int64_t>(search.bytes_per_node()));
    const ResolvedAutomaton& automaton = valid_.automaton;
    if (automaton.grid.has_value()) {
      *summary->mutable_grid() = GridAsBuilt(automaton);
      *summary->mutable_start_cell() =
          ToProto(GridCell(*automaton.grid, search.start_state()));
    }
    for (const std::string& name : automaton.automaton->action_names()) {
      summary->add_action_names(name);
    }
    if (valid_.bfs_path.has_value()) {
      FillSolution(*valid_.bfs_path, automaton, valid_.include_action_names,
                   summary->mutable_bfs_path());
    }
    writer_->Write(event);
  }

 private:
  bool Write(const Response& event) {
    gone_ = !writer_->Write(event);
    return !gone_;
  }

  const ValidSearch& valid_;
  grpc::ServerWriter<Response>* writer_;
  Metrics* metrics_;
  const char* method_;
  int64_t nodes_counted_ = 0;
  bool gone_ = false;
};

// Writes what RunScap reports: each stage's progress event at once (a
// client gone cancels the work), the plans into the result.
class ScapWriter final : public ScapSink {
 public:
  ScapWriter(const ResolvedAutomaton& automaton, int stages, bool hard,
             bool include_action_names, absl::Time start_time,
             grpc::ServerWriter<v1::ScapResponse>* writer, WorkBudget& budget,
             v1::ScapResult* result)
      : automaton_(automaton),
        stages_(stages),
        include_action_names_(include_action_names),
        start_time_(start_time),
        writer_(writer),
        budget_(budget),
        result_(result) {
    if (hard) result->mutable_admissible_sequences()->Resize(stages, 0);
  }

  void StageReady(int stage, int64_t admissible_sequences) override {
    result_->set_admissible_sequences(stage, admissible_sequences);
    v1::ScapResponse event;
    v1::ScapStageProgress* p = event.mutable_progress();
    p->set_stage(stage);
    p->set_stages(stages_);
    p->set_admissible_sequences(admissible_sequences);
    p->set_elapsed_seconds(absl::ToDoubleSeconds(absl::Now() - start_time_));
    if (!writer_->Write(event)) budget_.Cancel();
  }
  void Plan(int32_t start, const ScapPlan* plan) override {
    FillScapPlan(start, plan, automaton_, include_action_names_,
                 result_->add_plans());
  }

 private:
  const ResolvedAutomaton& automaton_;
  const int stages_;
  const bool include_action_names_;
  const absl::Time start_time_;
  grpc::ServerWriter<v1::ScapResponse>* writer_;
  WorkBudget& budget_;
  v1::ScapResult* result_;
};

}  // namespace

PlannerService::PlannerService(const CtmTableSet* tables, ServerLimits limits,
                               CacheSizes caches, Metrics* metrics)
    : state_(tables, limits, caches, metrics) {}

grpc::Status PlannerService::EstimateComplexity(
    grpc::ServerContext* context, const v1::EstimateComplexityRequest* request,
    v1::EstimateComplexityResponse* response) {
  RequestLog log(context, "EstimateComplexity", state_.metrics);
  log.Add("sequences", request->sequences_size());
  if (!request->estimator().table().empty()) {
    log.Add("table", request->estimator().table());
  }
  const absl::Status status = [&]() -> absl::Status {
    const int n = request->sequences_size();
    if (n == 0) {
      return absl::InvalidArgumentError("sequences must not be empty");
    }
    const ServerLimits& limits = state_.limits;
    if (n > limits.max_batch_sequences) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "sequences has %d entries; the limit is %d per request", n,
          limits.max_batch_sequences));
    }
    absl::StatusOr<EstimatorRequest> asked = ToCore(request->estimator());
    if (!asked.ok()) return asked.status();
    absl::StatusOr<BuiltEstimator> built =
        BuildEstimator(*asked, *state_.tables);
    if (!built.ok()) return built.status();
    const BdmEstimator* bdm = built->bdm;
    const bool blocks = request->include_blocks();
    if (blocks && bdm == nullptr) {
      return absl::InvalidArgumentError(
          "include_blocks needs a BDM estimator, got LZ76");
    }
    if (absl::Status s = CheckResponseBytes(
            EstimateResponseBytes(request->sequences(),
                                  blocks ? bdm->config().block : 0),
            limits, "the response",
            "the sequences or leave include_blocks unset");
        !s.ok()) {
      return s;
    }
    WorkBudget budget(
        WorkLimits{.deadline = absl::FromChrono(context->deadline())}, nullptr,
        [context] { return context->IsCancelled(); });
    const int alphabet = built->estimator->alphabet();
    std::vector<BdmTerm> terms;
    std::vector<Symbol> symbols;
    for (int i = 0; i < n; ++i) {
      if (absl::Status s = budget.Check(); !s.ok()) return s;
      const std::string& digits = request->sequences(i);
      if (digits.empty()) {
        return absl::InvalidArgumentError(
            absl::StrFormat("sequences[%d] is empty", i));
      }
      if (digits.size() > static_cast<size_t>(limits.max_sequence_length)) {
        return absl::InvalidArgumentError(
            absl::StrFormat("sequences[%d] has %d symbols; the limit is %d", i,
                            digits.size(), limits.max_sequence_length));
      }
      if (absl::Status s = ParseDigits(digits, alphabet, &symbols); !s.ok()) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "sequences[%d]: %s of %s", i, s.message(),
            bdm != nullptr ? absl::StrCat("table ", bdm->table().name())
                           : std::string("the LZ76 estimator")));
      }
      v1::ComplexityResult* result = response->add_results();
      if (blocks) {
        absl::StatusOr<double> value = bdm->Estimate(symbols, &terms);
        if (!value.ok()) return value.status();
        result->set_value(*value);
        for (const BdmTerm& t : terms) {
          v1::BlockTerm* term = result->add_blocks();
          term->set_block(t.block);
          term->set_count(t.count);
          term->set_ctm_bits(t.ctm_bits);
        }
      } else if (bdm != nullptr) {
        result->set_value(bdm->EstimateUnchecked(symbols));
      } else {
        absl::StatusOr<double> value = built->estimator->Estimate(symbols);
        if (!value.ok()) return value.status();
        result->set_value(*value);
      }
    }
    *response->mutable_estimator() = ToProto(*built);
    return absl::OkStatus();
  }();
  if (!status.ok()) response->Clear();
  return log.Finish(status);
}

grpc::Status PlannerService::ListTables(grpc::ServerContext* context,
                                        const v1::ListTablesRequest* request,
                                        v1::ListTablesResponse* response) {
  RequestLog log(context, "ListTables", state_.metrics);
  for (const auto& table : state_.tables->List()) {
    FillTableInfo(*table, response->add_tables());
  }
  log.Add("tables", response->tables_size());
  return log.Finish(absl::OkStatus());
}

grpc::Status PlannerService::GetServerInfo(
    grpc::ServerContext* context, const v1::GetServerInfoRequest* request,
    v1::GetServerInfoResponse* response) {
  RequestLog log(context, "GetServerInfo", state_.metrics);
  response->set_version(KPLAN_VERSION);
  for (const auto& table : state_.tables->List()) {
    FillTableInfo(*table, response->add_tables());
  }
  FillLimits(state_.limits, response->mutable_limits());
  return log.Finish(absl::OkStatus());
}

grpc::Status PlannerService::SolveOptimal(
    grpc::ServerContext* context, const v1::SolveOptimalRequest* request,
    v1::SolveOptimalResponse* response) {
  RequestLog log(context, "SolveOptimal", state_.metrics);
  const absl::Status status = [&]() -> absl::Status {
    std::unique_ptr<Capacity::Lease> build;
    absl::StatusOr<ResolvedAutomaton> automaton = ResolveAutomaton(
        request->automaton(), state_.limits.max_automaton_size,
        [&](int64_t bytes) { return state_.ReserveBuild(bytes, build); });
    if (!automaton.ok()) return automaton.status();
    const Automaton& m = *automaton->automaton;
    std::optional<int64_t> start_state;
    std::optional<Cell> start_cell;
    StartOf(*request, start_state, start_cell);
    absl::StatusOr<StateId> start =
        ResolveStart(m, automaton->room(), start_state, start_cell,
                     "start_state", "start_cell");
    if (!start.ok()) return start.status();
    if (absl::Status s = CheckResponseBytes(
            SolveOptimalResponseBytes(*automaton, request->include_values(),
                                      request->include_optimal_actions()),
            state_.limits, "the response",
            "the automaton or leave include_values and "
            "include_optimal_actions unset");
        !s.ok()) {
      return s;
    }
    if (absl::Status s = CheckSolveMemory(m, state_.limits.max_memory_bytes);
        !s.ok()) {
      return s;
    }
    // No search slot, but its memory is reserved like any request's.
    absl::StatusOr<std::unique_ptr<Admission>> admission = Admission::Admit(
        state_, context, WorkLimits{.max_memory_bytes = SolveMemoryBytes(m)},
        /*slot=*/false, std::move(build));
    if (!admission.ok()) return admission.status();
    WorkBudget& budget = (*admission)->budget();
    if (absl::Status s = budget.Charge(AutomatonBytes(m), "the automaton");
        !s.ok()) {
      return s;
    }
    absl::StatusOr<std::shared_ptr<const DpSolution>> dp =
        state_.Dp(m, automaton->content_key, /*keep_all_values=*/false, budget);
    if (!dp.ok()) return dp.status();
    const StateId s0 = *start;
    response->set_value((*dp)->Value(0, s0));
    response->set_start_state(static_cast<int32_t>(s0));
    const OptimalSequenceCount paths = CountOptimalSequences(m, **dp, s0);
    response->set_optimal_sequences(paths.count);
    response->set_optimal_sequences_log2(paths.log2);
    response->set_tolerance((*dp)->tolerance());
    if (request->include_values()) {
      for (int s = 0; s < m.num_states(); ++s) {
        response->add_values((*dp)->Value(0, s));
      }
    }
    if (request->include_optimal_actions()) {
      for (int t = 0; t <= m.horizon(); ++t) {
        for (int s = 0; s < m.num_states(); ++s) {
          response->add_optimal_actions((*dp)->OptimalMask(t, s));
        }
      }
    }
    if (automaton->grid.has_value()) {
      *response->mutable_grid() = GridAsBuilt(*automaton);
      *response->mutable_start_cell() = ToProto(GridCell(*automaton->grid, s0));
      if (request->include_values()) {
        AppendStateCells(*automaton->grid, response->mutable_state_cells());
      }
    }
    log.Add("states", m.num_states());
    log.Add("horizon", m.horizon());
    return absl::OkStatus();
  }();
  if (!status.ok()) response->Clear();
  return log.Finish(status);
}

template <typename Request>
absl::StatusOr<ValidSearch> PlannerService::CheckSearchRequest(
    const Request& request, SearchMode mode, double beta) {
  ValidSearch out;
  out.include_action_names = request.include_action_names();
  absl::StatusOr<ResolvedAutomaton> automaton =
      ResolveAutomaton(request.automaton(), state_.limits.max_automaton_size,
                       [&](int64_t bytes) {
                         return state_.ReserveBuild(bytes, out.build_memory);
                       });
  if (!automaton.ok()) return automaton.status();
  out.automaton = *std::move(automaton);
  const Automaton& m = *out.automaton.automaton;
  absl::StatusOr<EstimatorRequest> asked = ToCore(request.estimator());
  if (!asked.ok()) return asked.status();
  absl::StatusOr<BuiltEstimator> estimator = BuildPlanningEstimator(
      *asked, *state_.tables, m.num_actions(),
      "planning searches need BDM (its incremental bounds)");
  if (!estimator.ok()) return estimator.status();
  out.estimator = *std::move(estimator);
  absl::StatusOr<CheckedSearch> search =
      CheckSearch(ToSearchRequest(request, mode, beta), m, out.automaton.room(),
                  out.estimator, state_.caps());
  if (!search.ok()) return search.status();
  out.search = *std::move(search);
  if (absl::Status s = CheckResponseBytes(
          RunBytes(m, out.automaton.grid.has_value(), out.include_action_names),
          state_.limits, "one Solution",
          "the horizon or leave include_action_names unset");
      !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckResponseBytes(
          SummaryBytes(out.automaton, /*bfs_path=*/false,
                       out.include_action_names),
          state_.limits, "the Summary", "the action names or the room");
      !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckSearchMemory(m, TraitsOf(mode).needs_all_values,
                                         out.search.limits.max_memory_bytes);
      !s.ok()) {
    return s;
  }
  return out;
}

template <typename Response>
absl::Status PlannerService::StreamSearch(grpc::ServerContext* context,
                                          ValidSearch& valid,
                                          grpc::ServerWriter<Response>* writer,
                                          RequestLog& log) {
  const Automaton& m = *valid.automaton.automaton;
  const SearchOptions& options = valid.search.options;
  // One budget for the whole request: the automaton (built) is charged now,
  // the DP while it is solved (a cached one is the cache's), the search as
  // it grows.
  absl::StatusOr<std::unique_ptr<Admission>> admission =
      Admission::Admit(state_, context, valid.search.limits, /*slot=*/true,
                       std::move(valid.build_memory));
  if (!admission.ok()) return admission.status();
  // Before the search is built, so the gauge drops only once its memory is
  // freed (a reader of the gauge may then trust the process's RSS).
  ActiveSearch active(state_.metrics);
  WorkBudget& budget = (*admission)->budget();
  if (absl::Status s = budget.Charge(AutomatonBytes(m), "the automaton");
      !s.ok()) {
    return s;
  }
  SearchCaches caches;
  caches.chunk_pool = state_.chunk_pool;
  absl::StatusOr<std::shared_ptr<const DpSolution>> dp =
      state_.Dp(m, valid.automaton.content_key,
                TraitsOf(options.mode).needs_all_values, budget);
  if (!dp.ok()) return dp.status();
  caches.dp = *dp;
  if (TraitsOf(options.mode).needs_bound) {
    absl::StatusOr<std::shared_ptr<const CompletionBound>> bound =
        state_.Bound(valid.estimator, static_cast<uint32_t>(m.steps()), budget);
    if (!bound.ok()) return bound.status();
    caches.bound = *bound;
  }
  absl::StatusOr<std::unique_ptr<PlanSearch>> search =
      PlanSearch::Create(valid.automaton.automaton, valid.estimator.table,
                         options, std::move(caches), &budget);
  if (!search.ok()) return search.status();
  log.Add("table", valid.estimator.table->name());
  log.Add("states", m.num_states());
  log.Add("horizon", m.horizon());
  SearchWriter<Response> sink(valid, writer, state_.metrics, log.method());
  const SearchStats stats =
      DriveSearch(**search, valid.search.progress_interval, sink);
  sink.CountNodes(stats.nodes_expanded);
  sink.Summary(**search, stats);
  log.Add("solutions", stats.results);
  log.Add("nodes", stats.nodes_expanded);
  log.Add("stop", std::string(StopReasonName((*search)->stop_reason())));
  return SearchStatus((*search)->stop_reason(), stats.results);
}

grpc::Status PlannerService::Cops(
    grpc::ServerContext* context, const v1::CopsRequest* request,
    grpc::ServerWriter<v1::CopsResponse>* writer) {
  RequestLog log(context, "Cops", state_.metrics);
  return log.Finish([&]() -> absl::Status {
    if (absl::Status s = CheckEnum(request->mode(), "mode"); !s.ok()) return s;
    const SearchMode mode = request->mode() == v1::COPS_MODE_EXACT
                                ? SearchMode::kCopsExact
                                : SearchMode::kCopsPaper;
    log.Add("mode", std::string(SearchModeName(mode)));
    absl::StatusOr<ValidSearch> valid =
        CheckSearchRequest(*request, mode, /*beta=*/0.0);
    if (!valid.ok()) return valid.status();
    if (request->include_bfs_path()) {
      absl::StatusOr<PlanResult> path = BfsPath(
          *valid->automaton.automaton, valid->automaton.room(),
          valid->search.options.start_state, *valid->estimator.estimator);
      if (!path.ok()) return path.status();
      if (absl::Status s = CheckResponseBytes(
              SummaryBytes(valid->automaton, /*bfs_path=*/true,
                           valid->include_action_names),
              state_.limits, "the Summary with bfs_path",
              "the map or leave include_bfs_path unset");
          !s.ok()) {
        return s;
      }
      valid->bfs_path = *std::move(path);
    }
    return StreamSearch(context, *valid, writer, log);
  }());
}

grpc::Status PlannerService::Plan(
    grpc::ServerContext* context, const v1::PlanRequest* request,
    grpc::ServerWriter<v1::PlanResponse>* writer) {
  RequestLog log(context, "Plan", state_.metrics);
  return log.Finish([&]() -> absl::Status {
    absl::StatusOr<ValidSearch> valid =
        CheckSearchRequest(*request, SearchMode::kPsi, request->beta());
    if (!valid.ok()) return valid.status();
    log.Add("beta", absl::StrCat(request->beta()));
    return StreamSearch(context, *valid, writer, log);
  }());
}

grpc::Status PlannerService::Scap(
    grpc::ServerContext* context, const v1::ScapRequest* request,
    grpc::ServerWriter<v1::ScapResponse>* writer) {
  RequestLog log(context, "Scap", state_.metrics);
  return log.Finish([&]() -> absl::Status {
    const absl::Time start_time = absl::Now();
    // Every fixed property of the request (enums, sizes, start states, the
    // response's size) is checked before admission.
    absl::StatusOr<ScapRequest> asked_scap = ToCore(*request);
    if (!asked_scap.ok()) return asked_scap.status();
    std::unique_ptr<Capacity::Lease> build;
    absl::StatusOr<ResolvedAutomaton> automaton = ResolveAutomaton(
        request->automaton(), state_.limits.max_automaton_size,
        [&](int64_t bytes) { return state_.ReserveBuild(bytes, build); });
    if (!automaton.ok()) return automaton.status();
    const Automaton& m = *automaton->automaton;
    absl::StatusOr<EstimatorRequest> asked = ToCore(request->estimator());
    if (!asked.ok()) return asked.status();
    absl::StatusOr<BuiltEstimator> estimator = BuildPlanningEstimator(
        *asked, *state_.tables, m.num_actions(), "Scap needs BDM");
    if (!estimator.ok()) return estimator.status();
    // budget.max_results does not apply.
    absl::StatusOr<CheckedBudget> limits = CheckBudget(
        ToCore(request->budget()), state_.caps(), kDefaultSearchResults);
    if (!limits.ok()) return limits.status();
    const int64_t memory_bytes = limits->limits.max_memory_bytes;
    if (absl::Status s = CheckScapMemory(m, memory_bytes); !s.ok()) return s;
    absl::StatusOr<std::vector<int32_t>> starts =
        ResolveStarts(m, automaton->room(), request->start_states(),
                      ToCore(request->start_cells()));
    if (!starts.ok()) return starts.status();
    absl::StatusOr<ScapStages> stages =
        CheckScap(*asked_scap, m, *estimator->bdm, memory_bytes);
    if (!stages.ok()) return stages.status();
    if (absl::Status s = CheckResponseBytes(
            ScapResultBytes(*automaton, stages->count(),
                            static_cast<int64_t>(starts->size()),
                            request->include_values(),
                            request->include_action_names()),
            state_.limits, "the ScapResult",
            "start_states, the horizon, or leave include_values and "
            "include_action_names unset");
        !s.ok()) {
      return s;
    }
    // The memory budget covers the automaton (charged now) and all the work.
    absl::StatusOr<std::unique_ptr<Admission>> admission = Admission::Admit(
        state_, context, limits->limits, /*slot=*/true, std::move(build));
    if (!admission.ok()) return admission.status();
    ActiveSearch active(state_.metrics);
    WorkBudget& budget = (*admission)->budget();
    if (absl::Status s = budget.Charge(AutomatonBytes(m), "the automaton");
        !s.ok()) {
      return s;
    }
    log.Add("constraint", stages->hard ? "hard" : "soft");
    v1::ScapResponse final_event;
    v1::ScapResult* result = final_event.mutable_result();
    ScapWriter sink(*automaton, stages->count(), stages->hard,
                    request->include_action_names(), start_time, writer, budget,
                    result);
    absl::StatusOr<ScapSolution> solution = RunScap(
        *stages, m, *estimator->bdm, estimator->table, *starts,
        [&](int length, double limit, const AdmissibleMethod& method) {
          return state_.Admissible(*estimator, m.num_actions(), length, limit,
                                   method, budget);
        },
        sink, budget);
    if (!solution.ok()) return solution.status();
    for (int len : stages->lengths) result->add_stage_lengths(len);
    if (request->include_values()) {
      for (int s = 0; s < m.num_states(); ++s) {
        result->add_values(solution->Value(0, s));
      }
    }
    for (const std::string& name : m.action_names()) {
      result->add_action_names(name);
    }
    if (automaton->grid.has_value()) {
      *result->mutable_grid() = GridAsBuilt(*automaton);
      if (request->include_values()) {
        AppendStateCells(*automaton->grid, result->mutable_state_cells());
      }
    }
    result->set_elapsed_seconds(
        absl::ToDoubleSeconds(absl::Now() - start_time));
    writer->Write(final_event);
    log.Add("stages", stages->count());
    log.Add("states", m.num_states());
    return absl::OkStatus();
  }());
}

}  // namespace kplan::server
