// What a request's memory costs, known before any work: the cap on what an
// automaton stores (|S| * |A| entries per layer) and the bytes of its
// tables, the callback through which the caller reserves those bytes before
// anything that grows with them is allocated, and the one memory rule every
// request is held to (CheckMemory) with the rules of SolveOptimal, the
// searches and SCAP built on it.
//
// Plain functions; thread-compatible.
#ifndef KPLAN_CORE_REQUESTS_BUILD_COST_H_
#define KPLAN_CORE_REQUESTS_BUILD_COST_H_

#include <cstdint>

#include "absl/functional/function_ref.h"
#include "absl/status/status.h"
#include "absl/strings/str_format.h"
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

// The least a search or SCAP needs beside what it holds before it starts:
// any room at all (one that then finds too little stops at its budget).
inline constexpr int64_t kRoomForWork = 1;

// The one memory rule: a request that needs more than its budget is
// refused. `held`: what it holds before its work grows (the automaton, a
// DP); `work`: the least its work needs beside (0 or kRoomForWork).
// INVALID_ARGUMENT with `message` formatted from held and budget (in this
// order; "%2$d" names the budget first) when held + work > budget.
absl::Status CheckMemory(int64_t held, int64_t work, int64_t budget,
                         const absl::FormatSpec<int64_t, int64_t>& message);

// SolveOptimal's memory: the automaton and a DP of V_0 and the masks
// (all it reads).
int64_t SolveMemoryBytes(const Automaton& automaton);
// SolveOptimal takes no search budget: it is held to `max_memory_bytes`,
// the server's per-request cap (a stationary automaton's horizon is bounded
// by the DP's memory, not by the size cap).
absl::Status CheckSolveMemory(const Automaton& automaton,
                              int64_t max_memory_bytes);
// A search's budget must hold the automaton and its DP (with V_t for every
// t when `keep_all_values`) and leave room for the search.
absl::Status CheckSearchMemory(const Automaton& automaton, bool keep_all_values,
                               int64_t budget);
// SCAP's budget must hold the automaton and leave room for its work.
absl::Status CheckScapMemory(const Automaton& automaton, int64_t budget);

}  // namespace kplan

#endif  // KPLAN_CORE_REQUESTS_BUILD_COST_H_
