// The one mapping between kplan.v1 messages and core: requests to core's
// request specs (core/requests), results back to messages, and the size of
// a response before any work (checked against --max_response_bytes).
//
// A message mapper only: the rules are core's. Enum values are checked
// here (CheckEnum) before a switch; every error is INVALID_ARGUMENT naming
// the field (e.g. "automaton.grid.goals[0] must lie in the 10x10 room
// (1-based), got (11,3)"). Size estimates err on the large side; the bounds
// of protobuf's encoding they use are named in mapping.cc, the one place
// they live.
#ifndef KPLAN_SERVER_MAPPING_H_
#define KPLAN_SERVER_MAPPING_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "absl/types/span.h"
#include "core/automaton/automaton.h"
#include "core/automaton/grid_world.h"
#include "core/complexity/ctm_table.h"
#include "core/planning/scap.h"
#include "core/planning/search_types.h"
#include "core/requests/build_cost.h"
#include "core/requests/estimator_request.h"
#include "core/requests/scap_request.h"
#include "core/requests/search_request.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/generated_enum_reflection.h"
#include "kplan/v1/planner.pb.h"
#include "proto/cell_mapping.h"
#include "server/server_state.h"

namespace kplan::server {

// The one rule for enum fields. proto3 enums are open: a caller may send
// any int32, and the generated accessor returns it as-is. OK iff `value` is
// one of the values the generated enum E declares; otherwise "mode: unknown
// value 7; known values: COPS_MODE_UNSPECIFIED (0), ...". `field` is the
// path of the field in the request; whether _UNSPECIFIED is allowed stays
// with the caller.
template <typename E>
absl::Status CheckEnum(E value, absl::string_view field) {
  static_assert(google::protobuf::is_proto_enum<E>::value,
                "CheckEnum takes a generated protobuf enum");
  const google::protobuf::EnumDescriptor* d =
      google::protobuf::GetEnumDescriptor<E>();
  const int number = static_cast<int>(value);
  if (d->FindValueByNumber(number) != nullptr) return absl::OkStatus();
  std::string known;
  for (int i = 0; i < d->value_count(); ++i) {
    absl::StrAppend(&known, i == 0 ? "" : ", ", d->value(i)->name(), " (",
                    d->value(i)->number(), ")");
  }
  return absl::InvalidArgumentError(absl::StrCat(
      field, ": unknown value ", number, "; known values: ", known));
}

struct ResolvedAutomaton {
  std::shared_ptr<const Automaton> automaton;
  // Set for grid worlds, to report cells.
  std::optional<GridSpec> grid;
  // For grid worlds given as a MovingAI map: the map text as given, echoed
  // in responses instead of the obstacle list.
  std::shared_ptr<const std::string> map;
  // Identifies the automaton's content (deterministic serialization of the
  // request message), for caches.
  std::string content_key;

  // The room, null unless a grid world (what core's start and path
  // functions take).
  const GridSpec* room() const { return grid.has_value() ? &*grid : nullptr; }
};

// Checks the request against `max_automaton_size`, then calls `reserve`
// (ServerState::ReserveBuild) once with what building takes, then builds.
absl::StatusOr<ResolvedAutomaton> ResolveAutomaton(const v1::Automaton& proto,
                                                   int64_t max_automaton_size,
                                                   BuildReservation reserve);

// The estimator asked for (enum values checked); its table name points
// into `proto`.
absl::StatusOr<EstimatorRequest> ToCore(const v1::Estimator& proto);
// The estimator as built, every default filled in.
v1::Estimator ToProto(const BuiltEstimator& built);

BudgetRequest ToCore(const v1::SearchBudget& proto);
// The stages and constraint (a constraint and the hard method checked).
absl::StatusOr<ScapRequest> ToCore(const v1::ScapRequest& proto);

// The start of a request with optional start_state and start_cell.
template <typename Request>
void StartOf(const Request& request, std::optional<int64_t>& state,
             std::optional<Cell>& cell) {
  if (request.has_start_state()) state = request.start_state();
  if (request.has_start_cell()) {
    cell = Cell{request.start_cell().x(), request.start_cell().y()};
  }
}

// A Cops or Plan request's search fields (the two share their names).
template <typename Request>
SearchRequest ToSearchRequest(const Request& request, SearchMode mode,
                              double beta) {
  SearchRequest out;
  out.mode = mode;
  out.beta = beta;
  StartOf(request, out.start_state, out.start_cell);
  out.budget = ToCore(request.budget());
  if (request.has_progress_interval_ms()) {
    out.progress_interval_ms = request.progress_interval_ms();
  }
  return out;
}

std::vector<Cell> ToCore(
    const google::protobuf::RepeatedPtrField<v1::Cell>& cells);
// The grid as built for a response: every field explicit, no preset; the
// map as given instead of the obstacles for a map. REQUIRES: automaton.grid.
v1::GridWorld GridAsBuilt(const ResolvedAutomaton& automaton);
// Cells of a state sequence in a grid world.
void AppendCells(const GridSpec& grid, absl::Span<const StateId> states,
                 google::protobuf::RepeatedPtrField<v1::Cell>* out);
// Cells of states 0..width*height-1, index = state (for drawing values).
void AppendStateCells(const GridSpec& grid,
                      google::protobuf::RepeatedPtrField<v1::Cell>* out);

// Solution.action_names only when `include_action_names` (the request asked
// for them; otherwise the Summary carries the names once).
void FillSolution(const PlanResult& result, const ResolvedAutomaton& automaton,
                  bool include_action_names, v1::Solution* out);
void FillProgress(const SearchStats& stats, v1::Progress* out);
v1::StopReason ToProto(StopReason reason);
// One ScapPlan from `start` (`plan` null: none is feasible).
void FillScapPlan(int32_t start, const ScapPlan* plan,
                  const ResolvedAutomaton& automaton, bool include_action_names,
                  v1::ScapPlan* out);
void FillTableInfo(const CtmTable& table, v1::TableInfo* info);
void FillLimits(const ServerLimits& limits, v1::ServerLimits* out);

// Serialized size of one run (a Solution or a ScapPlan): T + 1 actions
// (indices, digits, names if asked), T + 2 states and cells for grids.
int64_t RunBytes(const Automaton& automaton, bool grid, bool names);
// A search's Summary: its fixed fields, the action names and the room, and
// with `bfs_path` one run more.
int64_t SummaryBytes(const ResolvedAutomaton& automaton, bool bfs_path,
                     bool include_action_names);
// A SolveOptimalResponse: V_0 of every state (with its cell) if asked, the
// masks of every (t, s) if asked, the room.
int64_t SolveOptimalResponseBytes(const ResolvedAutomaton& automaton,
                                  bool include_values,
                                  bool include_optimal_actions);
// A ScapResult of `stages` stages and one plan per start.
int64_t ScapResultBytes(const ResolvedAutomaton& automaton, int stages,
                        int64_t starts, bool include_values,
                        bool include_action_names);
// An EstimateComplexityResponse: a value per sequence and, for `block` > 0
// (include_blocks), at most one block term per symbol.
int64_t EstimateResponseBytes(
    const google::protobuf::RepeatedPtrField<std::string>& sequences,
    int block);
// INVALID_ARGUMENT if `bytes` exceeds --max_response_bytes: the response
// `what` would be too large ("..., reduce <remedy>").
absl::Status CheckResponseBytes(int64_t bytes, const ServerLimits& limits,
                                const char* what, const char* remedy);

}  // namespace kplan::server

#endif  // KPLAN_SERVER_MAPPING_H_
