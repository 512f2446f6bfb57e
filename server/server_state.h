// What the requests of kplan-server share, and what one holds while it
// works:
//
//  * ServerLimits and CacheSizes: the caps it enforces and the caches'
//    budgets, set once from flags at start-up, then read-only. The member
//    initializers are the defaults, the flags' included (server/main.cc
//    takes them from kDefaultLimits and CacheSizes{}): one place for each.
//  * Capacity: a bound on units held at once (bytes of the server's memory,
//    running searches), as admission control: a Lease that does not fit is
//    refused at once rather than queued, so what is held never exceeds the
//    bound. A request reserves its whole memory budget before it starts
//    and its work is charged against that reservation (its WorkBudget), so
//    none can outgrow it; a request that finds every search slot taken is
//    turned away (RESOURCE_EXHAUSTED) instead of queueing behind searches
//    that may run for minutes.
//  * ServerState: the CTM tables (immutable), the limits, the caches of
//    precomputed values (each a SharedCache, computed under the asking
//    request's WorkBudget), the memory, the search slots and the chunk pool.
//    Every member is immutable or thread-safe, so handlers on any thread
//    use it without further locking.
//  * Admission: a request's slot and memory, and the one budget its work
//    polls; taken only after the request has been validated (an invalid
//    request gets its INVALID_ARGUMENT even while the server is busy).
#ifndef KPLAN_SERVER_SERVER_STATE_H_
#define KPLAN_SERVER_SERVER_STATE_H_

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/budget/work_budget.h"
#include "core/cache/shared_cache.h"
#include "core/complexity/ctm_table_set.h"
#include "core/memory/chunk_pool.h"
#include "core/memory/pool_releaser.h"
#include "core/planning/admissible_set.h"
#include "core/planning/completion_bound.h"
#include "core/planning/dynamic_programming.h"
#include "core/planning/stage_classes.h"
#include "core/requests/estimator_request.h"
#include "core/requests/scap_request.h"
#include "core/requests/search_request.h"
#include "grpcpp/grpcpp.h"
#include "server/metrics.h"

namespace kplan::server {

// What ResolveMemoryCaps derives the caps left at 0 from: the server's
// bound when the machine's memory cannot be read, and the most one search
// gets by default.
inline constexpr int64_t kUnknownMemoryServerBytes = int64_t{16} << 30;
inline constexpr int64_t kMaxDerivedSearchMemoryBytes = int64_t{4} << 30;

struct ServerLimits {
  int max_batch_sequences = 10000;
  int max_sequence_length = 100000;
  int max_message_bytes = 16 << 20;
  // What an automaton stores: |S| * |A| entries per layer, one layer for a
  // stationary automaton (every grid world), T + 1 layers otherwise.
  int64_t max_automaton_size = int64_t{1} << 26;
  // Per search: sequences handed out, node expansions, search memory (0:
  // derived, see ResolveMemoryCaps).
  int64_t max_results = 100000;
  int64_t max_nodes = int64_t{1} << 30;
  int64_t max_memory_bytes = 0;
  // Searches (Cops, Plan, Scap) running at once; more get RESOURCE_EXHAUSTED.
  int max_concurrent_searches = 8;
  // Bound on the whole server: running requests' memory budgets + caches +
  // the chunk pool (0: derived from the cgroup limit or the machine's
  // memory, see ResolveMemoryCaps). Checked at admission.
  int64_t max_server_memory_bytes = 0;
  // Largest response message; checked (estimated) before work starts.
  int64_t max_response_bytes = 16 << 20;
};

inline constexpr ServerLimits kDefaultLimits{};

struct CacheSizes {
  size_t dp_bytes = size_t{256} << 20;
  // Sorted stage classes, admissible sets and completion bounds.
  size_t complexity_bytes = size_t{512} << 20;
  // Search-tree chunks kept for reuse between searches (ChunkPool), and how
  // often the ones no search needed meanwhile are returned to the system.
  size_t arena_pool_bytes = size_t{256} << 20;
  std::chrono::milliseconds arena_pool_release{10000};
  // Of the pool, bytes mapped and faulted in at start-up and never released,
  // so that the first searches do not pay the page faults (kplan-server's
  // --arena_prefault_bytes; 0 here, for in-process servers and tests).
  size_t arena_prefault_bytes = 0;
};

// Fills the caps left at 0 (their defaults): max_server_memory_bytes = 3/4
// of AvailableMemoryBytes() (kUnknownMemoryServerBytes if unknown);
// max_memory_bytes = what is left after the caches and pool, shared by
// max_concurrent_searches, at most kMaxDerivedSearchMemoryBytes.
// INVALID_ARGUMENT naming the flag when the caches and pool do not fit in the
// bound, or one search's cap does not fit in what is left.
absl::Status ResolveMemoryCaps(ServerLimits& limits, const CacheSizes& caches);

class Capacity {
 public:
  explicit Capacity(int64_t capacity) : capacity_(capacity) {}

  // Holds `units` of `capacity` while alive; check ok() after construction.
  // A null `capacity` bounds nothing: the lease holds nothing and is ok().
  class Lease {
   public:
    Lease(Capacity* capacity, int64_t units);
    ~Lease() {
      if (ok_ && capacity_ != nullptr) capacity_->used_.fetch_sub(units_);
    }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    bool ok() const { return ok_; }
    int64_t units() const { return units_; }

