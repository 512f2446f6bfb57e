#include "server/search_mapping.h"

#include "absl/strings/str_format.h"
#include "core/complexity/symbols.h"
#include "server/automaton_mapping.h"

namespace kplan::server {
namespace {

absl::Status CheckCap(const char* field, int64_t value, int64_t cap,
                      const char* flag) {
  if (value <= 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("budget.%s must be > 0 (leave it unset for the "
                        "server's cap %d), got %d",
                        field, cap, value));
  }
  if (value > cap) {
    return absl::InvalidArgumentError(
        absl::StrFormat("budget.%s must be <= %d (the server's --%s), got %d",
                        field, cap, flag, value));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<CheckedBudget> ToCoreBudget(const v1::SearchBudget& proto,
                                           const ServerLimits& limits,
                                           int64_t default_results) {
  CheckedBudget budget;
  budget.max_results = std::min(default_results, limits.max_results);
  budget.limits.max_nodes = limits.max_nodes;
  budget.limits.max_memory_bytes = limits.max_memory_bytes;
  if (proto.has_max_results()) {
    if (absl::Status s = CheckCap("max_results", proto.max_results(),
                                  limits.max_results, "max_results");
        !s.ok()) {
      return s;
    }
    budget.max_results = proto.max_results();
  }
  if (proto.has_max_nodes()) {
    if (absl::Status s = CheckCap("max_nodes", proto.max_nodes(),
                                  limits.max_nodes, "max_nodes");
        !s.ok()) {
      return s;
    }
    budget.limits.max_nodes = proto.max_nodes();
  }
  if (proto.has_max_memory_bytes()) {
    if (absl::Status s = CheckCap("max_memory_bytes", proto.max_memory_bytes(),
                                  limits.max_memory_bytes, "max_memory_bytes");
        !s.ok()) {
      return s;
    }
    budget.limits.max_memory_bytes = proto.max_memory_bytes();
  }
  return budget;
}

absl::StatusOr<absl::Duration> ProgressInterval(bool has, int32_t ms) {
  if (!has) return absl::Milliseconds(500);
  if (ms < 10) {
    return absl::InvalidArgumentError(
        absl::StrFormat("progress_interval_ms must be >= 10, got %d", ms));
  }
  return absl::Milliseconds(ms);
}

void AppendCells(const GridSpec& grid, const std::vector<StateId>& states,
                 google::protobuf::RepeatedPtrField<v1::Cell>* out) {
  for (StateId s : states) *out->Add() = ToProto(GridCell(grid, s));
}

void FillSolution(const PlanResult& r, const Automaton& automaton,
                  const std::optional<GridSpec>& grid,
                  bool include_action_names, v1::Solution* out) {
  out->set_rank(r.rank);
  std::string digits;
  for (int a : r.actions) {
    out->add_actions(a);
    if (include_action_names) {
      out->add_action_names(automaton.action_names()[a]);
    }
    digits.push_back(static_cast<char>('0' + a));
  }
  // Digit strings only exist for alphabets the estimators accept.
  if (automaton.num_actions() <= kMaxAlphabet) out->set_digits(digits);
  for (StateId s : r.states) out->add_states(static_cast<int32_t>(s));
  if (grid.has_value()) AppendCells(*grid, r.states, out->mutable_cells());
  out->set_reward(r.reward);
  out->set_complexity(r.complexity);
  out->set_objective(r.objective);
  out->set_nodes_expanded(r.nodes_expanded);
  out->set_elapsed_seconds(absl::ToDoubleSeconds(r.elapsed));
}

void FillProgress(const SearchStats& stats, v1::Progress* out) {
  out->set_nodes_expanded(stats.nodes_expanded);
  out->set_nodes_generated(stats.nodes_generated);
  out->set_frontier(stats.open);
  out->set_memory_bytes(stats.memory_bytes);
  out->set_solutions(stats.results);
  out->set_elapsed_seconds(absl::ToDoubleSeconds(stats.elapsed));
}

v1::StopReason ToProto(StopReason reason) {
  switch (reason) {
    case StopReason::kFoundK:
      return v1::STOP_REASON_FOUND_K;
    case StopReason::kExhausted:
      return v1::STOP_REASON_EXHAUSTED;
    case StopReason::kNodeLimit:
      return v1::STOP_REASON_NODE_LIMIT;
    case StopReason::kMemoryLimit:
      return v1::STOP_REASON_MEMORY_LIMIT;
    case StopReason::kDeadline:
      return v1::STOP_REASON_DEADLINE;
    case StopReason::kCancelled:
      return v1::STOP_REASON_CANCELLED;
    case StopReason::kNone:
      break;
  }
  return v1::STOP_REASON_UNSPECIFIED;
}

grpc::Status FinalStatus(StopReason reason, int64_t solutions) {
  switch (reason) {
    case StopReason::kFoundK:
    case StopReason::kExhausted:
    case StopReason::kNodeLimit:
    case StopReason::kMemoryLimit:
      return grpc::Status::OK;
    case StopReason::kDeadline:
      return grpc::Status(
          grpc::StatusCode::DEADLINE_EXCEEDED,
          absl::StrFormat("deadline passed after %d solutions", solutions));
    case StopReason::kCancelled:
    case StopReason::kNone:
      break;
  }
  return grpc::Status(
      grpc::StatusCode::CANCELLED,
      absl::StrFormat("cancelled after %d solutions", solutions));
}

}  // namespace kplan::server
