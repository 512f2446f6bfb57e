#include "core/requests/build_cost.h"

#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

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

}  // namespace kplan