   private:
    Capacity* capacity_;
    int64_t units_ = 0;
    bool ok_ = false;
  };

  int64_t capacity() const { return capacity_; }
  int64_t used() const { return used_.load(std::memory_order_relaxed); }

 private:
  const int64_t capacity_;
  std::atomic<int64_t> used_{0};
};

class ServerState {
 public:
  // `tables` and `metrics` must outlive the state.
  ServerState(const CtmTableSet* tables, ServerLimits limits, CacheSizes caches,
              Metrics* metrics);

  const CtmTableSet* const tables;
  const ServerLimits limits;
  Metrics* const metrics;
  // What running requests may reserve in all: --max_server_memory_bytes
  // less the caches' and the pool's budgets.
  Capacity memory;
  // Searches running at once (--max_concurrent_searches), one unit each.
  Capacity slots;
  // Shared by every search's node arena.
  const std::shared_ptr<ChunkPool> chunk_pool;

  // The caps a request's budget is checked against.
  BudgetCaps caps() const {
    return {limits.max_results, limits.max_nodes, limits.max_memory_bytes};
  }

  // Memory for building a request's automaton before it is admitted (a
  // BuildReservation, core/requests/build_cost.h), held by `lease` until
  // the caller hands it to Admission::Admit(). INVALID_ARGUMENT when it
  // exceeds --max_memory_bytes (no budget could hold the automaton);
  // RESOURCE_EXHAUSTED when the server's memory is in use, before anything
  // is built.
  absl::Status ReserveBuild(int64_t bytes,
                            std::unique_ptr<Capacity::Lease>& lease);

  // The shared precomputed values, computed under `budget` on a miss.
  // The DP is keyed by the automaton's content (`content_key`) and
  // keep_all_values (a DP without V_t for t >= 1 never reaches a caller
  // that needs them).
  absl::StatusOr<std::shared_ptr<const DpSolution>> Dp(
      const Automaton& automaton, const std::string& content_key,
      bool keep_all_values, WorkBudget& budget);
  absl::StatusOr<std::shared_ptr<const CompletionBound>> Bound(
      const BuiltEstimator& estimator, uint32_t length, WorkBudget& budget);
  absl::StatusOr<std::shared_ptr<const AdmissibleSet>> Admissible(
      const BuiltEstimator& estimator, int actions, int length, double limit,
      const AdmissibleMethod& method, WorkBudget& budget);

 private:
  absl::StatusOr<std::shared_ptr<const StageClasses>> Classes(
      const BuiltEstimator& estimator, int actions, int length,
      WorkBudget& budget);

  // Keyed by the automaton's content.
  SharedCache<DpSolution> dp_cache_;
  // Keyed by table, BDM config, |A| and stage length.
  SharedCache<StageClasses> classes_cache_;
  // ... plus the limit and the method.
  SharedCache<AdmissibleSet> admissible_cache_;
  // Keyed by table, BDM config and final length.
  SharedCache<CompletionBound> bound_cache_;
  PoolReleaser pool_releaser_;
};

class Admission {
 public:
  // `limits`: the request's budget (the deadline is the call's), whose
  // memory is everything the request may allocate, reserved from
  // state.memory and charged by its work (automaton, DP, search, SCAP) as
  // it grows. `slot`: whether it takes a search slot. `build`: what building
  // the request's automaton reserved (ReserveBuild), part of that memory:
  // the admission keeps it and reserves only the rest. RESOURCE_EXHAUSTED
  // naming the flag when no slot is free or the memory does not fit. The
  // budget stops at the call's deadline, when the client cancels or the
  // server cancels calls at shutdown (the context is polled at most every
  // WorkBudget::kPollInterval), and at the memory.
  static absl::StatusOr<std::unique_ptr<Admission>> Admit(
      ServerState& state, grpc::ServerContext* context, WorkLimits limits,
      bool slot, std::unique_ptr<Capacity::Lease> build);

  WorkBudget& budget() { return *budget_; }

 private:
  Admission(ServerState& state, int64_t memory_bytes, bool slot,
            std::unique_ptr<Capacity::Lease> build)
      : slot_(slot ? &state.slots : nullptr, 1),
        build_(std::move(build)),
        memory_(&state.memory, memory_bytes) {}

  Capacity::Lease slot_;
  std::unique_ptr<Capacity::Lease> build_;
  Capacity::Lease memory_;
  std::unique_ptr<WorkBudget> budget_;
};

// Counts one search in kplan_active_searches while alive.
class ActiveSearch {
 public:
  explicit ActiveSearch(Metrics* metrics) : metrics_(metrics) {
    metrics_->active_searches().Increment();
  }
  ~ActiveSearch() { metrics_->active_searches().Decrement(); }
  ActiveSearch(const ActiveSearch&) = delete;
  ActiveSearch& operator=(const ActiveSearch&) = delete;

 private:
  Metrics* metrics_;
};

}  // namespace kplan::server

#endif  // KPLAN_SERVER_SERVER_STATE_H_
