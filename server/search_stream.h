// StreamSearch: drives a PlanSearch and streams what it finds.
//
// Loops "while the search has not stopped": each Step() expands up to
// kCheckInterval nodes; a found sequence is written at once; a Progress
// event goes out every `interval`. Client cancellation (or the server
// cancelling calls at shutdown) stops the search through its WorkBudget,
// whose poll hook asks the call at most every WorkBudget::kPollInterval (see
// Admission); a failed write cancels it at once. Writes
// block while the client is not reading (HTTP/2 flow control), which pauses
// the search instead of buffering results without bound. Solutions carry
// action names only when `include_action_names`; the Summary always has
// them, once. The last event is the Summary (stop_reason says why the search
// stopped); the status is OK for budget stops too (see FinalStatus).
// kplan_nodes_expanded_total{method} grows at every progress tick, so a
// scrape shows a running search advance (or stall on a slow reader).
// `bfs_path` (may be null) goes into the Summary as bfs_path.
#ifndef KPLAN_SERVER_SEARCH_STREAM_H_
#define KPLAN_SERVER_SEARCH_STREAM_H_

#include "absl/time/clock.h"
#include "core/planning/plan_search.h"
#include "grpcpp/grpcpp.h"
#include "server/automaton_mapping.h"
#include "server/metrics.h"
#include "server/request_log.h"
#include "server/search_mapping.h"

namespace kplan::server {

template <typename Response>
grpc::Status StreamSearch(PlanSearch& search, absl::Duration interval,
                          const ResolvedAutomaton& automaton,
                          bool include_action_names, const PlanResult* bfs_path,
                          grpc::ServerWriter<Response>* writer, RequestLog& log,
                          Metrics* metrics, const char* method) {
  absl::Time next_progress = absl::Now() + interval;
  bool client_gone = false;
  int64_t nodes_counted = 0;
  auto count_nodes = [&](int64_t nodes) {
    metrics->AddNodes(method, static_cast<double>(nodes - nodes_counted));
    nodes_counted = nodes;
  };
  while (true) {
    const PlanSearch::StepStatus step = search.Step();
    if (step == PlanSearch::StepStatus::kStopped) break;
    if (step == PlanSearch::StepStatus::kSolution && !client_gone) {
      Response event;
      FillSolution(search.solution(), *automaton.automaton, automaton.grid,
                   include_action_names, event.mutable_solution());
      if (!writer->Write(event)) {
        client_gone = true;
        search.Cancel();
      }
    }
    const absl::Time now = absl::Now();
    if (now >= next_progress) {
      const SearchStats stats = search.stats();
      count_nodes(stats.nodes_expanded);
      Response event;
      FillProgress(stats, event.mutable_progress());
      if (!client_gone && !writer->Write(event)) {
        client_gone = true;
        search.Cancel();
      }
      next_progress = now + interval;
    }
  }
  const SearchStats stats = search.stats();
  count_nodes(stats.nodes_expanded);
  if (!client_gone) {
    Response event;
    v1::Summary* summary = event.mutable_summary();
    summary->set_stop_reason(ToProto(search.stop_reason()));
    FillProgress(stats, summary->mutable_progress());
    summary->set_optimal_reward(search.dp().Value(0, search.start_state()));
    summary->set_start_state(static_cast<int32_t>(search.start_state()));
    summary->set_bytes_per_node(static_cast<int64_t>(search.bytes_per_node()));
    if (automaton.grid.has_value()) {
      *summary->mutable_grid() = GridAsBuilt(automaton);
      *summary->mutable_start_cell() =
          ToProto(GridCell(*automaton.grid, search.start_state()));
    }
    for (const std::string& name : automaton.automaton->action_names()) {
      summary->add_action_names(name);
    }
    if (bfs_path != nullptr) {
      FillSolution(*bfs_path, *automaton.automaton, automaton.grid,
                   include_action_names, summary->mutable_bfs_path());
    }
    writer->Write(event);
  }
  log.Add("solutions", stats.results);
  log.Add("nodes", stats.nodes_expanded);
  log.Add("stop", std::string(StopReasonName(search.stop_reason())));
  return FinalStatus(search.stop_reason(), stats.results);
}

}  // namespace kplan::server

#endif  // KPLAN_SERVER_SEARCH_STREAM_H_
