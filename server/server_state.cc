#include "server/server_state.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_format.h"
#include "absl/time/time.h"
#include "core/cache/cache_key.h"
#include "core/requests/build_cost.h"
#include "core/util/available_memory.h"

namespace kplan::server {
namespace {

// A key of `kind` that starts with the table's name and the BDM
// configuration.
CacheKey EstimatorKey(const char* kind, const BuiltEstimator& estimator) {
  const BdmConfig& config = estimator.bdm->config();
  CacheKey key(kind);
  key.Add(estimator.table->name())
      .Add(PartitionName(config.partition))
      .Add(config.block)
      .Add(config.min_length)
      .Add(config.shift);
  return key;
}

std::function<void(bool)> CacheHook(Metrics* metrics, const char* name) {
  return [metrics, name](bool hit) { metrics->RecordCache(name, hit); };
}

}  // namespace

absl::Status ResolveMemoryCaps(ServerLimits& limits, const CacheSizes& caches) {
  if (limits.max_server_memory_bytes < 0 || limits.max_memory_bytes < 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "--max_server_memory_bytes and --max_memory_bytes must be >= 0 (0: "
        "derived), got %d and %d",
        limits.max_server_memory_bytes, limits.max_memory_bytes));
  }
  if (limits.max_concurrent_searches < 1) {
    return absl::InvalidArgumentError(
        absl::StrFormat("--max_concurrent_searches must be >= 1, got %d",
                        limits.max_concurrent_searches));
  }
  if (limits.max_server_memory_bytes == 0) {
    const int64_t available = AvailableMemoryBytes();
    limits.max_server_memory_bytes =
        available > 0 ? available / 4 * 3 : kUnknownMemoryServerBytes;
  }
  const int64_t fixed = static_cast<int64_t>(
      caches.dp_bytes + caches.complexity_bytes + caches.arena_pool_bytes);
  const int64_t left = limits.max_server_memory_bytes - fixed;
  if (left <= 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "--max_server_memory_bytes = %d leaves nothing for requests after "
        "the caches and the chunk pool (%d bytes: --dp_cache_bytes, "
        "--complexity_cache_bytes, --arena_pool_bytes)",
        limits.max_server_memory_bytes, fixed));
  }
  if (limits.max_memory_bytes == 0) {
    limits.max_memory_bytes = std::min(kMaxDerivedSearchMemoryBytes,
                                       left / limits.max_concurrent_searches);
  }
  if (limits.max_memory_bytes > left) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "--max_memory_bytes = %d does not fit in --max_server_memory_bytes = "
        "%d less the caches and pool (%d bytes left)",
        limits.max_memory_bytes, limits.max_server_memory_bytes, left));
  }
  if (limits.max_response_bytes < 1024) {
    return absl::InvalidArgumentError(
        absl::StrFormat("--max_response_bytes must be >= 1024, got %d",
                        limits.max_response_bytes));
  }
  return absl::OkStatus();
}

Capacity::Lease::Lease(Capacity* capacity, int64_t units)
    : capacity_(capacity) {
  if (capacity_ == nullptr) {
    ok_ = true;
    return;
  }
  int64_t used = capacity_->used_.load(std::memory_order_relaxed);
  while (units <= capacity_->capacity_ - used) {
    if (capacity_->used_.compare_exchange_weak(used, used + units)) {
      units_ = units;
      ok_ = true;
      return;
    }
  }
}

ServerState::ServerState(const CtmTableSet* tables, ServerLimits limits,
                         CacheSizes caches, Metrics* metrics)
    : tables(tables),
      limits(limits),
      metrics(metrics),
      // May be <= 0: main refuses to start then (ResolveMemoryCaps).
      memory(limits.max_server_memory_bytes -
             static_cast<int64_t>(caches.dp_bytes + caches.complexity_bytes +
                                  caches.arena_pool_bytes)),
      slots(limits.max_concurrent_searches),
      chunk_pool(std::make_shared<ChunkPool>(caches.arena_pool_bytes)),
      dp_cache_(caches.dp_bytes, CacheHook(metrics, "dp")),
      classes_cache_(caches.complexity_bytes / 2,
                     CacheHook(metrics, "stage_classes")),
      admissible_cache_(caches.complexity_bytes / 4,
                        CacheHook(metrics, "admissible_sets")),
      bound_cache_(caches.complexity_bytes / 4,
                   CacheHook(metrics, "completion_bounds")),
      pool_releaser_(chunk_pool, caches.arena_pool_release) {
  chunk_pool->Prefault(
      std::min(caches.arena_prefault_bytes, caches.arena_pool_bytes));
  metrics->SetArenaPoolSource([pool = chunk_pool] {
    return static_cast<double>(pool->retained_bytes());
  });
}

