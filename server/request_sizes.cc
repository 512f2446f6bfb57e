#include "server/request_sizes.h"

#include <algorithm>

#include "absl/strings/str_format.h"
#include "server/automaton_mapping.h"

namespace kplan::server {
namespace {

// Upper bounds of protobuf's encoding: a tag and a length prefix, a varint
// of 32 and of 64 bits, a double with its tag.
constexpr int64_t kFieldOverhead = 6;
constexpr int64_t kVarint32 = 5;
constexpr int64_t kVarint64 = 10;
constexpr int64_t kTaggedDouble = 9;
// The scalar fields of a message beside its repeated ones, at most: a run
// or a SolveOptimalResponse; a Summary (progress, stop reason, optimal
// reward...) or a ScapResult.
constexpr int64_t kFixedFieldsBytes = 256;
constexpr int64_t kLargeFixedFieldsBytes = 512;
// A ScapResult's per-stage fields: its length and admissible count.
constexpr int64_t kScapStageBytes = 20;
// An EstimateComplexityResponse: its estimator, each result (a double in a
// sub-message), each block term beside its digits (count, bits, framing).
constexpr int64_t kEstimateFixedBytes = 64;
constexpr int64_t kEstimateResultBytes = 12;
constexpr int64_t kBlockTermBytes = 24;

}  // namespace

int64_t ActionNamesBytes(const Automaton& automaton) {
  int64_t bytes = 0;
  for (const std::string& name : automaton.action_names()) {
    bytes += kFieldOverhead + static_cast<int64_t>(name.size());
  }
  return bytes;
}

int64_t RunBytes(const Automaton& automaton, bool grid, bool names) {
  const int64_t steps = automaton.steps();
  int64_t longest_name = 0;
  for (const std::string& name : automaton.action_names()) {
    longest_name = std::max<int64_t>(longest_name, name.size());
  }
  // Packed action indices (< 64: one byte), one digit each, states.
  int64_t bytes = kFixedFieldsBytes + steps * 2 + (steps + 1) * kVarint32;
  if (grid) bytes += (steps + 1) * kCellBytes;
  if (names) bytes += steps * (kFieldOverhead + longest_name);
  return bytes;
}

int64_t GridBytes(const ResolvedAutomaton& automaton) {
  if (!automaton.grid.has_value()) return 0;
  if (automaton.map == nullptr) {
    return static_cast<int64_t>(ToProto(*automaton.grid).ByteSizeLong());
  }
  // The room without its obstacles, plus the map's text (not copied).
  GridSpec room = *automaton.grid;
  room.obstacles.clear();
  return static_cast<int64_t>(ToProto(room).ByteSizeLong()) + kFieldOverhead +
         static_cast<int64_t>(automaton.map->size());
}

int64_t SummaryBytes(const ResolvedAutomaton& automaton, bool bfs_path,
                     bool include_action_names) {
  const Automaton& m = *automaton.automaton;
  return kLargeFixedFieldsBytes + ActionNamesBytes(m) + GridBytes(automaton) +
         (bfs_path ? RunBytes(m, /*grid=*/true, include_action_names) : 0);
}

int64_t SolveOptimalResponseBytes(const ResolvedAutomaton& automaton,
                                  bool include_values,
                                  bool include_optimal_actions) {
  const Automaton& m = *automaton.automaton;
  const int64_t states = m.num_states();
  const int64_t value_bytes =
      kTaggedDouble + (automaton.grid.has_value() ? kCellBytes : 0);
  return kFixedFieldsBytes + GridBytes(automaton) +
         (include_values ? states * value_bytes : 0) +
         (include_optimal_actions ? int64_t{m.steps()} * states * kVarint64
                                  : 0);
}

int64_t ScapResultBytes(const ResolvedAutomaton& automaton, int stages,
                        int64_t starts, bool include_values,
                        bool include_action_names) {
  const Automaton& m = *automaton.automaton;
  const bool grid = automaton.grid.has_value();
  const int64_t value_bytes = kTaggedDouble + (grid ? kCellBytes : 0);
  return kLargeFixedFieldsBytes + GridBytes(automaton) + ActionNamesBytes(m) +
         int64_t{stages} * kScapStageBytes +
         (include_values ? int64_t{m.num_states()} * value_bytes : 0) +
         starts * (RunBytes(m, grid, include_action_names) +
                   int64_t{stages} * kTaggedDouble);
}

int64_t EstimateResponseBytes(
    const google::protobuf::RepeatedPtrField<std::string>& sequences,
    int block) {
  int64_t bytes =
      kEstimateFixedBytes + int64_t{sequences.size()} * kEstimateResultBytes;
  if (block > 0) {
    for (const std::string& digits : sequences) {
      bytes += static_cast<int64_t>(digits.size()) * (kBlockTermBytes + block);
    }
  }
  return bytes;
}

absl::Status CheckResponseBytes(int64_t bytes, const ServerLimits& limits,
                                const char* what, const char* remedy) {
  if (bytes <= limits.max_response_bytes) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrFormat("%s would be about %d bytes, more than this server's "
                      "--max_response_bytes = %d; reduce %s",
                      what, bytes, limits.max_response_bytes, remedy));
}

}  // namespace kplan::server
