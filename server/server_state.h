// ServerState: what every request shares: the CTM tables (immutable), the
// limits, the caches and the search slots. Built once at start-up; every
// member is either immutable or thread-safe, so handlers on any thread use
// it without further locking.
#ifndef KPLAN_SERVER_SERVER_STATE_H_
#define KPLAN_SERVER_SERVER_STATE_H_

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>

#include "core/cache/shared_cache.h"
#include "core/complexity/ctm_table_set.h"
#include "core/memory/chunk_pool.h"
#include "core/memory/pool_releaser.h"
#include "core/planning/admissible_set.h"
#include "core/planning/completion_bound.h"
#include "core/planning/dynamic_programming.h"
#include "core/planning/stage_classes.h"
#include "server/metrics.h"
#include "server/server_limits.h"
#include "server/server_memory.h"

namespace kplan::server {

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

struct ServerState {
  // `metrics` must outlive the state.
  ServerState(const CtmTableSet* tables, ServerLimits limits, CacheSizes caches,
              Metrics* metrics)
      : tables(tables),
        limits(limits),
        metrics(metrics),
        dp_cache(caches.dp_bytes, Hook(metrics, "dp")),
        classes_cache(caches.complexity_bytes / 2,
                      Hook(metrics, "stage_classes")),
        admissible_cache(caches.complexity_bytes / 4,
                         Hook(metrics, "admissible_sets")),
        bound_cache(caches.complexity_bytes / 4,
                    Hook(metrics, "completion_bounds")),
        slots(limits.max_concurrent_searches),
        memory(RequestMemory(limits, caches)),
        chunk_pool(std::make_shared<ChunkPool>(caches.arena_pool_bytes)),
        pool_releaser(chunk_pool, caches.arena_pool_release) {
    chunk_pool->Prefault(
        std::min(caches.arena_prefault_bytes, caches.arena_pool_bytes));
    metrics->SetArenaPoolSource([pool = chunk_pool] {
      return static_cast<double>(pool->retained_bytes());
    });
  }

  const CtmTableSet* tables;
  const ServerLimits limits;
  Metrics* metrics;
  // Keyed by the automaton's content.
  SharedCache<DpSolution> dp_cache;
  // Keyed by table, BDM config, |A| and stage length.
  SharedCache<StageClasses> classes_cache;
  // ... plus the limit.
  SharedCache<AdmissibleSet> admissible_cache;
  // Keyed by table, BDM config and final length.
  SharedCache<CompletionBound> bound_cache;
  // Searches running at once (--max_concurrent_searches), one unit each.
  Capacity slots;
  // What running requests may reserve in all.
  ServerMemory memory;
  // Shared by every search's node arena.
  std::shared_ptr<ChunkPool> chunk_pool;
  PoolReleaser pool_releaser;

  // --max_server_memory_bytes less the caches' and the pool's budgets (may
  // be <= 0: main refuses to start then).
  static int64_t RequestMemory(const ServerLimits& limits,
                               const CacheSizes& caches) {
    return limits.max_server_memory_bytes -
           static_cast<int64_t>(caches.dp_bytes + caches.complexity_bytes +
                                caches.arena_pool_bytes);
  }

 private:
  static std::function<void(bool)> Hook(Metrics* metrics, const char* name) {
    return [metrics, name](bool hit) { metrics->RecordCache(name, hit); };
  }
};

}  // namespace kplan::server

#endif  // KPLAN_SERVER_SERVER_STATE_H_
