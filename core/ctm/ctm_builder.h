// BuildCtm: computes the output distribution of an (n, m) Turing machine
// space, exhaustively or by uniform sampling, on several threads.
//
// Work is cut into units independent of the thread count (exhaustive:
// subtrees at a fixed branching depth; sampled: fixed chunks of machines,
// each with its own random stream), each thread accumulates its own counts,
// and integer counts are summed at the end, so a complete run gives the same
// counts for any number of threads.
//
// A run stops early, at a unit boundary, when *cancel becomes true or the
// time budget is spent; the result is then a valid partial distribution whose
// provenance records the machines actually run (complete == false). Progress
// is reported from the calling thread.
//
// BuildCtm() is thread-compatible: concurrent calls share nothing.
#ifndef KPLAN_CORE_CTM_CTM_BUILDER_H_
#define KPLAN_CORE_CTM_CTM_BUILDER_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "core/complexity/ctm_table.h"
#include "core/ctm/output_counts.h"

namespace kplan::ctm {

struct BuildProgress {
  double fraction = 0;    // of the planned work done, 0..1
  uint64_t machines = 0;  // machines accounted for so far
  uint64_t halting = 0;   // of which halted
  double elapsed_s = 0;
  double machines_per_s = 0;
  double eta_s = 0;         // remaining time at the current rate
  uint64_t units_done = 0;  // work units (subtrees or chunks) finished
  uint64_t units_total = 0;
};

struct BuildOptions {
  int states = 0;
  int symbols = 0;
  bool exhaustive = false;
  uint64_t samples = 0;     // sampled runs: machines to draw
  uint64_t step_limit = 0;  // 0: DefaultStepLimit(states, symbols)
  int max_length = 12;      // longer outputs count as halting, unrecorded
  uint64_t seed = 1;
  int threads = 0;  // 0: std::thread::hardware_concurrency()
  // Exhaustive reductions and non-halting filters (all exact; off only to
  // validate them).
  bool mirror = true;
  bool relabel = true;
  bool filters = true;
  bool track_strings = false;  // keep exact per-string counts (small runs)
  absl::Duration time_budget = absl::InfiniteDuration();
  const std::atomic<bool>* cancel = nullptr;  // may be set from any thread
  std::function<void(const BuildProgress&)> progress;
  absl::Duration progress_interval = absl::Seconds(1);
};

struct BuildResult {
  OutputCounts counts;
  bool complete = false;
  uint64_t steps = 0;  // transitions simulated
  double seconds = 0;
  int threads = 0;
  CtmProvenance provenance;
};

// The step limit used when none is given: the busy-beaver step counts where
// they are known and small ((2,2) 6, (3,2) 21, (4,2) 107, (2,3) 38), 500 for
// (5,2) as in the published tables, else 2000.
uint64_t DefaultStepLimit(int states, int symbols);

// The kplan-ctm command line that reproduces a build.
std::string BuildCommand(const BuildOptions& options);

// INVALID_ARGUMENT for a bad space, an exhaustive space too large for 64-bit
// counts, a sampled run without samples, or bad lengths.
absl::StatusOr<BuildResult> BuildCtm(const BuildOptions& options);

}  // namespace kplan::ctm

#endif  // KPLAN_CORE_CTM_CTM_BUILDER_H_
