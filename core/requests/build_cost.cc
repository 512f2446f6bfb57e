#include "core/requests/build_cost.h"

#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/planning/dynamic_programming.h"

namespace kplan {

absl::Status CheckStoredSize(int64_t states, int64_t actions, int64_t layers,
                             int64_t max_automaton_size,
                             absl::string_view where) {
  if (states <= 0 || actions <= 0 || layers <= 0) return absl::OkStatus();
  // The product of three request fields can overflow int64: multiply with a
  // check (an overflow is above any cap).
  int64_t size = 0;
  const bool overflow = __builtin_mul_overflow(states, actions, &size) ||
                        __builtin_mul_overflow(size, layers, &size);
  if (overflow || size > max_automaton_size) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s has |S| * |A| * layers = %d * %d * %d = %s; this server's limit "
        "(--max_automaton_size) is %d",
        where, states, actions, layers,
        overflow ? std::string("more than 2^63") : absl::StrCat(size),
        max_automaton_size));
  }
  return absl::OkStatus();
}

int64_t AutomatonTableBytes(int64_t states, int64_t actions, int64_t layers) {
  return layers * states * actions *
         static_cast<int64_t>(sizeof(StateId) + sizeof(double));
}

int64_t AutomatonBytes(const Automaton& automaton) {
  return AutomatonTableBytes(automaton.num_states(), automaton.num_actions(),
                             automaton.stationary() ? 1 : automaton.steps());
}

absl::Status CheckMemory(int64_t held, int64_t work, int64_t budget,
                         const absl::FormatSpec<int64_t, int64_t>& message) {
  if (held + work <= budget) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrFormat(message, held, budget));
}

int64_t SolveMemoryBytes(const Automaton& automaton) {
  return AutomatonBytes(automaton) +
         DpSolution::BytesFor(automaton.num_states(), automaton.horizon(),
                              automaton.num_actions(),
                              /*keep_all_values=*/false);
}

absl::Status CheckSolveMemory(const Automaton& automaton,
                              int64_t max_memory_bytes) {
  return CheckMemory(
      SolveMemoryBytes(automaton), 0, max_memory_bytes,
      "the automaton and its dynamic programming would take %d bytes, more "
      "than this server's --max_memory_bytes = %d; shrink the automaton or "
      "its horizon");
}

absl::Status CheckSearchMemory(const Automaton& automaton, bool keep_all_values,
                               int64_t budget) {
  const int64_t held =
      AutomatonBytes(automaton) +
      DpSolution::BytesFor(automaton.num_states(), automaton.horizon(),
                           automaton.num_actions(), keep_all_values);
  return CheckMemory(
      held, kRoomForWork, budget,
      "budget.max_memory_bytes = %2$d (or the server's --max_memory_bytes "
      "when unset) cannot hold this automaton and its dynamic programming "
      "(%1$d bytes) and a search; raise it or shrink the automaton");
}

absl::Status CheckScapMemory(const Automaton& automaton, int64_t budget) {
  return CheckMemory(
      AutomatonBytes(automaton), kRoomForWork, budget,
      "budget.max_memory_bytes = %2$d (or the server's --max_memory_bytes "
      "when unset) cannot hold this automaton (%1$d bytes) and its work");
}

}  // namespace kplan
