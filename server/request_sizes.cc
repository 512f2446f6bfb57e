#include "server/request_sizes.h"

#include "absl/strings/str_format.h"
#include "server/automaton_mapping.h"

namespace kplan::server {
namespace {

// Upper bounds of protobuf's encoding: a tag and a length prefix, a varint.
constexpr int64_t kFieldOverhead = 6;
constexpr int64_t kVarint32 = 5;

}  // namespace

int64_t AutomatonBytes(const Automaton& automaton) {
  return AutomatonTableBytes(automaton.num_states(), automaton.num_actions(),
                             automaton.stationary() ? 1 : automaton.steps());
}

int64_t AutomatonTableBytes(int64_t states, int64_t actions, int64_t layers) {
  return layers * states * actions *
         static_cast<int64_t>(sizeof(StateId) + sizeof(double));
}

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
  int64_t bytes = 256 + steps * 2 + (steps + 1) * kVarint32;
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

absl::Status CheckResponseBytes(int64_t bytes, const ServerLimits& limits,
                                const char* what, const char* remedy) {
  if (bytes <= limits.max_response_bytes) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrFormat("%s would be about %d bytes, more than this server's "
                      "--max_response_bytes = %d; reduce %s",
                      what, bytes, limits.max_response_bytes, remedy));
}

}  // namespace kplan::server