absl::Status ServerState::ReserveBuild(
    int64_t bytes, std::unique_ptr<Capacity::Lease>& lease) {
  if (absl::Status s = CheckMemory(
          bytes, 0, limits.max_memory_bytes,
          "building this automaton takes %d bytes, more than this server's "
          "--max_memory_bytes = %d for a whole request; shrink the automaton");
      !s.ok()) {
    return s;
  }
  lease = std::make_unique<Capacity::Lease>(&memory, bytes);
  if (!lease->ok()) {
    lease.reset();
    return absl::ResourceExhaustedError(absl::StrFormat(
        "building this automaton takes %d bytes of memory; %d of the %d "
        "bytes this server gives running requests (--max_server_memory_bytes) "
        "are reserved; retry later",
        bytes, memory.used(), memory.capacity()));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::shared_ptr<const DpSolution>> ServerState::Dp(
    const Automaton& automaton, const std::string& content_key,
    bool keep_all_values, WorkBudget& budget) {
  return dp_cache_.GetOrCompute(
      CacheKey("dp")
          .Add(content_key)
          .Add(keep_all_values ? "all-values" : "v0")
          .str(),
      budget,
      [&](WorkBudget& work)
          -> absl::StatusOr<std::shared_ptr<const DpSolution>> {
        absl::StatusOr<DpSolution> dp = DpSolution::Solve(
            automaton, DpOptions{.keep_all_values = keep_all_values}, &work);
        if (!dp.ok()) return dp.status();
        return std::make_shared<const DpSolution>(*std::move(dp));
      },
      [](const DpSolution& dp) { return dp.bytes(); });
}

absl::StatusOr<std::shared_ptr<const CompletionBound>> ServerState::Bound(
    const BuiltEstimator& estimator, uint32_t length, WorkBudget& budget) {
  return bound_cache_.GetOrCompute(
      EstimatorKey("bound", estimator).Add(length).str(), budget,
      [&](WorkBudget& work)
          -> absl::StatusOr<std::shared_ptr<const CompletionBound>> {
        // Small (one value per length and open-block state) and quick.
        absl::StatusOr<CompletionBound> b = CompletionBound::Create(
            estimator.table, estimator.bdm->config(), length);
        if (!b.ok()) return b.status();
        return std::make_shared<const CompletionBound>(*std::move(b));
      },
      [](const CompletionBound& b) { return b.bytes(); });
}

absl::StatusOr<std::shared_ptr<const StageClasses>> ServerState::Classes(
    const BuiltEstimator& estimator, int actions, int length,
    WorkBudget& budget) {
  return classes_cache_.GetOrCompute(
      EstimatorKey("classes", estimator).Add(actions).Add(length).str(), budget,
      [&](WorkBudget& work)
          -> absl::StatusOr<std::shared_ptr<const StageClasses>> {
        absl::StatusOr<StageClasses> c =
            StageClasses::Create(*estimator.bdm, actions, length,
                                 StageClasses::kDefaultMaxClasses, &work);
        if (!c.ok()) return c.status();
        return std::make_shared<const StageClasses>(*std::move(c));
      },
      [](const StageClasses& c) { return c.bytes(); });
}

absl::StatusOr<std::shared_ptr<const AdmissibleSet>> ServerState::Admissible(
    const BuiltEstimator& estimator, int actions, int length, double limit,
    const AdmissibleMethod& method, WorkBudget& budget) {
  CacheKey key = EstimatorKey("admissible", estimator);
  key.Add(actions).Add(length).Add(limit);
  if (method.search) key.Add("search").Add(method.margin);
  return admissible_cache_.GetOrCompute(
      key.str(), budget,
      [&](WorkBudget& work)
          -> absl::StatusOr<std::shared_ptr<const AdmissibleSet>> {
        absl::StatusOr<AdmissibleSet> set;
        if (method.search) {
          set = AdmissibleSet::Search(estimator.table, estimator.bdm->config(),
                                      actions, length, limit,
                                      AdmissibleSearch::kMargin, method.margin,
                                      budget.limits().max_nodes, &work);
        } else {
          absl::StatusOr<std::shared_ptr<const StageClasses>> classes =
              Classes(estimator, actions, length, work);
          if (!classes.ok()) return classes.status();
          set = AdmissibleSet::FromClasses(
              **classes, limit, AdmissibleSet::kDefaultMaxSequences, &work);
        }
        if (!set.ok()) return set.status();
        return std::make_shared<const AdmissibleSet>(*std::move(set));
      },
      [](const AdmissibleSet& s) { return s.bytes(); });
}

absl::StatusOr<std::unique_ptr<Admission>> Admission::Admit(
    ServerState& state, grpc::ServerContext* context, WorkLimits limits,
    bool slot, std::unique_ptr<Capacity::Lease> build) {
  const int64_t memory_bytes = limits.max_memory_bytes;
  const int64_t capacity = state.memory.capacity();
  if (memory_bytes > capacity) {
    return absl::ResourceExhaustedError(absl::StrFormat(
        "this request needs %d bytes of memory, more than the %d bytes this "
        "server gives all running requests (--max_server_memory_bytes less "
        "the caches and the chunk pool); lower budget.max_memory_bytes or "
        "the request's size",
        memory_bytes, capacity));
  }
  const int64_t built = build != nullptr ? build->units() : 0;
  std::unique_ptr<Admission> admission(
      new Admission(state, std::max<int64_t>(0, memory_bytes - built), slot,
                    std::move(build)));
  if (!admission->slot_.ok()) {
    return absl::ResourceExhaustedError(
        absl::StrFormat("%d searches are running, this server's limit "
                        "(--max_concurrent_searches); retry later",
                        state.slots.capacity()));
  }
  if (!admission->memory_.ok()) {
    return absl::ResourceExhaustedError(absl::StrFormat(
        "this request needs %d bytes of memory; %d of the %d bytes this "
        "server gives running requests (--max_server_memory_bytes) are "
        "reserved; retry later",
        memory_bytes, state.memory.used(), capacity));
  }
  limits.deadline = absl::FromChrono(context->deadline());
  // At least one byte: 0 would mean "no cap".
  limits.max_memory_bytes = std::max<int64_t>(1, memory_bytes);
  admission->budget_ = std::make_unique<WorkBudget>(
      limits, nullptr, [context] { return context->IsCancelled(); });
  return admission;
}

}  // namespace kplan::server
