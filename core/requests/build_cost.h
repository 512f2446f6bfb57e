// What building an automaton costs, known before it is built: the cap on
// what it stores (|S| * |A| entries per layer) and the bytes of its tables,
// and the callback through which the caller reserves those bytes before
// anything that grows with them is allocated.
//
// Plain functions; thread-compatible.
#ifndef KPLAN_CORE_REQUESTS_BUILD_COST_H_
#define KPLAN_CORE_REQUESTS_BUILD_COST_H_

#include <cstdint>

#include "absl/functional/function_ref.h"
#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "core/automaton/automaton.h"

namespace kplan {

// Called once, after a request's sizes are checked and before anything that
// grows with them is built, with the bytes that building takes at most. A
// status other than OK is returned as is and nothing is built.
using BuildReservation = absl::FunctionRef<absl::Status(int64_t bytes)>;

// INVALID_ARGUMENT naming `where` unless states * actions * layers (what is
// stored: one layer for a stationary automaton, T + 1 otherwise) is at most
// `max_automaton_size` (the server's --max_automaton_size, which the message
// names). Overflow of the product is above any cap. Non-positive counts pass:
// building the automaton refuses them with its own message.
absl::Status CheckStoredSize(int64_t states, int64_t actions, int64_t layers,
                             int64_t max_automaton_size,
                             absl::string_view where);

// Bytes of the transition and reward tables of `layers` layers of |S| =
// states by |A| = actions. REQUIRES: CheckStoredSize passed.
int64_t AutomatonTableBytes(int64_t states, int64_t actions, int64_t layers);

// The same for a built automaton.
int64_t AutomatonBytes(const Automaton& automaton);

}  // namespace kplan

#endif  // KPLAN_CORE_REQUESTS_BUILD_COST_H_
